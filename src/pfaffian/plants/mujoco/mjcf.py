"""MJCF text of a wheeled vehicle, generated from its :class:`MultibodyDescription`.

Everything physical comes from the description (masses, inertias, wheel positions and radii,
the Ackermann map, the payload and the unbalance); this module only chooses how MuJoCo
represents it. The choices (``docs/mujoco.md`` gives the reasons):

* the body is a free body whose frame is the planar model's pose point at axle height;
* a steered wheel is a knuckle (hinge about z, the steering angle) carrying the wheel
  (hinge about y, the spin angle; positive spin rolls forward); the knuckle holds 1 % of the
  wheel's mass and vertical inertia so that it is a proper body, the wheel the rest, so the
  sums are the model's;
* each wheel touches the ground through a sphere of its radius (one contact point under the
  axle, as the planar model's point contact) with ``condim=3`` (sliding friction only: the
  planar model has no rolling or torsional resistance); the tread is drawn as a cylinder
  that does not collide — a colliding cylinder touches the plane at both rims, and the
  scrub torque of that line contact (μ N times the half width, ≈ 300 N·m for the car)
  locks the steering against the planar model's torques of a few N·m;
* the Ackermann linkage is a joint ``<equality>``: the follower's angle is a quartic in the
  leader's, fitted by least squares to the model's map over the steering range;
* every input of τ is a ``<motor>`` on its joint (gear 1, unlimited);
* the payload is a body on two slide joints in the body frame, driven along its time laws
  by a position and a velocity actuator (a stiff, critically damped servo); the unbalance
  is a small sphere fixed to its wheel at its radius;
* solver: Newton, elliptic friction cones with ``impratio`` 10 (stiff friction, little
  creep), ``implicitfast`` integration, contact and equality ``solref`` time constant four
  steps (critically damped), default ``solimp``.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from pfaffian.errors import ValidationError
from pfaffian.models.multibody import MultibodyDescription, WheelBody

#: Share of a steered wheel's mass and vertical inertia carried by its knuckle.
KNUCKLE_SHARE = 0.01
#: Natural frequency of the payload servo, rad/s (its motion is at ≤ 1 rad/s).
PAYLOAD_SERVO_RAD_S = 2 * math.pi * 5.0
#: Radius of the sphere that draws (and carries the small inertia of) the unbalance, m.
UNBALANCE_RADIUS_M = 0.02
#: Contact and equality constraint time constant, in time steps (MuJoCo needs ≥ 2).
SOLREF_STEPS = 4
#: MuJoCo's impratio: friction-to-normal impedance ratio (elliptic cones).
IMPRATIO = 10.0


@dataclass(frozen=True)
class ContactSettings:
    """The ground and the integration step.

    Parameters
    ----------
    friction_coefficient : float
        Sliding friction coefficient μ of the wheel–ground contact.
    gravity_mps2 : float
        Gravity, m/s² (downwards).
    timestep_s : float
        MuJoCo's time step, s.
    """

    friction_coefficient: float = 1.0
    gravity_mps2: float = 9.80665
    timestep_s: float = 1e-3

    def __post_init__(self) -> None:
        checks = {
            "contact.friction_coefficient": (self.friction_coefficient, 1e-3, 10.0, ""),
            "contact.gravity_mps2": (self.gravity_mps2, 0.01, 100.0, " m/s²"),
            "simulation.dt_s": (self.timestep_s, 1e-6, 0.01, " s"),
        }
        for name, (value, low, high, unit) in checks.items():
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not low <= value <= high
            ):
                raise ValidationError(name, f"is {value!r}", f"{low:g} … {high:g}{unit}")


def _vector(values: ArrayLike) -> str:
    return " ".join(f"{float(v):.12g}" for v in np.ravel(values))


def steering_polynomial(description: MultibodyDescription) -> tuple[np.ndarray, float]:
    """Quartic fit of the Ackermann map for MuJoCo's joint equality.

    Parameters
    ----------
    description : MultibodyDescription
        The vehicle.

    Returns
    -------
    coefficients : numpy.ndarray
        a₀ … a₄ of follower = Σ aₖ leaderᵏ.
    max_error_rad : float
        Largest |fit − map| over the steering range, rad.
    """
    low, high = description.steering_range
    leader = np.linspace(low, high, 401)
    follower = np.asarray(description.steering_map(leader), dtype=float)
    coefficients = np.polynomial.polynomial.polyfit(leader, follower, 4)
    error = np.polynomial.polynomial.polyval(leader, coefficients) - follower
    return coefficients, float(np.max(np.abs(error)))


def _inertial(
    parent: ET.Element, mass: float, inertia: ArrayLike, pos: ArrayLike = (0, 0, 0)
) -> None:
    ET.SubElement(
        parent, "inertial", pos=_vector(pos), mass=f"{mass:.12g}", diaginertia=_vector(inertia)
    )


def _wheel(parent: ET.Element, wheel: WheelBody, friction: float) -> ET.Element:
    """The wheel's body (and knuckle when steered) under ``parent``; returns the wheel body."""
    position = (*wheel.position, 0.0)
    mass, vertical = wheel.mass, wheel.vertical_inertia
    if wheel.steer is not None:
        knuckle = ET.SubElement(parent, "body", name=f"knuckle_{wheel.name}", pos=_vector(position))
        ET.SubElement(knuckle, "joint", name=wheel.steer, type="hinge", axis="0 0 1")
        share = KNUCKLE_SHARE
        _inertial(knuckle, share * mass, [share * vertical] * 3)
        mass, vertical = (1 - share) * mass, (1 - share) * vertical
        body = ET.SubElement(knuckle, "body", name=f"wheel_{wheel.name}")
    else:
        body = ET.SubElement(parent, "body", name=f"wheel_{wheel.name}", pos=_vector(position))
    ET.SubElement(body, "joint", name=wheel.spin, type="hinge", axis="0 1 0")
    _inertial(body, mass, (vertical, wheel.spin_inertia, vertical))
    ET.SubElement(
        body, "geom", name=f"contact_{wheel.name}", type="sphere", size=f"{wheel.radius:.12g}",
        friction=_vector((friction, 0, 0)), condim="3", contype="1", conaffinity="0",
        group="3", rgba="0 0 0 0",
    )  # fmt: skip
    ET.SubElement(
        body, "geom", name=f"tyre_{wheel.name}", type="cylinder", zaxis="0 1 0",
        size=_vector((wheel.radius, wheel.half_width)), contype="0", conaffinity="0",
        rgba="0.15 0.15 0.15 1",
    )  # fmt: skip
    ET.SubElement(
        body, "geom", type="box", size=_vector((wheel.radius * 0.7, wheel.half_width * 1.05, 0.02)),
        contype="0", conaffinity="0", rgba="0.9 0.6 0.1 1",
    )  # fmt: skip
    return body


