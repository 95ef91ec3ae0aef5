"""An implicit reduction's generated pieces: cached on disk, checksummed, rebuilt when damaged."""

import logging

import numpy as np
import pytest
import sympy as sp

from pfaffian.mechanics import ConstrainedSystem, ImplicitReduction

x, y, x_dot, y_dot = sp.symbols("x y x_dot y_dot", real=True)
CURVE = x + sp.sin(x) / 2 + y + sp.sin(y) / 2


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("PFAFFIAN_CACHE_DIR", str(tmp_path))
    return tmp_path / "kernels"


def bead(mass=0.5):
    system = ConstrainedSystem(
        (x, y), constraints=sp.Matrix([[CURVE.diff(x), CURVE.diff(y)]]), inputs=sp.zeros(2, 0),
        kinetic_energy=mass * (x_dot**2 + y_dot**2) / 2, potential=mass * 9.81 * y,
    )  # fmt: skip
    return ImplicitReduction(system, holonomic=[CURVE], dependent=[y], quasi_velocities=[x_dot])


def test_a_second_reduction_reads_the_cache_and_a_damaged_entry_is_rebuilt(cache, caplog):
    state = np.array([0.4, 0.3])
    with caplog.at_level(logging.INFO, logger="pfaffian"):
        first = bead().rates(state)
    assert "deriving the kernels" in caplog.text
    (entry,) = cache.glob("source_*.py.txt")
    caplog.clear()
    with caplog.at_level(logging.INFO, logger="pfaffian"):
        assert np.array_equal(bead().rates(state), first)
    assert "deriving" not in caplog.text  # read from the cache
    entry.write_text(entry.read_text()[:-40])  # truncated by a crash or a full disk
    with caplog.at_level(logging.INFO, logger="pfaffian"):
        assert np.array_equal(bead().rates(state), first)
    assert "damaged; rebuilding" in caplog.text and "deriving the kernels" in caplog.text
    assert len(list(cache.glob("source_*.py.txt"))) == 1


def test_the_key_is_the_description(cache):
    state = np.array([0.4, 0.3])
    light, heavy = bead(0.5), bead(2.0)
    # the same motion (mass cancels), from two entries
    assert light.rates(state) == pytest.approx(heavy.rates(state), rel=1e-13)
    assert len(list(cache.glob("source_*.py.txt"))) == 2


def test_without_cache_nothing_is_written(cache):
    system = bead().system
    model = ImplicitReduction(
        system, holonomic=[CURVE], dependent=[y], quasi_velocities=[x_dot], cache=False
    )
    before = set(cache.glob("*"))
    model.rates(np.array([0.1, 0.0]))
    assert set(cache.glob("*")) == before


def test_a_snapshot_restores_the_reduction_without_its_description(cache):
    from pfaffian.mechanics.snapshot import DescriptionRecord, cached_reduction

    builds = []

    def build():
        builds.append(1)
        return bead()

    key = ("bead", "v1")
    state = np.array([0.4, 0.3])
    first = cached_reduction(key, build)
    again = cached_reduction(key, build)
    assert builds == [1] and isinstance(again.system, DescriptionRecord)
    assert np.array_equal(again.rates(state), first.rates(state))
    assert again.state == first.state and again.holonomic == first.holonomic
    assert again.full_coordinates(np.array([0.7])) == pytest.approx(
        first.full_coordinates(np.array([0.7])), abs=1e-15
    )
    entries = sorted(cache.glob("source_*.py.txt"), key=lambda p: p.stat().st_size)
    record = next(p for p in entries if p.read_text().count('"fingerprint"'))
    record.write_text(record.read_text()[:-30])  # damaged: rebuilt
    assert isinstance(cached_reduction(key, build).system, ConstrainedSystem)
    assert builds == [1, 1]
    pieces = next(p for p in cache.glob("source_*.py.txt") if "SHAPES" in p.read_text())
    pieces.unlink()  # the record alone is not enough: rebuilt
    assert isinstance(cached_reduction(key, build).system, ConstrainedSystem)
    assert builds == [1, 1, 1]
