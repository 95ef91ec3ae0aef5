"""Sampled-data control and noisy sensing: the controller's view of the plant.

A digital controller updates every ``hold_steps`` plant steps and holds its torques in
between (zero-order hold); it sees the state measured ``delay_steps`` plant steps earlier,
plus white noise: Gaussian, zero mean, standard deviation per restricted coordinate
(metres for positions, radians for angles) and per quasi-velocity (its own unit).

The noise is drawn by a counter-based generator, :func:`gaussian`: a pure function of the
seed and a counter, so both engines draw the identical sequence without a stored table
(memory stays flat in the horizon) and any sample can be recomputed on its own. The counter
of the measurement of plant step j is ``j·(n + b) + channel``, channel i < n for q_i and
n + i for η_i. The integer hash is Wellons' *lowbias32* (hash-prospector, bias 0.17), run on
the seed, the counter's two 32-bit words and a stream index (two uniforms per sample);
Box–Muller turns the two uniforms into one standard normal. Every intermediate is reduced
mod 2³² after each multiplication, so Python's integers and numba's wrapping int64 give
the same bits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Low 32 bits.
_MASK32 = 0xFFFFFFFF


def gaussian(seed: int, counter: int) -> float:
    """Standard normal sample number ``counter`` of the stream ``seed`` (counter-based).

    Written in scalar integer arithmetic, so numba compiles it unchanged (the compiled loop
    inlines it) and Python gives the same bits.

    Parameters
    ----------
    seed : int
        Stream seed, 0 ≤ seed < 2³².
    counter : int
        Sample index, 0 ≤ counter < 2⁶³.

    Returns
    -------
    float
        N(0, 1) sample (|value| < 6.7 by construction of the 32-bit uniforms).

    Examples
    --------
    >>> gaussian(1, 0) == gaussian(1, 0) != gaussian(2, 0)
    True
    """
    u1 = 0.0
    u2 = 0.0
    for stream in range(2):
        x = seed & _MASK32
        for word in (counter & _MASK32, (counter >> 32) & _MASK32, stream):
            x = (x ^ word) & _MASK32
            x ^= x >> 16
            x = (x * 0x7FEB352D) & _MASK32
            x ^= x >> 15
            x = (x * 0x846CA68B) & _MASK32
            x ^= x >> 16
        u = (x + 0.5) / 4294967296.0  # in (0, 1)
        if stream == 0:
            u1 = u
        else:
            u2 = u
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@dataclass(frozen=True)
class Sampling:
    """A sampled-data controller with a delayed, noisy measurement.

    Parameters
    ----------
    hold_steps : int
        Plant steps per controller update (1: every step), ≥ 1.
    delay_steps : int
        Measurement delay in plant steps, ≥ 0.
    q_sigma : tuple of float
        Noise standard deviation per restricted coordinate (m or rad), ≥ 0.
    eta_sigma : tuple of float
        Noise standard deviation per quasi-velocity (its unit), ≥ 0.
    seed : int
        Noise stream, 0 ≤ seed < 2³².
    """

    hold_steps: int = 1
    delay_steps: int = 0
    q_sigma: tuple[float, ...] = ()
    eta_sigma: tuple[float, ...] = ()
    seed: int = 0

    def measure(
        self, step: int, q: list[float], eta: list[float]
    ) -> tuple[list[float], list[float]]:
        """The measured (q, η) of plant step ``step`` from its true values.

        Parameters
        ----------
        step : int
            Plant step of the measurement (the counter's step).
        q, eta : list of float
            True restricted coordinates and quasi-velocities at that step.

        Returns
        -------
        tuple of list of float
            q + noise, η + noise (a channel with σ = 0 is returned exactly).
        """
        n, channels = len(q), len(q) + len(eta)
        qm = [
            v + s * gaussian(self.seed, step * channels + i) if s > 0.0 else v
            for i, (v, s) in enumerate(zip(q, self.q_sigma, strict=True))
        ]
        em = [
            v + s * gaussian(self.seed, step * channels + n + i) if s > 0.0 else v
            for i, (v, s) in enumerate(zip(eta, self.eta_sigma, strict=True))
        ]
        return qm, em