def _payload(body: ET.Element, description: MultibodyDescription) -> None:
    payload = description.payload
    if payload is None or payload.mass <= 0:
        return
    centre = (0, 0, description.body_centre[2])
    node = ET.SubElement(body, "body", name="payload", pos=_vector(centre))
    for axis, name in (("1 0 0", "payload_x"), ("0 1 0", "payload_y")):
        ET.SubElement(node, "joint", name=name, type="slide", axis=axis)
    yaw = max(payload.yaw_inertia, 1e-6 * payload.mass)
    _inertial(node, payload.mass, (0.6 * yaw, 0.6 * yaw, yaw))
    side = 0.25 * min(description.body_size[:2])
    ET.SubElement(
        node, "geom", type="box", size=_vector((side, side, side)), contype="0", conaffinity="0",
        rgba="0.2 0.5 0.9 1",
    )  # fmt: skip


def _actuators(root: ET.Element, description: MultibodyDescription) -> None:
    actuators = ET.SubElement(root, "actuator")
    for joint, name in zip(description.inputs, description.input_names, strict=True):
        ET.SubElement(actuators, "motor", name=name, joint=joint, gear="1")
    payload = description.payload
    if payload is None or payload.mass <= 0:
        return
    kp = payload.mass * PAYLOAD_SERVO_RAD_S**2
    kv = 2 * payload.mass * PAYLOAD_SERVO_RAD_S
    for axis in ("x", "y"):
        joint = f"payload_{axis}"
        ET.SubElement(actuators, "position", name=f"{joint}_position", joint=joint, kp=f"{kp:.12g}")
        ET.SubElement(actuators, "velocity", name=f"{joint}_velocity", joint=joint, kv=f"{kv:.12g}")


