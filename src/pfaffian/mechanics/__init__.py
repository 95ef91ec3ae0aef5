"""Describe, reduce and compile mechanical systems with Pfaffian constraints (Sec. II).

* :class:`ConstrainedSystem` – the description (eqs 1–2): coordinates, kinetic energy or
  mass matrix, potential, constraint rows, inputs, disturbance directions;
* :func:`reduce_system` – involutive closure, holonomic/nonholonomic classification,
  restriction ι_Q, quasi-velocities and the reduced dynamics (eqs 3–10);
* :class:`Uncertainty` – uncertain inertia, potential and disturbance terms (eqs 34–40);
* :func:`compile_reduced_system` – the compiled :class:`NumericModel` of a reduction, with
  or without an uncertainty (``reduce_system(...).numeric()`` is the same).
* :class:`ImplicitReduction` – the reduced dynamics evaluated numerically, with holonomic
  constraints that have no closed-form solution kept as implicit coordinates.
* :func:`reduce_implicit` – the symbolic reduction with such constraints
  (:class:`ImplicitReducedSystem`: q_d solved by Newton's method in the compiled kernels and
  the closed loop, J by the implicit function theorem).
* :class:`KaneSystem` – a description in Kane form: generalized speeds with q̂̇ = W u,
  velocity constraints in the speeds, Kane's generalized mass matrix and inertia forces.

The names are imported when first read (PEP 562, :func:`pfaffian._lazy.lazy_exports`):
``import pfaffian.mechanics.solver`` or loading a cached :class:`NumericModel` does not
import the symbolic modules.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pfaffian._lazy import lazy_exports

if TYPE_CHECKING:
    from pfaffian.mechanics.holonomic import HolonomicConstraint
    from pfaffian.mechanics.implicit import ImplicitReduction
    from pfaffian.mechanics.implicit_reduced import ImplicitReducedSystem, reduce_implicit
    from pfaffian.mechanics.kane import KaneSystem
    from pfaffian.mechanics.lie import Closure, involutive_closure, lie_bracket
    from pfaffian.mechanics.numeric import NumericModel, compile_reduced_system
    from pfaffian.mechanics.reduction import Classification, ReducedSystem, reduce_system
    from pfaffian.mechanics.system import ConstrainedSystem, christoffel_matrix
    from pfaffian.mechanics.uncertainty import Uncertainty

_EXPORTS = {
    "Classification": "pfaffian.mechanics.reduction",
    "Closure": "pfaffian.mechanics.lie",
    "ConstrainedSystem": "pfaffian.mechanics.system",
    "HolonomicConstraint": "pfaffian.mechanics.holonomic",
    "ImplicitReducedSystem": "pfaffian.mechanics.implicit_reduced",
    "ImplicitReduction": "pfaffian.mechanics.implicit",
    "KaneSystem": "pfaffian.mechanics.kane",
    "NumericModel": "pfaffian.mechanics.numeric",
    "ReducedSystem": "pfaffian.mechanics.reduction",
    "Uncertainty": "pfaffian.mechanics.uncertainty",
    "christoffel_matrix": "pfaffian.mechanics.system",
    "compile_reduced_system": "pfaffian.mechanics.numeric",
    "involutive_closure": "pfaffian.mechanics.lie",
    "lie_bracket": "pfaffian.mechanics.lie",
    "reduce_implicit": "pfaffian.mechanics.implicit_reduced",
    "reduce_system": "pfaffian.mechanics.reduction",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = [
    "Classification",
    "Closure",
    "ConstrainedSystem",
    "HolonomicConstraint",
    "ImplicitReducedSystem",
    "ImplicitReduction",
    "KaneSystem",
    "NumericModel",
    "ReducedSystem",
    "Uncertainty",
    "christoffel_matrix",
    "compile_reduced_system",
    "involutive_closure",
    "lie_bracket",
    "reduce_implicit",
    "reduce_system",
]
