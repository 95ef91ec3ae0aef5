"""Holonomic constraints: detection, verification and the inclusion map ι_Q (Sec. II).

A combination ω = λᵀÂ of the constraint rows with *constant* coefficients λ that is a
closed 1-form (dω = 0) is exact on a simply connected chart: ω = dφ, and φ(q̂) = const is a
holonomic constraint. Closedness is linear in λ, so all such combinations are found at once
as a null space (numerically at sample points, then rationalised and verified exactly).
Because ω annihilates D = ker Â by construction and is closed, it also annihilates every
Lie bracket of D, i.e. the involutive closure D̄.

The potential φ is integrated with sympy where it can; combinations whose potential sympy
cannot find in real closed form are reported, and the user supplies the function (or the
inclusion map) instead, which is then verified.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.sampling import SamplePoints, max_abs_at, numeric_rank

#: Tolerance of the numeric closedness null space (relative singular value).
NULLSPACE_RTOL = 1e-9


@dataclass(frozen=True)
class HolonomicConstraint:
    """A holonomic constraint φ(q̂) = 0 (integration constant zero, Assumption 12).

    Parameters
    ----------
    function : sympy.Expr
        φ(q̂), with φ(0) = 0.
    combination : tuple of sympy.Rational or None
        The constant coefficients λ with dφ = λᵀÂ, when the constraint was detected from the
        rows of Â; ``None`` when it was given by the user.
    source : str
        ``"detected"`` or ``"given"``.
    """

    function: sp.Expr
    combination: tuple[sp.Rational, ...] | None
    source: str

    def describe(self) -> str:
        """One line for reports, e.g. ``"theta - R*(phi_R - phi_L)/(2*c) = 0 (detected)"``.

        Returns
        -------
        str
            The constraint and where it came from.
        """
        return f"{sp.sstr(self.function)} = 0 ({self.source})"


@dataclass(frozen=True)
class ClosedCombination:
    """A closed constant-coefficient combination of the constraint rows.

    Parameters
    ----------
    coefficients : tuple of sympy.Expr
        λ, one per row of Â, scaled so that the first constant component of ω is one.
    form : sympy.Matrix
        ω = λᵀÂ as a row vector.
    potential : sympy.Expr or None
        φ with dφ = ω and φ(0) = 0, or ``None`` if sympy found no real closed form.
    """

    coefficients: tuple[sp.Expr, ...]
    form: sp.Matrix
    potential: sp.Expr | None


def exterior_derivative(form: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Matrix:
    """Components ``∂ω_j/∂q_i − ∂ω_i/∂q_j`` (i < j) of dω for a 1-form ω.

    Parameters
    ----------
    form : sympy.MatrixBase
        Row (or column) vector of the components ω_i.
    coordinates : sequence of sympy.Symbol
        Coordinates q.

    Returns
    -------
    sympy.Matrix
        Column vector of the n(n−1)/2 components; zero iff ω is closed.
    """
    w = list(sp.Matrix(form))
    n = len(coordinates)
    return sp.Matrix(
        [
            w[j].diff(coordinates[i]) - w[i].diff(coordinates[j])
            for i in range(n)
            for j in range(i + 1, n)
        ]
    )


def _rationalise(vector: np.ndarray) -> tuple[sp.Rational, ...]:
    """Nearest small rationals to a numeric vector (largest entry scaled to one)."""
    scale = vector[np.argmax(np.abs(vector))]
    return tuple(sp.nsimplify(float(v / scale), rational=True, tolerance=1e-8) for v in vector)


def _rref_rows(basis: np.ndarray) -> np.ndarray:
    """Reduced row echelon form of a numeric row basis (partial pivoting)."""
    rows = basis.copy()
    pivot_row = 0
    for col in range(rows.shape[1]):
        if pivot_row == rows.shape[0]:
            break
        k = pivot_row + int(np.argmax(np.abs(rows[pivot_row:, col])))
        if abs(rows[k, col]) < 1e-9:
            continue
        rows[[pivot_row, k]] = rows[[k, pivot_row]]
        rows[pivot_row] /= rows[pivot_row, col]
        for other in range(rows.shape[0]):
            if other != pivot_row:
                rows[other] -= rows[other, col] * rows[pivot_row]
        pivot_row += 1
    return rows[:pivot_row]


def potential_of(form: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Expr | None:
    """Potential φ of a closed 1-form with φ(0) = 0, or ``None`` if none is found.

    Integrates coordinate by coordinate with sympy and accepts the result only if it is real
    (no ``I``), contains no unevaluated integral, and ``dφ = ω`` holds exactly.

    Parameters
    ----------
    form : sympy.MatrixBase
        Components of the closed 1-form.
    coordinates : sequence of sympy.Symbol
        Coordinates.

    Returns
    -------
    sympy.Expr or None
        The potential, or ``None``.
    """
    w = list(sp.Matrix(form))
    phi = sp.S.Zero
    for q, component in zip(coordinates, w, strict=True):
        rest = sp.simplify(component - phi.diff(q))
        if rest == 0:
            continue
        term = sp.integrate(rest, q)
        if term.has(sp.Integral) or term.has(sp.I):
            return None
        phi = phi + term
    phi = sp.simplify(phi - phi.xreplace({q: 0 for q in coordinates}))
    residual = [sp.simplify(phi.diff(q) - c) for q, c in zip(coordinates, w, strict=True)]
    return phi if all(r == 0 for r in residual) else None


def closed_combinations(
    constraints: sp.MatrixBase,
    coordinates: Sequence[sp.Symbol],
    points: SamplePoints,
) -> list[ClosedCombination]:
    """All closed constant-coefficient combinations of the rows of Â.

    The conditions dω = 0 are stacked at the sample points, the null space gives the
    coefficient vectors, which are put in reduced row echelon form, rationalised and then
    verified to be closed exactly (symbolically).

    Parameters
    ----------
    constraints : sympy.MatrixBase
        Â(q̂), r×n̂.
    coordinates : sequence of sympy.Symbol
        q̂.
    points : SamplePoints
        Sample points over the coordinates.

    Returns
    -------
    list of ClosedCombination
        One entry per independent closed combination (verified exactly).
    """
    r = constraints.rows
    derivatives = [exterior_derivative(constraints.row(k), coordinates) for k in range(r)]
    stacked = sp.Matrix.hstack(*derivatives)  # pairs × r, linear in λ
    values = points.evaluate(stacked)
    conditions = values.reshape(-1, r)
    if conditions.size and np.max(np.abs(conditions)) > 0:
        _, singular, vt = np.linalg.svd(conditions)
        tol = NULLSPACE_RTOL * max(singular[0], 1.0)
        rank = int(np.sum(singular > tol))
        null = vt[rank:]
    else:
        null = np.eye(r)
    if null.shape[0] == 0:
        return []
    found: list[ClosedCombination] = []
    for row in _rref_rows(null):
        coefficients = _rationalise(row)
        form = sum(
            (c * constraints.row(k) for k, c in enumerate(coefficients) if c != 0),
            sp.zeros(1, constraints.cols),
        )
        if any(sp.simplify(e) != 0 for e in exterior_derivative(form, coordinates)):
            continue  # the rational guess did not hold exactly
        scale = _leading_constant(form, coordinates)
        potential = potential_of(form / scale, coordinates)
        found.append(
            ClosedCombination(tuple(c / scale for c in coefficients), form / scale, potential)
        )
    return found


def _leading_constant(form: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Expr:
    """First component of ω that is constant in the coordinates (1 if none), for scaling."""
    for component in form:
        if component != 0 and component.free_symbols.isdisjoint(coordinates):
            return component
    return sp.S.One


def check_given_constraints(
    functions: Sequence[sp.Expr],
    constraints: sp.MatrixBase,
    null_basis: sp.MatrixBase,
    coordinates: Sequence[sp.Symbol],
    points: SamplePoints,
) -> None:
    """Verify user-supplied holonomic constraint functions φ_i(q̂).

    Each dφ_i must annihilate D = im N̂ (equivalently lie in the row space of Â) — checked
    symbolically, and at the sample points — and the differentials must be independent.
    Because dφ_i is exact, annihilating D implies annihilating D̄.

    Parameters
    ----------
    functions : sequence of sympy.Expr
        The φ_i.
    constraints : sympy.MatrixBase
        Â(q̂).
    null_basis : sympy.MatrixBase
        N̂(q̂) with Â N̂ = 0.
    coordinates : sequence of sympy.Symbol
        q̂.
    points : SamplePoints
        Sample points over the coordinates.

    Raises
    ------
    ValidationError
        If a differential does not annihilate D or the differentials are dependent.
    """
    x = sp.Matrix(coordinates)
    gradients = [sp.Matrix([sp.sympify(f)]).jacobian(x) for f in functions]
    for k, gradient in enumerate(gradients):
        along = gradient * null_basis
        if max_abs_at(points, along) > 1e-9 or any(sp.simplify(e) != 0 for e in along):
            raise ValidationError(
                f"holonomic[{k}]",
                f"dφ of {sp.sstr(functions[k])} does not annihilate the admissible velocities "
                "(it is not a combination of the constraint rows)",
                "φ with dφ in the row space of Â",
            )
        if functions[k].xreplace({q: 0 for q in coordinates}) != 0:
            raise ValidationError(
                f"holonomic[{k}]",
                "is not zero at q̂ = 0",
                "integration constant zero (Assumption 12)",
            )
    if gradients:
        stacked = points.evaluate(sp.Matrix.vstack(*gradients))
        if min(numeric_rank(m) for m in stacked) < len(gradients):
            raise ValidationError("holonomic", "the given constraint functions are not independent")


def solve_inclusion(
    functions: Sequence[sp.Expr],
    coordinates: Sequence[sp.Symbol],
    eliminate: Sequence[sp.Symbol] | None = None,
) -> tuple[tuple[sp.Symbol, ...], sp.Matrix]:
    """Inclusion map ι_Q: solve φ(q̂) = 0 for ``p`` eliminated coordinates.

    Parameters
    ----------
    functions : sequence of sympy.Expr
        The p holonomic constraint functions.
    coordinates : sequence of sympy.Symbol
        q̂.
    eliminate : sequence of sympy.Symbol, optional
        The p coordinates to express through the others. By default, for each constraint in
        turn, the last coordinate in which it is linear with a constant coefficient.

    Returns
    -------
    restricted : tuple of sympy.Symbol
        The kept coordinates q, in the order of q̂.
    inclusion : sympy.Matrix
        ι_Q(q), a column of n̂ expressions in q.

    Raises
    ------
    ValidationError
        If the chosen coordinates cannot be solved for uniquely.
    """
    funcs = [sp.sympify(f) for f in functions]
    if eliminate is None:
        chosen: list[sp.Symbol] = []
        for k, f in enumerate(funcs):
            candidates = [
                q
                for q in reversed(coordinates)
                if q not in chosen
                and f.has(q)
                and sp.diff(f, q).free_symbols.isdisjoint(coordinates)
                and sp.diff(f, q) != 0
            ]
            if not candidates:
                raise ValidationError(
                    f"holonomic[{k}]",
                    f"no coordinate can be eliminated automatically from {sp.sstr(f)} = 0",
                    "pass `eliminate=`, an explicit inclusion map, or keep the coordinate "
                    "implicit with pfaffian.mechanics.ImplicitReduction",
                )
            chosen.append(candidates[0])
        eliminate = chosen
    eliminate = tuple(eliminate)
    if len(eliminate) != len(funcs) or len(set(eliminate)) != len(eliminate):
        raise ValidationError(
            "eliminate",
            f"lists {len(eliminate)} coordinates for {len(funcs)} holonomic constraints",
            "one distinct coordinate per holonomic constraint",
        )
    unknown = [q for q in eliminate if q not in coordinates]
    if unknown:
        raise ValidationError("eliminate", f"{unknown} are not coordinates")
    if not funcs:
        return tuple(coordinates), sp.Matrix(list(coordinates))
    try:
        solutions = sp.solve(funcs, list(eliminate), dict=True)
    except NotImplementedError:
        raise ValidationError(
            "eliminate",
            f"sympy cannot solve {sp.sstr(funcs)} = 0 for {list(eliminate)} in closed form",
            "coordinates with a closed-form solution; otherwise keep them as implicit "
            "coordinates: pfaffian.mechanics.ImplicitReduction(system, holonomic=[...], "
            f"dependent={list(eliminate)}, quasi_velocities=[...]) solves them by Newton's method",
        ) from None
    if len(solutions) != 1 or set(solutions[0]) != set(eliminate):
        raise ValidationError(
            "eliminate",
            f"the holonomic constraints do not give a unique solution for {list(eliminate)}",
            "coordinates that the constraints determine uniquely",
        )
    solution = solutions[0]
    restricted = tuple(q for q in coordinates if q not in eliminate)
    inclusion = sp.Matrix([solution.get(q, q) for q in coordinates])
    return restricted, inclusion


def check_inclusion(
    inclusion: sp.MatrixBase,
    restricted: Sequence[sp.Symbol],
    functions: Sequence[sp.Expr],
    closure_basis: Sequence[sp.MatrixBase],
    coordinates: Sequence[sp.Symbol],
    points: SamplePoints,
) -> None:
    """Verify that ι_Q parameterises an integral manifold of D̄ through q̂ = 0.

    Checks: φ_i(ι_Q(q)) ≡ 0 symbolically; J = ∂ι_Q/∂q has full column rank n; and D̄ at
    ι_Q(q) lies in im J (so the image of ι_Q is tangent to D̄, i.e. it is the maximal integral
    manifold), at sample points of Q.

    Parameters
    ----------
    inclusion : sympy.MatrixBase
        ι_Q(q), n̂ entries.
    restricted : sequence of sympy.Symbol
        q.
    functions : sequence of sympy.Expr
        The holonomic constraint functions φ_i(q̂).
    closure_basis : sequence of sympy.MatrixBase
        Vector fields spanning D̄ over q̂.
    coordinates : sequence of sympy.Symbol
        q̂.
    points : SamplePoints
        Sample points over ``restricted``.

    Raises
    ------
    ValidationError
        If any check fails.
    """
    substitution = dict(zip(coordinates, inclusion, strict=True))
    for f in functions:
        if sp.simplify(sp.sympify(f).xreplace(substitution)) != 0:
            raise ValidationError(
                "inclusion",
                f"does not satisfy the holonomic constraint {sp.sstr(f)} = 0",
                "ι_Q(q) on the constraint manifold",
            )
    J = sp.Matrix(inclusion).jacobian(sp.Matrix(restricted))
    n = len(restricted)
    closure_on_q = sp.Matrix.hstack(*[sp.Matrix(b).xreplace(substitution) for b in closure_basis])
    for value_J, value_closure in zip(
        points.evaluate(J), points.evaluate(closure_on_q), strict=True
    ):
        if numeric_rank(value_J) < n:
            raise ValidationError("inclusion", "its Jacobian J is rank deficient", f"rank {n}")
        if numeric_rank(np.column_stack([value_J, value_closure])) > n:
            raise ValidationError(
                "inclusion",
                "its image is not tangent to the involutive closure D̄",
                "an integral manifold of D̄",
            )
