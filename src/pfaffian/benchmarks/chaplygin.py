"""Chaplygin sleigh: the passive open-loop motion against its closed-form solution.

With the centre of mass a distance a ahead of the knife edge, the unforced sleigh obeys
v̇ = a ω² and ω̇ = −(m a / J) v ω with J = I_c + m a² (Neĭmark & Fufaev 1972). The energy
½(m v² + J ω²) is conserved, so with c² = v₀² + (J/m) ω₀², k = m a c / J and
s₀ = artanh(v₀/c):

    v(t) = c tanh(k t + s₀),      ω(t) = ω₀ cosh(s₀) / cosh(k t + s₀).

The reduced sleigh (:func:`pfaffian.models.chaplygin_sleigh.chaplygin_sleigh`) is compiled
and integrated open loop with zero inputs (RK4) and compared with these.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pfaffian.models.chaplygin_sleigh import DEFAULT_PARAMETERS, chaplygin_sleigh
from pfaffian.sim.open_loop import simulate_open_loop
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.simulate import Settings


def closed_form(t: np.ndarray, v0: float, omega0: float) -> tuple[np.ndarray, np.ndarray]:
    """v(t) (m/s) and ω(t) (rad/s) of the unforced sleigh.

    Parameters
    ----------
    t : numpy.ndarray
        Times, s.
    v0, omega0 : float
        Initial forward speed (m/s) and yaw rate (rad/s).

    Returns
    -------
    tuple of numpy.ndarray
        v(t) and ω(t).
    """
    p = DEFAULT_PARAMETERS
    J = p["I_c"] + p["m"] * p["a"] ** 2
    c = np.sqrt(v0**2 + J / p["m"] * omega0**2)
    k = p["m"] * p["a"] * c / J
    s0 = np.arctanh(v0 / c)
    return c * np.tanh(k * t + s0), omega0 * np.cosh(s0) / np.cosh(k * t + s0)


def chaplygin_agreement(
    v0: float = 0.2, omega0: float = 1.5, dt_s: float = 1e-3, steps: int = 4000
) -> dict[str, Any]:
    """Largest deviation of the simulated (v, ω) from the closed form over the run.

    Parameters
    ----------
    v0, omega0 : float
        Initial forward speed (m/s) and yaw rate (rad/s).
    dt_s : float
        RK4 step, s.
    steps : int
        Number of steps.

    Returns
    -------
    dict
        ``{"max_error": float, "duration_s": float}``.
    """
    model = chaplygin_sleigh(look_ahead=False).numeric(backend="python")
    result = simulate_open_loop(
        NominalPlant(model),
        np.zeros(3),
        np.array([v0, omega0]),
        Settings(dt_s=dt_s, steps=steps, integrator="rk4"),
    )
    v, omega = closed_form(result.time, v0, omega0)
    error = np.max(np.abs(result["eta"] - np.column_stack([v, omega])))
    return {"max_error": float(error), "duration_s": float(result.time[-1])}
