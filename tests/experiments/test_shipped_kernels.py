"""The shipped vehicles' generated kernel source: current, reproducible, used by a first run."""

from __future__ import annotations

from pathlib import Path

import pytest

from pfaffian.experiments import case, shipped_kernels
from pfaffian.experiments.scenario import load_scenario
from pfaffian.experiments.shipped_kernels import (
    KERNEL_DIRECTORY,
    Configuration,
    generate_kernel_source,
    shipped_configurations,
    shipped_file,
    shipped_model,
)
from pfaffian.mechanics.numeric import cached_model

ROOT = Path(__file__).resolve().parents[2]
STALE = "the shipped kernel sources are stale: run `make kernels` and commit the folder"


def _alias(name: str, parameters: tuple[tuple[str, float], ...], variant: str) -> str:
    return case.shipped_vehicle_alias(Configuration(name, parameters, variant))


def test_every_shipped_configuration_has_its_current_source() -> None:
    # the key holds the hashes of the derivation, the models and the closed loop: any edit
    # of them makes these files unreachable until they are regenerated
    expected = {shipped_file(_alias(*c)) for c in shipped_configurations()}
    assert len(expected) == 5  # four vehicles, the rover with two variants
    assert expected == set(KERNEL_DIRECTORY.glob("*.py.txt")), STALE
    for path in expected:
        assert shipped_kernels._read_source(path) is not None, f"{path.name}: bad checksum"


def test_the_shipped_scenarios_use_shipped_sources() -> None:
    shipped = {_alias(*c) for c in shipped_configurations()}
    for name in ("paper.toml", "paper-derived.toml", "vehicles/car.toml"):
        scenario = load_scenario(ROOT / "scenarios" / name)
        parameters = tuple(sorted(scenario.values["vehicle"].items()))
        variant = scenario.values["uncertainty"]["variant"]
        assert _alias(scenario.model, parameters, variant) in shipped, name


def test_regeneration_gives_the_same_bytes() -> None:
    # the smallest vehicle (the rover takes a minute); `make kernels` regenerates all
    configuration = next(c for c in shipped_configurations() if c.name == "chaplygin-sleigh")
    source = shipped_kernels._read_source(shipped_file(_alias(*configuration)))
    assert source == generate_kernel_source(configuration), STALE


def test_a_first_run_loads_the_shipped_source_without_deriving(
    monkeypatch, tmp_path, reduce_calls
) -> None:
    monkeypatch.setenv("PFAFFIAN_CACHE_DIR", str(tmp_path))  # an empty cache
    scenario = load_scenario(ROOT / "scenarios" / "paper.toml")
    parameters = tuple(sorted(scenario.values["vehicle"].items()))
    model = case.vehicle_model.__wrapped__("rover", parameters, "paper")
    assert reduce_calls == []
    alias = _alias("rover", parameters, "paper")
    assert model.source == shipped_kernels._read_source(shipped_file(alias))
    assert model.n_eta == 2 and "closed_loop" in model.metadata
    stored = cached_model(alias, "python")  # now in the cache as well
    assert stored is not None and stored.source == model.source


def test_a_damaged_or_missing_file_is_not_used(monkeypatch, tmp_path) -> None:
    alias = _alias(*shipped_configurations()[0])
    monkeypatch.setattr(shipped_kernels, "KERNEL_DIRECTORY", tmp_path / "kernels")
    monkeypatch.setenv("PFAFFIAN_CACHE_DIR", str(tmp_path / "cache"))
    assert shipped_model(alias, "python") is None  # missing
    (tmp_path / "kernels").mkdir()
    text = (KERNEL_DIRECTORY / shipped_file(alias).name).read_text()
    shipped_file(alias).write_text(text.replace("math.sin", "math.cos", 1))
    assert shipped_model(alias, "python") is None  # checksum mismatch: derive instead


@pytest.mark.parametrize("text", ["", "one line only\n"])
def test_truncated_files_read_as_missing(tmp_path, text: str) -> None:
    path = tmp_path / "x.py.txt"
    path.write_text(text)
    assert shipped_kernels._read_source(path) is None
