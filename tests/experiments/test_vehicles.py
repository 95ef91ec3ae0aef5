"""Every shipped vehicle through scenarios and cases: validation, and ORS beating OPID."""

from pathlib import Path

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario, parse_scenario
from pfaffian.models import VEHICLE_NAMES
from pfaffian.models.vehicle import vehicle_by_name

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]

SCENARIOS = sorted((ROOT / "scenarios").glob("**/*.toml"))
VEHICLE_SCENARIOS = sorted((ROOT / "scenarios" / "vehicles").glob("*.toml"))


@pytest.mark.parametrize("path", [p for p in SCENARIOS if "sweep" not in p.name], ids=str)
def test_shipped_scenarios_load(path):
    scenario = load_scenario(path)
    assert scenario.model in VEHICLE_NAMES
    assert set(scenario.values["vehicle"]) == set(scenario.vehicle.parameters)


def test_every_vehicle_has_a_figure_eight_and_a_lane_change_scenario():
    kinds: dict[str, set[str]] = {}
    for path in VEHICLE_SCENARIOS:
        scenario = load_scenario(path)
        kinds.setdefault(scenario.model, set()).add(scenario.values["reference"]["kind"])
    assert {m for m in VEHICLE_NAMES if m != "rover"} <= set(kinds)
    for model, found in kinds.items():
        assert found == {"figure-eight", "lane-change"}, model


DD, CS = "differential-drive", "chaplygin-sleigh"
BAD = [
    ({"model": "boat"}, "model", "rover"),
    ({"model": 3}, "model", "string"),
    ({"rover": {"L": 1.0}}, "rover", "[vehicle]"),
    ({"model": DD, "vehicle": {"L": 1.0}}, "vehicle.L", "R, c"),
    ({"model": DD, "vehicle": {"R": -0.1}}, "vehicle.R", "> 0"),
    ({"model": "car", "vehicle": {"c": 5.0}}, "vehicle.c", "L / (2 tan"),
    ({"model": CS, "uncertainty": {"m_u_mean": 1.0}}, "uncertainty.m_u_mean", "drag"),
    ({"model": CS, "uncertainty": {"variant": "paper"}}, "uncertainty.variant", "derived"),
    ({"model": CS, "uncertainty": {"friction": -1.0}}, "uncertainty.friction", "N"),
    ({"model": DD, "reference": {"kind": "steering-commands"}}, "reference.kind", "lane-change"),
    ({"reference": {"kind": "circle"}}, "reference.kind", "lane-change"),
    ({"reference": {"kind": "lane-change", "size_m": 3.0}}, "reference.size_m", "width_m"),
    ({"reference": {"kind": "figure-eight", "period_s": 0.0}}, "reference.period_s", "s"),
    (
        {"model": DD, "uncertainty": {"I_zl_mean": 0.001, "I_zl_amplitude": 0.01}},
        "uncertainty.I_zl_amplitude",
        "I_zl_mean",
    ),
]


@pytest.mark.parametrize(("raw", "field", "text"), BAD)
def test_invalid_vehicle_scenarios_name_the_field(raw, field, text):
    with pytest.raises(ValidationError) as error:
        parse_scenario(raw)
    assert error.value.field == field
    assert text in str(error.value)


def test_rover_parameters_only_for_the_rover():
    with pytest.raises(ValidationError, match="model"):
        _ = parse_scenario({"model": "chaplygin-sleigh"}).rover


def test_rover_runs_an_output_path_too():
    scenario = parse_scenario(
        {
            "reference": {"kind": "lane-change", "speed_mps": 2.0, "start_s": 1.0},
            "simulation": {"duration_s": 3.0},
            "metrics": {"steady_state_start_s": 2.0},
        }
    )
    case = build_case(scenario, "ors")
    np.testing.assert_allclose(case.reference.y[0], [0.0, 0.0], atol=1e-12)
    _, metrics = run_case(case)
    assert np.isfinite(metrics.max_position_error_m)


@pytest.mark.parametrize("path", VEHICLE_SCENARIOS, ids=lambda p: p.stem)
def test_ors_tracks_closer_than_opid(path):
    scenario = load_scenario(path).with_changes(
        {"simulation": {"duration_s": 20.0}, "metrics": {"steady_state_start_s": 10.0}}
    )
    errors = {}
    for controller in ("opid", "ors"):
        _, metrics = run_case(build_case(scenario, controller))
        errors[controller] = metrics.max_output_error_m
        assert metrics.assumption9_fraction == 1.0
    assert errors["ors"] < 0.2 * errors["opid"], errors


def test_catalog_defaults_are_valid():
    for name in VEHICLE_NAMES:
        vehicle = vehicle_by_name(name)
        assert set(vehicle.uncertainty_defaults) <= set(vehicle.uncertainty_ranges)
        vehicle.check_uncertainty(dict(vehicle.uncertainty_defaults))
        assert vehicle.variants


def test_sweep_fields_of_a_vehicle_name_its_uncertainty_parameters():
    import dataclasses

    rover = vehicle_by_name("rover")
    assert rover.steering_commands and not vehicle_by_name("car").steering_commands
    assert set(rover.scaled_uncertainties) <= set(rover.uncertainty_defaults)
    with pytest.raises(ValidationError) as info:
        dataclasses.replace(rover, scaled_uncertainties=("m_l", "mass"))
    assert info.value.field == "vehicle.scaled_uncertainties" and "'mass'" in str(info.value)
    with pytest.raises(ValidationError, match="derived_rates"):
        dataclasses.replace(rover, derived_rates={"x_l_rate_printed": ("x_l_amplitude", "w")})
