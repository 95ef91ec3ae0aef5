"""The report of ``pfaffian analyze MODEL --json``: keys, values, serialisation, errors."""

import json

import pytest

from pfaffian.analysis import analysis_report
from pfaffian.errors import ValidationError


def test_rover_report(rover_analysis):
    report = rover_analysis.as_dict()
    expected = {
        "reachability_rank": 9,
        "state_dimension": 9,
        "closure_dimension": 7,
        "holonomic": 4,
        "nonholonomic": 5,
        "full_state_linearizable": False,
        "relative_degree": [2, 2],
        "det_F": "R_w*l",
        "observability_rank_moving": 6,
        "observability_rank_rest": 4,
        "observability_rank_moving_invariant_under_G": 6,
        "observability_rank_rest_invariant_under_G": 6,
        "unobservable": ["psi_1 + psi_2", "psi_p", "psi_s"],
    }
    assert {k: report[k] for k in expected} == expected
    zero = report["zero_dynamics"]
    assert (zero["forward"], zero["backward"]) == ("stable", "unstable")
    assert zero["internal"] == ["theta", "delta_p"]
    assert [round(re, 6) for re, _ in zero["eigenvalues"]["forward"]] == [-1.0, -1.0]
    assert [round(re, 6) for re, _ in zero["eigenvalues"]["backward"]] == [1.0, 1.0]
    assert report["full_state_linearizability"]["failed"] == "F_2 is not involutive"
    assert report["output_acceleration_residual"] < 1e-12
    assert report["null_reasons"] == {}
    assert json.loads(json.dumps(report)) == report


def test_differential_drive_report(drive):
    """Through the public function, as the CLI calls it."""
    report = analysis_report(drive, samples=8, seed=0)
    expected = {
        "reachability_rank": 6,
        "state_dimension": 6,
        "closure_dimension": 4,
        "holonomic": 1,
        "nonholonomic": 2,
        "full_state_linearizable": False,
        "relative_degree": [2, 2],
        "det_F": "R**2*l/(2*c)",
        "observability_rank_moving": 5,
        "observability_rank_rest": 4,
        "observability_rank_moving_invariant_under_G": 5,
        "observability_rank_rest_invariant_under_G": 5,
        "unobservable": ["phi_L + phi_R"],
    }
    assert {k: report[k] for k in expected} == expected
    assert report["zero_dynamics"]["forward"] == "stable"
    assert report["zero_dynamics"]["backward"] == "unstable"
    assert json.loads(json.dumps(report)) == report


def test_report_without_output(drive_without_output):
    report = analysis_report(drive_without_output, samples=4)
    assert report["reachability_rank"] == 6
    assert report["full_state_linearizable"] is False
    assert report["has_output"] is False
    for key in ("relative_degree", "det_F", "observability_rank_moving", "unobservable",
                "zero_dynamics"):  # fmt: skip
        assert report[key] is None
        assert "no output" in report["null_reasons"][key]
    json.dumps(report)


def test_sleigh_report(sleigh):
    report = analysis_report(sleigh, samples=4, seed=1)
    assert (report["reachability_rank"], report["state_dimension"]) == (5, 5)
    assert (report["holonomic"], report["nonholonomic"]) == (0, 1)
    assert report["det_F"] == "l"
    assert report["unobservable"] == []
    assert report["zero_dynamics"]["forward"] == "stable"


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"samples": 1}, "samples"),
        ({"seed": -1}, "seed"),
        ({"samples": "8"}, "samples"),
        ({"samples": 10**6}, "samples"),
    ],
)
def test_report_validation(drive, kwargs, field):
    with pytest.raises(ValidationError) as info:
        analysis_report(drive, **kwargs)
    assert info.value.field == field


def test_report_needs_a_reduced_system():
    with pytest.raises(ValidationError) as info:
        analysis_report("rover")
    assert info.value.field == "reduced"
