"""A payload-and-friction uncertainty for any planar vehicle, derived from first principles.

The vehicle carries a payload of mass m_l that moves on a prescribed path in the body frame,
x_l = x₀ − A_x cos(ω_x t), y_l = A_y sin(ω_y t), with yaw inertia I_zl = I₀ − A_I cos(ω_I t)
(the time laws of the paper's Table I, with a mean offset x₀), and meets a Coulomb
resistance ϖ and a viscous drag d·v, both along the heading and opposing the forward speed v
of the body reference point. The core derives ΔM̂, ΔĈ (with the ∂/∂t and relative-velocity
terms) and Δĝ from the payload's kinetic energy (eqs 34–40); the forces are disturbances
along the generalized direction of a force on the reference point along the heading.

The only vehicle data needed are the symbols of the body pose (x, y, θ) among the
coordinates; every parameter is a runtime value (the vector ``theta`` of the kernels).
"""

from __future__ import annotations

from collections.abc import Mapping

import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics import ConstrainedSystem
from pfaffian.mechanics.uncertainty import Uncertainty
from pfaffian.models.multibody import payload_path
from pfaffian.models.payload_data import (  # noqa: F401  (the numbers, re-exported)
    MAGNITUDES,
    PAYLOAD_RANGES,
    VARIANTS,
    check_payload_values,
    payload_defaults,
)
from pfaffian.models.planar import heading_vector, rotation

t = sp.Symbol("t", real=True)

P = {name: sp.Symbol(name, real=True) for name in PAYLOAD_RANGES}


def payload_uncertainty(
    system: ConstrainedSystem,
    pose: tuple[sp.Symbol, sp.Symbol, sp.Symbol],
    values: Mapping[str, float],
) -> Uncertainty:
    """The payload-and-friction uncertainty of a planar vehicle (module docstring).

    Parameters
    ----------
    system : ConstrainedSystem
        The vehicle; ``pose`` must be among its coordinates.
    pose : tuple of sympy.Symbol
        (x, y, θ): the body reference point's position (m) and the heading (rad).
    values : Mapping[str, float]
        Default values of every parameter of :data:`PAYLOAD_RANGES`.

    Returns
    -------
    Uncertainty
        Lagrangian uncertainty (the energy identity of the core holds).

    Raises
    ------
    ValidationError
        If a pose symbol is not a coordinate, or for invalid values.
    """
    velocity = dict(zip(system.coordinates, system.velocities, strict=True))
    for name, symbol in zip(("x", "y", "theta"), pose, strict=True):
        if symbol not in velocity:
            raise ValidationError(f"pose.{name}", f"{symbol} is not a coordinate of the system")
    x, y, theta = pose
    heading = heading_vector(theta)
    rot = rotation(theta)
    r_l = sp.Matrix(
        payload_path(
            t, P["x_l_mean"], P["x_l_amplitude"], P["x_l_frequency"], P["y_l_amplitude"],
            P["y_l_frequency"], lib=sp,
        )
    )  # fmt: skip
    base = sp.Matrix([velocity[x], velocity[y]])
    spin = sp.Matrix([[0, -1], [1, 0]]) * rot * r_l * velocity[theta]
    v_l = base + spin + rot * r_l.diff(t)
    I_zl = P["I_zl_mean"] - P["I_zl_amplitude"] * sp.cos(P["I_zl_frequency"] * t)
    T = P["m_l"] * (v_l.T * v_l)[0, 0] / 2 + I_zl * velocity[theta] ** 2 / 2
    forward = (heading.T * base)[0, 0]
    direction = sp.Matrix([sp.expand(forward).coeff(v) for v in system.velocities])
    resistance = -P["friction"] * sp.sign(forward) - P["drag"] * forward
    return Uncertainty(
        system,
        time=t,
        parameters={P[k]: v for k, v in check_payload_values(values).items()},
        kinetic_energy=T,
        disturbances=[(direction, resistance)],
        name="derived",
        payload_position=r_l,
    )
