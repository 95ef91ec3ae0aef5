"""The rover and the car as rigid bodies (:class:`~pfaffian.models.multibody.MultibodyDescription`).

Each function takes the same parameter values as the vehicle's reduction and the runtime
values of its uncertainty model, and returns the bodies an external engine simulates: the
masses, inertias, wheel positions and radii of the planar model, the Ackermann linkage, the
inputs, and the parts of the uncertainty that bodies can carry — the moving payload (mass
and path of Table I's time laws), the unbalanced wheel mass, the car's rolling resistance
and drag — with a line for each part they cannot.
"""

from __future__ import annotations

from collections.abc import Mapping

from pfaffian.models import car as cr
from pfaffian.models import rover as rv
from pfaffian.models import rover_uncertainty as ru
from pfaffian.models.multibody import (
    MultibodyDescription,
    PayloadPath,
    WheelInertia,
    WheelUnbalance,
    wheeled_vehicle,
)

#: Steering range over which an engine's Ackermann linkage is fitted, rad (the scenarios steer
#: within ±0.1 rad; a quartic fits both vehicles' maps to 2e-4 rad over ±0.3 rad).
STEERING_FIT_RANGE = (-0.3, 0.3)

_VARYING_INERTIA = "the payload's yaw inertia I_zl(t) varies in time: the engine uses its mean"


def rover_bodies(
    values: Mapping[str, float], uncertainty: Mapping[str, float]
) -> MultibodyDescription:
    """The six-wheel rover (Table I) with its payload and unbalanced wheel.

    Parameters
    ----------
    values : Mapping[str, float]
        Rover parameters (:class:`~pfaffian.models.rover.RoverParameters` fields).
    uncertainty : Mapping[str, float]
        Runtime uncertainty values (:data:`~pfaffian.models.rover_uncertainty.
        PAPER_UNCERTAINTY` keys; missing ones take Table I's).

    Returns
    -------
    MultibodyDescription
        Bodies, joints, linkage and inputs.
    """
    p = rv.RoverParameters.from_mapping(values)
    u = ru.check_uncertainty_values(uncertainty)
    payload = PayloadPath(
        u["m_l"], u["I_zl_mean"], 0.0,
        u["x_l_amplitude"], u["x_l_frequency"], u["y_l_amplitude"], u["y_l_frequency"],
    )  # fmt: skip
    return wheeled_vehicle(
        rv.WHEELS,
        p.symbol_values(),
        ("x_b", "y_b", "theta"),
        (p.m_r, p.J_r, p.x_cm, p.y_cm),
        WheelInertia(p.m_w, p.J_wy, p.J_wz, p.R_w),
        (rv.delta_s, rv.ackermann(rv.delta_p), STEERING_FIT_RANGE),
        [rv.FULL_COORDINATES[k] for k in (3, 4, 5, 6, 7, 8, 9, 10)],
        rv.TORQUE_NAMES,
        payload=payload,
        unbalance=WheelUnbalance("psi_1", u["m_u_mean"], u["R_u"]),
        side_slip_wheels=("psi_3", "psi_4"),
        not_reproduced=(
            _VARYING_INERTIA,
            "the unbalanced mass m_u(t) varies in time: the engine uses its mean m_u_mean",
            "the rear-axle friction ϖ_r is not applied: the rear wheels' own Coulomb friction "
            "(μ times their normal load) resists their side-slip instead",
            "the 'paper' variant's printed ΔM, ΔC, Δg (eqs 98-100) are formulas, not bodies: "
            "the engine moves the payload and the unbalance physically (as 'derived' does)",
            "uncertainty.g_u is the planar model's; the engine's gravity is contact.gravity_mps2",
        ),
    )


def car_bodies(
    values: Mapping[str, float], uncertainty: Mapping[str, float]
) -> MultibodyDescription:
    """The car with its shifting payload, rolling resistance and drag.

    Parameters
    ----------
    values : Mapping[str, float]
        Car parameters (:class:`~pfaffian.models.car.CarParameters` fields).
    uncertainty : Mapping[str, float]
        Payload parameters (:data:`~pfaffian.models.car.PAYLOAD_DEFAULTS` keys; missing ones
        take the defaults).

    Returns
    -------
    MultibodyDescription
        Bodies, joints, linkage and inputs.
    """
    p = cr.CarParameters.from_mapping(values)
    u = {**cr.PAYLOAD_DEFAULTS, **dict(uncertainty)}
    payload = PayloadPath(
        u["m_l"], u["I_zl_mean"], u["x_l_mean"],
        u["x_l_amplitude"], u["x_l_frequency"], u["y_l_amplitude"], u["y_l_frequency"],
    )  # fmt: skip
    return wheeled_vehicle(
        cr.WHEELS,
        p.symbol_values(),
        ("x", "y", "theta"),
        (p.m_b, p.J_b, p.x_cm, p.y_cm),
        WheelInertia(p.m_w, p.J_wy, p.J_wz, p.R_w),
        (cr.delta_R, cr.ackermann(cr.delta_L), STEERING_FIT_RANGE),
        [cr.psi_RL, cr.psi_RR, cr.delta_L, cr.delta_R],
        cr.TORQUE_NAMES,
        payload=payload,
        resistance=(u["friction"], u["drag"]),
        not_reproduced=(_VARYING_INERTIA,),
    )
