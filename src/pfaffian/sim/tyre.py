"""Tyre/soil force law and wheel loads of the slip plant (scalar code, numba-compatible).

Force law: Dugoff's combined-slip model (Dugoff, Fancher & Segel, "An analysis of tire
traction properties and their influence on vehicle dynamic performance", SAE 700377, 1970;
as in Rajamani, *Vehicle Dynamics and Control*, 2nd ed., §13.8), written on regularized
slips. For a wheel with longitudinal and lateral slip velocities s_x, s_y (m/s, the Pfaffian
rows' residuals, :mod:`pfaffian.mechanics.contact`), rolling speed R ψ̇ and forward speed
v_x = s_x + R ψ̇:

* reference speed v_r = max(|v_x|, |R ψ̇|, v_ε) (eq. T1): the slip ratio
  κ = (R ψ̇ − v_x)/v_r = −s_x/v_r and the slip angle tan α = s_y/v_r (eq. T2) are the
  usual ones above v_ε and stay finite at standstill, where the law becomes a stiff viscous
  contact (force C s/v_ε) instead of the singular 0/0 of the textbook definitions;
* linear forces u = (−C_x s_x, −C_y s_y)/v_r = (C_x κ, −C_y tan α), S = |u| (eq. T3);
* Dugoff's saturation with λ = μN/(2S): F = u·g(S) with g = 1 for λ ≥ 1 and
  g = (2 − λ)λ = μN/S − (μN)²/(4S²) for λ < 1 (eq. T4). |F| ≤ μN always (the friction
  circle; the directions are coupled through S, and C_x ≠ C_y make the slip-space
  iso-force curves ellipses), F is C¹ in s, and Fᵀs = −g (C_x s_x² + C_y s_y²)/v_r ≤ 0 (the contact
  only dissipates).

The slip stiffnesses are proportional to the static load: C_x = k·c_x N₀, C_y = k·c_y N₀,
with c_x = 10 per unit slip ratio and c_y = 8 per rad (typical pneumatic-tyre values,
Pacejka, *Tire and Vehicle Dynamics*, 3rd ed., §1.3: BCD/F_z ≈ 8–20) and k the scenario's
``slip_stiffness_scale``.

Normal loads (eq. T5): the body on equally stiff wheel supports, N_i = a + b (x_i − x̄) +
c (y_i − ȳ) with ΣN = mg, ΣN x = mg x_e, ΣN y = mg y_e, where the effective centre
x_e = x_c − a_x h/g, y_e = y_c − a_y h/g shifts with the body-frame acceleration (a_x, a_y)
of the centre of mass at height h (longitudinal and lateral load transfer). A wheel whose
load would be negative lifts off (N = 0) and the others are scaled to carry mg.
"""

from __future__ import annotations

import numpy as np

from pfaffian.control.loads import plane_loads

__all__ = ["dugoff", "plane_loads", "reference_speed"]

#: A number or an array over wheels.
Values = float | np.ndarray

#: Longitudinal slip stiffness per newton of static load, per unit slip ratio.
LONGITUDINAL_STIFFNESS = 10.0
#: Lateral (cornering) stiffness per newton of static load, per rad.
LATERAL_STIFFNESS = 8.0
#: Speed below which the slips are taken relative to v_ε (eq. T1), m/s.
SPEED_FLOOR_MPS = 0.1


def reference_speed(forward: np.ndarray, rolling: np.ndarray, floor: float) -> np.ndarray:
    """v_r of eq. (T1) per wheel, m/s.

    Parameters
    ----------
    forward : numpy.ndarray
        Forward speed of each contact point v_x, m/s.
    rolling : numpy.ndarray
        Rolling speed R ψ̇ of each wheel, m/s.
    floor : float
        v_ε, m/s.

    Returns
    -------
    numpy.ndarray
        max(|v_x|, |R ψ̇|, v_ε).
    """
    result: np.ndarray = np.maximum(np.maximum(np.abs(forward), np.abs(rolling)), floor)
    return result


def dugoff(
    s_x: Values, s_y: Values, v_r: Values, C_x: Values, C_y: Values, limit: Values
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dugoff's combined-slip forces (eqs T3–T4) and the saturation factor g, per wheel.

    F = −g (C_x s_x, C_y s_y)/v_r: g is also the factor of the *secant* stiffness
    K = g diag(C_x, C_y)/v_r with F = −K s, which the slip plant's implicit step uses.
    Every argument is a number or an array over wheels (broadcast).

    Parameters
    ----------
    s_x, s_y : float or numpy.ndarray
        Longitudinal and lateral slip velocities, m/s.
    v_r : float or numpy.ndarray
        Reference speed (eq. T1), m/s.
    C_x, C_y : float or numpy.ndarray
        Longitudinal (N per unit slip ratio) and lateral (N/rad) slip stiffness.
    limit : float or numpy.ndarray
        μN, N.

    Returns
    -------
    tuple of numpy.ndarray
        (F_x, F_y) in N and g (1 in the linear range, < 1 saturated, 0 without load).
    """
    speed = np.asarray(v_r, dtype=float)
    u_x = -np.asarray(C_x, dtype=float) * np.asarray(s_x, dtype=float) / speed
    u_y = -np.asarray(C_y, dtype=float) * np.asarray(s_y, dtype=float) / speed
    S = np.hypot(u_x, u_y)
    cap = np.asarray(limit, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        saturated = cap / S - cap * cap / (4.0 * S * S)
    g = np.where(cap <= 0.0, 0.0, np.where(2.0 * S <= cap, 1.0, saturated))
    return u_x * g, u_y * g, g
