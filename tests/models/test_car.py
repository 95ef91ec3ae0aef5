"""The car-like vehicle (issue 8): classification, physics along trajectories, analysis."""

import numpy as np
import pytest
import sympy as sp
from test_rover_physics import simpson, trajectory

from pfaffian.analysis import analysis_report
from pfaffian.errors import ValidationError
from pfaffian.mechanics import reduce_system
from pfaffian.models import car as cm
from pfaffian.sim.integrators import rk4_step
from pfaffian.sim.plant import NominalPlant

Q0 = np.array([0.5, -0.3, 0.1, 0.2, -0.1, 0.0, 0.0])
ETA0 = np.array([15.0, 0.1])  # 4.5 m/s at the front-left wheel, steering at 0.1 rad/s
PARAMS = cm.DEFAULT_PARAMETERS


@pytest.fixture(scope="module")
def car():
    """The reduced car with the look-ahead output."""
    return cm.car()


@pytest.fixture(scope="module")
def car_model(car):
    """Its compiled model."""
    return car.numeric()


@pytest.fixture(scope="module")
def zero_torque_states(car_model):
    """States of a 4 s RK4 run with zero torque, turning left and steering."""
    _, states = trajectory(NominalPlant(car_model), np.zeros(4), 4.0, q0=Q0, eta0=ETA0)
    return states


def full_lambda(car, expressions):
    """A numeric function of (q̂, q̂̇) with the parameters substituted."""
    system = car.system
    values = sp.Matrix(expressions).xreplace(system.parameters)
    return sp.lambdify([system.coordinates, system.velocities], list(values))


# ---------------------------------------------------------------------- classification
def test_classification(car):
    classification = car.verify()
    assert classification.closure.numeric_dimension == 7
    assert classification.closure.certified_dimension == 7
    assert (classification.p, classification.m, classification.n) == (2, 5, 7)
    assert car.coordinates == cm.RESTRICTED_COORDINATES
    assert [str(v) for v in car.quasi_velocities] == ["psi_FL_dot", "delta_L_dot"]
    assert car.state == (*cm.RESTRICTED_COORDINATES, *car.quasi_velocities)
    # A = E Â J drops the Ackermann row and the rear-right rolling row (dependent on Q).
    assert [list(row).index(1) for row in car.E.tolist()] == [1, 2, 3, 5, 6]


def test_both_holonomic_constraints_are_detected(car):
    ackermann, heading = car.holonomic_constraints
    assert (ackermann.source, heading.source) == ("detected", "detected")
    assert ackermann.combination == (1, 0, 0, 0, 0, 0, 0)
    assert sp.simplify(ackermann.function - cm.ackermann_function()) == 0
    expected = cm.theta - cm.heading_of(cm.psi_RL, cm.psi_RR)
    assert sp.simplify(heading.function - 2 * cm.c / cm.R_w * expected) == 0
    # from the difference of the rear rolling rows (rows 4 and 5)
    assert heading.combination == (0, 0, 0, -1 / cm.R_w, 1 / cm.R_w, 0, 0)
    assert car.classification.unintegrated == []


def test_ackermann_relation_given_is_verified():
    system = cm.car_system()
    heading = cm.theta - cm.heading_of(cm.psi_RL, cm.psi_RR)
    options = dict(detect=False, full_null_basis=cm.full_null_basis())
    given = reduce_system(system, holonomic=[cm.ackermann_function(), heading], **options)
    assert [h.source for h in given.holonomic_constraints] == ["given", "given"]
    parallel = reduce_system(system, holonomic=[cm.delta_R - cm.delta_L, heading], **options)
    with pytest.raises(ValidationError, match="does not annihilate") as info:
        parallel.holonomic_constraints
    assert info.value.field == "holonomic[0]"


def test_inclusion_is_the_ackermann_geometry(car):
    """cot δ_R − cot δ_L = 2c/L on Q: both front axles point at one center on the rear axle."""
    delta_R = car.inclusion[cm.FULL_COORDINATES.index(cm.delta_R)]
    assert delta_R == cm.ackermann(cm.delta_L)
    assert sp.simplify(1 / sp.tan(delta_R) - 1 / sp.tan(cm.delta_L) - 2 * cm.c / cm.L) == 0


