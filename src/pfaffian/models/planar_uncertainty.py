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
from pfaffian.models.planar import heading_vector, rotation

t = sp.Symbol("t", real=True)

#: The runtime parameters: (physical range low, high, unit).
PAYLOAD_RANGES: dict[str, tuple[float, float, str]] = {
    "m_l": (0.0, 1e5, "kg"),
    "x_l_mean": (-100.0, 100.0, "m"),
    "x_l_amplitude": (0.0, 10.0, "m"),
    "x_l_frequency": (0.0, 1e3, "rad/s"),
    "y_l_amplitude": (0.0, 10.0, "m"),
    "y_l_frequency": (0.0, 1e3, "rad/s"),
    "I_zl_mean": (0.0, 1e6, "kg·m²"),
    "I_zl_amplitude": (0.0, 1e6, "kg·m²"),
    "I_zl_frequency": (0.0, 1e3, "rad/s"),
    "friction": (0.0, 1e6, "N"),
    "drag": (0.0, 1e6, "N·s/m"),
}

VARIANTS = ("derived",)
#: The runtime parameters that are magnitudes (a sweep's uncertainty scale multiplies them).
MAGNITUDES = (
    "m_l", "x_l_amplitude", "y_l_amplitude", "I_zl_mean", "I_zl_amplitude", "friction", "drag",
)  # fmt: skip

P = {name: sp.Symbol(name, real=True) for name in PAYLOAD_RANGES}


def payload_defaults(
    m_l: float,
    amplitudes: tuple[float, float],
    inertia: tuple[float, float],
    friction: float,
    drag: float,
    x_l_mean: float = 0.0,
    frequencies: tuple[float, float, float] = (1 / 3, 1 / 3, 0.5),
) -> dict[str, float]:
    """Default runtime parameters for a vehicle of some size (Table I's frequencies).

    Parameters
    ----------
    m_l : float
        Payload mass, kg.
    amplitudes : tuple of float
        (A_x, A_y) of its path in the body frame, m.
    inertia : tuple of float
        (I₀, A_I) of its yaw inertia, kg·m².
    friction : float
        Coulomb resistance, N.
    drag : float
        Viscous drag, N·s/m.
    x_l_mean : float, optional
        Mean position x₀ of the payload ahead of the reference point, m.
    frequencies : tuple of float, optional
        (ω_x, ω_y, ω_I), rad/s (default: Table I's 1/3, 1/3, 1/2).

    Returns
    -------
    dict
        Every key of :data:`PAYLOAD_RANGES`.
    """
    return {
        "m_l": m_l,
        "x_l_mean": x_l_mean,
        "x_l_amplitude": amplitudes[0],
        "x_l_frequency": frequencies[0],
        "y_l_amplitude": amplitudes[1],
        "y_l_frequency": frequencies[1],
        "I_zl_mean": inertia[0],
        "I_zl_amplitude": inertia[1],
        "I_zl_frequency": frequencies[2],
        "friction": friction,
        "drag": drag,
    }


def check_payload_values(values: Mapping[str, float]) -> dict[str, float]:
    """Validate a complete set of payload parameters.

    Parameters
    ----------
    values : Mapping[str, float]
        Every key of :data:`PAYLOAD_RANGES`.

    Returns
    -------
    dict
        The values as floats.

    Raises
    ------
    ValidationError
        For a missing or unknown key, a value out of its range, or I_zl(t) < 0.
    """
    unknown = sorted(set(values) - set(PAYLOAD_RANGES))
    if unknown:
        raise ValidationError(
            f"uncertainty.{unknown[0]}", "is not a payload parameter", ", ".join(PAYLOAD_RANGES)
        )
    checked = {}
    for name, (low, high, unit) in PAYLOAD_RANGES.items():
        if name not in values:
            raise ValidationError(f"uncertainty.{name}", "is missing")
        value = float(values[name])
        if not low <= value <= high:
            raise ValidationError(
                f"uncertainty.{name}", f"is {value}", f"{low:g} … {high:g} {unit}"
            )
        checked[name] = value
    if checked["I_zl_amplitude"] > checked["I_zl_mean"]:
        raise ValidationError(
            "uncertainty.I_zl_amplitude",
            f"{checked['I_zl_amplitude']} exceeds I_zl_mean = {checked['I_zl_mean']}",
            "≤ I_zl_mean",
        )
    return checked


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