def mjcf(description: MultibodyDescription, contact: ContactSettings, name: str = "vehicle") -> str:
    """The MJCF text of a vehicle on flat ground.

    Parameters
    ----------
    description : MultibodyDescription
        The vehicle's bodies (``Vehicle.multibody``).
    contact : ContactSettings
        Friction coefficient, gravity and time step.
    name : str, optional
        Model name.

    Returns
    -------
    str
        The XML document (MuJoCo loads it with ``MjModel.from_xml_string``).
    """
    dt = contact.timestep_s
    solref = _vector((SOLREF_STEPS * dt, 1.0))
    root = ET.Element("mujoco", model=name)
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(
        root, "option", timestep=f"{dt:.12g}", gravity=_vector((0, 0, -contact.gravity_mps2)),
        integrator="implicitfast", cone="elliptic", impratio=f"{IMPRATIO:g}", solver="Newton",
        iterations="50", tolerance="1e-10",
    )  # fmt: skip
    default = ET.SubElement(root, "default")
    ET.SubElement(default, "geom", solref=solref)
    ET.SubElement(default, "equality", solref=solref)
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 50", dir="0 0 -1", directional="true")
    ET.SubElement(
        world, "geom", name="ground", type="plane", size="0 0 1", contype="0", conaffinity="1",
        friction=_vector((contact.friction_coefficient, 0, 0)), rgba="0.55 0.55 0.5 1",
    )  # fmt: skip
    radius = max(w.radius for w in description.wheels)
    body = ET.SubElement(world, "body", name="body", pos=_vector((0, 0, radius)))
    ET.SubElement(body, "freejoint", name="pose")
    _inertial(body, description.body_mass, description.body_inertia, description.body_centre)
    ET.SubElement(
        body, "geom", type="box", size=_vector(description.body_size),
        pos=_vector((description.body_offset, 0, description.body_size[2])), contype="0",
        conaffinity="0", rgba="0.8 0.8 0.85 0.6",
    )  # fmt: skip
    wheels = {w.name: _wheel(body, w, contact.friction_coefficient) for w in description.wheels}
    unbalance = description.unbalance
    if unbalance is not None and unbalance.mass > 0:
        holder = ET.SubElement(
            wheels[unbalance.wheel], "body", name="unbalance", pos=_vector((unbalance.radius, 0, 0))
        )
        ball = 0.4 * unbalance.mass * UNBALANCE_RADIUS_M**2
        _inertial(holder, unbalance.mass, (ball, ball, ball))
        ET.SubElement(
            holder, "geom", type="sphere", size=f"{UNBALANCE_RADIUS_M}", contype="0",
            conaffinity="0", rgba="0.9 0.1 0.1 1",
        )  # fmt: skip
    _payload(body, description)
    coefficients, _ = steering_polynomial(description)
    equality = ET.SubElement(root, "equality")
    ET.SubElement(
        equality, "joint", name="ackermann", joint1=description.steering_follower,
        joint2=description.steering_leader, polycoef=_vector(coefficients),
    )  # fmt: skip
    _actuators(root, description)
    ET.indent(root)
    return ET.tostring(root, encoding="unicode") + "\n"