def test_front_right_lateral_slip_vanishes_on_Q(car):
    """Not a row of Â, but the Ackermann linkage makes it hold (symbolically, on Q)."""
    qdot = dict(zip(car.system.velocities, car.full_velocities, strict=True))
    on_Q = dict(zip(car.system.coordinates, car.inclusion, strict=True))
    lateral = sp.Matrix([cm.wheel_slip(3)[1]]).xreplace(on_Q).xreplace(qdot)
    per_eta = car.sample_points.evaluate(lateral.jacobian(car.quasi_velocities))
    assert np.max(np.abs(per_eta)) < 1e-12


def test_given_bases_agree_with_the_core(car):
    assert (car.system.constraints * cm.full_null_basis()).applyfunc(sp.simplify) == sp.zeros(7, 2)
    solved = reduce_system(
        car.system,
        full_null_basis=cm.full_null_basis(),
        inclusion=(cm.RESTRICTED_COORDINATES, cm.inclusion_map()),
        quasi_velocities=list(car.quasi_velocities),
    )
    points = car.sample_points
    np.testing.assert_allclose(points.evaluate(solved.N), points.evaluate(car.N), atol=1e-12)


# ---------------------------------------------------------------------- output
def test_decoupling_determinant_is_R_w_l(car, car_model):
    assert sp.simplify(car.F.det() - cm.R_w * cm.l) == 0
    rng = np.random.default_rng(3)
    for q in rng.uniform(-0.6, 0.6, (5, 7)):
        assert np.linalg.det(car_model.F(q)) == pytest.approx(PARAMS.R_w * PARAMS.l, rel=1e-12)


def test_rear_axle_look_ahead_would_be_singular(car):
    """The steering rate never reaches a point fixed to the body: such an output has F singular."""
    heading = car.inclusion[2]
    h = sp.Matrix([cm.x + cm.l * sp.cos(heading), cm.y + cm.l * sp.sin(heading)])
    F = h.jacobian(sp.Matrix(car.coordinates)) * car.N
    assert F[:, 1] == sp.zeros(2, 1)


def test_analysis_report(car):
    report = analysis_report(car, samples=8, seed=0)
    expected = {
        "reachability_rank": 9,
        "state_dimension": 9,
        "closure_dimension": 7,
        "holonomic": 2,
        "nonholonomic": 5,
        "full_state_linearizable": False,
        "relative_degree": [2, 2],
        "det_F": "R_w*l",
        "observability_rank_moving": 6,
        "observability_rank_rest": 4,
        "unobservable": ["psi_FL", "psi_FR", "psi_RL + psi_RR"],
    }
    assert {k: report[k] for k in expected} == expected
    zero = report["zero_dynamics"]
    assert (zero["forward"], zero["backward"]) == ("stable", "unstable")
    # at 1 m/s: the heading relaxes at v/L, the steering at v/l
    rates = sorted(re for re, _ in zero["eigenvalues"]["forward"])
    assert rates == pytest.approx([-1 / PARAMS.l, -1 / PARAMS.L])
    assert report["output_acceleration_residual"] < 1e-12
    assert report["null_reasons"] == {}


# ---------------------------------------------------------------------- physics
def test_energy_conserved_with_zero_torque(car_model, zero_torque_states):
    states = zero_torque_states
    energy = np.array([car_model.kinetic_energy(x[:7], x[7:]) for x in states])
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-10
    heading = PARAMS.R_w / (2 * PARAMS.c) * (states[:, 4] - states[:, 3])
    assert np.ptp(heading) > 0.5  # it turned
    assert np.ptp(states[:, 2]) > 0.02  # it steered
    assert np.ptp(states[:, 7]) > 0.1  # and the wheel speed changed (Coriolis coupling)


