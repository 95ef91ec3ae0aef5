"""A slip run through the pipeline: reference engine, contact metrics, feasibility."""

import numpy as np
import pytest

from pfaffian.experiments.case import build_case, run_case
from pfaffian.mechanics.contact import ContactDescription, ContactWheel
from pfaffian.sim.feasibility import check_reference, reference_accelerations


@pytest.fixture(scope="module")
def slip_case(short_scenario):
    scenario = short_scenario.with_changes(
        {"contact": {"model": "slip", "friction_coefficient": 0.6},
         "simulation": {"duration_s": 0.3}, "metrics": {"steady_state_start_s": 0.0}}
    )  # fmt: skip
    return build_case(scenario, "ors")


def test_the_reference_engine_runs_the_slip_plant_and_reports_the_contact(slip_case):
    result, metrics = run_case(slip_case, "reference")
    assert result.names["wheel"] == [w.name for w in slip_case.plant.contact.wheels]
    assert result["traction_utilisation"].shape == (result.time.size, 6)
    assert 0.0 < metrics.max_traction_utilisation < 1.05
    assert metrics.max_slip_ratio > 0.0 and metrics.max_slip_angle_rad >= 0.0
    assert metrics.reference_feasible is True  # the paper's start: slow, straight
    assert metrics.reference_peak_longitudinal_acceleration_mps2 == pytest.approx(0.18, rel=0.05)
    report = metrics.report()
    assert report["units"]["max_slip_angle_rad"] == "rad"
    assert np.all(result["contact_dissipation"] >= -1e-9)


def test_a_circle_beyond_mu_g_is_infeasible_and_the_warning_names_the_worst_point():
    t = np.linspace(0, 20, 4001)
    radius, speed = 10.0, 3.0  # a_n = v²/R = 0.9 m/s²
    angle = speed / radius * t
    path = radius * np.column_stack([np.sin(angle), 1 - np.cos(angle)])
    across, along = reference_accelerations(t, path)
    assert np.allclose(across[5:-5], 0.9, rtol=1e-4) and np.allclose(along[5:-5], 0, atol=1e-4)
    wheels = tuple(
        ContactWheel(f"w{k}", None, None, None, None if k >= 2 else 0, 0.3, position)
        for k, position in enumerate([(1, 0.5), (1, -0.5), (-1, 0.5), (-1, -0.5)])
    )
    contact = ContactDescription(wheels, (), mass=100.0)
    lunar = check_reference(t, path, contact, 0.6, 1.636)  # μg = 0.98; lateral on half the load
    assert not lunar.feasible and lunar.lateral_share == pytest.approx(0.5)
    assert lunar.worst_ratio == pytest.approx(0.9 / 0.5 / 0.98, rel=3e-3)
    line = lunar.warning(0.6, 1.636)
    assert "\n" not in line and "3.00 m/s" in line and "0.9 m/s²" in line
    earth = check_reference(t, path, contact, 0.6, 9.81)
    assert earth.feasible and earth.warning(0.6, 9.81) == ""


def test_the_slip_closed_loop_tends_to_the_rolling_closed_loop(short_scenario):
    """ORS on the slip plant with μ = 10 and 10⁴ × the stiffness follows the rolling run.

    (Over the paper's first 12 s, its first turn included, the distance stayed below 1e-5 m;
    here 0.3 s.)
    """
    changes = {"simulation": {"duration_s": 0.3}, "metrics": {"steady_state_start_s": 0.0}}
    rolling = short_scenario.with_changes(changes)
    stiff = rolling.with_changes(
        {"contact": {"model": "slip", "friction_coefficient": 10.0, "slip_stiffness_scale": 1e4}}
    )
    rolling_result, _ = run_case(build_case(rolling, "ors"), "compiled")
    slip_result, _ = run_case(build_case(stiff, "ors"), "reference")
    distance = np.abs(rolling_result["q_full"][:, :2] - slip_result["q_full"][:, :2])
    assert distance.max() < 1e-6
