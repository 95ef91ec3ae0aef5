"""Per-input units: the sleigh's thrust is a force (N), the rover's inputs are torques (N·m)."""

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.metric_names import RENAMED, current_name
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.plotting import metrics_table
from pfaffian.sim.metrics import UNITS, Metrics, MetricSpec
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
    assert units["peak_input"] == {"thrust": "N", "yaw": "N·m"}
    assert units["chattering_rms"] == units["chattering_peak"] == "N or N·m"
    assert units["peak_wheel_input"] == "N or N·m"  # thrust and yaw are both not "steering"
    assert units["peak_steering_input"] == "N·m"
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


def test_no_metric_name_claims_a_unit_the_inputs_may_not_have():
    # the inputs' metrics carry no unit suffix; every suffixed name has a fixed unit
    inputs = {"peak_input", "peak_wheel_input", "peak_steering_input", "chattering_rms",
              "chattering_peak"}  # fmt: skip
    assert not [name for name in UNITS if "Nm" in name or "torque" in name]
    assert inputs <= set(UNITS) and set(RENAMED.values()) == inputs


def test_old_names_still_read():
    assert current_name("chattering_Nm") == "chattering_rms"
    assert current_name("chattering_peak_Nm") == "chattering_peak"
    assert current_name("peak_torque_Nm_front") == "peak_input_front"  # a sweep column
    assert current_name("peak_torque_Nm.front") == "peak_input.front"  # a dotted table key
    assert current_name("peak_wheel_torque_Nm") == "peak_wheel_input"
    assert current_name("max_position_error_m") == "max_position_error_m"
    spec = MetricSpec(
        position=("x", "y"),
        torque_groups={"thrust": ("F_thrust",), "yaw": ("M_yaw",)},
        input_units={"F_thrust": "N"},
    )
    new = _metrics(units=spec.metric_units(["F_thrust", "M_yaw"]))
    old = {RENAMED_BACK.get(k, k): v for k, v in new.report().items()}
    old["units"] = {RENAMED_BACK.get(k, k): v for k, v in old["units"].items()}
    assert "chattering_Nm" in old and "peak_torque_Nm" in old["units"]
    assert Metrics.from_report(old) == new  # values and the vehicle's units


def test_the_table_prints_the_units_of_the_inputs():
    spec = MetricSpec(
        position=("x", "y"),
        torque_groups={"thrust": ("F_thrust",), "yaw": ("M_yaw",)},
        input_units={"F_thrust": "N"},
    )
    table = metrics_table({"ORS": _metrics(units=spec.metric_units(["F_thrust", "M_yaw"]))})
    units = {line.split("|")[1].strip(): line.split("|")[2].strip() for line in table.splitlines()}
    assert units["peak input, thrust (steady state)"] == "N"
    assert units["peak input, yaw (steady state)"] == "N·m"
    assert units["chattering RMS (high-pass, worst channel)"] == "N or N·m"


RENAMED_BACK = {new: old for old, new in RENAMED.items()}


def _metrics(**changes):
    values = dict(
        max_position_error_m=0.3, rms_position_error_m=0.1, max_output_error_m=0.3,
        rms_output_error_m=0.1, max_angle_error_rad={}, peak_input={"thrust": 2.0, "yaw": 0.5},
        peak_wheel_input=2.0, peak_steering_input=None, chattering_rms=0.07,
        chattering_peak=0.4, convergence_time_s=2.0, settling_time_s=None,
        circling_speed_mps=None, boundary_layer_fraction=None, assumption9_fraction=1.0,
        assumption11_fraction=1.0, min_eps1_margin=0.1, min_eps2_margin=0.2, wall_s=1.0,
        steps=10,
    )  # fmt: skip
    values.update(changes)
    return Metrics(**values)
