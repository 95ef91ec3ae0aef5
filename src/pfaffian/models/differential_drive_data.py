"""The differential-drive robot's numbers: defaults, payload defaults, top view (no sympy).

What a scenario's ``[vehicle]`` and ``[uncertainty]`` sections are checked against and what
the drawings read; :mod:`pfaffian.models.differential_drive` (the symbolic description,
imported only when a run derives the vehicle) re-exports these names.
"""

from __future__ import annotations

from collections.abc import Mapping

from pfaffian.models.outline import Outline, Wheel, pointed_body
from pfaffian.models.payload_data import payload_defaults

#: The names of the body pose (x, y, θ): axle midpoint, m, and heading, rad.
POSE_NAMES = ("x", "y", "theta")

#: Default parameter values: wheel radius R, half track c and offset d of the center of mass
#: ahead of the axle (m), mass m (kg), yaw inertia I_z about the center of mass and wheel
#: spin inertia I_w (kg·m²), look-ahead distance l of the output point (m).
DEFAULT_PARAMETERS: dict[str, float] = {
    "R": 0.1,
    "c": 0.25,
    "d": 0.05,
    "m": 10.0,
    "I_z": 0.5,
    "I_w": 0.02,
    "l": 0.3,
}


#: Runtime parameters of the payload-and-friction uncertainty
#: (:mod:`pfaffian.models.planar_uncertainty`) for a robot of this size.
PAYLOAD_DEFAULTS: dict[str, float] = payload_defaults(
    m_l=2.0, amplitudes=(0.05, 0.03), inertia=(0.02, 0.005), friction=2.0, drag=1.0
)  # kg, m, kg·m², N, N·s/m


def outline(values: Mapping[str, float]) -> Outline:
    """Top view of the robot (axle midpoint at the origin), for drawings.

    Parameters
    ----------
    values : Mapping[str, float]
        Parameter values (``R``, ``c`` are used), m.

    Returns
    -------
    Outline
        A body about the axle and the two driven wheels.
    """
    R_, c_ = float(values["R"]), float(values["c"])
    width = 0.4 * R_
    wheels = (Wheel(0.0, c_, R_, width), Wheel(0.0, -c_, R_, width))
    return Outline(pointed_body(c_, -c_, c_ - width), wheels, 0.5 * c_)
