"""A wheeled vehicle as rigid bodies and joints: what an external physics engine needs.

The symbolic models (:mod:`pfaffian.models.rover`, :mod:`pfaffian.models.car`) describe a
vehicle by its kinetic energy and Pfaffian rows. An independent multibody engine (MuJoCo,
:mod:`pfaffian.plants.mujoco`) needs the same vehicle as bodies, joints and actuators
instead; a :class:`MultibodyDescription` is that, built by each vehicle from the *same*
parameter values (``Vehicle.multibody``), so that the engine's masses, inertias and
geometry are the model's and nothing is typed twice.

The planar models fix only what moves in the plane: masses, the yaw inertia of the body,
the spin and vertical inertias of the wheels, the wheel positions and radii. An engine in
three dimensions also needs the body's roll and pitch inertias, the height of its centre of
mass and the wheel width; :func:`planar_body_inertia` and the vehicles' ``multibody``
functions state the rules used for those, and :mod:`pfaffian.plants.mujoco` documents
their effect (``docs/mujoco.md``).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import array_function


@dataclass(frozen=True)
class WheelBody:
    """One wheel: a disc that spins about its axle and, if steered, turns about the vertical.

    Parameters
    ----------
    name : str
        Short name (``"port_front"``).
    position : tuple of float
        (forward, left) position of the wheel centre in the body frame, m.
    spin : str
        Full coordinate of its spin angle (``"psi_p"``), rad.
    steer : str or None
        Full coordinate of its steering angle, or ``None`` for a fixed wheel.
    radius : float
        Rolling radius, m.
    half_width : float
        Half the width of the tread, m.
    mass : float
        Mass of the wheel (with its knuckle when steered), kg.
    spin_inertia : float
        Inertia about the axle, kg·m².
    vertical_inertia : float
        Inertia about the vertical (and, by the disc's symmetry, the longitudinal) axis
        through its centre, kg·m².
    """

    name: str
    position: tuple[float, float]
    spin: str
    steer: str | None
    radius: float
    half_width: float
    mass: float
    spin_inertia: float
    vertical_inertia: float


def payload_path(
    t: Any,
    x_mean: Any,
    x_amplitude: Any,
    x_frequency: Any,
    y_amplitude: Any,
    y_frequency: Any,
    lib: Any = math,
) -> tuple[Any, Any]:
    """The payload's path in the body frame (Table I's time laws; the one place they live).

    x(t) = x₀ − A_x cos(ω_x t), y(t) = A_y sin(ω_y t) (the paper's rover: x₀ = 0, eq. 98).
    The symbolic uncertainties (:mod:`pfaffian.models.rover_uncertainty`,
    :mod:`pfaffian.models.planar_uncertainty`) call it with sympy symbols and ``lib=sympy``;
    :class:`PayloadPath` with numbers.

    Parameters
    ----------
    t : float or sympy.Expr
        Time, s.
    x_mean, x_amplitude, x_frequency : float or sympy.Expr
        x₀ (m), A_x (m), ω_x (rad/s).
    y_amplitude, y_frequency : float or sympy.Expr
        A_y (m), ω_y (rad/s).
    lib : module, optional
        Where ``cos`` and ``sin`` come from: :mod:`math` (default) or :mod:`sympy`.

    Returns
    -------
    tuple
        (x, y), m.
    """
    return (
        x_mean - x_amplitude * lib.cos(x_frequency * t),
        y_amplitude * lib.sin(y_frequency * t),
    )


def payload_path_velocity(
    t: Any,
    x_amplitude: Any,
    x_frequency: Any,
    y_amplitude: Any,
    y_frequency: Any,
    lib: Any = math,
) -> tuple[Any, Any]:
    """The time derivative of :func:`payload_path` (checked against sympy's by the tests).

    Parameters
    ----------
    t : float or sympy.Expr
        Time, s.
    x_amplitude, x_frequency, y_amplitude, y_frequency : float or sympy.Expr
        A_x (m), ω_x (rad/s), A_y (m), ω_y (rad/s).
    lib : module, optional
        :mod:`math` (default) or :mod:`sympy`.

    Returns
    -------
    tuple
        (ẋ, ẏ), m/s.
    """
    return (
        x_amplitude * x_frequency * lib.sin(x_frequency * t),
        y_amplitude * y_frequency * lib.cos(y_frequency * t),
    )


@dataclass(frozen=True)
class PayloadPath:
    """A payload moved along a prescribed path in the body frame (Table I's time laws).

    The path is :func:`payload_path`, at the height of the body's centre of mass.

    Parameters
    ----------
    mass : float
        Payload mass, kg.
    yaw_inertia : float
        Its yaw inertia about its own centre (the mean of a time-varying one), kg·m².
    x_mean, x_amplitude, x_frequency : float
        x₀ (m), A_x (m), ω_x (rad/s).
    y_amplitude, y_frequency : float
        A_y (m), ω_y (rad/s).
    """

    mass: float
    yaw_inertia: float
    x_mean: float
    x_amplitude: float
    x_frequency: float
    y_amplitude: float
    y_frequency: float

    def position(self, t: float) -> tuple[float, float]:
        """Position in the body frame.

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        tuple of float
            (x, y), m.
        """
        return payload_path(
            t, self.x_mean, self.x_amplitude, self.x_frequency, self.y_amplitude,
            self.y_frequency,
        )  # fmt: skip

    def velocity(self, t: float) -> tuple[float, float]:
        """Velocity relative to the body.

        Parameters
        ----------
        t : float
            Time, s.

        Returns
        -------
        tuple of float
            (ẋ, ẏ), m/s.
        """
        return payload_path_velocity(
            t, self.x_amplitude, self.x_frequency, self.y_amplitude, self.y_frequency
        )


@dataclass(frozen=True)
class WheelUnbalance:
    """A point mass fixed to a wheel off its axle.

    Parameters
    ----------
    wheel : str
        Name of the wheel (:attr:`WheelBody.name`).
    mass : float
        The mass, kg.
    radius : float
        Its distance from the axle, m.
    """

    wheel: str
    mass: float
    radius: float


@dataclass(frozen=True)
class MultibodyDescription:
    """A wheeled vehicle as bodies, joints, a steering linkage and actuators.

    Body frame: origin at the pose point (x, y) of the planar model at axle height, x
    forward, y to the left, z up.

    Parameters
    ----------
    pose : tuple of str
        Full coordinates of the body pose (x, y, heading).
    body_mass : float
        Mass of the body without wheels and payload, kg.
    body_centre : tuple of float
        (forward, left, up) position of the body's centre of mass, m.
    body_inertia : tuple of float
        Principal inertias (roll, pitch, yaw) about the body's centre of mass, kg·m².
    body_size : tuple of float
        Half extents (forward, left, up) of the body's box, for drawing only, m.
    body_offset : float
        Forward position of the box's centre in the body frame, for drawing only, m.
    wheels : tuple of WheelBody
        The wheels.
    steering_leader : str
        Full coordinate of the steering angle that the linkage follows (δ_p, δ_L).
    steering_follower : str
        Full coordinate of the other steering angle.
    steering_map : callable
        ``follower = steering_map(leader)`` (the Ackermann relation), rad → rad, vectorised.
    steering_range : tuple of float
        Range of the leader over which the engine's linkage must be accurate, rad.
    inputs : tuple of str
        Full coordinate driven by each input, in the order of τ.
    input_names : tuple of str
        Names of the inputs (``tau_1``).
    payload : PayloadPath or None
        A moving payload, if the uncertainty has one.
    unbalance : WheelUnbalance or None
        An off-axle wheel mass, if the uncertainty has one.
    resistance : tuple of float or None
        (Coulomb N, viscous N·s/m) of a resistance along the heading at the pose point,
        opposing the forward speed, if the uncertainty has one.
    side_slip_wheels : tuple of str
        Wheels the planar model lets slide sideways (no lateral constraint); their
        uncertainty force is the one named ``friction`` in the runtime values.
    not_reproduced : tuple of str
        Terms of the vehicle's uncertainty model that bodies cannot reproduce (one line each).
    """

    pose: tuple[str, str, str]
    body_mass: float
    body_centre: tuple[float, float, float]
    body_inertia: tuple[float, float, float]
    body_size: tuple[float, float, float]
    body_offset: float
    wheels: tuple[WheelBody, ...]
    steering_leader: str
    steering_follower: str
    steering_map: Callable[[np.ndarray], np.ndarray]
    steering_range: tuple[float, float]
    inputs: tuple[str, ...]
    input_names: tuple[str, ...]
    payload: PayloadPath | None = None
    unbalance: WheelUnbalance | None = None
    resistance: tuple[float, float] | None = None
    side_slip_wheels: tuple[str, ...] = ()
    not_reproduced: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        names = [w.name for w in self.wheels]
        if len(set(names)) != len(names):
            raise ValidationError("multibody.wheels", f"has repeated names {names}")
        if len(self.inputs) != len(self.input_names):
            raise ValidationError(
                "multibody.inputs", f"has {len(self.inputs)} joints", "one per input name"
            )
        joints = {w.spin for w in self.wheels} | {w.steer for w in self.wheels if w.steer}
        missing = [q for q in self.inputs if q not in joints]
        if missing:
            raise ValidationError("multibody.inputs", f"{missing} are not wheel joints")
        if self.unbalance is not None and self.unbalance.wheel not in names:
            raise ValidationError(
                "multibody.unbalance.wheel", f"is {self.unbalance.wheel!r}", ", ".join(names)
            )

    @property
    def total_mass(self) -> float:
        """Mass of the body, the wheels and the payload, kg."""
        payload = self.payload.mass if self.payload is not None else 0.0
        unbalance = self.unbalance.mass if self.unbalance is not None else 0.0
        return self.body_mass + sum(w.mass for w in self.wheels) + payload + unbalance

    def wheel(self, name: str) -> WheelBody:
        """The wheel of a name.

        Parameters
        ----------
        name : str
            :attr:`WheelBody.name`.

        Returns
        -------
        WheelBody
            The wheel.
        """
        for wheel in self.wheels:
            if wheel.name == name:
                return wheel
        raise ValidationError("wheel", f"is {name!r}", ", ".join(w.name for w in self.wheels))


def planar_body_inertia(
    mass: float, yaw: float, size: tuple[float, float, float]
) -> tuple[float, float, float]:
    """Roll, pitch and yaw inertia of a body of which the planar model knows only the yaw.

    The body is taken as a box of the given extents whose yaw inertia is the model's: its
    planform is a plate with I_zz = I_xx' + I_yy' and I_xx' : I_yy' = width² : length², and
    its height adds m h²/12 to roll and pitch. Roll and pitch never enter the planar model;
    on flat ground they only set how the body rocks on its soft contacts.

    Parameters
    ----------
    mass : float
        Mass of the body, kg.
    yaw : float
        Yaw inertia about the centre of mass, kg·m².
    size : tuple of float
        Full extents (length, width, height) of the box, m.

    Returns
    -------
    tuple of float
        (I_xx, I_yy, I_zz), kg·m² (they satisfy the triangle inequality strictly).
    """
    length, width, height = size
    share = width**2 / (length**2 + width**2)
    vertical = mass * height**2 / 12
    return (yaw * share + vertical, yaw * (1 - share) + vertical, yaw)


#: A wheel of a planar model: (body x, body y, spin symbol, steering symbol or None).
ModelWheel = tuple[sp.Expr, sp.Expr, sp.Symbol, sp.Symbol | None]


@dataclass(frozen=True)
class WheelInertia:
    """Mass and inertias shared by the wheels of a planar model.

    Parameters
    ----------
    mass : float
        Mass of one wheel, kg.
    spin : float
        Inertia about the axle, kg·m².
    vertical : float
        Inertia about the vertical axis, kg·m².
    radius : float
        Wheel radius, m.
    """

    mass: float
    spin: float
    vertical: float
    radius: float


def wheeled_vehicle(
    wheels: Sequence[ModelWheel],
    values: Mapping[sp.Symbol, float],
    pose: tuple[str, str, str],
    body: tuple[float, float, float, float],
    wheel: WheelInertia,
    steering: tuple[sp.Symbol, sp.Expr, tuple[float, float]],
    inputs: Sequence[sp.Symbol],
    input_names: Sequence[str],
    **uncertain: Any,
) -> MultibodyDescription:
    """The description of a planar wheeled model from its wheel table and parameter values.

    Rules for what the planar model leaves open: the body's centre of mass is at axle
    height; its box spans the wheel positions (length and width) and is one wheel radius
    high (:func:`planar_body_inertia` gives its roll and pitch inertia from that); each
    tread is half a radius wide.

    Parameters
    ----------
    wheels : sequence of tuple
        The model's wheels, (body x, body y, spin symbol, steering symbol or None), with
        lengths as expressions in the parameter symbols.
    values : Mapping
        Parameter symbol → value.
    pose : tuple of str
        Full coordinates of the pose (x, y, heading).
    body : tuple of float
        (mass kg, yaw inertia kg·m², centre x m, centre y m) of the body without wheels.
    wheel : WheelInertia
        Mass, inertias and radius of every wheel.
    steering : tuple
        (follower symbol, its Ackermann expression in the leader, leader's range rad); the
        leader is the only other steering symbol of the wheel table.
    inputs : sequence of sympy.Symbol
        Coordinate driven by each input, in the order of τ.
    input_names : sequence of str
        Names of the inputs.
    **uncertain
        ``payload``, ``unbalance``, ``resistance``, ``side_slip_wheels`` and
        ``not_reproduced`` of
        :class:`MultibodyDescription`.

    Returns
    -------
    MultibodyDescription
        The description.
    """
    number = lambda expr: float(sp.sympify(expr).xreplace(dict(values)))  # noqa: E731
    bodies = tuple(
        WheelBody(
            spin.name,
            (number(a), number(b)),
            spin.name,
            steer.name if steer is not None else None,
            wheel.radius,
            wheel.radius / 4,
            wheel.mass,
            wheel.spin,
            wheel.vertical,
        )
        for a, b, spin, steer in wheels
    )
    xs = [w.position[0] for w in bodies]
    ys = [w.position[1] for w in bodies]
    size = (max(xs) - min(xs), max(ys) - min(ys), wheel.radius)
    mass, yaw, x_cm, y_cm = body
    follower, expression, steer_range = steering
    leaders = {s for *_, s in wheels if s is not None and s != follower}
    (leader,) = leaders
    steer = array_function([sp.sympify(expression).xreplace(dict(values))], [leader])
    return MultibodyDescription(
        pose=pose,
        body_mass=mass,
        body_centre=(x_cm, y_cm, 0.0),
        body_inertia=planar_body_inertia(mass, yaw, size),
        body_size=(size[0] / 2, size[1] / 2 - wheel.radius / 4, size[2] / 2),
        body_offset=(max(xs) + min(xs)) / 2,
        wheels=bodies,
        steering_leader=leader.name,
        steering_follower=follower.name,
        steering_map=lambda angle: steer(angle)[0],
        steering_range=steer_range,
        inputs=tuple(q.name for q in inputs),
        input_names=tuple(input_names),
        **uncertain,
    )
