"""Kinematics of a rigid body with wheels moving in the plane, shared by the wheeled models.

A :class:`PlanarBody` knows the pose symbols (x, y, θ) of its body-frame origin and the
velocity symbols of every coordinate q̂. From them it gives the velocity of a body-frame
point, the slip velocities of a wheel's contact point (whose zeros are the rolling and
no-lateral-slip constraints), a Pfaffian row from an expression linear in q̂̇, and the kinetic
energy of the body with its wheels.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

#: A wheel: (body x, body y, spin coordinate, steering angle or ``None``), lengths in m.
Wheel = tuple[sp.Expr, sp.Expr, sp.Symbol, sp.Symbol | None]


def rotation(angle: sp.Expr) -> sp.Matrix:
    """Rotation matrix R(angle) of the plane.

    Parameters
    ----------
    angle : sympy.Expr
        Angle, rad.

    Returns
    -------
    sympy.Matrix
        2×2 matrix [[cos, −sin], [sin, cos]].
    """
    return sp.Matrix([[sp.cos(angle), -sp.sin(angle)], [sp.sin(angle), sp.cos(angle)]])


def heading_vector(angle: sp.Expr) -> sp.Matrix:
    """Unit vector (cos angle, sin angle).

    Parameters
    ----------
    angle : sympy.Expr
        Angle, rad.

    Returns
    -------
    sympy.Matrix
        2-vector.
    """
    return sp.Matrix([sp.cos(angle), sp.sin(angle)])


@dataclass(frozen=True)
class PlanarBody:
    """A rigid body in the plane: its pose coordinates and the velocity symbols of q̂.

    Parameters
    ----------
    x, y : sympy.Symbol
        Position of the body-frame origin, m.
    theta : sympy.Symbol
        Heading of the body frame (x forward, y to the left), rad.
    coordinates : tuple of sympy.Symbol
        All generalized coordinates q̂ (x, y and θ among them).
    velocities : tuple of sympy.Symbol
        Their velocity symbols q̂̇, in the same order.
    """

    x: sp.Symbol
    y: sp.Symbol
    theta: sp.Symbol
    coordinates: tuple[sp.Symbol, ...]
    velocities: tuple[sp.Symbol, ...]

    def velocity(self, coordinate: sp.Symbol) -> sp.Symbol:
        """Velocity symbol of one coordinate.

        Parameters
        ----------
        coordinate : sympy.Symbol
            A coordinate of q̂.

        Returns
        -------
        sympy.Symbol
            Its velocity symbol.
        """
        return self.velocities[self.coordinates.index(coordinate)]

    def point_velocity(self, a: sp.Expr, b: sp.Expr) -> sp.Matrix:
        """Inertial velocity of the body-frame point (a, b) (m/s), linear in q̂̇.

        Parameters
        ----------
        a, b : sympy.Expr
            Body-frame coordinates of the point (forward, to the left), m.

        Returns
        -------
        sympy.Matrix
            2-vector v + θ̇ ẑ × R(θ)(a, b), with v the velocity of the body-frame origin.
        """
        r = rotation(self.theta) * sp.Matrix([a, b])
        origin = sp.Matrix([self.velocity(self.x), self.velocity(self.y)])
        return origin + self.velocity(self.theta) * sp.Matrix([-r[1], r[0]])

    def wheel_slip(self, wheel: Wheel, radius: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
        """Longitudinal and lateral slip velocity of a wheel's contact point (m/s).

        Parameters
        ----------
        wheel : tuple
            (body x, body y, spin coordinate, steering angle or ``None``).
        radius : sympy.Expr
            Wheel radius, m.

        Returns
        -------
        tuple of sympy.Expr
            (velocity of the contact point along the wheel's heading minus radius · ψ̇,
            velocity across it), both linear in q̂̇; rolling without slip makes both zero.
        """
        a, b, spin, steer = wheel
        angle = self.theta + (steer if steer is not None else 0)
        velocity = self.point_velocity(a, b)
        forward = (velocity.T * heading_vector(angle))[0, 0] - radius * self.velocity(spin)
        lateral = (velocity.T * heading_vector(angle + sp.pi / 2))[0, 0]
        return forward, lateral

    def row(self, expression: sp.Expr) -> list[sp.Expr]:
        """Coefficients of q̂̇ in an expression linear in the velocities (one Pfaffian row).

        Parameters
        ----------
        expression : sympy.Expr
            Linear in q̂̇, e.g. one of :meth:`wheel_slip`.

        Returns
        -------
        list of sympy.Expr
            One coefficient per coordinate.
        """
        return [sp.expand(expression).coeff(v) for v in self.velocities]

    def kinetic_energy(
        self,
        mass: sp.Expr,
        inertia: sp.Expr,
        center: tuple[sp.Expr, sp.Expr],
        wheels: Sequence[Wheel],
        wheel_inertias: tuple[sp.Expr, sp.Expr, sp.Expr],
    ) -> sp.Expr:
        """Kinetic energy of the body and its wheels (J).

        Body: ½ mass |v_cm|² + ½ inertia θ̇². Each wheel, with (m_w, J_wy, J_wz) =
        ``wheel_inertias``: ½m_w|v|² + ½J_wy ψ̇² + ½J_wz (θ̇ + δ̇)², δ the wheel's steering
        angle (zero for a wheel without one).

        Parameters
        ----------
        mass : sympy.Expr
            Mass of the body without the wheels, kg.
        inertia : sympy.Expr
            Yaw inertia of the body about its center of mass, kg·m².
        center : tuple of sympy.Expr
            Body-frame position of the body's center of mass, m.
        wheels : sequence of tuple
            The wheels, each (body x, body y, spin coordinate, steering angle or ``None``).
        wheel_inertias : tuple of sympy.Expr
            Mass of a wheel (kg), its spin inertia about the axle and its inertia about the
            vertical axis (kg·m²).

        Returns
        -------
        sympy.Expr
            T(q̂, q̂̇).
        """
        m_w, J_wy, J_wz = wheel_inertias
        yaw_rate = self.velocity(self.theta)
        T = mass * _square(self.point_velocity(*center)) / 2 + inertia * yaw_rate**2 / 2
        for a, b, spin, steer in wheels:
            yaw = yaw_rate + (self.velocity(steer) if steer is not None else 0)
            T += m_w * _square(self.point_velocity(a, b)) / 2
            T += J_wy * self.velocity(spin) ** 2 / 2 + J_wz * yaw**2 / 2
        return T


def _square(vector: sp.Matrix) -> sp.Expr:
    return (vector.T * vector)[0, 0]
