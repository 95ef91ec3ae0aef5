"""Scenario files: Table I values, the derived steering, and every validation error."""

import math
import tomllib
from pathlib import Path

import pytest

from pfaffian.errors import ValidationError
from pfaffian.experiments.paper import figure_eight_steering
from pfaffian.experiments.scenario import load_scenario, parse_scenario
from pfaffian.models.rover import PAPER_PARAMETERS
from pfaffian.models.rover_uncertainty import PAPER_UNCERTAINTY
from pfaffian.sim.reference import FigureEightCommand

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def paper():
    return load_scenario(ROOT / "scenarios" / "paper.toml")


def test_paper_scenario_holds_table_i(paper):
    assert paper.rover == PAPER_PARAMETERS
    unc = paper.section("uncertainty")
    assert unc.pop("variant") == "paper"
    assert unc == pytest.approx(PAPER_UNCERTAINTY)
    ctl = paper.section("controller")
    assert (ctl["Kv"], ctl["Ke"], ctl["tf_s"]) == ([1.0, 1.0], [1.0, 1.0], 10.0)
    assert (ctl["eps1"], ctl["eps2"], ctl["kappa"], ctl["beta0"]) == (0.31, 1.0, 0.55, 1e-4)
    sim = paper.section("simulation")
    assert (sim["dt_s"], sim["integrator"], sim["duration_s"]) == (1e-3, "euler", 120.0)
    derived = load_scenario(ROOT / "scenarios" / "paper-derived.toml")
    assert derived.section("uncertainty")["variant"] == "derived"
    assert derived.values["vehicle"] == paper.values["vehicle"]


def test_steering_angles_satisfy_the_papers_statements(paper):
    """First circle closes at 40 s (heading 2π); the origin circles at 17.5 m/s after 100 s."""
    ref = paper.section("reference")
    d1, d2 = figure_eight_steering(PAPER_PARAMETERS.L, PAPER_PARAMETERS.c)
    assert ref["first_steer_rad"] == pytest.approx(d1, abs=1e-6)
    assert ref["second_steer_rad"] == pytest.approx(d2, abs=1e-6)
    assert abs(d2) > abs(d1) and d1 > 0 > d2
    L, c, R = PAPER_PARAMETERS.L, PAPER_PARAMETERS.c, PAPER_PARAMETERS.R_w
    command = FigureEightCommand(R, first_steer_rad=d1, second_steer_rad=d2)
    import numpy as np

    t = np.linspace(0, 40, 400001)
    eta, _ = command.eta(t)
    angle, _, _ = command.steering(t)
    heading = np.trapezoid(R / L * np.sin(angle) * eta[:, 0], t)
    assert heading == pytest.approx(2 * math.pi, rel=1e-6)
    eta100, _ = command.eta(np.array([100.0]))
    speed = R / L * (L * math.cos(d2) + c * math.sin(d2)) * eta100[0, 0]
    assert speed == pytest.approx(17.5, rel=1e-9)


@pytest.mark.parametrize(
    ("raw", "field", "fragment"),
    [
        ({"controller": {"eps1": 0.5}}, "controller.eps1", "0.4142"),
        ({"controller": {"kappa": -1}}, "controller.kappa", "> 0"),
        ({"controller": {"Kv": [1.0]}}, "controller.Kv", "two numbers"),
        ({"controller": {"gain": 1}}, "controller.gain", "not a known key"),
        ({"controller": {"initial_integral": "both"}}, "controller.initial_integral", "integral"),
        ({"vehicle": {"l": 0}}, "vehicle.l", "> 0"),
        ({"vehicle": {"m_r": "heavy"}}, "vehicle.m_r", "not a number"),
        ({"uncertainty": {"variant": "measured"}}, "uncertainty.variant", "paper | derived"),
        ({"uncertainty": {"m_u_amplitude": 1.0}}, "uncertainty.m_u_amplitude", "m_u_mean"),
        ({"simulation": {"dt_s": 0.5}}, "simulation.dt_s", "0.01"),
        ({"simulation": {"integrator": "rk45"}}, "simulation.integrator", "euler | rk4"),
        ({"simulation": {"log_every": 1.5}}, "simulation.log_every", "integer"),
        ({"simulation": {"duration_s": 0.001}}, "simulation.duration_s", "two steps"),
        ({"reference": {"second_steer_time_s": 5.0}}, "reference.second_steer_time_s", "first"),
        ({"reference": {"first_steer_rad": 2.0}}, "reference.first_steer_rad", "π/2"),
        ({"plant": {}}, "plant", "not a scenario section"),
        ({"contact": {"friction_coefficient": 0.0}}, "contact.friction_coefficient", "0.001"),
        ({"contact": {"friction_coefficient": "ice"}}, "contact.friction_coefficient", "number"),
        ({"contact": {"gravity_mps2": 500.0}}, "contact.gravity_mps2", "100 m/s²"),
        ({"contact": {"gravity_mps2": True}}, "contact.gravity_mps2", "not a number"),
        ({"contact": {"tyre": "slick"}}, "contact.tyre", "not a known key"),
        ({"name": 3}, "name", "string"),
        ({"vehicle": 3}, "vehicle", "table"),
    ],
)
def test_validation_errors_name_the_field(raw, field, fragment):
    with pytest.raises(ValidationError, match=fragment) as info:
        parse_scenario(raw)
    assert info.value.field == field


