"""Export to python-control (issue 8): the error dynamics of eqs (47)/(57) and the closed loop.

The closed loop is the differential drive (plain-Python kernels: no numba compile in the
test) under OPID with a nominal plant, tracking a gently weaving path from a 5 cm offset,
for 1 s. ``control.input_output_response`` (DOP853, rtol 1e-10, atol 1e-12) must agree with
pfaffian's adaptive integration at the same tolerances to 1e-12 (the same right-hand side:
in practice bit for bit), and with pfaffian's fixed-step RK4 loop (dt = 1 ms, an
independent integrator) to 1e-7 (measured: 3e-8 on η, 1e-8 on q).
"""

import control
import numpy as np
import pytest
from scipy.linalg import expm

from pfaffian.control import OptimalSlidingManifold, SwitchingLaw
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.interop.python_control import (
    closed_loop_initial_state,
    closed_loop_system,
    error_dynamics,
)
from pfaffian.sim.adaptive import simulate_adaptive
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.reference import reference_table
from pfaffian.sim.simulate import Settings, simulate

DT_S = 1e-3
STEPS = 1000
TIMES = np.linspace(0.0, DT_S * STEPS, 11)
RTOL, ATOL = 1e-10, 1e-12
TIGHT = {"solve_ivp_method": "DOP853", "solve_ivp_kwargs": {"rtol": RTOL, "atol": ATOL}}


class Weave:
    """Wheel-rate commands φ̇_L,d, φ̇_R,d (rad/s): 0.5 m/s with a slow left-right weave."""

    def eta(self, t):
        t = np.asarray(t, dtype=float)
        weave, rate = 0.8 * np.sin(2.0 * t), 1.6 * np.cos(2.0 * t)
        eta = np.column_stack([5.0 - weave, 5.0 + weave])
        return eta, np.column_stack([-rate, rate])


@pytest.fixture(scope="module")
def manifold():
    return OptimalSlidingManifold(np.eye(2), 4.0 * np.eye(2), 3.0)


@pytest.fixture(scope="module")
def drive(manifold, hand_drive):
    model = hand_drive.numeric(backend="python")
    reference = reference_table(model, Weave(), np.zeros(4), DT_S, STEPS)
    q0 = np.array([0.0, 0.05, 0.0, 0.0])  # 5 cm to the left of the desired path
    eta0 = reference.eta[0]
    return model, NominalPlant(model), OutputTracker(model, manifold), reference, q0, eta0


# ------------------------------------------------------------------ linear error dynamics
def test_error_dynamics_poles_and_feedback(manifold):
    open_loop = error_dynamics(manifold)
    closed = error_dynamics(manifold, closed_loop=True)
    A_cl = manifold.closed_loop_matrix()
    expected = np.sort_complex(np.linalg.eigvals(A_cl))
    np.testing.assert_allclose(np.sort_complex(closed.poles()), expected, atol=1e-12)
    np.testing.assert_array_equal(open_loop.poles(), np.zeros(6))
    # the PID law v = −[K_I K_p K_d] y_e closes the chain of eq. (47) into eq. (57)
    fed_back = control.feedback(open_loop, manifold.gain_matrix)
    np.testing.assert_allclose(np.sort_complex(fed_back.poles()), expected, atol=1e-10)
    assert open_loop.state_labels == ["int_e_1", "int_e_2", "e_1", "e_2", "e_dot_1", "e_dot_2"]
    assert closed.input_labels == ["w_1", "w_2"] and open_loop.input_labels == ["v_1", "v_2"]


def test_error_dynamics_initial_response_is_expm(manifold):
    y_e0 = np.array([0.02, -0.01, 0.05, 0.1, 0.0, -0.2])
    T = np.linspace(0.0, 10.0, 201)
    response = control.initial_response(error_dynamics(manifold, closed_loop=True), T, y_e0)
    A_cl = manifold.closed_loop_matrix()
    expected = np.array([expm(A_cl * t) @ y_e0 for t in T]).T
    assert np.max(np.abs(response.outputs - expected)) < 1e-10
    only_e = error_dynamics(manifold, closed_loop=True, output="e")
    response_e = control.initial_response(only_e, T, y_e0)
    assert np.max(np.abs(response_e.outputs - expected[2:4])) < 1e-10


def test_error_dynamics_errors(manifold):
    with pytest.raises(ValidationError) as info:
        error_dynamics(np.eye(6))
    assert info.value.field == "manifold"
    with pytest.raises(ValidationError) as info:
        error_dynamics(manifold, output="y")
    assert info.value.field == "output"
    with pytest.raises(ValidationError) as info:
        error_dynamics(manifold, name="pid.v1")
    assert info.value.field == "name"


# ------------------------------------------------------------------ nonlinear closed loop
@pytest.fixture(scope="module")
def opid_response(drive):
    """The exported OPID loop simulated by python-control, outputs y, e and ė."""
    _, plant, tracker, reference, q0, eta0 = drive
    system = closed_loop_system(plant, tracker, reference, outputs=("y", "e", "e_dot"))
    z0 = closed_loop_initial_state(tracker, reference, q0, eta0)
    response = control.input_output_response(system, TIMES, 0.0, z0, return_states=True, **TIGHT)
    return system, z0, response


