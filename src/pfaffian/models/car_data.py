"""The car's numbers: parameters, payload defaults, steering range, top view (no sympy).

What a scenario's ``[vehicle]`` and ``[uncertainty]`` sections are checked against and what
the drawings read; :mod:`pfaffian.models.car` (the symbolic description, imported only
when a run derives the car) re-exports these names.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import ClassVar

from pfaffian.errors import ValidationError
from pfaffian.models.outline import Outline, Wheel, pointed_body
from pfaffian.models.parameters import PhysicalParameters
from pfaffian.models.payload_data import payload_defaults

#: The names of the body pose (x, y, θ): rear-axle midpoint, m, and heading, rad.
POSE_NAMES = ("x", "y", "theta")

#: Sampling interval of the steering angles for the core's numeric checks, rad (±40°): the
#: Ackermann relation is singular where tan δ_L = −L/(2c).
STEERING_RANGE = (-0.7, 0.7)


@dataclass(frozen=True)
class CarParameters(PhysicalParameters):
    """Kinematic and inertial parameters of the car (defaults: a small passenger car).

    Validated field by field on construction (:class:`PhysicalParameters`), and the half
    track against the wheelbase; build from a mapping with ``CarParameters.from_mapping``.

    Parameters
    ----------
    L : float
        Wheelbase, distance from the rear axle to the front axle, m.
    c : float
        Half the track, lateral distance from the center line to a wheel, m.
    R_w : float
        Wheel radius, m.
    l : float
        Look-ahead distance of the output point ahead of the front-left wheel, m.
    x_cm : float
        Longitudinal position of the body's center of mass ahead of the rear axle, m.
    y_cm : float
        Lateral position of the body's center of mass (to the left), m.
    m_b : float
        Mass of the body without the wheels, kg.
    m_w : float
        Mass of one wheel, kg.
    J_b : float
        Yaw inertia of the body about its center of mass, kg·m².
    J_wy : float
        Spin inertia of a wheel about its axle, kg·m².
    J_wz : float
        Inertia of a wheel (with its steering knuckle) about the vertical axis, kg·m².
    """

    L: float = 2.5
    c: float = 0.75
    R_w: float = 0.3
    l: float = 1.0
    x_cm: float = 1.1
    y_cm: float = 0.0
    m_b: float = 1200.0
    m_w: float = 20.0
    J_b: float = 1500.0
    J_wy: float = 1.2
    J_wz: float = 0.7

    UNITS: ClassVar[Mapping[str, str]] = {
        "m_b": "kg", "m_w": "kg", "J_b": "kg·m²", "J_wy": "kg·m²", "J_wz": "kg·m²",
    }  # fmt: skip
    SIGNED: ClassVar[frozenset[str]] = frozenset({"x_cm", "y_cm"})
    PREFIX: ClassVar[str] = "car"
    SYMBOLS_MODULE: ClassVar[str] = "pfaffian.models.car"

    def __post_init__(self) -> None:
        super().__post_init__()
        # The inner (right) wheel of a right turn reaches 90° at tan δ_L = −L/(2c): keep that
        # outside the steering range the core samples.
        widest = self.L / (2 * math.tan(STEERING_RANGE[1]))
        if self.c >= widest:
            raise ValidationError(
                "car.c",
                f"is {self.c} m: the Ackermann angle of the inner wheel reaches 90° inside "
                f"the steering range ±{STEERING_RANGE[1]} rad",
                f"< L / (2 tan {STEERING_RANGE[1]}) = {widest:.4g} m",
            )


#: A small passenger car: wheelbase 2.5 m, track 1.5 m, wheels of radius 0.3 m, 1200 kg.
DEFAULT_PARAMETERS = CarParameters()


#: Runtime parameters of the payload-and-friction uncertainty
#: (:mod:`pfaffian.models.planar_uncertainty`) for a car of this size: luggage and passengers
#: shifting in the cabin 1.2 m ahead of the rear axle, rolling resistance (about 1 % of the
#: weight) and drag.
PAYLOAD_DEFAULTS: dict[str, float] = payload_defaults(
    m_l=300.0,
    amplitudes=(0.3, 0.2),
    inertia=(50.0, 15.0),
    friction=150.0,
    drag=30.0,
    x_l_mean=1.2,
)  # kg, m, kg·m², N, N·s/m


def car_parameters(parameters: CarParameters | Mapping[str, float] | None) -> CarParameters:
    """Validated parameters from a :class:`CarParameters`, a mapping or ``None``.

    Parameters
    ----------
    parameters : CarParameters or Mapping[str, float] or None
        The parameters, field names and values (missing fields take the defaults), or
        ``None`` for :data:`DEFAULT_PARAMETERS`.

    Returns
    -------
    CarParameters
        The validated parameters.

    Raises
    ------
    ValidationError
        For an unknown or out-of-range field (named ``car.<field>``) or another type.
    """
    if parameters is None:
        return DEFAULT_PARAMETERS
    if isinstance(parameters, CarParameters):
        return parameters
    if isinstance(parameters, Mapping):
        return CarParameters.from_mapping(parameters)
    raise ValidationError(
        "car", f"parameters are a {type(parameters).__name__}", "CarParameters, a mapping or None"
    )


def outline(values: Mapping[str, float]) -> Outline:
    """Top view of the car (body frame of the module docstring), for drawings.

    Parameters
    ----------
    values : Mapping[str, float]
        Parameter values (``L``, ``c``, ``R_w`` are used), m.

    Returns
    -------
    Outline
        A body with overhangs of 0.3 L (rear) and 0.35 L (front), four wheels, the front ones
        steered by δ_L and δ_R.
    """
    L_, c_, R = (float(values[k]) for k in ("L", "c", "R_w"))
    width = 0.6 * R
    wheels = (
        Wheel(0.0, c_, R, width),
        Wheel(0.0, -c_, R, width),
        Wheel(L_, c_, R, width, "delta_L"),
        Wheel(L_, -c_, R, width, "delta_R"),
    )
    return Outline(pointed_body(1.35 * L_, -0.3 * L_, c_ + 0.1 * R), wheels, 0.4 * c_)
