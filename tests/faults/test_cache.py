"""The kernel cache survives damage and interruption (issue 12, item 6)."""

import logging
import subprocess
import sys
import uuid
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from pfaffian import cli
from pfaffian.experiments import case, shipped_kernels
from pfaffian.mechanics import codegen
from pfaffian.mechanics.codegen import Kernel
from pfaffian.mechanics.numeric import compile_kernels
from pfaffian.mechanics.system import fingerprint

x = sp.Symbol("x")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    """An empty private kernel cache."""
    monkeypatch.setenv("PFAFFIAN_CACHE_DIR", str(tmp_path))
    return tmp_path / "kernels"


def tiny(calls, power):
    """A build function of one scalar kernel x**power that counts its calls."""

    def build():
        calls.append(power)
        return [Kernel("f", (("q", (x,)),), sp.Matrix([[x**power]]), scalar=True)], {}, {}, ""

    return build


def test_a_damaged_source_entry_is_rebuilt(cache, caplog):
    calls = []
    key = ("faults", uuid.uuid4().hex)
    first = compile_kernels(key, tiny(calls, 3), backend="python")
    assert first.module.f(np.array([2.0])) == 8.0
    compile_kernels(key, tiny(calls, 3), backend="python")
    assert calls == [3]  # an intact entry is reused
    (entry,) = cache.glob("source_*.py.txt")
    entry.write_text(entry.read_text()[:-25])  # truncated, as by a full disk or a crash
    with caplog.at_level(logging.WARNING, logger="pfaffian"):
        again = compile_kernels(key, tiny(calls, 3), backend="python")
    assert calls == [3, 3] and "damaged; rebuilding" in caplog.text
    assert again.module.f(np.array([2.0])) == 8.0
    assert codegen.cached_source(fingerprint(*key)) is not None  # stored again, intact


def test_a_binary_source_entry_is_rebuilt(cache):
    calls = []
    key = ("faults", uuid.uuid4().hex)
    compile_kernels(key, tiny(calls, 2), backend="python")
    (entry,) = cache.glob("source_*.py.txt")
    entry.write_bytes(b"\xff\xfe\x00garbage")
    compile_kernels(key, tiny(calls, 2), backend="python")
    assert calls == [2, 2]


def test_a_damaged_kernel_module_is_rewritten(cache):
    source = codegen.generate_source(
        [Kernel("g", (("q", (x,)),), sp.Matrix([[x + 33]]), scalar=True)]
    )
    module = codegen.load_module(source, "python")
    path = Path(module.__file__)
    del sys.modules[module.__name__]
    path.write_text("raise SystemExit('damaged')\n")
    again = codegen.load_module(source, "python")
    assert again.g(np.array([0.0])) == 33.0


def test_an_interrupted_compile_stores_nothing(cache, sleigh_scenario, monkeypatch, capsys):
    def interrupt(*_args, **_kwargs):
        raise KeyboardInterrupt

    scenario = sleigh_scenario
    monkeypatch.setattr("pfaffian.mechanics.numeric.generate_source", interrupt)
    # a package without the shipped source, so that the first run derives
    monkeypatch.setattr(shipped_kernels, "KERNEL_DIRECTORY", cache.parent / "none")
    case.vehicle_model.cache_clear()
    try:
        assert cli.main(["simulate", str(scenario), "--controller", "ors"]) == 130
    finally:
        case.vehicle_model.cache_clear()
    lines = capsys.readouterr().err.splitlines()
    # the first line comes before the symbolic reduction, the second before code generation
    assert lines[0].startswith("pfaffian: deriving the chaplygin-sleigh model's reduced")
    assert lines[1].startswith("pfaffian: deriving and compiling the Chaplygin sleigh model")
    assert lines[-1].startswith("pfaffian: interrupted")
    assert not cache.exists() or list(cache.iterdir()) == []


def test_uncached_modules_leave_no_folder_behind():
    program = (
        "import sympy as sp\n"
        "from pfaffian.mechanics import codegen\n"
        "x = sp.Symbol('x')\n"
        "k = codegen.Kernel('h', (('q', (x,)),), sp.Matrix([[2 * x]]), scalar=True)\n"
        "m = codegen.load_module(codegen.generate_source([k]), 'python', cache=False)\n"
        "print(m.__file__)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", program], capture_output=True, text=True, check=True
    )
    path = Path(done.stdout.strip())
    assert path.name.startswith("pfaffian_kernels_") and not path.parent.exists()


def test_damaged_numba_machine_code_is_recompiled(cache, caplog):
    source = codegen.generate_source(
        [Kernel("k", (("q", (x,)),), sp.Matrix([[3 * x - 1]]), scalar=True)]
    )
    module = codegen.load_module(source, "numba")
    assert module.k(np.array([1.0])) == 2.0  # compiles and writes numba's cache
    stored = sorted((cache / "__pycache__").glob(f"{module.__name__}.*.nb[ic]"))
    assert {p.suffix for p in stored} == {".nbi", ".nbc"}
    for path in stored:
        path.write_bytes(path.read_bytes()[:20])  # truncated
    del sys.modules[module.__name__]
    with caplog.at_level(logging.WARNING, logger="pfaffian"):
        again = codegen.load_module(source, "numba")
    assert "machine code" in caplog.text and "damaged; recompiling" in caplog.text
    assert again.k(np.array([1.0])) == 2.0
