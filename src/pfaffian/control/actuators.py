"""Motor limits: symmetric torque saturation and a slew-rate limit per motor.

:func:`limit_in_place` is the one implementation, in scalar code: the reference engine calls
it on numpy arrays and the compiled loop inlines it (numba compiles it unchanged). At a
control update the commanded torque first moves at most ``rate·elapsed`` from the torque of
the previous update, then is clipped to ±limit, so |τ| ≤ limit always holds. An infinite
limit or rate is no limit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]


def limit_in_place(
    tau: FloatArray,
    previous: FloatArray,
    elapsed_s: float,
    limit: FloatArray,
    rate: FloatArray,
    first: bool,
) -> bool:
    """Apply the rate limit and the saturation to a commanded torque, in place.

    Parameters
    ----------
    tau : numpy.ndarray
        Commanded torques (s,), N·m; overwritten by the applied torques.
    previous : numpy.ndarray
        Torques applied at the previous update (s,), N·m.
    elapsed_s : float
        Time since that update, s.
    limit : numpy.ndarray
        |τ| limit per motor (s,), N·m (``inf``: none).
    rate : numpy.ndarray
        |dτ/dt| limit per motor (s,), N·m/s (``inf``: none).
    first : bool
        The first update (no previous torque: no rate limit).

    Returns
    -------
    bool
        Whether any motor was limited.
    """
    saturated = False
    for c in range(tau.shape[0]):
        v = tau[c]
        if not first:
            step = rate[c] * elapsed_s
            if v > previous[c] + step:
                v = previous[c] + step
                saturated = True
            elif v < previous[c] - step:
                v = previous[c] - step
                saturated = True
        if v > limit[c]:
            v = limit[c]
            saturated = True
        elif v < -limit[c]:
            v = -limit[c]
            saturated = True
        tau[c] = v
    return saturated


@dataclass(frozen=True)
class ActuatorLimits:
    """The motors' limits, one entry per input.

    Parameters
    ----------
    torque_limit : tuple of float
        |τ| limit per input, N·m (N for a thrust input); ``inf`` where unlimited.
    rate_limit : tuple of float
        |dτ/dt| limit per input, N·m/s; ``inf`` where unlimited.
    """

    torque_limit: tuple[float, ...]
    rate_limit: tuple[float, ...]

    def arrays(self) -> tuple[FloatArray, FloatArray]:
        """(limit, rate) as float arrays.

        Returns
        -------
        tuple of numpy.ndarray
            The limits, shape (s,) each.
        """
        return np.array(self.torque_limit, dtype=float), np.array(self.rate_limit, dtype=float)

    @property
    def unlimited(self) -> bool:
        """No finite limit at all."""
        return all(math.isinf(v) for v in (*self.torque_limit, *self.rate_limit))