def test_bad_files(tmp_path):
    with pytest.raises(ValidationError, match="cannot read"):
        load_scenario(tmp_path / "missing.toml")
    broken = tmp_path / "broken.toml"
    broken.write_text("[rover\nL = 1")
    with pytest.raises(ValidationError, match="not valid TOML"):
        load_scenario(broken)


def test_with_changes_revalidates(paper):
    assert paper.with_changes({"controller": {"kappa": 0.1}}).values["controller"]["kappa"] == 0.1
    with pytest.raises(ValidationError, match=r"controller\.kappa"):
        paper.with_changes({"controller": {"kappa": 0.0}})
    with pytest.raises(ValidationError, match="not a scenario section"):
        paper.with_changes({"plant": {"x": 1}})


def test_defaults_are_the_paper_scenario(paper):
    defaults = parse_scenario({})
    assert defaults.values == paper.values


@pytest.mark.parametrize(
    ("key", "value"),
    [("m_l", -1.0), ("friction", 1e9), ("m_u_frequency", 1e300), ("R_u", -0.1)],
)
def test_uncertainty_ranges(key, value):
    with pytest.raises(ValidationError) as info:
        parse_scenario({"uncertainty": {key: value}})
    assert info.value.field == f"uncertainty.{key}"


def test_reference_acceleration_is_bounded():
    with pytest.raises(ValidationError, match="10 m/s²"):
        parse_scenario({"reference": {"acceleration_mps2": 1e6}})


@pytest.mark.parametrize(("model", "gravity"), [("rover", 1.636), ("car", 9.80665)])
def test_contact_defaults_come_from_the_vehicle(model, gravity):
    contact = parse_scenario({"model": model}).section("contact")
    assert contact == {
        "model": "rolling",
        "friction_coefficient": 1.0,
        "gravity_mps2": gravity,
        "slip_stiffness_scale": 1.0,
    }


def test_the_vehicle_is_named_in_its_table():
    car = parse_scenario({"vehicle": {"name": "car", "L": 3.0}})
    assert car.model == "car" and car.values["vehicle"]["L"] == 3.0
    assert "name" not in car.values["vehicle"]
    assert car.with_changes({"controller": {"kappa": 0.1}}).model == "car"
    with pytest.raises(ValidationError) as info:
        parse_scenario({"vehicle": {"name": "boat"}})
    assert info.value.field == "vehicle.name" and "module:attribute" in str(info.value)


def test_the_old_model_key_reads_with_one_warning():
    with pytest.warns(FutureWarning, match=r"write name = 'car' in \[vehicle\]") as record:
        assert parse_scenario({"model": "car"}).model == "car"
    assert len(record) == 1
    with pytest.raises(ValidationError) as info:
        parse_scenario({"model": "car", "vehicle": {"name": "car"}})
    assert info.value.field == "model"


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios").rglob("*.toml")))
def test_shipped_scenarios_use_the_current_spelling(path, recwarn):
    if "scenario" not in tomllib.loads(path.read_text()):  # not a sweep specification
        load_scenario(path)
    assert not [w for w in recwarn if issubclass(w.category, FutureWarning)]
