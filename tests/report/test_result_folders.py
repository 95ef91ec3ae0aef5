"""Reading result folders back: kinds, runs, metrics, the stored scenario and payload."""

import json

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.report.folders import folder_kind, load_run_folder, read_result


def test_the_three_kinds_are_recognised(compare_folder, simulate_folder, sweep_folder):
    assert folder_kind(compare_folder) == "compare"
    assert folder_kind(simulate_folder) == "simulate"
    assert folder_kind(sweep_folder) == "sweep"


def test_other_folders_are_refused_naming_the_field(tmp_path):
    with pytest.raises(ValidationError) as info:
        folder_kind(tmp_path)
    assert info.value.field == "directory"
    with pytest.raises(ValidationError) as info:
        folder_kind(tmp_path / "missing")
    assert info.value.field == "directory"
    (tmp_path / "file.txt").write_text("x")
    with pytest.raises(ValidationError):
        folder_kind(tmp_path / "file.txt")


def test_a_sweep_folder_has_no_runs(sweep_folder):
    with pytest.raises(ValidationError, match="sweep folder"):
        load_run_folder(sweep_folder)


def test_unreadable_metrics_are_a_validation_error(simulate_folder, tmp_path):
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / "ors.nc").write_bytes((simulate_folder / "ors.nc").read_bytes())
    (broken / "ors_metrics.json").write_text("{not json")
    with pytest.raises(ValidationError, match="cannot read"):
        load_run_folder(broken)


def test_unreadable_netcdf_is_a_validation_error(tmp_path):
    (tmp_path / "bad.nc").write_text("not netcdf")
    with pytest.raises(ValidationError, match="cannot read"):
        read_result(tmp_path / "bad.nc")


def test_runs_come_back_as_written(compare_folder, paper_short):
    run = load_run_folder(compare_folder)
    assert list(run.results) == ["OPID", "ORS"]
    ors = run.results["ORS"]
    stored = json.loads((compare_folder / "ors_metrics.json").read_text())
    assert run.metrics["ORS"].max_position_error_m == stored["max_position_error_m"]
    assert ors.time[-1] == pytest.approx(paper_short.values["simulation"]["duration_s"])
    assert ors.names["full_coordinate"][:3] == ["x_b", "y_b", "theta"]
    # the scenario as the run read it, with every section
    assert run.scenario["model"] == "rover"
    assert run.scenario["name"] == paper_short.name
    assert run.scenario["vehicle"] == paper_short.values["vehicle"]
    assert run.scenario["controller"]["kappa"] == paper_short.values["controller"]["kappa"]
    assert any(p.name == "ors.csv" for p in run.files)


def test_payload_position_is_the_time_law_of_table_i(compare_folder, paper_short):
    """x_l = −A_x cos(ω_x t), y_l = A_y sin(ω_y t) in the body frame (Table I)."""
    ors = load_run_folder(compare_folder).results["ORS"]
    u = paper_short.values["uncertainty"]
    t = ors.time
    expected = np.c_[
        -u["x_l_amplitude"] * np.cos(u["x_l_frequency"] * t),
        u["y_l_amplitude"] * np.sin(u["y_l_frequency"] * t),
    ]
    np.testing.assert_allclose(ors["payload"], expected, atol=1e-12)
    assert ors.names["body_axis"] == ["x", "y"]


def test_runs_without_their_scenario_are_refused(simulate_folder, tmp_path):
    """A folder from before runs stored the scenario: say so, do not guess the vehicle."""
    old = tmp_path / "old"
    old.mkdir()
    result = read_result(simulate_folder / "ors.nc")
    del result.attributes["scenario_values"]
    result.to_netcdf(old / "ors.nc")
    (old / "ors_metrics.json").write_text((simulate_folder / "ors_metrics.json").read_text())
    with pytest.raises(ValidationError, match="scenario"):
        load_run_folder(old)
