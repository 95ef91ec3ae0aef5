"""``sympy.physics.mechanics`` models with configuration constraints, as implicit reductions.

The ``KanesMethod`` way of stating a holonomic constraint — ``q_dependent`` coordinates and
``configuration_constraints`` f(q) = 0 — is accepted here: the description is built by
:func:`pfaffian.interop.sympy_mechanics.from_mechanics`, the time derivatives of the
configuration constraints are added to the velocity constraints unless the given rows
already contain them, and the dependent coordinates are solved by Newton's method
(:class:`~pfaffian.mechanics.implicit.ImplicitReduction`). The independent rates (``u_ind``
when the speeds are the coordinate rates) become the quasi-velocities η.

Here the velocities are the coordinate rates. Generalized speeds without coordinates (a
wheel rate with no wheel angle), ``u_dependent`` and ``u_auxiliary``, and models whose
kinematics already embed a rolling constraint (no contact-point coordinates, as in sympy's
own bicycle test, where only a constrained kinetic energy exists and Lagrange's equations do
not hold) are reduced in Kane form by :func:`pfaffian.interop.kane_mechanics.from_kane`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import sympy as sp
from sympy.physics.mechanics import ReferenceFrame, dynamicsymbols

from pfaffian.errors import ValidationError
from pfaffian.interop.sympy_mechanics import from_mechanics, plain_symbols
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.mechanics.sampling import numeric_rank

__all__ = ["implicit_from_mechanics"]


def _rows_contain(
    rows: list[sp.Expr],
    extra: sp.Expr,
    coordinates: Sequence[sp.Expr],
    parameters: Mapping[sp.Symbol, float] | None,
) -> bool:
    """Whether ``extra`` (linear in the rates) is a combination of ``rows`` at a random point."""
    if not rows:
        return False
    rates = [c.diff(dynamicsymbols._t) for c in coordinates]
    matrix = plain_symbols(sp.Matrix([*rows, extra]).jacobian(rates), coordinates)
    rng = np.random.default_rng(7)
    values = {s: rng.uniform(-0.5, 0.5) for s in matrix.free_symbols}
    values.update({sp.sympify(k): v for k, v in dict(parameters or {}).items()})
    numeric = np.array(matrix.subs(values).evalf(), dtype=float)
    return numeric_rank(numeric) == numeric_rank(numeric[:-1])


def implicit_from_mechanics(
    coordinates: Sequence[sp.Expr],
    frame: ReferenceFrame,
    bodies: Sequence[object],
    *,
    q_dependent: Sequence[sp.Expr],
    configuration_constraints: Sequence[sp.Expr],
    independent_rates: Sequence[sp.Expr],
    velocity_constraints: Sequence[object] = (),
    initial: Sequence[float] | None = None,
    parameters: Mapping[sp.Symbol, float] | None = None,
    **options: Any,
) -> ImplicitReduction:
    """Reduce a ``sympy.physics.mechanics`` model with configuration constraints.

    Parameters
    ----------
    coordinates : sequence of dynamicsymbols
        All coordinates q̂(t), dependent ones included.
    frame : ReferenceFrame
        The inertial frame.
    bodies : sequence of RigidBody or Particle
        The bodies.
    q_dependent : sequence of dynamicsymbols
        The coordinates solved from the configuration constraints.
    configuration_constraints : sequence of sympy.Expr
        f(q(t)) = 0, one per dependent coordinate.
    independent_rates : sequence of sympy.Expr
        The rates q'(t) chosen as quasi-velocities (n̂ − r of them after the derivatives of
        the configuration constraints are added).
    velocity_constraints : sequence of sympy.Expr, optional
        The other velocity constraints (linear and homogeneous in q'(t)).
    initial : sequence of float, optional
        Starting values of the dependent coordinates for Newton's method.
    parameters : Mapping[sympy.Symbol, float], optional
        Values of every other symbol (as for :func:`from_mechanics`).
    **options
        Every other keyword of :func:`~pfaffian.interop.sympy_mechanics.from_mechanics`
        (``loads``, ``inputs``, ``input_directions``, ``potential``, ``parameters``, ...).

    Returns
    -------
    ImplicitReduction
        The numerically reduced model.

    Raises
    ------
    ValidationError
        Naming ``q_dependent``, ``configuration_constraints`` or ``independent_rates``, and
        every error of :func:`from_mechanics` and :class:`ImplicitReduction`.
    """
    t = dynamicsymbols._t
    q = tuple(coordinates)
    dependent = tuple(q_dependent)
    constraints = [sp.sympify(f) for f in configuration_constraints]
    if len(constraints) != len(dependent) or not dependent:
        raise ValidationError(
            "configuration_constraints",
            f"has {len(constraints)} entries for {len(dependent)} dependent coordinates",
            "one configuration constraint per entry of q_dependent, at least one",
        )
    missing = [d for d in dependent if d not in q]
    if missing:
        raise ValidationError("q_dependent", f"{missing} are not coordinates")
    for k, f in enumerate(constraints):
        if f.atoms(sp.Derivative):
            raise ValidationError(
                f"configuration_constraints[{k}]", "depends on rates", "f(q) without q'(t)"
            )
    rows = [sp.sympify(c) for c in velocity_constraints]
    for f in constraints:
        derivative = f.diff(t)
        if not _rows_contain(rows, derivative, q, parameters):
            rows.append(derivative)
    system = from_mechanics(
        q, frame, bodies, velocity_constraints=rows, parameters=parameters, **options
    )
    known_rates = [c.diff(t) for c in q]
    unknown = [r for r in independent_rates if r not in known_rates]
    if unknown:
        raise ValidationError(
            "independent_rates", f"{unknown} are not rates of the coordinates", "q'(t) entries"
        )
    plain_rates = [plain_symbols(r, q) for r in independent_rates]
    return ImplicitReduction(
        system,
        holonomic=[plain_symbols(f, q) for f in constraints],
        dependent=[plain_symbols(d, q) for d in dependent],
        quasi_velocities=plain_rates,
        initial=initial,
    )
