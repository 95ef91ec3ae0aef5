"""Differential-drive robot with wheel spin angles: the smallest mixed-constraint example.

q̂ = [x, y, θ, φ_L, φ_R]: position of the axle midpoint (m), heading (rad) and the spin
angles of the left and right wheels (rad). Three Pfaffian rows: no lateral slip of the axle,
and rolling without slip of each wheel. One combination of the rolling rows is integrable,
θ − (R/2c)(φ_R − φ_L) = 0 (compare the rover's eq. 79), the other two rows are
nonholonomic. The third support is an ideal skid: a frictionless point contact, which adds
neither a coordinate nor a constraint (its friction, if any, belongs to the uncertainty).
Inputs are the two wheel torques. The output is the look-ahead point, a
distance l ahead of the axle midpoint along the heading (the analogue of the rover's eq. 87);
its decoupling matrix has det F = R² l / (2c), so the robot is input–output linearizable.
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from pfaffian.mechanics import ConstrainedSystem, ReducedSystem, reduce_system
from pfaffian.models.differential_drive_data import (  # noqa: F401  (the numbers, re-exported)
    DEFAULT_PARAMETERS,
    PAYLOAD_DEFAULTS,
    outline,
)

x, y, theta, phi_L, phi_R = sp.symbols("x y theta phi_L phi_R", real=True)
R, c, d, m, I_z, I_w, l = sp.symbols("R c d m I_z I_w l", positive=True)
#: The body pose (x, y, θ): axle midpoint, m, and heading, rad.
POSE = (x, y, theta)


def differential_drive_system(parameters: Mapping[str, float] | None = None) -> ConstrainedSystem:
    """The unrestricted description of a differential-drive robot.

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        Values for ``R``, ``c``, ``d``, ``l`` (m), ``m`` (kg), ``I_z``, ``I_w`` (kg·m²);
        missing entries take :data:`DEFAULT_PARAMETERS`.

    Returns
    -------
    ConstrainedSystem
        Coordinates [x, y, θ, φ_L, φ_R], three constraint rows, two wheel-torque inputs.
    """
    values = {**DEFAULT_PARAMETERS, **dict(parameters or {})}
    symbols = {"R": R, "c": c, "d": d, "m": m, "I_z": I_z, "I_w": I_w, "l": l}
    q = (x, y, theta, phi_L, phi_R)
    xd, yd, thd, pld, prd = sp.symbols("x_dot y_dot theta_dot phi_L_dot phi_R_dot", real=True)
    v_cm = sp.Matrix([xd - d * thd * sp.sin(theta), yd + d * thd * sp.cos(theta)])
    T = (m * (v_cm.T * v_cm)[0, 0] + I_z * thd**2 + I_w * (pld**2 + prd**2)) / 2
    A_hat = sp.Matrix(
        [
            [-sp.sin(theta), sp.cos(theta), 0, 0, 0],
            [sp.cos(theta), sp.sin(theta), -c, -R, 0],
            [sp.cos(theta), sp.sin(theta), c, 0, -R],
        ]
    )
    B_hat = sp.Matrix([[0, 0], [0, 0], [0, 0], [1, 0], [0, 1]])
    return ConstrainedSystem(
        q,
        velocities=(xd, yd, thd, pld, prd),
        kinetic_energy=T,
        constraints=A_hat,
        inputs=B_hat,
        parameters={symbols[k]: v for k, v in values.items()},
        name="differential drive",
        input_names=("tau_L", "tau_R"),
    )


def look_ahead_output() -> sp.Matrix:
    """Output y: the point a distance l ahead of the axle midpoint along the heading, m.

    Returns
    -------
    sympy.Matrix
        2-vector [x + l cos θ, y + l sin θ] over q̂.
    """
    return sp.Matrix([x + l * sp.cos(theta), y + l * sp.sin(theta)])


def differential_drive(
    parameters: Mapping[str, float] | None = None, *, look_ahead: bool = True
) -> ReducedSystem:
    """The reduced differential-drive robot, η = [φ̇_L, φ̇_R].

    The holonomic constraint is detected (not given) and θ is eliminated, so the restricted
    coordinates are q = [x, y, φ_L, φ_R].

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        See :func:`differential_drive_system`.
    look_ahead : bool, optional
        Give the look-ahead output (:func:`look_ahead_output`); ``False`` reduces the
        system without an output.

    Returns
    -------
    ReducedSystem
        The lazily evaluated reduction.
    """
    system = differential_drive_system(parameters)
    velocity = dict(zip(system.coordinates, system.velocities, strict=True))
    return reduce_system(
        system,
        eliminate=[theta],
        quasi_velocities=[velocity[phi_L], velocity[phi_R]],
        output=list(look_ahead_output()) if look_ahead else None,
    )
