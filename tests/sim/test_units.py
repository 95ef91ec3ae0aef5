"""Per-input units: the sleigh's thrust is a force (N), the rover's inputs are torques (N·m)."""

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.sim.metrics import UNITS, MetricSpec
from pfaffian.sim.result import SimulationResult


def test_units_come_from_the_vehicle():
    sleigh = vehicle_by_name("chaplygin-sleigh")
    assert sleigh.input_unit("F_thrust") == "N" and sleigh.input_unit("M_yaw") == "N·m"
    assert vehicle_by_name("rover").input_units == {}


def test_metric_units_follow_the_inputs():
    spec = MetricSpec(
        position=("x", "y"),
        torque_groups={"thrust": ("F_thrust",), "yaw": ("M_yaw",)},
        input_units={"F_thrust": "N"},
    )
    units = spec.metric_units(["F_thrust", "M_yaw"])
    assert units["peak_torque_Nm"] == {"thrust": "N", "yaw": "N·m"}
    assert units["chattering_Nm"] == "N or N·m"
    torques = MetricSpec(position=("x", "y"), torque_groups={"wheels": ("tau_L", "tau_R")})
    assert torques.metric_units(["tau_L", "tau_R"]) == UNITS


def test_a_torque_group_mixing_units_is_refused():
    spec = MetricSpec(
        position=("x", "y"),
        torque_groups={"all": ("F_thrust", "M_yaw")},
        input_units={"F_thrust": "N"},
    )
    with pytest.raises(ValidationError, match="mixes units") as error:
        spec.metric_units(["F_thrust", "M_yaw"])
    assert error.value.field == "metrics.torque_groups.all"


def test_the_dataset_carries_each_input_unit():
    names = {"input": ["F_thrust", "M_yaw"]}
    result = SimulationResult(np.arange(2.0), {"tau": np.zeros((2, 2))}, names, {}, ["N", "N·m"])
    dataset = result.to_dataset()
    assert list(dataset["input_unit"].values) == ["N", "N m"]
    assert dataset["tau"].attrs["units"] == "per input: see input_unit"
