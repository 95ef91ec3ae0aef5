"""Both compiled loops run the traction-aware allocations as the reference engine does (1e-9).

The rover (paper scenario) and the car, ``load_weighted`` and ``traction``, rolling and slip
contact, with motor limits; μ low enough that the traction box binds.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pfaffian.experiments.case import build_case, case_engine, run_case

ROOT = Path(__file__).resolve().parents[2]
METRICS = (
    "allocation_infeasible_fraction", "saturated_fraction", "max_position_error_m",
    "rms_output_error_m", "peak_wheel_input", "chattering_rms", "max_traction_utilisation",
)  # fmt: skip
PAPER = "scenarios/paper.toml"
CAR = "scenarios/vehicles/car.toml"
#: The car's models compile cold in a test session (minutes): marked slow, as elsewhere.
CAR_CASES = [
    pytest.param(CAR, method, contact, marks=pytest.mark.slow)
    for method in ("load_weighted", "traction")
    for contact in ("rolling", "slip")
]


def scenario(path: str, method: str, contact: str, mu: float, limit: float, duration: float):
    from pfaffian.experiments.scenario import load_scenario

    return load_scenario(ROOT / path).with_changes(
        {
            "allocation": {"method": method},
            "contact": {"model": contact, "friction_coefficient": mu},
            "actuators": {"torque_limit_Nm": limit},
            "simulation": {"duration_s": duration},
            "metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0},
        }
    )


@pytest.mark.parametrize(
    ("path", "method", "contact"),
    [
        (PAPER, "load_weighted", "rolling"),
        (PAPER, "traction", "rolling"),
        (PAPER, "load_weighted", "slip"),
        (PAPER, "traction", "slip"),
        *CAR_CASES,
    ],
)
def test_compiled_loops_equal_the_reference_engine(path, method, contact):
    # μ = 0.1 under the scenario's gravity: the start-up asks for more than traction allows
    case = build_case(scenario(path, method, contact, 0.1, 20.0, 0.05), "ors")
    assert case_engine(case) == "compiled"
    compiled, metrics = run_case(case, "compiled")
    reference, expected = run_case(case, "reference")
    assert compiled.attributes["engine"] == "compiled"
    for name, values in reference.series.items():
        scale = max(1.0, float(np.max(np.abs(values))))
        np.testing.assert_allclose(compiled[name], values, rtol=0, atol=1e-9 * scale, err_msg=name)
    for name in METRICS:
        want, got = getattr(expected, name), getattr(metrics, name)
        if want is None:
            assert got is None, name
        else:
            assert got == pytest.approx(want, rel=1e-9, abs=1e-12), name
    assert metrics.allocation_infeasible_fraction is not None
    if method == "traction" and path == PAPER:  # lunar g: the box binds (the car's g does not)
        assert metrics.allocation_infeasible_fraction > 0.5


def test_the_default_allocation_is_unchanged_in_the_compiled_loop():
    # pseudo-inverse: no infeasible share, and the same torques as the reference engine
    case = build_case(scenario(PAPER, "pseudo_inverse", "rolling", 0.1, 20.0, 0.05), "ors")
    compiled, metrics = run_case(case, "compiled")
    reference, _ = run_case(case, "reference")
    assert metrics.allocation_infeasible_fraction is None
    np.testing.assert_allclose(compiled["tau"], reference["tau"], rtol=0, atol=1e-9)
