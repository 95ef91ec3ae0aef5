"""[actuators] and [sampling]: validation (one field per error) and their records."""

import math
from types import SimpleNamespace

import pytest

from pfaffian.errors import ValidationError
from pfaffian.experiments.control_sections import actuator_limits, sampling_of
from pfaffian.experiments.scenario import parse_scenario

BASE = {
    "vehicle": {"name": "rover"},
    "simulation": {"duration_s": 1.0},
    "metrics": {"steady_state_start_s": 0.5},
}


@pytest.fixture
def ors_model_rover():
    """The rover model's names (all these records read; no compilation needed)."""
    return SimpleNamespace(
        input_names=["tau_psi_s", "tau_delta_s", "tau_1", "tau_2", "tau_3", "tau_4",
                     "tau_psi_p", "tau_delta_p"],
        coordinate_names=["x_b", "y_b", "psi_s", "psi_1", "psi_2", "psi_p", "delta_p"],
        quasi_velocity_names=["psi_p_dot", "delta_p_dot"],
        n_eta=2,
    )  # fmt: skip


def scenario(**sections):
    return parse_scenario({**BASE, **sections})


@pytest.mark.parametrize(
    ("sections", "field"),
    [
        ({"actuators": {"input_limit": 0}}, "actuators.input_limit"),
        ({"actuators": {"input_limit": -3.0}}, "actuators.input_limit"),
        ({"actuators": {"input_limit": "big"}}, "actuators.input_limit"),
        ({"actuators": {"input_limit": math.inf}}, "actuators.input_limit"),
        ({"actuators": {"input_limit": {"wheels": 3}}}, "actuators.input_limit.wheels"),
        ({"actuators": {"input_limit": {"front": True}}}, "actuators.input_limit.front"),
        ({"actuators": {"input_rate_limit_per_s": 0.0}}, "actuators.input_rate_limit_per_s"),
        # the names of earlier versions: an error names the key as it was given
        ({"actuators": {"torque_limit_Nm": -3.0}}, "actuators.torque_limit_Nm"),
        ({"actuators": {"rate_limit_Nm_per_s": {"x": 1}}}, "actuators.rate_limit_Nm_per_s.x"),
        ({"actuators": {"limit": 3}}, "actuators.limit"),
        ({"sampling": {"controller_rate_hz": 300}}, "sampling.controller_rate_hz"),
        ({"sampling": {"controller_rate_hz": 2000}}, "sampling.controller_rate_hz"),
        ({"sampling": {"controller_rate_hz": 0}}, "sampling.controller_rate_hz"),
        ({"sampling": {"delay_s": 0.0015}}, "sampling.delay_s"),
        ({"sampling": {"delay_s": -0.001}}, "sampling.delay_s"),
        ({"sampling": {"position_noise_m": -1e-3}}, "sampling.position_noise_m"),
        ({"sampling": {"angle_noise_rad": 4.0}}, "sampling.angle_noise_rad"),
        ({"sampling": {"velocity_noise": "0.1"}}, "sampling.velocity_noise"),
        ({"sampling": {"seed": -1}}, "sampling.seed"),
        ({"sampling": {"seed": 2**32}}, "sampling.seed"),
        ({"sampling": {"seed": 1.5}}, "sampling.seed"),
        ({"sampling": {"rate": 100}}, "sampling.rate"),
    ],
)
def test_bad_values_name_their_field(sections, field):
    with pytest.raises(ValidationError) as info:
        scenario(**sections)
    assert info.value.field == field
    assert "\n" not in str(info.value)


def test_group_table_reaches_every_motor_of_the_group(ors_model_rover):
    model = ors_model_rover
    s = scenario(actuators={"input_limit": {"front": 10.0, "steering": 1.5}})
    limits = actuator_limits(s.section("actuators"), s.vehicle, model)
    by_name = dict(zip(model.input_names, limits.torque_limit, strict=True))
    for group, members in s.vehicle.torque_groups.items():
        expected = {"front": 10.0, "steering": 1.5}.get(group, math.inf)
        assert all(by_name[m] == expected for m in members)
    assert all(math.isinf(r) for r in limits.rate_limit)
    assert actuator_limits(scenario().section("actuators"), s.vehicle, model) is None


def test_sampling_record_from_the_vehicle_positions_and_angles(ors_model_rover):
    model = ors_model_rover
    s = scenario(
        sampling={"controller_rate_hz": 100, "delay_s": 0.003, "position_noise_m": 0.01,
                  "angle_noise_rad": 0.002, "velocity_noise": 0.05, "seed": 9}
    )  # fmt: skip
    record = sampling_of(s.section("sampling"), s.vehicle, model, 1e-3)
    assert (record.hold_steps, record.delay_steps, record.seed) == (10, 3, 9)
    for name, sigma in zip(model.coordinate_names, record.q_sigma, strict=True):
        assert sigma == (0.01 if name in s.vehicle.position else 0.002)
    assert record.eta_sigma == (0.05,) * model.n_eta
    assert sampling_of(scenario().section("sampling"), s.vehicle, model, 1e-3) is None


def test_values_survive_a_round_trip_through_with_changes():
    s = scenario(sampling={"controller_rate_hz": 50})
    again = s.with_changes({"simulation": {"duration_s": 0.8}})
    assert again.section("sampling") == s.section("sampling")
    assert again.section("actuators")["input_limit"] is None


@pytest.mark.parametrize(
    ("sections", "message"),
    [
        (
            {"sampling": {"controller_rate_hz": 300}},
            "sampling.controller_rate_hz: gives 3.33333 plant steps "
            "(allowed: a whole number of dt_s = 0.001 s)",
        ),
        (
            {"sampling": {"controller_rate_hz": 2000}},
            "sampling.controller_rate_hz: is 2000.0 (allowed: 0 < rate ≤ 1/dt_s = 1000 Hz, "
            "a whole number of plant steps per update)",
        ),
        (
            {"sampling": {"delay_s": 0.0015}},
            "sampling.delay_s: gives 1.5 plant steps (allowed: a whole number of dt_s = 0.001 s)",
        ),
        (
            {"actuators": {"input_limit": {"wheels": 3}}},
            "actuators.input_limit.wheels: is not an input group "
            "(allowed: front, center, rear, steering)",
        ),
        (
            {"sampling": {"seed": 2**32}},
            "sampling.seed: is 4294967296 (allowed: an integer 0 ≤ seed < 2³²)",
        ),
    ],
)
def test_messages_of_the_schema_and_the_dt_checks(sections, message):
    with pytest.raises(ValidationError) as info:
        scenario(**sections)
    assert str(info.value) == message


def test_an_optional_key_reads_none_as_not_given_and_a_required_one_does_not():
    from pfaffian import schema

    fields = {"limit": schema.real(None, "> 0", lambda v: v > 0), "gain": schema.positive(1.0, "")}
    assert schema.parse_table({"limit": None}, "t", fields) == {"limit": None, "gain": 1.0}
    with pytest.raises(ValidationError, match=r"^t\.gain: is None, not a number"):
        schema.parse_table({"gain": None}, "t", fields)
