"""An adaptive-step reference integration of the closed loop, for accuracy checks.

:func:`simulate_adaptive` integrates the same closed loop as :func:`pfaffian.sim.simulate.simulate`
(z = [q, η, ∫e, ∫∫e], the same tracker and plant) with scipy's DOP853 at tight tolerances.
The reference table is sampled at spacing h; between samples y_d and ẏ_d are cubic Hermite
interpolants (they use ẏ_d and ÿ_d, so their error is O(h⁴)) and ÿ_d is linear (O(h²)).

Use it on smooth cases (OPID, no friction, no sign function): with a switching law or
Coulomb friction the right-hand side is discontinuous and an adaptive integrator spends its
steps locating switching instants; the fixed-step integrators then are the right tool
(Euler chatters at the step scale, RK4 drops to first order near each switch).
"""

from __future__ import annotations

import numpy as np

from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.reference import ReferenceTable


def _hermite(
    t: float, h: float, p0: np.ndarray, m0: np.ndarray, p1: np.ndarray, m1: np.ndarray
) -> np.ndarray:
    s = t / h
    h00 = 2 * s**3 - 3 * s**2 + 1
    h10 = s**3 - 2 * s**2 + s
    h01 = -2 * s**3 + 3 * s**2
    h11 = s**3 - s**2
    value: np.ndarray = h00 * p0 + h10 * h * m0 + h01 * p1 + h11 * h * m1
    return value


def reference_at(reference: ReferenceTable, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(y_d, ẏ_d, ÿ_d) at any time inside the table, by Hermite/linear interpolation.

    Parameters
    ----------
    reference : ReferenceTable
        The table.
    t : float
        Time, s (0 ≤ t ≤ last sample).

    Returns
    -------
    tuple of numpy.ndarray
        Interpolated output reference.
    """
    h = reference.spacing_s
    j = min(int(t / h), reference.samples - 2)
    tau = t - j * h
    y0, y1 = reference.y[j], reference.y[j + 1]
    v0, v1 = reference.y_dot[j], reference.y_dot[j + 1]
    a0, a1 = reference.y_ddot[j], reference.y_ddot[j + 1]
    return (
        _hermite(tau, h, y0, v0, y1, v1),
        _hermite(tau, h, v0, a0, v1, a1),
        a0 + (a1 - a0) * tau / h,
    )


def simulate_adaptive(
    plant: NominalPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    q0: np.ndarray,
    eta0: np.ndarray,
    times: np.ndarray,
    rtol: float = 1e-11,
    atol: float = 1e-12,
) -> np.ndarray:
    """Integrate the closed loop with DOP853 and return the states at ``times``.

    Parameters
    ----------
    plant : NominalPlant
        True dynamics.
    tracker : OutputTracker
        The controller.
    reference : ReferenceTable
        Reference table covering ``times``.
    q0 : numpy.ndarray
        Initial restricted coordinates.
    eta0 : numpy.ndarray
        Initial quasi-velocities.
    times : numpy.ndarray
        Increasing output times, s, starting at 0.
    rtol, atol : float, optional
        Tolerances of :func:`scipy.integrate.solve_ivp`.

    Returns
    -------
    numpy.ndarray
        States z = [q, η, ∫e, ∫∫e] at ``times``, shape ``(len(times), n + 3b)``.

    Raises
    ------
    ValidationError
        If ``times`` leave the table or the integration fails.
    """
    times = np.asarray(times, dtype=float)
    if times[0] != 0 or np.any(np.diff(times) <= 0) or times[-1] > reference.time[-1]:
        raise ValidationError("times", "must increase from 0 inside the reference table")
    model = tracker.model
    n, b = model.n, tracker.b
    y_d0, y_dot_d0, _ = reference_at(reference, 0.0)
    int_e0, int2_e0 = tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0)

    def rhs(t: float, z: np.ndarray) -> np.ndarray:
        q, eta = z[:n], z[n : n + b]
        int_e, int2_e = z[n + b : n + 2 * b], z[n + 2 * b :]
        sample = tracker.evaluate(q, eta, int_e, int2_e, *reference_at(reference, t))
        eta_dot = plant.acceleration(t, q, eta, sample.tau)
        return np.concatenate([model.N(q) @ eta, eta_dot, sample.e, int_e])

    from scipy.integrate import solve_ivp  # imported when used: scipy is slow to import

    solution = solve_ivp(
        rhs,
        (0.0, float(times[-1])),
        np.concatenate([q0, eta0, int_e0, int2_e0]),
        method="DOP853",
        t_eval=times,
        rtol=rtol,
        atol=atol,
    )
    if not solution.success:
        raise ValidationError("simulate_adaptive", f"integration failed: {solution.message}")
    states: np.ndarray = solution.y.T
    return states
