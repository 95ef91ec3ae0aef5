"""The public API: ``import pfaffian as pf`` is cheap and names the main objects."""

import importlib
import pkgutil
import subprocess
import sys

import pytest

import pfaffian as pf

SUBPACKAGES = sorted(
    info.name for info in pkgutil.iter_modules(pf.__path__, "pfaffian.") if info.ispkg
)


def test_import_pfaffian_loads_no_heavy_library():
    code = "import sys, pfaffian; print(sorted(set(sys.modules) & {'numpy', 'sympy', 'numba'}))"
    output = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert output.strip() == "[]"


@pytest.mark.parametrize(
    "name",
    [
        "ConstrainedSystem",
        "reduce_system",
        "OptimalSlidingManifold",
        "OutputTracker",
        "simulate",
        "load_scenario",
        "Vehicle",
    ],
)
def test_the_main_names_are_at_the_top_level(name):
    assert name in pf.__all__ and name in dir(pf)
    obj = getattr(pf, name)
    assert getattr(importlib.import_module(obj.__module__), name) is obj


def test_every_top_level_name_resolves_and_unknown_ones_do_not():
    assert sorted(pf.__all__) == sorted(dir(pf))
    for name in pf.__all__:
        assert getattr(pf, name) is not None
    with pytest.raises(AttributeError, match="has no attribute 'simulat'"):
        pf.simulat


@pytest.mark.parametrize("package", SUBPACKAGES)
def test_every_subpackage_declares_its_public_names(package):
    module = importlib.import_module(package)
    assert module.__all__, package
    for name in module.__all__:
        assert getattr(module, name) is not None, f"{package}.{name}"
