"""The lunar rover's numbers: parameters (Table I), uncertainty values and ranges, top view.

What a scenario's ``[vehicle]`` and ``[uncertainty]`` sections are checked against and what
the drawings read, without sympy: the symbolic description (:mod:`pfaffian.models.rover`,
:mod:`pfaffian.models.rover_uncertainty`) is imported only when a run derives the rover,
so that a warm run (its compiled model in the cache) never imports it. Those modules
re-export these names.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

from pfaffian.errors import ValidationError
from pfaffian.models.outline import Outline, Wheel, pointed_body
from pfaffian.models.parameters import PhysicalParameters


@dataclass(frozen=True)
class RoverParameters(PhysicalParameters):
    """Kinematic and inertial parameters of the rover (Table I).

    Validated field by field on construction (:class:`PhysicalParameters`); build from a
    mapping with ``RoverParameters.from_mapping``.

    Parameters
    ----------
    L : float
        Longitudinal distance from the center axle to the front axle, m.
    L0 : float
        Longitudinal distance from the center axle to the rear axle, m.
    c : float
        Half the lateral distance between the wheels, m.
    R_w : float
        Wheel radius, m.
    l : float
        Look-ahead distance of the output point ahead of the port front wheel, m (eq. 87).
    x_cm : float
        Longitudinal position of the main body's center of mass in the body frame, m.
    y_cm : float
        Lateral position of the main body's center of mass in the body frame, m.
    m_r : float
        Mass of the main body, kg.
    m_w : float
        Mass of one wheel, kg.
    J_r : float
        Yaw inertia of the main body about its center of mass, kg·m².
    J_wy : float
        Spin inertia of a wheel about its axle, kg·m².
    J_wz : float
        Inertia of a wheel about the vertical axis, kg·m².
    """

    L: float = 1.0
    L0: float = 0.5
    c: float = 0.5
    R_w: float = 0.3
    l: float = 1.0
    x_cm: float = 0.25
    y_cm: float = 0.0
    m_r: float = 600.0
    m_w: float = 40.0
    J_r: float = 450.0
    J_wy: float = 1.3
    J_wz: float = 1.0

    UNITS: ClassVar[Mapping[str, str]] = {
        "m_r": "kg", "m_w": "kg", "J_r": "kg·m²", "J_wy": "kg·m²", "J_wz": "kg·m²",
    }  # fmt: skip
    SIGNED: ClassVar[frozenset[str]] = frozenset({"x_cm", "y_cm"})
    PREFIX: ClassVar[str] = "rover"
    SYMBOLS_MODULE: ClassVar[str] = "pfaffian.models.rover"


#: Table I of the paper.
PAPER_PARAMETERS = RoverParameters()


#: Runtime parameters with their Table I values (units in the names' docs below).
PAPER_UNCERTAINTY: dict[str, float] = {
    "m_l": 250.0,  # payload mass, kg
    "x_l_amplitude": 0.5,  # x_l = -A cos(w t), m
    "x_l_frequency": 1 / 3,  # rad/s
    "y_l_amplitude": 0.3,  # y_l = A sin(w t), m
    "y_l_frequency": 1 / 3,  # rad/s
    "I_zl_mean": 75.0,  # I_zl = I0 - A cos(w t), kg m^2
    "I_zl_amplitude": 20.0,
    "I_zl_frequency": 0.5,  # rad/s
    "m_u_mean": 0.1,  # m_u = m0 - A cos(w t), kg
    "m_u_amplitude": 0.025,
    "m_u_frequency": 5.0,  # rad/s
    "R_u": 0.3,  # radius of the unbalanced mass, m
    "friction": 140.0,  # varpi_r, N
    "g_u": 1.636,  # gravity, m/s^2
    # printed rates of Table I, used only by the "paper" variant (eq. 99):
    "x_l_rate_printed": 0.16,  # dx_l/dt = 0.16 sin(t/3) m/s (exact: 0.1667)
    "y_l_rate_printed": 0.1,  # dy_l/dt = 0.1 cos(t/3) m/s
    "I_zl_rate_printed": 10.0,  # dI_zl/dt = 10 sin(t/2) kg m^2/s
    "m_u_rate_printed": 0.125,  # dm_u/dt = 0.125 sin(5t) kg/s
}

VARIANTS = ("paper", "derived")

#: Physical ranges of the runtime parameters: (low, high, unit).
UNCERTAINTY_RANGES: dict[str, tuple[float, float, str]] = {
    "m_l": (0.0, 1e5, "kg"),
    "x_l_amplitude": (0.0, 10.0, "m"),
    "x_l_frequency": (0.0, 1e3, "rad/s"),
    "y_l_amplitude": (0.0, 10.0, "m"),
    "y_l_frequency": (0.0, 1e3, "rad/s"),
    "I_zl_mean": (0.0, 1e5, "kg·m²"),
    "I_zl_amplitude": (0.0, 1e5, "kg·m²"),
    "I_zl_frequency": (0.0, 1e3, "rad/s"),
    "m_u_mean": (0.0, 1e3, "kg"),
    "m_u_amplitude": (0.0, 1e3, "kg"),
    "m_u_frequency": (0.0, 1e3, "rad/s"),
    "R_u": (0.0, 10.0, "m"),
    "friction": (0.0, 1e6, "N"),
    "g_u": (0.0, 100.0, "m/s²"),
    "x_l_rate_printed": (-100.0, 100.0, "m/s"),
    "y_l_rate_printed": (-100.0, 100.0, "m/s"),
    "I_zl_rate_printed": (-1e5, 1e5, "kg·m²/s"),
    "m_u_rate_printed": (-1e3, 1e3, "kg/s"),
}


def check_uncertainty_values(values: Mapping[str, float] | None) -> dict[str, float]:
    """Complete and validate runtime parameters.

    Parameters
    ----------
    values : Mapping[str, float] or None
        Overrides of :data:`PAPER_UNCERTAINTY`.

    Returns
    -------
    dict
        Every parameter by name.

    Raises
    ------
    ValidationError
        For an unknown name, a negative magnitude, or an amplitude exceeding its mean
        (m_u(t) or I_zl(t) would become negative).
    """
    merged = dict(PAPER_UNCERTAINTY)
    for key, value in dict(values or {}).items():
        if key not in merged:
            raise ValidationError(
                f"uncertainty.{key}", "is not an uncertainty parameter", ", ".join(merged)
            )
        merged[key] = float(value)
    for key in ("m_l", "R_u", "friction", "g_u"):
        if merged[key] < 0:
            raise ValidationError(f"uncertainty.{key}", f"is {merged[key]}", "≥ 0")
    for mean, amplitude in (("m_u_mean", "m_u_amplitude"), ("I_zl_mean", "I_zl_amplitude")):
        if merged[mean] < abs(merged[amplitude]):
            raise ValidationError(
                f"uncertainty.{amplitude}",
                f"|{merged[amplitude]}| exceeds {mean} = {merged[mean]}",
                f"|{amplitude}| ≤ {mean}",
            )
    return merged


def outline(values: Mapping[str, float]) -> Outline:
    """Top view of the rover (module docstring's wheel positions), for drawings.

    Parameters
    ----------
    values : Mapping[str, float]
        Parameter values (``L``, ``L0``, ``c``, ``R_w`` are used), m.

    Returns
    -------
    Outline
        The body between the wheel rows, six wheels, the front pair steered by δ_p (port)
        and δ_s (starboard).
    """
    L_, L0_, c_, R = (float(values[k]) for k in ("L", "L0", "c", "R_w"))
    width = 0.5 * R
    rows = ((L_, "delta_p", "delta_s"), (0.0, None, None), (-L0_, None, None))
    wheels = tuple(
        Wheel(x, side * c_, R, width, port if side > 0 else starboard)
        for x, port, starboard in rows
        for side in (1, -1)
    )
    body = pointed_body(L_ + 0.5 * R, -L0_ - 0.5 * R, c_ - 0.75 * width)
    return Outline(body, wheels, payload_size_m=0.6 * c_)
