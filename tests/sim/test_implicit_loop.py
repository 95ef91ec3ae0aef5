"""The closed loop with an implicit ι_Q against the explicit one, on both engines (issue 15).

The differential drive reduced with θ implicit (:mod:`pfaffian.models.implicit_drive`: θ
solved by Newton's method in the loop, from the last step's value) must run exactly as the
shipped differential drive (θ eliminated in closed form): the same motion, torques and
metrics, in the compiled loop and in the reference engine.
"""

from pathlib import Path

import numpy as np
import pytest

from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.models.implicit_drive import NAME

ROOT = Path(__file__).resolve().parents[2]
SIGNALS = ("q", "eta", "tau", "s", "e", "e_dot", "v_eq", "v_s", "uncertainty_ratio")
FULL = ("q_full", "q_full_desired", "q_full_dot")
METRICS = ("max_output_error_m", "rms_position_error_m", "chattering_rms")


def relative_gap(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


def _runs(changes, engines):
    explicit = load_scenario(ROOT / "scenarios" / "vehicles" / "differential-drive.toml")
    explicit = explicit.with_changes(
        {
            "simulation": {"duration_s": 2.0, "log_every": 1, "integrator": "rk4"},
            "metrics": {"steady_state_start_s": 0.5},
            **changes,
        }
    )
    implicit = explicit.with_changes({"vehicle": {"name": NAME}})
    return {
        (kind, engine): run_case(build_case(scenario, "ors"), engine)
        for kind, scenario in (("explicit", explicit), ("implicit", implicit))
        for engine in engines
    }


def _assert_same(implicit, explicit, label):
    (a, ma), (b, mb) = implicit, explicit
    assert a.names["full_coordinate"] == b.names["full_coordinate"]
    for key in (*SIGNALS, *FULL):
        assert relative_gap(a[key], b[key]) < 1e-9, (label, key)
    da, db = ma.to_dict(), mb.to_dict()
    for key in METRICS:
        if db[key] is None:  # e.g. no chattering window
            assert da[key] is None, (label, key)
        else:
            assert da[key] == pytest.approx(db[key], rel=1e-9), (label, key)


@pytest.mark.slow
def test_implicit_heading_runs_as_the_explicit_one_on_both_engines():
    runs = _runs({}, ("compiled", "reference"))
    for engine in ("compiled", "reference"):
        _assert_same(runs["implicit", engine], runs["explicit", engine], engine)
    compiled, reference = runs["implicit", "compiled"][0], runs["implicit", "reference"][0]
    for key in SIGNALS:
        assert relative_gap(compiled[key], reference[key]) < 1e-9, key


@pytest.mark.slow
def test_sampled_noisy_controller_with_an_implicit_heading():
    # the measured q gets its own Newton solve (warm from the last measurement's θ)
    sampling = {"controller_rate_hz": 100.0, "delay_s": 0.002, "position_noise_m": 0.001,
                "velocity_noise": 0.01, "seed": 3}  # fmt: skip
    runs = _runs({"sampling": sampling}, ("compiled",))
    _assert_same(runs["implicit", "compiled"], runs["explicit", "compiled"], "sampled")