def test_constraints_hold_along_the_trajectory(car, car_model, zero_torque_states):
    """Â q̂̇ = 0 through ι_Q, plus the front-right wheel's lateral slip and the holonomic φ."""
    slips = full_lambda(car, [s for k in range(4) for s in cm.wheel_slip(k)])
    functions = full_lambda(car, [h.function for h in car.holonomic_constraints])
    worst_rows = worst_slip = worst_phi = 0.0
    for x in zero_torque_states[::40]:
        q, eta = x[:7], x[7:]
        q_hat, qdot_hat = car_model.full_coordinates(q), car_model.full_velocities(q, eta)
        worst_rows = max(worst_rows, np.max(np.abs(car_model.constraint_residual(q, eta))))
        worst_slip = max(worst_slip, np.max(np.abs(slips(q_hat, qdot_hat))))
        worst_phi = max(worst_phi, np.max(np.abs(functions(q_hat, qdot_hat))))
    assert worst_rows < 1e-12
    assert worst_slip < 1e-12
    assert worst_phi < 1e-12


def test_power_balance_with_torques(car_model):
    tau = np.array([300.0, 200.0, 5.0, -2.0])  # rear drive, N·m; steering, N·m
    _, states = trajectory(NominalPlant(car_model), tau, 1.0, q0=Q0, eta0=ETA0)
    energy = np.array([car_model.kinetic_energy(x[:7], x[7:]) for x in states])
    power = np.array([tau @ car_model.B_r(x[:7]).T @ x[7:] for x in states])
    work = simpson(power, 1e-3)
    assert energy[-1] - energy[0] == pytest.approx(work, rel=1e-8)
    assert work > 100.0


def test_unrestricted_flow_keeps_the_holonomic_constraints(car, car_model):
    """q̂̇ = N̂(q̂) η in all nine coordinates keeps both functions at zero."""
    _, states = trajectory(NominalPlant(car_model), np.zeros(4), 1.0, q0=Q0, eta0=ETA0)
    system = car.system
    N_hat = sp.lambdify([system.coordinates], car.full_null_basis.xreplace(system.parameters))
    functions = full_lambda(car, [h.function for h in car.holonomic_constraints])
    q_hat = np.array(car_model.full_coordinates(states[0, :7]))
    worst = 0.0
    for k in range(len(states) - 1):
        eta = (states[k, 7:] + states[k + 1, 7:]) / 2
        q_hat = rk4_step(lambda t, z, e=eta: np.asarray(N_hat(z), float) @ e, 0.0, q_hat, 1e-3)
        worst = max(worst, np.max(np.abs(functions(q_hat, q_hat))))
    assert worst < 1e-10
    np.testing.assert_allclose(q_hat, car_model.full_coordinates(states[-1, :7]), atol=1e-5)


# ---------------------------------------------------------------------- parameters
@pytest.mark.parametrize(
    ("values", "field", "fragment"),
    [
        ({"L": 0.0}, "car.L", "> 0 m"),
        ({"m_b": -1.0}, "car.m_b", "> 0 kg"),
        ({"J_b": 0}, "car.J_b", "> 0 kg·m²"),
        ({"J_wz": float("nan")}, "car.J_wz", "finite"),
        ({"R_w": float("inf")}, "car.R_w", "finite"),
        ({"c": "wide"}, "car.c", "real number"),
        ({"l": True}, "car.l", "real number"),
        ({"c": 1.6}, "car.c", "90°"),
        ({"wheelbase": 2.5}, "car.wheelbase", "not a car parameter"),
    ],
)
def test_parameter_validation(values, field, fragment):
    with pytest.raises(ValidationError, match=fragment) as info:
        cm.CarParameters.from_mapping(values)
    assert info.value.field == field


def test_parameters_through_the_factories():
    with pytest.raises(ValidationError, match="not a car parameter") as info:
        cm.car_system({"mass": 1.0})
    assert info.value.field == "car.mass"
    with pytest.raises(ValidationError, match="CarParameters") as info:
        cm.car(3.0)
    assert info.value.field == "car"
    assert cm.car_parameters({"m_b": 900}).m_b == 900
    assert cm.car_parameters(None) is cm.DEFAULT_PARAMETERS
    assert cm.CarParameters(x_cm=-0.5, y_cm=0.1).y_cm == 0.1
    assert not cm.car(look_ahead=False).has_output
