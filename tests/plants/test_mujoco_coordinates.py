"""The coordinate map from MuJoCo's state to (q, η): at rest, in steady rolling, with slip."""

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.sim.simulate import SimulationDivergedError


def _start(model):
    q = np.zeros(model.n)
    q[:2] = (3.0, -2.0)
    return q


def test_round_trip_on_q(setup):
    """A state placed on Q maps back to itself exactly."""
    _, model, engine, mapping = setup
    q0 = np.linspace(0.1, 0.7, model.n)
    q0[model.coordinate_names.index(engine.description.steering_leader)] = 0.08
    eta0 = np.array([4.0, 0.3])
    engine.set_state(model.full_coordinates(q0), model.full_velocities(q0, eta0))
    q, eta = mapping.reduce(*engine.measure())
    np.testing.assert_allclose(q, q0, atol=1e-9)
    np.testing.assert_allclose(eta, eta0, atol=1e-9)


def test_at_rest_the_vehicle_stays_put(setup):
    _, model, engine, mapping = setup
    q0 = _start(model)
    engine.set_state(model.full_coordinates(q0), np.zeros(len(engine.names)))
    for _ in range(500):
        engine.step(np.zeros(len(engine.description.inputs)))
    q, eta = mapping.reduce(*engine.measure())
    np.testing.assert_allclose(q, q0, atol=1e-5)
    np.testing.assert_allclose(eta, 0.0, atol=1e-4)


def test_steady_rolling_matches_the_rolling_kinematics(setup):
    """Coasting straight: η and the wheel spins are those of rolling without slip."""
    _, model, engine, mapping = setup
    radius = engine.description.wheels[0].radius
    speed = 2.0
    q0 = _start(model)
    eta0 = np.array([speed / radius, 0.0])
    engine.set_state(model.full_coordinates(q0), model.full_velocities(q0, eta0))
    for _ in range(1000):
        engine.step(np.zeros(len(engine.description.inputs)))
    q_full, q_full_dot = engine.measure()
    _q, eta = mapping.reduce(q_full, q_full_dot)
    v = float(np.hypot(*q_full_dot[:2]))
    assert eta[0] == pytest.approx(v / radius, rel=1e-4)
    assert abs(eta[1]) < 1e-6
    x = model.coordinate_names.index(engine.description.pose[0])
    spins = [engine.names.index(w.spin) for w in engine.description.wheels]
    travelled = q_full[engine.names.index(engine.description.pose[0])] - q0[x]
    np.testing.assert_allclose(q_full[spins] * radius, travelled, rtol=2e-3)


def test_slip_is_absorbed_by_the_spin_angles(setup):
    """A heading off the wheel odometry: q keeps the measured heading and mean spin."""
    _, model, engine, mapping = setup
    q0 = _start(model)
    q_full = model.full_coordinates(q0)
    heading = engine.names.index(engine.description.pose[2])
    q_full[heading] += 0.02
    q = mapping.configuration(q_full)
    on_q = model.full_coordinates(q)
    assert on_q[heading] == pytest.approx(q_full[heading], abs=1e-6)
    spins = [
        model.coordinate_names.index(w.spin)
        for w in engine.description.wheels
        if w.spin in model.coordinate_names
    ]
    assert np.mean(q[spins]) == pytest.approx(np.mean(q0[spins]), abs=1e-3)


def test_a_coordinate_without_a_joint_is_refused(setup):
    _, model, engine, _ = setup
    with pytest.raises(ValidationError, match="no joint"):
        MujocoVehicle(engine.description, engine.contact, [*model.full_coordinate_names, "zeta"])


def test_a_diverging_run_is_stopped_not_reset(setup):
    """MuJoCo resets its state after non-finite accelerations: the step raises instead."""
    _, model, engine, _ = setup
    engine.set_state(model.full_coordinates(_start(model)), np.zeros(len(engine.names)))
    tau = np.zeros(len(engine.description.inputs))
    with pytest.raises(SimulationDivergedError, match="non-finite torques"):
        engine.step(tau + np.nan)
    with pytest.raises(SimulationDivergedError, match="MuJoCo reported"):
        engine.step(tau + 1e300)
