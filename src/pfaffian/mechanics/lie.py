"""Lie brackets and the involutive closure of a distribution (paper Sec. II and V).

The involutive closure D̄ of D = im N̂ decides how many constraints are holonomic:
if dim D̄ = n = n̂ − p then p constraints are holonomic and m = r − p nonholonomic.

Two independent decisions of the dimension are reported:

* **numeric** – the brackets are built symbolically and evaluated in double precision at
  random sample points; the rank is read off the singular values;
* **certified** – an exact lower bound (the rank of the symbolic basis evaluated at an exact
  rational point with 60-digit arithmetic, so that a non-zero minor proves the rank) and an
  exact upper bound (n̂ minus the number of independent *closed* 1-forms in the row space
  of Â, each verified symbolically; a closed 1-form that annihilates D annihilates every
  bracket of D, so it annihilates D̄). When both bounds meet, the dimension is proved.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mpmath
import numpy as np
import sympy as sp

from pfaffian.mechanics.sampling import SamplePoints, numeric_rank, rational_point

#: Decimal digits used for the exact-point rank decision.
CERTIFY_DIGITS = 60


def lie_derivative(phi: sp.Expr, v: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Expr:
    """Lie derivative of a function along a vector field, L_v φ = Σᵢ (∂φ/∂xᵢ) vᵢ (eq. 20).

    Terms where vᵢ = 0 or φ does not depend on xᵢ are skipped, which keeps the derivatives of
    large drifts (the rover's has rows of ~10⁴ operations) cheap.

    Parameters
    ----------
    phi : sympy.Expr
        The function φ(x).
    v : sympy.MatrixBase
        Column vector field over ``coordinates``.
    coordinates : sequence of sympy.Symbol
        The coordinates x.

    Returns
    -------
    sympy.Expr
        L_v φ (exactly ``0`` when φ does not depend on any coordinate along which v is
        non-zero).
    """
    phi = sp.sympify(phi)
    free = phi.free_symbols
    terms = [
        sp.diff(phi, x) * vi
        for x, vi in zip(coordinates, sp.Matrix(v), strict=True)
        if vi != 0 and x in free
    ]
    return sp.Add(*terms) if terms else sp.S.Zero


def lie_bracket(f: sp.MatrixBase, g: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Matrix:
    """Lie bracket of two vector fields, eq. (14): [f, g] = (∂g/∂x) f − (∂f/∂x) g.

    Parameters
    ----------
    f, g : sympy.MatrixBase
        Column vector fields over ``coordinates``.
    coordinates : sequence of sympy.Symbol
        The coordinates x.

    Returns
    -------
    sympy.Matrix
        The bracket, a column vector field.
    """
    f, g = sp.Matrix(f), sp.Matrix(g)
    return sp.Matrix(
        [
            lie_derivative(g[i], f, coordinates) - lie_derivative(f[i], g, coordinates)
            for i in range(f.rows)
        ]
    )


@dataclass
class Closure:
    """The involutive closure of a distribution.

    Parameters
    ----------
    basis : list of sympy.Matrix
        Vector fields spanning D̄; the first ones are the generators of D.
    labels : list of str
        A name for each basis field, e.g. ``"N1"``, ``"[N1,N2]"``.
    numeric_ranks : list of int
        Rank of the basis at each sample point (float64 singular values).
    ambient_dimension : int
        n̂, the dimension of the space.
    certified_lower : int or None
        Rank proved at an exact rational point (60 digits), if computed.
    certified_upper : int or None
        n̂ minus the number of proved independent closed annihilating 1-forms, if computed.
    """

    basis: list[sp.Matrix]
    labels: list[str]
    numeric_ranks: list[int]
    ambient_dimension: int
    certified_lower: int | None = None
    certified_upper: int | None = None

    @property
    def numeric_dimension(self) -> int:
        """Generic rank of D̄ at the sample points (the maximum over the points)."""
        return max(self.numeric_ranks)

    @property
    def constant_rank(self) -> bool:
        """Whether D̄ had the same rank at every sample point."""
        return min(self.numeric_ranks) == max(self.numeric_ranks)

    @property
    def certified_dimension(self) -> int | None:
        """The proved dimension, when the exact lower and upper bounds meet."""
        if self.certified_lower is not None and self.certified_lower == self.certified_upper:
            return self.certified_lower
        return None


def _generic_rank(columns: list[np.ndarray]) -> list[int]:
    """Rank at each point of the stacked columns (``columns[k]`` has shape (points, n))."""
    stacked = np.stack(columns, axis=-1)
    return [numeric_rank(m) for m in stacked]


def involutive_closure(
    generators: Sequence[sp.MatrixBase],
    coordinates: Sequence[sp.Symbol],
    points: SamplePoints,
    labels: Sequence[str] | None = None,
    max_rounds: int = 10,
) -> Closure:
    """Involutive closure of the span of ``generators``.

    Iterated brackets are added while they raise the generic rank at the sample points; the
    loop stops when a whole round of brackets between the basis fields adds nothing (then the
    span is involutive at the points) or the rank reaches the ambient dimension.

    Parameters
    ----------
    generators : sequence of sympy.MatrixBase
        Column vector fields spanning D (for D = im N̂, the columns of N̂).
    coordinates : sequence of sympy.Symbol
        Coordinates of the space.
    points : SamplePoints
        Sample points over ``coordinates`` for the numeric rank decisions.
    labels : sequence of str, optional
        Names of the generators (default ``"N1"``, ``"N2"``, ...).
    max_rounds : int, optional
        Safety bound on the number of bracket rounds.

    Returns
    -------
    Closure
        Basis of D̄ with the numeric ranks (certification is added by the caller, which knows
        the constraint rows).
    """
    n = len(coordinates)
    basis = [sp.Matrix(g) for g in generators]
    names = list(labels) if labels is not None else [f"N{k + 1}" for k in range(len(basis))]
    values = [points.evaluate(b)[:, :, 0] for b in basis]
    ranks = _generic_rank(values)
    if max(ranks) < len(basis):
        raise ValueError("the generators are linearly dependent at every sample point")
    newest = list(range(len(basis)))
    examined: set[tuple[int, int]] = set()
    for _ in range(max_rounds):
        added: list[int] = []
        for i in range(len(basis)):
            for j in newest:
                pair = (min(i, j), max(i, j))
                if i == j or pair in examined or max(ranks) == n:
                    continue
                examined.add(pair)
                candidate = lie_bracket(basis[pair[0]], basis[pair[1]], coordinates)
                value = points.evaluate(candidate)[:, :, 0]
                trial = _generic_rank([*values, value])
                if max(trial) > max(ranks):
                    basis.append(candidate)
                    names.append(f"[{names[pair[0]]},{names[pair[1]]}]")
                    values.append(value)
                    ranks = trial
                    added.append(len(basis) - 1)
        if not added:
            break
        newest = added
    return Closure(basis, names, ranks, n)


def certified_rank_at_rational_point(
    columns: Sequence[sp.MatrixBase],
    coordinates: Sequence[sp.Symbol],
    parameters: dict[sp.Symbol, float],
    seed: int = 1,
) -> int:
    """Rank of a symbolic matrix at an exact rational point, with 60-digit arithmetic.

    The coordinates and parameters are replaced by exact rationals, each entry is evaluated
    with sympy's adaptive-precision ``evalf`` and the singular values are computed with
    mpmath. A singular value far above the working precision proves a non-zero minor, so the
    result is a proved lower bound of the generic rank.

    Parameters
    ----------
    columns : sequence of sympy.MatrixBase
        Column vectors of the matrix.
    coordinates : sequence of sympy.Symbol
        Variables to replace by a random rational point in (−1, 1).
    parameters : dict
        Parameter values, replaced by the nearest rational with denominator ≤ 10⁶.
    seed : int, optional
        Seed of the rational point.

    Returns
    -------
    int
        The rank at that point.
    """
    subs = rational_point(coordinates, parameters, seed)
    matrix = sp.Matrix.hstack(*[sp.Matrix(c) for c in columns])
    with mpmath.workdps(CERTIFY_DIGITS):
        entries = [
            [
                mpmath.mpf(str(sp.N(matrix[i, j].xreplace(subs), CERTIFY_DIGITS)))
                for j in range(matrix.cols)
            ]
            for i in range(matrix.rows)
        ]
        singular = mpmath.svd_r(mpmath.matrix(entries), compute_uv=False)
        values = [abs(s) for s in singular]
        if not values or max(values) == 0:
            return 0
        threshold = max(values) * mpmath.mpf(10) ** (-(CERTIFY_DIGITS // 2))
        return int(sum(1 for s in values if s > threshold))
