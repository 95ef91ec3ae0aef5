"""A cache key for the inputs of :func:`pfaffian.interop.kane_mechanics.from_kane`.

``from_kane`` spends most of its time in sympy's ``KanesMethod`` (5–7 s on the Whipple
bicycle); its result is kept by :func:`pfaffian.mechanics.snapshot.cached_reduction` under a
key computed here from everything Kane's equations depend on, each sympy object by a digest
of its expression tree (what ``srepr`` prints, shared subtrees digested once):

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

import hashlib
from collections.abc import Iterable, Mapping, Sequence
from typing import Any, cast

import sympy as sp
from sympy.physics.mechanics import Particle, Point, ReferenceFrame, RigidBody
from sympy.physics.vector import Vector

from pfaffian.errors import ValidationError
from pfaffian.mechanics.system import fingerprint

#: Bump when the key's contents change.
KEY_VERSION = "2"


class _Keys:
    """Digests of expressions and vectors, with each frame's orientation (inertial frame)."""

    def __init__(self, frame: ReferenceFrame) -> None:
        self.frame = frame
        self._orientations: dict[str, str] = {}
        self._texts: dict[int, tuple[object, str]] = {}

    def text(self, expression: object) -> str:
        """A digest of an expression's tree: class names, symbol names and assumptions,
        exact numbers, arguments in order (what ``srepr`` prints, without its printer's
        cost: shared subtrees are digested once)."""
        if isinstance(expression, sp.MatrixBase):
            return "M" + repr(expression.shape) + ",".join(self.text(e) for e in expression)
        known = self._texts.get(id(expression))
        if known is not None and known[0] is expression:
            return known[1]
        if isinstance(expression, sp.Symbol):
            assumptions = sorted(expression.assumptions0.items())
            raw = f"{type(expression).__name__}:{expression.name}:{assumptions}"
        elif isinstance(expression, sp.Float):
            raw = f"F:{expression._mpf_!r}"
        elif isinstance(expression, sp.Number | sp.NumberSymbol):
            raw = f"{type(expression).__name__}:{expression}"
        elif isinstance(expression, sp.Basic):
            name = type(expression).__name__
            raw = name + "(" + ",".join(self.text(a) for a in expression.args) + ")"
        else:
            raw = repr(expression)
        digest = hashlib.sha256(raw.encode()).hexdigest()[:32]
        self._texts[id(expression)] = (expression, digest)  # the object kept: ids stay unique
        return digest

    def orientation(self, other: ReferenceFrame) -> str:
        """The DCM to the inertial frame, or (a frame given only an angular velocity, as a
        wheel's) the angular velocity relative to it."""
        if other.name not in self._orientations:
            try:
                text = self.text(other.dcm(self.frame))
            except ValueError:  # no orientation path: Kane's method uses only its motion
                self._orientations[other.name] = "motion only"
                text = "motion:" + repr(self.vector(other.ang_vel_in(self.frame)))
            self._orientations[other.name] = text
        return self._orientations[other.name]

    def vector(self, vector: object) -> list[str]:
        if vector == 0 or not isinstance(vector, Vector):
            return [self.text(sp.sympify(vector))]
        return [
            f"{other.name}:{self.text(matrix)}:{self.orientation(other)}"
            for matrix, other in vector.args
        ]

    def body(self, body: object) -> list[object]:
        if isinstance(body, RigidBody):
            inertia = [
                (self.text(c), self.vector(a), self.vector(b))
                for c, a, b in body.central_inertia.args
            ]
            return [
                "rigid body", body.name, self.text(body.mass),
                self.vector(body.masscenter.vel(self.frame)),
                self.vector(body.frame.ang_vel_in(self.frame)),
                self.orientation(body.frame), inertia,
            ]  # fmt: skip
        if isinstance(body, Particle):
            return [
                "particle", body.name, self.text(body.mass),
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
        parts.append((name, _plain(arguments[name], keys)))
    return fingerprint(*parts)


def _plain(value: object, keys: _Keys) -> object:
    """Text of an argument: digests of sympy objects, recursively through containers."""
    if isinstance(value, sp.Basic | sp.MatrixBase):
        return keys.text(value)
    if isinstance(value, Mapping):
        return sorted((str(_plain(k, keys)), _plain(v, keys)) for k, v in value.items())
    if isinstance(value, str):
        return value
    if isinstance(value, Sequence):
        return [_plain(v, keys) for v in value]
    return repr(value)
