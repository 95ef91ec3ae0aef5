"""Describe, reduce and compile mechanical systems with Pfaffian constraints (Sec. II).

* :class:`ConstrainedSystem` – the description (eqs 1–2): coordinates, kinetic energy or
  mass matrix, potential, constraint rows, inputs, disturbance directions;
* :func:`reduce_system` – involutive closure, holonomic/nonholonomic classification,
  restriction ι_Q, quasi-velocities and the reduced dynamics (eqs 3–10);
* :class:`NumericModel` – compiled kernels (``reduce_system(...).numeric()``);
* :class:`ImplicitReduction` – the reduced dynamics evaluated numerically, with holonomic
  constraints that have no closed-form solution kept as implicit coordinates.
"""

from pfaffian.mechanics.holonomic import HolonomicConstraint
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.mechanics.lie import Closure, involutive_closure, lie_bracket
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.mechanics.reduction import Classification, ReducedSystem, reduce_system
from pfaffian.mechanics.system import ConstrainedSystem, christoffel_matrix

__all__ = [
    "Classification",
    "Closure",
    "ConstrainedSystem",
    "HolonomicConstraint",
    "ImplicitReduction",
    "NumericModel",
    "ReducedSystem",
    "christoffel_matrix",
    "involutive_closure",
    "lie_bracket",
    "reduce_system",
]
