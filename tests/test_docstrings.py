"""Every public function and class has a numpydoc docstring with its parameters documented.

Uses ``numpydoc.validate`` as python-control does. Checked: a docstring exists (GL08), it has
a summary (SS01), every parameter is documented (PR01) and no unknown one is (PR02).
"""

import enum
import importlib
import inspect
import pkgutil

import pytest
from numpydoc.validate import validate

import pfaffian

CHECKED = {"GL08", "SS01", "PR01", "PR02"}


def public_objects():
    for info in pkgutil.walk_packages(pfaffian.__path__, "pfaffian."):
        module = importlib.import_module(info.name)
        for name, obj in vars(module).items():
            if name.startswith("_") or getattr(obj, "__module__", None) != module.__name__:
                continue
            if inspect.isclass(obj) and issubclass(obj, enum.Enum):
                continue  # an enum's members are its documentation, its signature is Enum's
            if inspect.isfunction(obj) or inspect.isclass(obj):
                yield f"{module.__name__}.{name}", obj
                if inspect.isclass(obj):
                    for attr, member in vars(obj).items():
                        if attr.startswith("_") or not inspect.isfunction(member):
                            continue
                        yield f"{module.__name__}.{name}.{attr}", member


OBJECTS = dict(public_objects())


@pytest.mark.parametrize("path", sorted(OBJECTS))
def test_numpydoc(path):
    errors = [f"{code}: {text}" for code, text in validate(path)["errors"] if code in CHECKED]
    assert not errors, "\n".join(errors)
