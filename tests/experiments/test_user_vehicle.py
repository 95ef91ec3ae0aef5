"""Vehicles of one's own: registered in-process, or imported by ``module:attribute``."""

import dataclasses
import json
import sys

import pytest

from pfaffian.cli import main
from pfaffian.errors import ValidationError
from pfaffian.experiments.scenario import load_scenario, parse_scenario
from pfaffian.models.vehicle import register_vehicle, vehicle_by_name

MODULE = """
import dataclasses
from pfaffian.models.vehicle import vehicle_by_name

vehicle = dataclasses.replace(vehicle_by_name("chaplygin-sleigh"), name="my-glider")
"""


def test_module_attribute_vehicle_runs_from_the_command_line(tmp_path, capsys):
    (tmp_path / "my_glider.py").write_text(MODULE)
    scenario = tmp_path / "glider.toml"
    scenario.write_text(
        'model = "my_glider:vehicle"\n[simulation]\nduration_s = 2.0\n'
        "[metrics]\nsteady_state_start_s = 1.0\n"
    )
    assert load_scenario(scenario).vehicle.name == "my-glider"
    assert main(["simulate", str(scenario), "--controller", "ors", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert record["steps"] == 2000


def test_analyze_takes_a_module_attribute_vehicle(tmp_path, monkeypatch, capsys):
    (tmp_path / "my_glider.py").write_text(MODULE)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", list(sys.path))
    assert main(["analyze", "my_glider:vehicle", "--json"]) == 0
    report = json.loads(capsys.readouterr().out)
    assert (report["closure_dimension"], report["det_F"]) == (3, "l")
    assert main(["analyze", "no_such_vehicle"]) == 2
    assert "model" in capsys.readouterr().err


def test_registered_vehicle_is_selectable_by_name():
    glider = dataclasses.replace(vehicle_by_name("chaplygin-sleigh"), name="registered-glider")
    register_vehicle(glider)
    assert parse_scenario({"model": "registered-glider"}).vehicle is glider


@pytest.mark.parametrize(
    ("call", "field"),
    [
        (lambda: register_vehicle("sleigh"), "vehicle"),
        (lambda: register_vehicle(vehicle_by_name("rover")), "vehicle.name"),
        (lambda: vehicle_by_name("no_such_module_xyz:vehicle"), "model"),
        (lambda: vehicle_by_name("json:dumps"), "model"),
        (lambda: vehicle_by_name("boat"), "model"),
    ],
)
def test_bad_vehicles_name_the_field(call, field):
    with pytest.raises(ValidationError) as error:
        call()
    assert error.value.field == field