def test_closed_loop_agrees_with_pfaffian_simulation(drive, opid_response):
    model, plant, tracker, reference, q0, eta0 = drive
    system, _, response = opid_response
    assert (system.nstates, system.ninputs, system.noutputs) == (4 + 2 + 2 + 2, 0, 6)
    assert system.state_labels == [
        *model.coordinate_names,
        *model.quasi_velocity_names,
        *("int_e_1", "int_e_2", "int2_e_1", "int2_e_2"),
    ]
    states = response.states.T
    adaptive = simulate_adaptive(plant, tracker, reference, q0, eta0, TIMES, RTOL, ATOL)
    assert np.max(np.abs(states - adaptive)) < 1e-12
    settings = Settings(DT_S, STEPS, "rk4", 100)
    result, _ = simulate(plant, tracker, reference, q0, eta0, settings)
    rk4 = np.column_stack([result["q"], result["eta"]])
    assert np.max(np.abs(states[:, :6] - rk4)) < 1e-7
    assert np.max(np.abs(response.outputs[:2].T - result["y"])) < 1e-8
    assert np.max(np.abs(result["e"][-1])) < 0.5 * 0.05  # it does track


def test_nonlinear_error_follows_the_linear_export(manifold, opid_response):
    """Nominal plant, OPID: ë = v_eq exactly, so e(t) is the initial response of eq. (57)."""
    _, z0, nonlinear = opid_response
    e0, e_dot0 = nonlinear.outputs[2:4, 0], nonlinear.outputs[4:6, 0]
    y_e0 = np.concatenate([z0[6:8], e0, e_dot0])
    linear = control.initial_response(error_dynamics(manifold, closed_loop=True), TIMES, y_e0)
    assert np.max(np.abs(nonlinear.outputs[2:] - linear.outputs[2:])) < 1e-8


class PushedPlant(NominalPlant):
    """The nominal plant with constant extra wheel torques (N·m)."""

    def __init__(self, model, push):
        super().__init__(model)
        self.push = np.asarray(push, dtype=float)

    def acceleration(self, t, q, eta, tau):
        return super().acceleration(t, q, eta, tau + self.push)


def test_disturbance_inputs_under_ors(drive, manifold):
    """A constant 0.2 N·m on the left wheel as an input of the exported ORS loop."""
    model, plant, _, reference, q0, eta0 = drive
    ors = OutputTracker(model, manifold, SwitchingLaw(0.31, 1.0, 1e-4, 0.05))
    system = closed_loop_system(plant, ors, reference, disturbance=True, outputs=("y", "s", "tau"))
    assert system.input_labels == ["d_tau_L", "d_tau_R"]
    assert system.output_labels == ["y_1", "y_2", "s_1", "s_2", "tau_L", "tau_R"]
    z0 = closed_loop_initial_state(ors, reference, q0, eta0)
    push = np.array([0.2, 0.0])
    T = TIMES[:6]
    U = np.repeat(push[:, None], T.size, axis=1)
    response = control.input_output_response(system, T, U, z0, return_states=True, **TIGHT)
    steps = 500
    settings = Settings(DT_S, steps, "rk4", 100)
    result, _ = simulate(PushedPlant(model, push), ors, reference, q0, eta0, settings)
    rk4 = np.column_stack([result["q"], result["eta"]])
    assert np.max(np.abs(response.states.T[:, :6] - rk4)) < 1e-7
    np.testing.assert_allclose(response.outputs[2:4].T, result["s"], atol=1e-6)
    np.testing.assert_allclose(response.outputs[4:].T, result["tau"], atol=1e-5)
    assert np.max(np.abs(result["s"])) > 1e-3  # the push moved the loop off the manifold


def test_closed_loop_errors(drive):
    _, plant, tracker, reference, q0, eta0 = drive
    cases = [
        (dict(reference=3.0), "reference"),
        (dict(outputs=("y", "q")), "outputs"),
        (dict(outputs=("y", "y")), "outputs"),
        (dict(outputs=()), "outputs"),
        (dict(name="drive.opid"), "name"),
    ]
    for changes, field in cases:
        with pytest.raises(ValidationError) as info:
            closed_loop_system(plant, tracker, **{"reference": reference, **changes})
        assert info.value.field == field
    from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh

    other = NominalPlant(chaplygin_sleigh().numeric(backend="python"))
    with pytest.raises(ValidationError) as info:
        closed_loop_system(other, tracker, reference)
    assert info.value.field == "plant"
    system = closed_loop_system(plant, tracker, reference)
    z0 = closed_loop_initial_state(tracker, reference, q0, eta0)
    with pytest.raises(ValidationError) as info:
        system.dynamics(10.0, z0, [])
    assert info.value.field == "t"
    for bad, field in (
        (dict(q0=q0[:3]), "q0"),
        (dict(eta0=[np.nan, 0.0]), "eta0"),
        (dict(integral_states=(np.zeros(2),)), "integral_states"),
        (dict(integral_states=(np.zeros(2), np.zeros(3))), "integral_states.int2_e0"),
    ):
        with pytest.raises(ValidationError) as info:
            closed_loop_initial_state(tracker, reference, **{"q0": q0, "eta0": eta0, **bad})
        assert info.value.field == field


def test_reference_as_a_function(drive):
    """A callable reference (here the table's interpolant) gives the same loop."""
    from pfaffian.sim.adaptive import reference_at

    _, plant, tracker, reference, q0, eta0 = drive
    system = closed_loop_system(plant, tracker, lambda t: reference_at(reference, t))
    z0 = closed_loop_initial_state(tracker, reference, q0, eta0)
    T = TIMES[:3]
    one = control.input_output_response(system, T, 0.0, z0, **TIGHT)
    two = control.input_output_response(
        closed_loop_system(plant, tracker, reference), T, 0.0, z0, **TIGHT
    )
    np.testing.assert_array_equal(one.outputs, two.outputs)
