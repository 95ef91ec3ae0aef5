"""Normal loads of the wheels: static distribution and load transfer (eq. T5).

The body stands on equally stiff wheel supports. The loads are the plane
N_i = a + b (x_i − x̄) + c (y_i − ȳ) through the wheel contact points (x_i, y_i) (body
frame) with ΣN = mg, ΣN x = mg x_e, ΣN y = mg y_e (eq. T5). The effective centre

    x_e = x_c − a_x h / g,  y_e = y_c − a_y h / g                              (T6)

is the centre of mass (x_c, y_c) shifted by the body-frame acceleration (a_x, a_y) of the
centre of mass at height h: longitudinal and lateral load transfer. A wheel whose load would be
negative lifts off (N = 0) and the others are scaled to carry mg.

Both the slip plant (:mod:`pfaffian.sim.slip_plant`, through :mod:`pfaffian.sim.tyre`), the
reference feasibility check and the traction-aware allocation
(:mod:`pfaffian.control.traction`) use these functions, so the controller's estimate of the
loads is the plant's law (with the controller's estimate of the acceleration).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["lateral_acceleration", "plane_loads", "transferred_centre"]

#: Below this speed (m/s) a path has no direction and :func:`lateral_acceleration` is 0.
STANDSTILL_MPS = 1e-6


def plane_loads(positions: np.ndarray, weight: float, centre: tuple[float, float]) -> np.ndarray:
    """Loads of eq. (T5) for an effective centre (x_e, y_e), with lift-off.

    Parameters
    ----------
    positions : numpy.ndarray
        (n_w, 2) wheel contact positions in the body frame, m.
    weight : float
        mg, N.
    centre : tuple of float
        (x_e, y_e), m.

    Returns
    -------
    numpy.ndarray
        N_i ≥ 0 with ΣN_i = mg, N.

    Examples
    --------
    >>> import numpy as np
    >>> square = np.array([[1.0, 1.0], [1.0, -1.0], [-1.0, 1.0], [-1.0, -1.0]])
    >>> plane_loads(square, 400.0, (0.5, 0.0))
    array([150., 150.,  50.,  50.])
    """
    n = positions.shape[0]
    mean = positions.mean(axis=0)
    d = positions - mean
    moments = weight * (np.asarray(centre) - mean)
    slopes = np.linalg.pinv(d.T @ d) @ moments
    loads = weight / n + d @ slopes
    loads = np.maximum(loads, 0.0)
    total = float(loads.sum())
    result: np.ndarray = loads * (weight / total) if total > 0 else np.full(n, weight / n)
    return result


def transferred_centre(
    centre: tuple[float, float, float], a_x: float, a_y: float, gravity: float
) -> tuple[float, float]:
    """The effective centre of eq. (T6) under a body-frame acceleration.

    Parameters
    ----------
    centre : tuple of float
        (forward, left, height) of the centre of mass in the body frame, m.
    a_x, a_y : float
        Body-frame acceleration of the centre of mass, m/s².
    gravity : float
        g, m/s².

    Returns
    -------
    tuple of float
        (x_e, y_e), m.
    """
    x_c, y_c, h = centre
    return x_c - a_x * h / gravity, y_c - a_y * h / gravity


def lateral_acceleration(v_x: float, v_y: float, a_x: float, a_y: float) -> float:
    """The signed acceleration across a planar path (left of the direction of travel > 0).

        a_n = (v_x a_y − v_y a_x) / |v|                                         (A3)

    of a point moving with velocity v and acceleration a (world frame): v²/ρ of the path's
    curvature 1/ρ, positive in a left turn. For a vehicle driving forward it is the
    body-frame lateral acceleration of a steady turn. Plain scalar code (the compiled
    allocation inlines it); 0 below :data:`STANDSTILL_MPS`.

    Parameters
    ----------
    v_x, v_y : float
        Velocity, m/s.
    a_x, a_y : float
        Acceleration, m/s².

    Returns
    -------
    float
        a_n, m/s².

    Examples
    --------
    >>> lateral_acceleration(2.0, 0.0, 0.0, 0.5)  # 2 m/s on a left circle of 8 m
    0.5
    """
    speed = math.sqrt(v_x * v_x + v_y * v_y)
    if speed <= STANDSTILL_MPS:
        return 0.0
    return (v_x * a_y - v_y * a_x) / speed
