"""The Whipple bicycle of Meijaard, Papadopoulos, Ruina & Schwab (2007), nonlinear.

Four rigid bodies — rear wheel R, rear frame B (with the rider), front frame H (fork and
handlebar) and front wheel F — with knife-edge wheels rolling without slip on flat ground
(Meijaard et al. 2007, Proc. R. Soc. A 463:1955–1982, Sec. 2 and Table 1).

Generalized coordinates q̂ (eight, SI units):

* ``x``, ``y`` — rear contact point on the ground (m);
* ``psi`` — yaw of the rear frame (rad, about the upward vertical);
* ``phi`` — roll (lean) of the rear frame (rad, about the yaw frame's forward axis);
* ``theta`` — pitch of the rear frame (rad, about the roll frame's lateral axis, positive nose
  down for the left-pointing axis used here); zero in the benchmark's upright configuration;
* ``delta`` — steer of the front frame relative to the rear frame (rad, about the steer axis,
  which is tilted back by λ from the vertical);
* ``theta_R``, ``theta_F`` — rotation angles of the rear and front wheels (rad, positive when
  rolling forward).

Axes here are x forward, y to the left, z up; Meijaard's are x forward, y to the right, z
down, so heights are −z_B, −z_H and the products of inertia change sign (a rotation by π
about x): I_xz here = −I_Bxz of Table 1.

Constraint rows Â(q̂) (eq. 1, five of them): the material point of each wheel at its ground
contact has zero velocity — two horizontal components for the rear wheel (its vertical
component vanishes identically) and three for the front wheel. The vertical front row is the
time derivative of the holonomic constraint φ(φ, θ, δ) = 0 (the front contact point stays
on the ground, :func:`front_contact_height`), so p = 1 and m = 4; pitch has no closed form
in roll and steer.

Inputs τ = [T_φ, T_δ, T_R]: a lean torque on the rear frame from the ground (N·m), the steer
torque between rear and front frame (N·m) and a rear-hub torque between rear frame and rear
wheel (N·m). Gravity acts downwards (g, m/s²).
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp
from sympy.physics.mechanics import (
    Point,
    ReferenceFrame,
    RigidBody,
    dynamicsymbols,
    inertia,
)

from pfaffian.errors import ValidationError
from pfaffian.mechanics import ConstrainedSystem
from pfaffian.models.rigid_bodies import partial_velocity_mass_matrix, plain

#: Table 1 of Meijaard et al. (2007), in their axes (z down): lengths m, masses kg,
#: inertias kg·m², angle rad, gravity m/s².
BENCHMARK_PARAMETERS: dict[str, float] = {
    "w": 1.02,
    "c": 0.08,
    "lam": float(sp.pi / 10),
    "g": 9.81,
    "r_R": 0.3,
    "m_R": 2.0,
    "I_Rxx": 0.0603,
    "I_Ryy": 0.12,
    "x_B": 0.3,
    "z_B": -0.9,
    "m_B": 85.0,
    "I_Bxx": 9.2,
    "I_Byy": 11.0,
    "I_Bzz": 2.8,
    "I_Bxz": 2.4,
    "x_H": 0.9,
    "z_H": -0.7,
    "m_H": 4.0,
    "I_Hxx": 0.05892,
    "I_Hyy": 0.06,
    "I_Hzz": 0.00708,
    "I_Hxz": -0.00756,
    "r_F": 0.35,
    "m_F": 3.0,
    "I_Fxx": 0.1405,
    "I_Fyy": 0.28,
}

#: The parameter symbols, by name (all positive except z_B, z_H and the products of inertia).
SYMBOLS: dict[str, sp.Symbol] = {
    name: sp.Symbol(name, real=True) if name in ("z_B", "z_H", "I_Bxz", "I_Hxz")
    else sp.Symbol(name, positive=True)
    for name in BENCHMARK_PARAMETERS
}  # fmt: skip

#: Coordinate names, in the order of q̂.
COORDINATE_NAMES = ("x", "y", "psi", "phi", "theta", "delta", "theta_R", "theta_F")


def _values(parameters: Mapping[str, float] | None) -> dict[sp.Symbol, float]:
    values = dict(BENCHMARK_PARAMETERS)
    for key, value in dict(parameters or {}).items():
        if key not in values:
            raise ValidationError(
                f"whipple.{key}", "is not a parameter of the Whipple bicycle", ", ".join(values)
            )
        values[key] = value
    return {SYMBOLS[k]: v for k, v in values.items()}


class _Kinematics:
    """Frames, points and bodies of the bicycle in dynamicsymbols q(t)."""

    def __init__(self) -> None:
        s = SYMBOLS
        self.q = dynamicsymbols(" ".join(COORDINATE_NAMES))
        x, y, psi, phi, theta, delta, theta_R, theta_F = self.q
        N = ReferenceFrame("N")
        yaw = N.orientnew("Yaw", "Axis", (psi, N.z))
        roll = yaw.orientnew("Roll", "Axis", (phi, yaw.x))
        rear = roll.orientnew("RearFrame", "Axis", (theta, roll.y))
        # the steer axis, tilted back by λ from the rear frame's z axis
        axis = -sp.sin(s["lam"]) * rear.x + sp.cos(s["lam"]) * rear.z
        front = rear.orientnew("FrontFrame", "Axis", (delta, axis))
        rear_wheel = rear.orientnew("RearWheel", "Axis", (theta_R, rear.y))
        front_wheel = front.orientnew("FrontWheel", "Axis", (theta_F, front.y))

        origin = Point("O")
        origin.set_vel(N, 0)
        rear_contact = origin.locatenew("RearContact", x * N.x + y * N.y)
        rear_centre = rear_contact.locatenew("RearCentre", s["r_R"] * roll.z)
        # upright, relative to the rear contact: frame mass centre (x_B, −z_B), the steer
        # axis meets the ground at w + c, the handlebar mass centre (x_H, −z_H)
        frame_centre = rear_centre.locatenew(
            "FrameCentre", s["x_B"] * rear.x + (-s["z_B"] - s["r_R"]) * rear.z
        )
        steer_point = rear_centre.locatenew(
            "SteerPoint", (s["w"] + s["c"]) * rear.x - s["r_R"] * rear.z
        )
        fork_centre = steer_point.locatenew(
            "ForkCentre", (s["x_H"] - s["w"] - s["c"]) * front.x - s["z_H"] * front.z
        )
        front_centre = steer_point.locatenew("FrontCentre", -s["c"] * front.x + s["r_F"] * front.z)
        down = (N.z - (N.z.dot(front.y)) * front.y).normalize()
        front_contact = front_centre.locatenew("FrontContact", -s["r_F"] * down)

        for point in (rear_contact, rear_centre, frame_centre, steer_point, fork_centre,
                      front_centre, front_contact):  # fmt: skip
            point.set_vel(N, point.pos_from(origin).dt(N))
        # material points of the wheels at their contacts
        rear_touch = rear_centre.locatenew("RearTouch", -s["r_R"] * roll.z)
        rear_touch.v2pt_theory(rear_centre, N, rear_wheel)
        front_touch = front_centre.locatenew("FrontTouch", -s["r_F"] * down)
        front_touch.v2pt_theory(front_centre, N, front_wheel)

        self.frame, self.yaw = N, yaw
        self.rear, self.front, self.rear_wheel = rear, front, rear_wheel
        self.origin, self.front_contact = origin, front_contact
        self.rear_touch, self.front_touch = rear_touch, front_touch
        self.bodies = [
            RigidBody(
                "R", rear_centre, rear_wheel, s["m_R"],
                (inertia(rear, s["I_Rxx"], s["I_Ryy"], s["I_Rxx"]), rear_centre),
            ),
            RigidBody(
                "B", frame_centre, rear, s["m_B"],
                (inertia(rear, s["I_Bxx"], s["I_Byy"], s["I_Bzz"], 0, 0, -s["I_Bxz"]),
                 frame_centre),
            ),
            RigidBody(
                "H", fork_centre, front, s["m_H"],
                (inertia(front, s["I_Hxx"], s["I_Hyy"], s["I_Hzz"], 0, 0, -s["I_Hxz"]),
                 fork_centre),
            ),
            RigidBody(
                "F", front_centre, front_wheel, s["m_F"],
                (inertia(front, s["I_Fxx"], s["I_Fyy"], s["I_Fxx"]), front_centre),
            ),
        ]  # fmt: skip

    def plain(self, expression: sp.Expr) -> sp.Expr:
        """Replace q(t), q'(t) by the real symbols ``<name>``, ``<name>_dot``."""
        return plain(expression, self.q, COORDINATE_NAMES)


