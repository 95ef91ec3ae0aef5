"""The output tracker on the rover: linear error dynamics, sliding, Lyapunov decrease (issue 4)."""

from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

from pfaffian.control import OptimalSlidingManifold, SwitchingLaw
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.experiments.case import build_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.sim.plant import UncertainPlant
from pfaffian.sim.simulate import Settings, simulate

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]

NO_UNCERTAINTY = {
    "m_l": 0.0,
    "I_zl_mean": 0.0,
    "I_zl_amplitude": 0.0,
    "m_u_mean": 0.0,
    "m_u_amplitude": 0.0,
    "friction": 0.0,
    "I_zl_rate_printed": 0.0,  # the printed rates enter eq. (99) on their own
    "m_u_rate_printed": 0.0,
}


@pytest.fixture(scope="module")
def scenario():
    return load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {
            "simulation": {"duration_s": 3.0, "integrator": "rk4", "log_every": 1},
            "metrics": {"steady_state_start_s": 1.0},
        }
    )


def run(case, plant=None, integral_states=None, steps=None):
    settings = Settings(
        case.settings.dt_s, steps or case.settings.steps, case.settings.integrator, 1
    )
    return simulate(
        plant or case.plant, case.tracker, case.reference, case.q0, case.eta0, settings,
        integral_states=integral_states,
    )[0]  # fmt: skip


def test_nominal_error_follows_eq_57(scenario):
    """Without uncertainty ë = v_eq exactly, so y_e(t) = expm(A_cl t) y_e(0)."""
    case = build_case(scenario.with_changes({"uncertainty": NO_UNCERTAINTY}), "opid")
    result = run(case)
    manifold = case.tracker.manifold
    e, e_dot = result["e"], result["e_dot"]
    y_d0, y_dot_d0, _ = case.reference.at(0)
    int_e0, _ = case.tracker.initial_integral_states(case.q0, case.eta0, y_d0, y_dot_d0)
    y_e0 = np.concatenate([int_e0, e[0], e_dot[0]])
    A = manifold.closed_loop_matrix()
    predicted = np.array([expm(A * t) @ y_e0 for t in result.time[::100]])
    np.testing.assert_allclose(e[::100], predicted[:, 2:4], atol=1e-8)
    assert np.max(np.abs(e[:, 1])) == pytest.approx(0.5)  # the initial 0.5 m offset
    assert abs(e[-1, 1]) < 0.5 * 0.5


def test_ors_without_uncertainty_stays_on_the_manifold(scenario):
    case = build_case(scenario.with_changes({"uncertainty": NO_UNCERTAINTY}), "ors")
    result = run(case)
    assert np.max(np.abs(result["s"])) < 1e-9
    assert np.max(np.abs(result["v_s"])) < 1e-8


def test_lyapunov_function_decreases_outside_the_boundary_layer(scenario):
    """Started off the manifold (no Remark 9), V = ½sᵀs decreases while some |s_i| ≥ κ.

    The paper's uncertainty satisfies Assumptions 9 and 11 on this run (the monitors say so).
    """
    case = build_case(scenario, "ors")
    zeros = (np.zeros(2), np.zeros(2))
    result = run(case, integral_states=zeros, steps=1500)
    s = result["s"]
    kappa = case.tracker.switching.kappa
    outside = np.any(np.abs(s) >= kappa, axis=1)
    assert outside[0] and not outside[-1]
    V = 0.5 * np.sum(s**2, axis=1)
    dV = np.diff(V)
    assert np.all(dV[outside[:-1]] < 0)
    assert np.all(result["uncertainty_ratio"] < 0.31)
    assert np.all(result["sigma_e_norm"] < 1.0)
    # once inside, it stays inside
    first_inside = np.argmax(~outside)
    assert not outside[first_inside:].any()


def test_ors_beats_opid_after_tf():
    scenario = load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {"simulation": {"duration_s": 20.0}, "metrics": {"steady_state_start_s": 10.0}}
    )
    from pfaffian.experiments.case import run_case

    opid = run_case(build_case(scenario, "opid"))[1]
    ors = run_case(build_case(scenario, "ors"))[1]
    assert ors.max_output_error_m < 0.2 * opid.max_output_error_m
    assert ors.boundary_layer_fraction == 1.0


def test_tracker_errors(scenario):
    case = build_case(scenario, "opid")
    model = case.model
    with pytest.raises(ValidationError, match="output dimension"):
        OutputTracker(model, OptimalSlidingManifold(np.eye(3), np.eye(3), 10.0))
    tracker = OutputTracker(model, case.tracker.manifold, SwitchingLaw(0.31, 1.0, 1e-4, 0.55))
    assert tracker.kind == "ORS" and case.tracker.kind == "OPID"
    bad_l = build_case(scenario.with_changes({"vehicle": {"l": 1e-12}}), "opid")
    q = bad_l.q0
    with pytest.raises(SingularityError, match="decoupling matrix F"):
        bad_l.tracker.evaluate(
            q, np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2)
        )


def test_tracker_needs_an_output():
    from pfaffian.models.differential_drive import differential_drive

    model = differential_drive(look_ahead=False).numeric()
    with pytest.raises(ValidationError, match="no output"):
        OutputTracker(model, OptimalSlidingManifold(np.eye(2), np.eye(2), 10.0))


def test_uncertain_plant_of_the_case(scenario):
    case = build_case(scenario, "ors")
    assert isinstance(case.plant, UncertainPlant)
    assert case.plant.theta[case.model.metadata["uncertainty_parameters"].index("m_l")] == 250.0
