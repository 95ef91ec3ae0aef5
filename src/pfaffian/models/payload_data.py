"""The numbers of the payload-and-friction uncertainty (:mod:`planar_uncertainty`).

Its runtime parameters with their ranges, the magnitudes a sweep scales, the defaults for a
vehicle of some size and their check — what a scenario's ``[uncertainty]`` section is
validated against, without sympy (the derivation imports :mod:`planar_uncertainty`, which
re-exports these names).
"""

from __future__ import annotations

from collections.abc import Mapping

from pfaffian.errors import ValidationError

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
