"""What a vehicle looks like from above: body outline, wheels and payload, for drawings.

A vehicle's :attr:`~pfaffian.models.vehicle.Vehicle.outline` turns its parameter values into
an :class:`Outline` in the body frame (x forward, y to the left, origin at the reference
point whose coordinates are the vehicle's ``position``). Reports and animations place it at
each logged pose with :meth:`Outline.placed`; nothing in them knows a particular vehicle.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Wheel:
    """One wheel (or skid) seen from above.

    Parameters
    ----------
    x_m, y_m : float
        Center of its contact patch in the body frame, m.
    radius_m : float
        Wheel radius (half the drawn length), m.
    width_m : float
        Drawn width, m.
    steering : str or None
        Full coordinate of its steering angle (rad, positive to the left), if it steers.
    """

    x_m: float
    y_m: float
    radius_m: float
    width_m: float
    steering: str | None = None


@dataclass(frozen=True)
class Outline:
    """Top view of a vehicle in its body frame.

    Parameters
    ----------
    body : tuple of (float, float)
        Corners of the body polygon, m (closed implicitly).
    wheels : tuple of Wheel
        Its wheels.
    payload_size_m : float
        Edge of the square drawn at the payload's position, m.
    heading : str
        Full coordinate of the heading, rad.
    """

    body: tuple[tuple[float, float], ...]
    wheels: tuple[Wheel, ...]
    payload_size_m: float
    heading: str = "theta"

    def placed(
        self, x: float, y: float, heading: float, steering: Mapping[str, float]
    ) -> list[np.ndarray]:
        """Body and wheel polygons in the plane at one pose.

        Parameters
        ----------
        x, y : float
            Position of the reference point, m.
        heading : float
            Heading, rad.
        steering : mapping of str to float
            Steering angle of each steering coordinate, rad (missing: 0).

        Returns
        -------
        list of numpy.ndarray
            The body polygon, then one rectangle per wheel, each of shape ``(k, 2)``, m.
        """
        turn = _rotation(heading)
        shapes = [np.asarray(self.body, dtype=float)]
        for wheel in self.wheels:
            angle = steering.get(wheel.steering, 0.0) if wheel.steering else 0.0
            center = np.array([wheel.x_m, wheel.y_m])
            shapes.append(wheel_rectangle(wheel) @ _rotation(angle).T + center)
        return [shape @ turn.T + np.array([x, y]) for shape in shapes]


def wheel_rectangle(wheel: Wheel) -> np.ndarray:
    """The wheel's rectangle about its own center, unsteered, m (shape ``(4, 2)``).

    Parameters
    ----------
    wheel : Wheel
        The wheel.

    Returns
    -------
    numpy.ndarray
        Corners.
    """
    r, w = wheel.radius_m, wheel.width_m / 2
    return np.array([(r, w), (-r, w), (-r, -w), (r, -w)])


def pointed_body(front_m: float, rear_m: float, half_width_m: float) -> tuple:
    """A body polygon from ``rear_m`` to ``front_m`` (body x, m) with a blunt nose, so that
    the heading reads at a glance.

    Parameters
    ----------
    front_m, rear_m : float
        Front and rear ends along the body x axis, m (front > rear).
    half_width_m : float
        Half the body width, m.

    Returns
    -------
    tuple of (float, float)
        Six corners.
    """
    nose = 0.25 * (front_m - rear_m)
    shoulder = front_m - min(nose, half_width_m)
    return (
        (rear_m, -half_width_m),
        (shoulder, -half_width_m),
        (front_m, -0.45 * half_width_m),
        (front_m, 0.45 * half_width_m),
        (shoulder, half_width_m),
        (rear_m, half_width_m),
    )


def _rotation(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s], [s, c]])