#: Plain real coordinate symbols, in the order of q̂.
COORDINATES: tuple[sp.Symbol, ...] = tuple(sp.Symbol(n, real=True) for n in COORDINATE_NAMES)


def front_contact_height(kinematics: _Kinematics | None = None) -> sp.Expr:
    """φ(φ, θ, δ): height of the front wheel's ground contact point above the ground, m.

    The holonomic constraint of the bicycle is φ = 0 (zero in the upright configuration
    θ = 0 by the construction of Table 1's geometry).

    Parameters
    ----------
    kinematics : optional
        Reuse an existing construction.

    Returns
    -------
    sympy.Expr
        The height in the plain coordinate symbols and the parameter symbols.
    """
    k = kinematics or _Kinematics()
    return k.plain(k.front_contact.pos_from(k.origin).dot(k.frame.z))


def whipple_system(parameters: Mapping[str, float] | None = None) -> ConstrainedSystem:
    """The unrestricted Whipple bicycle: 8 coordinates, 5 Pfaffian rows, 3 inputs.

    Parameters
    ----------
    parameters : Mapping[str, float], optional
        Overrides of :data:`BENCHMARK_PARAMETERS` (Table 1 names, Meijaard's axes).

    Returns
    -------
    ConstrainedSystem
        The description of eq. (2).

    Raises
    ------
    ValidationError
        For an unknown parameter name (field ``whipple.<name>``) and every check of
        :class:`ConstrainedSystem`.
    """
    values = _values(parameters)
    k = _Kinematics()
    N, yaw = k.frame, k.yaw
    s = SYMBOLS
    M = partial_velocity_mass_matrix(N, k.bodies, k.q)
    M = M.applyfunc(k.plain)
    heights = [body.masscenter.pos_from(k.origin).dot(N.z) for body in k.bodies]
    V = k.plain(s["g"] * sum(body.mass * h for body, h in zip(k.bodies, heights, strict=True)))
    velocities = [sp.Symbol(f"{n}_dot", real=True) for n in COORDINATE_NAMES]
    slips = [
        k.rear_touch.vel(N).dot(yaw.x),
        k.rear_touch.vel(N).dot(yaw.y),
        k.front_touch.vel(N).dot(yaw.x),
        k.front_touch.vel(N).dot(yaw.y),
        k.front_touch.vel(N).dot(N.z),
    ]
    rows = sp.Matrix([k.plain(c) for c in slips]).jacobian(velocities)
    inputs = sp.zeros(len(COORDINATES), 3)
    inputs[3, 0] = 1  # lean torque T_φ on the rear frame (its angular velocity has φ̇ Yaw.x)
    inputs[5, 1] = 1  # steer torque T_δ
    inputs[6, 2] = 1  # rear-hub torque T_R
    return ConstrainedSystem(
        COORDINATES,
        mass_matrix=M,
        potential=V,
        constraints=rows,
        inputs=inputs,
        parameters=values,
        velocities=velocities,
        name="whipple",
        input_names=("T_phi", "T_delta", "T_R"),
        coordinate_ranges={COORDINATES[4]: (-0.2, 0.2)},
    )
