"""The public API's docstrings: numpydoc-complete, and their examples run as doctests.

Uses ``numpydoc.validate`` as python-control does. Checked for every public function and
class (and public method) of every public module (no leading underscore): a docstring
exists (GL08), it has a summary (SS01), every parameter is documented (PR01) and no unknown
one is (PR02). Every ``>>>`` example in the package's docstrings runs as a doctest.
"""

import doctest
import enum
import importlib
import inspect
import pkgutil

import pytest
from numpydoc.validate import validate

import pfaffian

CHECKED = {"GL08", "SS01", "PR01", "PR02"}


def modules(public_only):
    yield pfaffian
    for info in pkgutil.walk_packages(pfaffian.__path__, "pfaffian."):
        if public_only and any(part.startswith("_") for part in info.name.split(".")):
            continue
        yield importlib.import_module(info.name)


def public_objects():
    for module in modules(public_only=True):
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
EXAMPLES = {
    test.name: test
    for module in modules(public_only=False)
    for test in doctest.DocTestFinder().find(module, module.__name__)
    if test.examples and test.name.startswith(module.__name__)
}


@pytest.mark.parametrize("path", sorted(OBJECTS))
def test_numpydoc(path):
    errors = [f"{code}: {text}" for code, text in validate(path)["errors"] if code in CHECKED]
    assert not errors, "\n".join(errors)


def test_private_modules_are_not_part_of_the_checked_api():
    assert not [path for path in OBJECTS if "._" in path]
    assert "pfaffian.control.tracker.OutputTracker" in OBJECTS


@pytest.mark.parametrize("name", sorted(EXAMPLES))
def test_docstring_examples_run(name):
    test = EXAMPLES[name]
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    report = []
    runner.run(test, out=report.append)
    assert runner.failures == 0, "".join(report)
