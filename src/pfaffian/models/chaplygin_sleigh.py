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
from pfaffian.models.chaplygin_sleigh_data import (  # noqa: F401  (the numbers, re-exported)
    DEFAULT_PARAMETERS,
    PAYLOAD_DEFAULTS,
    outline,
)

x, y, theta = sp.symbols("x y theta", real=True)
m, I_c, a, l = sp.symbols("m I_c a l", positive=True)
#: The body pose (x, y, θ): contact point, m, and heading, rad.
POSE = (x, y, theta)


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
