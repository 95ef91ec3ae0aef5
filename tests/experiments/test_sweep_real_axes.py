"""Sweeps over the real-world scenario keys: μ, motor limits, control rate, noise, allocation."""

from __future__ import annotations

import copy

import pandas as pd
import pytest
from tests.experiments.test_sweep_spec import SCENARIOS

from pfaffian.errors import ValidationError
from pfaffian.experiments.sweep_runner import run_in_process
from pfaffian.experiments.sweep_spec import parse_sweep_spec, whole_step_rate

BASE = {
    "name": "real",
    "scenario": "paper.toml",
    "duration_s": 0.2,
    "overrides": {"metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0}},
    "grid": {
        "controller": ["ors"],
        # as TOML reads the dotted keys contact.friction_coefficient = [...]
        "contact": {"friction_coefficient": [0.3, 0.6]},
        "sampling": {"controller_rate_hz": [1000.0, 100.0]},
        "allocation": {"method": ["pseudo_inverse", "traction"]},
    },
}


def spec_of(**changes):
    raw = copy.deepcopy(BASE)
    raw.update(changes)
    return parse_sweep_spec(raw, SCENARIOS)


def test_scenario_axes_parse_and_reach_the_cases():
    spec = spec_of()
    assert spec.case_count == 8
    assert spec.grid["contact.friction_coefficient"] == (0.3, 0.6)
    assert "allocation.method" in spec.varying_axes
    changes = spec.case(spec.case_count - 1).changes
    assert changes["contact"] == {"friction_coefficient": 0.6}
    assert changes["sampling"] == {"controller_rate_hz": 100.0}
    assert changes["allocation"] == {"method": "traction"}
    # a quoted key names the same axis
    quoted = spec_of(grid={"controller": ["ors"], "contact.friction_coefficient": [0.3, 0.6]})
    assert quoted.grid["contact.friction_coefficient"] == (0.3, 0.6)
    assert quoted.case(0).changes.get("sampling") is None  # untouched keys keep the base value


@pytest.mark.parametrize(
    ("axis", "field"),
    [
        (
            {"contact": {"friction_coefficient": [0.5, 20.0]}},
            "grid.contact.friction_coefficient[1]",
        ),
        ({"allocation": {"method": ["magic"]}}, "grid.allocation.method[0]"),
        ({"sampling": {"controller_rate_hz": [300.0]}}, "grid.sampling.controller_rate_hz[0]"),
        ({"actuators": {"input_limit": [-1.0]}}, "grid.actuators.input_limit[0]"),
        ({"actuators": {"input_limit": [{"wheels": 3.0}]}}, "grid.actuators.input_limit[0]"),
        # an axis of an earlier version is read under its name now
        ({"actuators": {"torque_limit_Nm": [-1.0]}}, "grid.actuators.input_limit[0]"),
        ({"sampling": {"seed": [1, 2]}}, "grid.sampling.seed"),  # not an axis
    ],
)
def test_bad_axis_values_name_the_axis(axis, field):
    with pytest.raises(ValidationError) as caught:
        spec_of(grid={"controller": ["ors"], **axis})
    assert caught.value.field == field
    assert "\n" not in str(caught.value)


def test_scenario_keys_as_distributions():
    spec = spec_of(
        grid={"controller": ["opid"]},
        samples=3,
        distributions={
            "actuators": {"input_limit": {"kind": "uniform", "low": 20.0, "high": 60.0}},
            "sampling": {"controller_rate_hz": {"kind": "uniform", "low": 40.0, "high": 400.0}},
        },
    )
    for index in range(3):
        case = spec.case(index)
        limit = case.changes["actuators"]["input_limit"]
        rate = case.changes["sampling"]["controller_rate_hz"]
        assert 20.0 <= limit <= 60.0
        steps = 1 / (rate * 0.001)
        assert abs(steps - round(steps)) < 1e-9  # a whole number of plant steps per update
        assert "actuators.input_limit" not in case.uncertainty
    with pytest.raises(ValidationError) as caught:
        spec_of(
            distributions={
                "sampling": {"angle_noise_rad": {"kind": "uniform", "low": 0.0, "high": 9.0}}
            }
        )
    assert caught.value.field == "distributions.sampling.angle_noise_rad.high"
    assert whole_step_rate(333.0, 0.001) == pytest.approx(1000 / 3)


def test_cases_run_with_their_values():
    spec = spec_of(
        grid={
            "controller": ["ors"],
            "contact": {"friction_coefficient": [0.05]},
            "actuators": {"input_limit": [40.0]},
            "allocation": {"method": ["pseudo_inverse", "traction"]},
        },
    )
    rows = pd.DataFrame(run_in_process(spec))
    assert len(rows) == 2 and (rows["status"] == "ok").all(), rows["error"].tolist()
    assert list(rows["allocation.method"]) == ["pseudo_inverse", "traction"]
    assert (rows["contact.friction_coefficient"] == 0.05).all()
    assert (rows["actuators.input_limit"] == 40.0).all()
    traction = rows[rows["allocation.method"] == "traction"]
    pseudo = rows[rows["allocation.method"] == "pseudo_inverse"]
    assert pseudo["allocation_infeasible_fraction"].isna().all()
    # μ = 0.05 under lunar g cannot carry the paper's start-up (0.5 m off the path): most
    # updates ask for more than 4.5 N·m per wheel
    (fraction,) = traction["allocation_infeasible_fraction"].tolist()
    assert 0.5 < fraction <= 1.0
