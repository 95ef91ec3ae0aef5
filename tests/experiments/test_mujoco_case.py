"""Scenarios on the MuJoCo plant: closed loop, open-loop agreement, errors."""

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.experiments.agreement import figure_eight, open_loop_agreement
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.comparison import shortened
from pfaffian.experiments.mujoco_case import (
    contact_settings,
    run_mujoco_case,
    scenario_description,
    scenario_mjcf,
)
from pfaffian.experiments.scenario import load_scenario, parse_scenario

CAR = "scenarios/vehicles/car-lane-change.toml"


@pytest.fixture(scope="module")
def car():
    return load_scenario(CAR)


def test_short_closed_loop_on_mujoco_tracks_like_pfaffians_plant(car):
    """ORS on MuJoCo: the 0.5 m initial offset is removed as on pfaffian's own plant."""
    scenario = shortened(car, 4.0).with_changes({"metrics": {"steady_state_start_s": 3.0}})
    case = build_case(scenario, "ors")
    result, metrics, timing = run_mujoco_case(case)
    _, ours = run_case(case)
    assert result.attributes["plant"] == "mujoco"
    assert result.time.size == case.settings.steps // case.settings.log_every + 1
    assert metrics.steps == case.settings.steps
    assert metrics.max_output_error_m < 0.05
    assert abs(metrics.max_output_error_m - ours.max_output_error_m) < 0.03
    assert np.all(np.isfinite(result["tau"]))
    assert timing.simulated_s == pytest.approx(4.0)
    assert 0 < timing.engine_s < timing.wall_s


def test_open_loop_agreement_in_the_ideal_limit(car):
    """Same torques, slow car figure-eight: MuJoCo stays within a centimetre for 6 s."""
    scenario = figure_eight(car, 40.0, 120.0, 6.0)
    agreement = open_loop_agreement(scenario)
    assert agreement.speed.max() > 0.5
    assert agreement.position_gap.max() < 0.01
    assert agreement.heading_gap.max() < 1e-3
    assert agreement.rear_friction_N == 0.0
    assert agreement.at(6.0)[0] == pytest.approx(agreement.position_gap[-1])


def test_rear_friction_is_mu_times_the_rear_load():
    """For the rover, the rear wheels that side-slip carry μ N of MuJoCo's static load."""
    scenario = figure_eight(load_scenario("scenarios/paper.toml"), 10.0, 120.0, 0.5)
    agreement = open_loop_agreement(scenario)
    weight = (600 + 6 * 40) * 1.636  # no payload, no unbalance
    assert 0.25 * weight < agreement.rear_friction_N < 0.45 * weight


def test_contact_section_reaches_mujoco(car):
    scenario = car.with_changes({"contact": {"friction_coefficient": 0.3, "gravity_mps2": 3.7}})
    settings = contact_settings(scenario)
    assert (settings.friction_coefficient, settings.gravity_mps2) == (0.3, 3.7)
    text = scenario_mjcf(scenario)
    assert 'gravity="0 0 -3.7"' in text and 'friction="0.3 0 0"' in text


def test_vehicle_without_bodies_is_refused():
    scenario = parse_scenario({"model": "differential-drive"})
    with pytest.raises(ValidationError, match="no multibody description") as info:
        scenario_description(scenario)
    assert info.value.field == "model"
