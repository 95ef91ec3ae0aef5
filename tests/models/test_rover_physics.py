"""Rover physics along RK4 trajectories: energy, power, constraints, uncertainty (issue 3)."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.models import rover as rv
from pfaffian.sim.integrators import rk4_step
from pfaffian.sim.plant import NominalPlant, UncertainPlant

DT = 1e-3
Q0 = np.array([0.5, -0.3, 0.2, 0.1, -0.1, 0.0, 0.1])
ETA0 = np.array([10.0, 0.02])  # 3 m/s at the port front wheel, steering at 0.02 rad/s


def trajectory(plant, tau, duration, q0=Q0, eta0=ETA0):
    """RK4 trajectory with constant input; returns times and states [q, η]."""
    steps = round(duration / DT)
    x = np.concatenate([q0, eta0])
    states = np.empty((steps + 1, x.size))
    states[0] = x
    for k in range(steps):
        x = rk4_step(lambda t, z: plant.derivative(t, z, tau), k * DT, x, DT)
        states[k + 1] = x
    return np.arange(steps + 1) * DT, states


def simpson(values, dt):
    """Composite Simpson rule (odd number of samples)."""
    return dt / 3 * (values[0] + values[-1] + 4 * values[1:-1:2].sum() + 2 * values[2:-1:2].sum())


def test_energy_conserved_with_zero_torque(rover_model):
    _, states = trajectory(NominalPlant(rover_model), np.zeros(8), duration=20.0)
    energy = np.array([rover_model.kinetic_energy(x[:7], x[7:]) for x in states])
    assert np.max(np.abs(energy / energy[0] - 1)) < 1e-6
    theta = rv.PAPER_PARAMETERS.R_w / (2 * rv.PAPER_PARAMETERS.c) * (states[:, 4] - states[:, 3])
    assert np.ptp(theta) > 0.1  # it turned
    assert np.ptp(states[:, 7]) > 1e-3  # and the wheel speed changed (Coriolis coupling)
    residual = max(
        np.max(np.abs(rover_model.constraint_residual(x[:7], x[7:]))) for x in states[::100]
    )
    assert residual < 1e-10


def test_power_balance_with_torques(rover_model):
    tau = np.array([3.0, -0.5, 2.0, 1.0, -1.0, 0.5, 4.0, 0.2])
    _, states = trajectory(NominalPlant(rover_model), tau, duration=4.0)
    energy = np.array([rover_model.kinetic_energy(x[:7], x[7:]) for x in states])
    power = np.array([tau @ rover_model.B_r(x[:7]).T @ x[7:] for x in states])
    work = simpson(power, DT)
    assert energy[-1] - energy[0] == pytest.approx(work, rel=1e-8)
    assert abs(work) > 1.0


def test_holonomic_constraints_hold_on_the_unrestricted_flow(rover, rover_model):
    """q̂̇ = N̂(q̂)η in all 11 coordinates keeps eq. (83) and Ackermann at their values."""
    _, states = trajectory(NominalPlant(rover_model), np.zeros(8), duration=2.0)
    system = rover.system
    N_hat = sp.lambdify([system.coordinates], rover.full_null_basis.xreplace(system.parameters))
    functions = sp.lambdify(
        [system.coordinates],
        [h.function.xreplace(system.parameters) for h in rover.holonomic_constraints],
    )
    q_hat = np.array(rover_model.full_coordinates(states[0, :7]))
    start = np.array(functions(q_hat))
    worst = 0.0
    for k in range(len(states) - 1):
        eta = (states[k, 7:] + states[k + 1, 7:]) / 2
        q_hat = rk4_step(lambda t, z, e=eta: np.asarray(N_hat(z), float) @ e, 0.0, q_hat, DT)
        worst = max(worst, np.max(np.abs(np.array(functions(q_hat)) - start)))
    assert worst < 1e-10
    np.testing.assert_allclose(q_hat, rover_model.full_coordinates(states[-1, :7]), atol=1e-5)


def test_uncertain_energy_identity(derived_plant):
    """Derived model: d/dt(total energy) = τᵀB_rᵀη + (−∂L/∂t + friction power)."""
    tau = np.array([2.0, 0.0, 1.0, 1.0, 0.5, 0.5, 2.0, 0.1])
    plant = UncertainPlant(derived_plant)
    times, states = trajectory(plant, tau, duration=3.0)
    theta = plant.theta
    energy = np.array(
        [
            derived_plant.total_energy(x[:7], x[7:], t, theta)
            for t, x in zip(times, states, strict=True)
        ]
    )
    power = np.array(
        [
            tau @ derived_plant.B_r(x[:7]).T @ x[7:]
            + derived_plant.external_power(x[:7], x[7:], t, theta)
            for t, x in zip(times, states, strict=True)
        ]
    )
    gap = energy[-1] - energy[0] - simpson(power, DT)
    assert abs(gap) < 1e-6 * np.max(np.abs(energy)), gap


def test_derived_friction_dissipates_printed_friction_feeds_energy(derived_plant, paper_plant):
    """Friction power at a turning state: ≤ 0 for the derived force, > 0 for eq. (101)'s sign."""
    q = np.array([0.0, 0.0, 0.0, -0.2, 0.2, 0.0, 0.1])  # turning left (δ_p > 0)
    eta = np.array([10.0, 0.0])
    no_friction = {"friction": 0.0}
    for model, sign in ((derived_plant, -1), (paper_plant, +1)):
        names = model.metadata["uncertainty_parameters"]
        theta = np.array(model.metadata["uncertainty_defaults"])
        frictionless = theta.copy()
        frictionless[names.index("friction")] = no_friction["friction"]
        varpi_r = model.delta_bias(q, eta, 0.0, frictionless) - model.delta_bias(q, eta, 0.0, theta)
        power = varpi_r @ eta  # ϖ_r enters delta_bias with a minus sign
        assert np.sign(power) == sign, (model.metadata["uncertainty"], power)
