"""A cache key for the inputs of :func:`pfaffian.interop.kane_mechanics.from_kane`.

``from_kane`` spends most of its time in sympy's ``KanesMethod`` (5–7 s on the Whipple
bicycle); its result is kept by :func:`pfaffian.mechanics.snapshot.cached_reduction` under a
key computed here from everything Kane's equations depend on, each sympy object through
``srepr``:

* per body: its type, name, mass, the velocity of its mass center in the inertial frame and
  (a rigid body) the angular velocity of its frame and its central inertia dyadic;
* per load: the point's velocity (a force) or the frame's angular velocity (a torque) and
  the load vector;
* every vector as its components in the frames it is stored in, with each such frame's
  direction cosine matrix relative to the inertial frame (or, for a frame given only an
  angular velocity, that angular velocity);
* the coordinates, speeds, kinematic differential equations, constraints, inputs,
  parameter values and the other arguments.

Two calls with the same key produce the same equations of motion; a key that differs only
because the same model was built differently (another frame in which a vector is stored)
costs a rebuild, never a wrong result.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any, cast

import sympy as sp
from sympy.physics.mechanics import Particle, Point, ReferenceFrame, RigidBody
from sympy.physics.vector import Vector

from pfaffian.errors import ValidationError
from pfaffian.mechanics.system import fingerprint

#: Bump when the key's contents change.
KEY_VERSION = "1"


class _Keys:
    """srepr texts of vectors, with each frame's orientation relative to the inertial frame."""

    def __init__(self, frame: ReferenceFrame) -> None:
        self.frame = frame
        self._orientations: dict[str, str] = {}

    def orientation(self, other: ReferenceFrame) -> str:
        """The DCM to the inertial frame, or (a frame given only an angular velocity, as a
        wheel's) the angular velocity relative to it."""
        if other.name not in self._orientations:
            try:
                text = sp.srepr(other.dcm(self.frame))
            except ValueError:  # no orientation path: Kane's method uses only its motion
                self._orientations[other.name] = "motion only"
                text = "motion:" + repr(self.vector(other.ang_vel_in(self.frame)))
            self._orientations[other.name] = text
        return self._orientations[other.name]

    def vector(self, vector: object) -> list[str]:
        if vector == 0 or not isinstance(vector, Vector):
            return [sp.srepr(sp.sympify(vector))]
        return [
            f"{other.name}:{sp.srepr(matrix)}:{self.orientation(other)}"
            for matrix, other in vector.args
        ]

    def body(self, body: object) -> list[object]:
        if isinstance(body, RigidBody):
            inertia = [
                (sp.srepr(c), self.vector(a), self.vector(b))
                for c, a, b in body.central_inertia.args
            ]
            return [
                "rigid body", body.name, sp.srepr(body.mass),
                self.vector(body.masscenter.vel(self.frame)),
                self.vector(body.frame.ang_vel_in(self.frame)),
                self.orientation(body.frame), inertia,
            ]  # fmt: skip
        if isinstance(body, Particle):
            return [
                "particle", body.name, sp.srepr(body.mass),
                self.vector(body.masscenter.vel(self.frame)),
            ]  # fmt: skip
        raise ValidationError("bodies", f"contains {body!r}", "RigidBody or Particle")

    def load(self, load: object) -> list[object]:
        try:
            where, vector = cast(Iterable[object], load)  # Force, Torque and pairs unpack
        except (TypeError, ValueError):
            raise ValidationError("loads", f"contains {load!r}", "Force, Torque or pairs") from None
        if isinstance(where, Point):
            return ["force", where.name, self.vector(where.vel(self.frame)), self.vector(vector)]
        if isinstance(where, ReferenceFrame):
            motion = self.vector(where.ang_vel_in(self.frame))
            return ["torque", where.name, motion, self.vector(vector)]
        raise ValidationError("loads", f"acts on {where!r}", "a Point or a ReferenceFrame")


def kane_inputs_key(
    frame: ReferenceFrame,
    bodies: Sequence[object],
    loads: Sequence[object],
    arguments: Mapping[str, Any],
) -> str:
    """The cache key of one call of ``from_kane``.

    Parameters
    ----------
    frame : ReferenceFrame
        The inertial frame.
    bodies : sequence of RigidBody or Particle
        The bodies.
    loads : sequence
        Forces and torques.
    arguments : Mapping
        The other arguments of ``from_kane`` (sympy objects, sequences of them, numbers,
        strings, mappings).

    Returns
    -------
    str
        A hexadecimal digest.

    Raises
    ------
    ValidationError
        For a body that is neither a RigidBody nor a Particle, or a load that is not a
        (point or frame, vector) pair, naming ``bodies`` or ``loads``.
    """
    keys = _Keys(frame)
    parts: list[object] = ["from_kane inputs", KEY_VERSION, frame.name]
    parts += [keys.body(body) for body in bodies]
    parts += [keys.load(load) for load in loads]
    for name in sorted(arguments):
        parts.append((name, _plain(arguments[name])))
    return fingerprint(*parts)


def _plain(value: object) -> object:
    """Text of an argument: srepr for sympy objects, recursively through containers."""
    if isinstance(value, sp.Basic | sp.MatrixBase):
        return sp.srepr(value)
    if isinstance(value, Mapping):
        return sorted((str(_plain(k)), _plain(v)) for k, v in value.items())
    if isinstance(value, str):
        return value
    if isinstance(value, Sequence):
        return [_plain(v) for v in value]
    return repr(value)
