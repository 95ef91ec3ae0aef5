"""The rover's and the car's wheel contact (a :class:`~pfaffian.mechanics.contact.
ContactDescription` each).

Each vehicle names the rows of its Â that are rolling contact and the wheels that carry
lateral friction; the slip velocities come from the same planar wheel kinematics that built
those rows (:meth:`~pfaffian.models.planar.PlanarBody.wheel_slip`), and the masses, wheel
positions and radii from the vehicle's multibody description (``Vehicle.multibody``), so no
number is typed twice. The centre of mass is at axle height (the multibody rule), one wheel
radius above the ground; the payload sits at its mean position.

* Rover: rows 2–9 of eq. (75) (lateral slip of the port front wheel and of the center axle,
  rolling of the six wheels); lateral friction on the four front and center wheels; the rear
  wheels skid sideways without friction, as in the paper (a lateral force there would
  over-constrain the type (1,1) rover). The Ackermann row stays a constraint.
* Car: rows 2–7 (lateral slip of the rear axle and of the front-left wheel, rolling of the
  four wheels); lateral friction on all four wheels. The Ackermann row stays a constraint.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import sympy as sp

from pfaffian.mechanics.contact import ContactDescription, ContactWheel
from pfaffian.models import car as cr
from pfaffian.models import rover as rv
from pfaffian.models.multibody import ModelWheel, MultibodyDescription
from pfaffian.models.planar import PlanarBody
from pfaffian.models.vehicle_bodies import car_bodies, rover_bodies


def wheel_contact(
    body: PlanarBody,
    wheels: Sequence[ModelWheel],
    radius: sp.Expr,
    bodies: MultibodyDescription,
    lateral: Sequence[sp.Symbol],
    rows: Sequence[int],
    linkage: tuple[sp.Symbol, sp.Expr],
) -> ContactDescription:
    """The contact of a planar wheeled model.

    Parameters
    ----------
    body : PlanarBody
        The model's body (its ``wheel_slip`` gives s_x, s_y).
    wheels : sequence of tuple
        The model's wheel table (body x, body y, spin, steer or None).
    radius : sympy.Expr
        The wheel radius symbol, m.
    bodies : MultibodyDescription
        The same vehicle as bodies (masses, positions, radii, numbers).
    lateral : sequence of sympy.Symbol
        Spin coordinates of the wheels with lateral friction.
    rows : sequence of int
        Rows of Â that are rolling contact.
    linkage : tuple
        (follower steering angle, φ): the holonomic steering linkage φ = 0 that stays a
        constraint (φ the integral of its row of Â), solved for the follower.

    Returns
    -------
    ContactDescription
        The description.
    """
    contact_wheels = []
    for wheel in wheels:
        spin, steer = wheel[2], wheel[3]
        part = bodies.wheel(spin.name)
        s_x, s_y = body.wheel_slip(wheel, radius)
        friction = s_y if spin in lateral else None
        contact_wheels.append(
            ContactWheel(part.name, spin, steer, s_x, friction, part.radius, part.position)
        )
    masses = [(bodies.body_mass, bodies.body_centre[:2])]
    masses += [(w.mass, w.position) for w in bodies.wheels]
    if bodies.payload is not None:
        masses.append((bodies.payload.mass, (bodies.payload.x_mean, 0.0)))
    if bodies.unbalance is not None:
        masses.append((bodies.unbalance.mass, bodies.wheel(bodies.unbalance.wheel).position))
    total = sum(m for m, _ in masses)
    centre_x = sum(m * p[0] for m, p in masses) / total
    centre_y = sum(m * p[1] for m, p in masses) / total
    height = max(w.radius for w in bodies.wheels) + bodies.body_centre[2]
    follower, function = linkage
    return ContactDescription(
        tuple(contact_wheels),
        tuple(rows),
        holonomic=(function,),
        eliminate=(follower,),
        mass=total,
        centre=(centre_x, centre_y, height),
    )


def rover_contact(
    values: Mapping[str, float], uncertainty: Mapping[str, float]
) -> ContactDescription:
    """The rover's contact (module docstring).

    Parameters
    ----------
    values : Mapping[str, float]
        Rover parameters.
    uncertainty : Mapping[str, float]
        Runtime uncertainty values (the payload's mass counts in the normal loads).

    Returns
    -------
    ContactDescription
        Six wheels, rows 1–8 (0-based) of eq. (75).
    """
    return wheel_contact(
        rv.BODY, rv.WHEELS, rv.R_w, rover_bodies(values, uncertainty),
        (rv.psi_p, rv.psi_s, rv.psi_1, rv.psi_2), range(1, 9),
        (rv.delta_s, rv.delta_s - rv.ackermann(rv.delta_p)),
    )  # fmt: skip


def car_contact(
    values: Mapping[str, float], uncertainty: Mapping[str, float]
) -> ContactDescription:
    """The car's contact (module docstring).

    Parameters
    ----------
    values : Mapping[str, float]
        Car parameters.
    uncertainty : Mapping[str, float]
        Payload parameters.

    Returns
    -------
    ContactDescription
        Four wheels, rows 1–6 (0-based) of the car's Â.
    """
    return wheel_contact(
        cr.BODY, cr.WHEELS, cr.R_w, car_bodies(values, uncertainty),
        (cr.psi_RL, cr.psi_RR, cr.psi_FL, cr.psi_FR), range(1, 7),
        (cr.delta_R, cr.ackermann_function()),
    )  # fmt: skip
