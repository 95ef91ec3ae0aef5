"""Fixed-step integrators for ẋ = f(t, x).

Explicit Euler is what the paper used (dt = 1 ms); classical RK4 is the accurate default for
smooth right-hand sides. The RK4 step is a plain function of (f, t, x, dt), for open-loop use such
as ``rk4_step(lambda t, x: plant.derivative(t, x, tau), t, x, dt)``; the closed loops
(:mod:`pfaffian.sim.simulate`, :mod:`pfaffian.sim.compiled`) apply the same rules stage by
stage because they also log the controller's first-stage signals.

With a switching law (sign function) the right-hand side is discontinuous on s = 0: Euler
then chatters at the step scale, and RK4 loses its fourth order near switching instants (it
stays first order there); the boundary layer (eq. 72) makes the right-hand side Lipschitz
and restores the nominal orders.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

RightHandSide = Callable[[float, np.ndarray], np.ndarray]


def rk4_step(f: RightHandSide, t: float, x: np.ndarray, dt: float) -> np.ndarray:
    """One classical fourth-order Runge–Kutta step.

    Parameters
    ----------
    f : callable
        Right-hand side ``f(t, x) -> dx/dt``.
    t : float
        Current time, s.
    x : numpy.ndarray
        Current state.
    dt : float
        Step, s.

    Returns
    -------
    numpy.ndarray
        The state at ``t + dt``.
    """
    k1 = f(t, x)
    k2 = f(t + dt / 2, x + dt / 2 * k1)
    k3 = f(t + dt / 2, x + dt / 2 * k2)
    k4 = f(t + dt, x + dt * k3)
    x_next: np.ndarray = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x_next
