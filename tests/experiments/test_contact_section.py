"""The [contact] section: defaults, and a one-line error naming the field for bad values."""

import pytest

from pfaffian.errors import ValidationError
from pfaffian.experiments.scenario import parse_scenario


def test_defaults_keep_the_rolling_plant_and_the_vehicles_gravity():
    contact = parse_scenario({}).values["contact"]
    assert contact == {
        "model": "rolling",
        "friction_coefficient": 1.0,
        "gravity_mps2": 1.636,  # the rover's: Table I's lunar g_u
        "slip_stiffness_scale": 1.0,
    }
    assert parse_scenario({"model": "car"}).values["contact"]["gravity_mps2"] == 9.80665


@pytest.mark.parametrize(
    ("raw", "field", "fragment"),
    [
        ({"contact": {"model": "sticky"}}, "contact.model", "rolling | slip"),
        ({"contact": {"model": 1}}, "contact.model", "rolling | slip"),
        ({"contact": {"slip_stiffness_scale": 0.0}}, "contact.slip_stiffness_scale", "1e-3"),
        ({"contact": {"slip_stiffness_scale": "big"}}, "contact.slip_stiffness_scale", "number"),
        ({"contact": {"slip_stiffness_scale": 1e7}}, "contact.slip_stiffness_scale", "1e6"),
        ({"contact": {"friction_coefficient": 0.0}}, "contact.friction_coefficient", "0.001"),
        ({"contact": {"grip": 1.0}}, "contact.grip", "slip_stiffness_scale"),
        (
            {"contact": {"model": "slip"}, "simulation": {"integrator": "rk4"}},
            "simulation.integrator",
            "euler",
        ),
        (
            {
                "model": "chaplygin-sleigh",
                "reference": {"kind": "lane-change"},
                "contact": {"model": "slip"},
            },
            "contact.model",
            "rolling",
        ),
    ],
)
def test_bad_contact_values_name_the_field(raw, field, fragment):
    with pytest.raises(ValidationError) as info:
        parse_scenario(raw)
    assert info.value.field == field
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_slip_is_accepted_for_the_rover_and_the_car():
    for model in ("rover", "car"):
        raw = {"model": model, "contact": {"model": "slip", "slip_stiffness_scale": 10.0}}
        if model == "car":
            raw["reference"] = {"kind": "lane-change"}
        assert parse_scenario(raw).values["contact"]["model"] == "slip"
