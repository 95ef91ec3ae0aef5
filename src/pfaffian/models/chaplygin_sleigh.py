"""Chaplygin sleigh: a rigid body on a knife edge, the classic purely nonholonomic system.

q̂ = [x, y, θ]: position of the knife-edge contact point (m) and heading (rad). The center
of mass lies a distance ``a`` ahead of the contact point along the heading. One Pfaffian row:
the contact point cannot move sideways. No constraint is holonomic (the closure has full
dimension 3). Inputs: a forward force at the contact point (N) and a yaw torque (N·m).
The quasi-velocities are the forward speed v (m/s) and the yaw rate ω (rad/s), given through
an explicit null-space basis. The output is the point a distance l ahead of the contact point
along the heading; its decoupling matrix has det F = l.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from pfaffian.mechanics import ConstrainedSystem, ReducedSystem, reduce_system
from pfaffian.models.outline import Outline, Wheel, pointed_body
from pfaffian.models.planar_uncertainty import payload_defaults

x, y, theta = sp.symbols("x y theta", real=True)
m, I_c, a, l = sp.symbols("m I_c a l", positive=True)
#: The body pose (x, y, θ): contact point, m, and heading, rad.
POSE = (x, y, theta)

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


def chaplygin_sleigh_system(parameters: Mapping[str, float] | None = None) -> ConstrainedSystem:
    """The unrestricted Chaplygin sleigh.

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        Values for ``m`` (kg), ``I_c`` (kg·m²), ``a`` and ``l`` (m).

    Returns
    -------
    ConstrainedSystem
        Coordinates [x, y, θ], one constraint row, two inputs.
    """
    values = {**DEFAULT_PARAMETERS, **dict(parameters or {})}
    symbols = {"m": m, "I_c": I_c, "a": a, "l": l}
    xd, yd, thd = sp.symbols("x_dot y_dot theta_dot", real=True)
    v_cm = sp.Matrix([xd - a * thd * sp.sin(theta), yd + a * thd * sp.cos(theta)])
    T = (m * (v_cm.T * v_cm)[0, 0] + I_c * thd**2) / 2
    return ConstrainedSystem(
        (x, y, theta),
        velocities=(xd, yd, thd),
        kinetic_energy=T,
        constraints=sp.Matrix([[-sp.sin(theta), sp.cos(theta), 0]]),
        inputs=sp.Matrix([[sp.cos(theta), 0], [sp.sin(theta), 0], [0, 1]]),
        parameters={symbols[k]: v for k, v in values.items()},
        name="Chaplygin sleigh",
        input_names=("F_thrust", "M_yaw"),
        coordinate_ranges={theta: (-3.1, 3.1)},
    )


def look_ahead_output() -> sp.Matrix:
    """Output y: the point a distance l ahead of the contact point along the heading, m.

    Returns
    -------
    sympy.Matrix
        2-vector [x + l cos θ, y + l sin θ].
    """
    return sp.Matrix([x + l * sp.cos(theta), y + l * sp.sin(theta)])


def chaplygin_sleigh(
    parameters: Mapping[str, float] | None = None, *, look_ahead: bool = True
) -> ReducedSystem:
    """The reduced Chaplygin sleigh with η = [v, ω].

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        See :func:`chaplygin_sleigh_system`.
    look_ahead : bool, optional
        Give the look-ahead output (:func:`look_ahead_output`); ``False`` reduces the
        system without an output.

    Returns
    -------
    ReducedSystem
        The reduction, q = [x, y, θ].
    """
    N = sp.Matrix([[sp.cos(theta), 0], [sp.sin(theta), 0], [0, 1]])
    return reduce_system(
        chaplygin_sleigh_system(parameters),
        null_basis=N,
        output=list(look_ahead_output()) if look_ahead else None,
    )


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
