"""Reference feasibility: can the contact carry the accelerations the reference asks for?

Before a slip run, the desired path of the frame origin p_d(t) (the reference's full
coordinates, sampled at dt/2) is differentiated twice by central differences; with
v = ṗ_d and a = p̈_d the reference asks for a longitudinal acceleration a_t = a·v/|v| and a
lateral one a_n = |v × a|/|v| (both 0 where |v| < 1 mm/s, the start from rest, where a_t
= |a|). Against the contact model (eq. F1):

* the lateral force m a_n is carried only by the wheels with lateral friction (the rover's
  rear wheels skid without it), whose share of the static load is σ_y = Σ_lat N_i / mg;
* the longitudinal force m a_t by every wheel;
* the demand ratio ρ = √((a_n/σ_y)² + a_t²) / (μ g) is the traction utilisation the
  reference needs if every wheel takes its share in proportion to its load (the best
  allocation; load transfer makes the worst wheel worse).

The reference is feasible when ρ ≤ 1 everywhere; the worst point (time, speed, a_n, a_t, ρ)
is reported in one line.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from pfaffian.sim.tyre import plane_loads

if TYPE_CHECKING:  # symbolic (sympy): a warm run never imports it
    from pfaffian.mechanics.contact import ContactDescription

#: Below this reference speed the direction of travel is undefined, m/s.
STANDSTILL_MPS = 1e-3


def reference_accelerations(
    time_s: np.ndarray, position: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Lateral and longitudinal acceleration of a path, m/s².

    Parameters
    ----------
    time_s : numpy.ndarray
        Sample times, s (uniform spacing).
    position : numpy.ndarray
        (T, 2) positions, m.

    Returns
    -------
    tuple of numpy.ndarray
        (|a_n|, a_t) per sample.
    """
    v = np.gradient(position, time_s, axis=0)
    a = np.gradient(v, time_s, axis=0)
    speed = np.linalg.norm(v, axis=1)
    moving = speed > STANDSTILL_MPS
    safe = np.where(moving, speed, 1.0)
    along = np.where(moving, np.sum(a * v, axis=1) / safe, np.linalg.norm(a, axis=1))
    across = np.where(moving, np.abs(v[:, 0] * a[:, 1] - v[:, 1] * a[:, 0]) / safe, 0.0)
    return across, along


@dataclass(frozen=True)
class Feasibility:
    """The result of :func:`check_reference`.

    Parameters
    ----------
    feasible : bool
        ρ ≤ 1 over the whole reference.
    peak_lateral_mps2 : float
        Peak |a_n|, m/s².
    peak_longitudinal_mps2 : float
        Peak |a_t|, m/s².
    worst_ratio : float
        Peak demand ratio ρ (eq. F1).
    worst_time_s : float
        Where it peaks, s.
    worst_speed_mps : float
        The reference speed there, m/s.
    lateral_share : float
        σ_y, the share of the static load on wheels with lateral friction.
    """

    feasible: bool
    peak_lateral_mps2: float
    peak_longitudinal_mps2: float
    worst_ratio: float
    worst_time_s: float
    worst_speed_mps: float
    lateral_share: float

    def warning(self, friction: float, gravity: float) -> str:
        """One line describing the worst point.

        Parameters
        ----------
        friction : float
            μ.
        gravity : float
            g, m/s².

        Returns
        -------
        str
            The line (empty when feasible).
        """
        if self.feasible:
            return ""
        return (
            f"reference infeasible for the contact: at t = {self.worst_time_s:.2f} s "
            f"({self.worst_speed_mps:.2f} m/s) it needs {100 * self.worst_ratio:.0f} % of the "
            f"traction μg = {friction * gravity:.3g} m/s² (peak lateral "
            f"{self.peak_lateral_mps2:.3g} m/s² on {100 * self.lateral_share:.0f} % of the load, "
            f"longitudinal {self.peak_longitudinal_mps2:.3g} m/s²)"
        )


def check_reference(
    time_s: np.ndarray,
    position: np.ndarray,
    contact: ContactDescription,
    friction: float,
    gravity: float,
) -> Feasibility:
    """Check a reference path against the contact model (module docstring).

    Parameters
    ----------
    time_s : numpy.ndarray
        Sample times, s.
    position : numpy.ndarray
        (T, 2) desired positions of the frame origin, m.
    contact : ContactDescription
        Wheels and load geometry.
    friction : float
        μ.
    gravity : float
        g, m/s².

    Returns
    -------
    Feasibility
        Verdict, peaks and worst point.
    """
    across, along = reference_accelerations(time_s, position)
    positions = np.array([w.position for w in contact.wheels], dtype=float)
    loads = plane_loads(positions, contact.mass * gravity, contact.centre[:2])
    share = float(loads[np.array(contact.has_lateral)].sum() / loads.sum())
    lateral = across / share if share > 0 else np.where(across > 0, math.inf, 0.0)
    ratio = np.hypot(lateral, along) / (friction * gravity)
    worst = int(np.argmax(ratio))
    speed = np.linalg.norm(np.gradient(position, time_s, axis=0), axis=1)
    return Feasibility(
        feasible=bool(np.all(ratio <= 1.0)),
        peak_lateral_mps2=float(np.max(across)),
        peak_longitudinal_mps2=float(np.max(np.abs(along))),
        worst_ratio=float(ratio[worst]),
        worst_time_s=float(time_s[worst]),
        worst_speed_mps=float(speed[worst]),
        lateral_share=share,
    )
