"""Physical invariants of reduced models along RK4 trajectories (issue 2, test 3)."""

import numpy as np
import sympy as sp

from pfaffian.sim.integrators import rk4_step

DT = 1e-3
DURATION = 20.0


def free_motion(model, q0, eta0, dt=DT, duration=DURATION):
    """Zero-input RK4 trajectory of a reduced model; returns (qs, etas)."""
    n = model.n

    def rhs(t, x):
        q, eta = x[:n], x[n:]
        return np.concatenate(
            [model.N(q) @ eta, np.linalg.solve(model.M_r(q), -model.bias(q, eta))]
        )

    steps = round(duration / dt)
    x = np.concatenate([q0, eta0])
    states = np.empty((steps + 1, x.size))
    states[0] = x
    for k in range(steps):
        x = rk4_step(rhs, k * dt, x, dt)
        states[k + 1] = x
    return states[:, :n], states[:, n:]


def test_energy_conserved_and_constraints_hold(drive, drive_model):
    """Differential drive (center of mass ahead of the axle, so C_r ≠ 0)."""
    qs, etas = free_motion(drive_model, np.array([0.3, -0.2, 0.1, 0.4]), np.array([2.0, -1.5]))
    energy = np.array([drive_model.kinetic_energy(q, e) for q, e in zip(qs, etas, strict=True)])
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    assert drift < 1e-6, drift
    assert np.ptp(etas[:, 0]) > 0.1  # the motion is not trivial: the wheel speeds change
    residual = max(
        np.max(np.abs(drive_model.constraint_residual(q, e)))
        for q, e in zip(qs[::50], etas[::50], strict=True)
    )
    assert residual < 1e-10


def test_holonomic_function_conserved_by_unrestricted_flow(drive, drive_model):
    """Integrate q̂̇ = N̂(q̂) η(t) in the full space: θ − R(φ_R − φ_L)/(2c) stays constant.

    This exercises the unrestricted null-space basis independently of ι_Q.
    """
    qs, etas = free_motion(drive_model, np.zeros(4), np.array([1.0, 3.0]), duration=5.0)
    system = drive.system
    (constraint,) = drive.holonomic_constraints
    params = system.parameters
    N_hat = sp.lambdify([system.coordinates], drive.full_null_basis.xreplace(params))
    phi = sp.lambdify([system.coordinates], constraint.function.xreplace(params))
    q_hat = np.array(drive_model.full_coordinates(qs[0]))
    values = []
    for k in range(len(etas) - 1):
        eta_mid = (etas[k] + etas[k + 1]) / 2
        q_hat = rk4_step(lambda t, z, e=eta_mid: np.asarray(N_hat(z), float) @ e, 0.0, q_hat, DT)
        values.append(phi(q_hat))
    assert np.max(np.abs(values)) < 1e-10
    np.testing.assert_allclose(q_hat, drive_model.full_coordinates(qs[-1]), atol=1e-5)


def test_sleigh_energy_conserved(sleigh):
    model = sleigh.numeric()
    qs, etas = free_motion(model, np.array([0.0, 0.0, 0.5]), np.array([1.0, 2.0]))
    energy = np.array([model.kinetic_energy(q, e) for q, e in zip(qs, etas, strict=True)])
    assert np.max(np.abs(energy - energy[0])) / energy[0] < 1e-6
    assert np.ptp(etas[:, 1]) > 0.5
