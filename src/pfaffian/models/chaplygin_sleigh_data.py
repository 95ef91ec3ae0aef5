"""The Chaplygin sleigh's numbers: default parameters, payload defaults, top view (no sympy).

What a scenario's ``[vehicle]`` and ``[uncertainty]`` sections are checked against and what
the drawings read; :mod:`pfaffian.models.chaplygin_sleigh` (the symbolic description,
imported only when a run derives the vehicle) re-exports these names.
"""

from __future__ import annotations

from collections.abc import Mapping

from pfaffian.models.outline import Outline, Wheel, pointed_body
from pfaffian.models.payload_data import payload_defaults

#: The names of the body pose (x, y, θ): contact point, m, and heading, rad.
POSE_NAMES = ("x", "y", "theta")

#: Default parameters: mass m (kg), inertia I_c about the center of mass (kg·m²), offset a
#: of the center of mass ahead of the contact point (m), look-ahead distance l of the output
#: point (m).
DEFAULT_PARAMETERS: dict[str, float] = {"m": 2.0, "I_c": 0.3, "a": 0.4, "l": 0.5}


#: Runtime parameters of the payload-and-drag uncertainty
#: (:mod:`pfaffian.models.planar_uncertainty`) for a vehicle of this size: no Coulomb
#: resistance, since a glider or hovercraft has no rolling contact.
PAYLOAD_DEFAULTS: dict[str, float] = payload_defaults(
    m_l=0.5, amplitudes=(0.05, 0.03), inertia=(0.01, 0.003), friction=0.0, drag=0.5
)  # kg, m, kg·m², N, N·s/m


def outline(values: Mapping[str, float]) -> Outline:
    """Top view of the sleigh (knife-edge contact at the origin), for drawings.

    Parameters
    ----------
    values : Mapping[str, float]
        Parameter values (``a`` is used), m.

    Returns
    -------
    Outline
        A hull around the contact point and the center of mass, and the knife edge.
    """
    a_ = float(values["a"])
    blade = (Wheel(0.0, 0.0, 0.3 * a_, 0.06 * a_),)
    return Outline(pointed_body(1.6 * a_, -0.6 * a_, 0.45 * a_), blade, 0.3 * a_)
