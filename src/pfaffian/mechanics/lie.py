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

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace

import mpmath
import numpy as np
import sympy as sp

from pfaffian.mechanics.sampling import SamplePoints, numeric_rank, rational_point

#: Decimal digits used for the exact-point rank decision.
CERTIFY_DIGITS = 60


#: q_d and ∂q_d/∂x at points: ``solve(points) -> (q_d, gradient)``, shapes (k, p), (k, p, n).
DependentSolver = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True, eq=False)
class TotalDerivative:
    """The derivative along coordinates x of functions f(x, q_d(x)), by the chain rule.

    When the dependent coordinates q_d of an implicit ι_Q (φ(q, q_d) = 0) stay symbols in
    an expression, its derivative along the coordinates is the total one (eq. 5, implicit
    function theorem):

        d f/d x_k = ∂f/∂x_k + Σ_d ∂f/∂q_d ∂q_d/∂x_k,   ∂q_d/∂q = −(∂φ/∂q_d)⁻¹ ∂φ/∂q.

    With no dependent coordinates (an explicit ι_Q) every method is the plain partial
    derivative of sympy, so the analyses give the same expressions either way.

    Parameters
    ----------
    coordinates : tuple of sympy.Symbol
        x, the coordinates derivatives are taken along (q, or the state [q, η]).
    dependent : tuple of sympy.Symbol, optional
        q_d, symbols standing for functions of x.
    gradient : sympy.Matrix, optional
        ∂q_d/∂x, p×len(x), over (x, q_d).
    solve : callable, optional
        ``solve(points) -> (q_d, ∂q_d/∂x)`` at real points over x, shapes (k, p) and
        (k, p, len(x)): the numeric ι_Q (required when ``dependent`` is not empty).
    """

    coordinates: tuple[sp.Symbol, ...]
    dependent: tuple[sp.Symbol, ...] = ()
    gradient: sp.Matrix = field(default_factory=lambda: sp.zeros(0, 0))
    solve: DependentSolver | None = None

    def __post_init__(self) -> None:
        if self.dependent and (
            self.gradient.shape != (len(self.dependent), len(self.coordinates))
            or self.solve is None
        ):
            raise ValueError("dependent coordinates need a p×n gradient and a solver")

    @staticmethod
    def of(coordinates: Coordinates) -> TotalDerivative:
        """The operator itself, or the plain partial derivative along a list of symbols.

        Parameters
        ----------
        coordinates : TotalDerivative or sequence of sympy.Symbol
            What a function of this module accepts as its coordinates.

        Returns
        -------
        TotalDerivative
            ``coordinates`` if it is one, else one without dependent coordinates.
        """
        if isinstance(coordinates, TotalDerivative):
            return coordinates
        return TotalDerivative(tuple(coordinates))

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        """(x, q_d): every symbol an expression over these coordinates may hold."""
        return (*self.coordinates, *self.dependent)

    def substituted(self, values: dict[sp.Symbol, sp.Expr]) -> TotalDerivative:
        """The same operator with parameter values substituted in ∂q_d/∂x.

        Parameters
        ----------
        values : dict
            ``{parameter: value}``.

        Returns
        -------
        TotalDerivative
            ``self`` when there is nothing to substitute.
        """
        if not self.dependent:
            return self
        return replace(self, gradient=self.gradient.xreplace(values))

    def depends(self, free: set[sp.Basic], k: int) -> bool:
        """Whether an expression with these free symbols can vary along x_k (through q_d too).

        Parameters
        ----------
        free : set of sympy.Basic
            The free symbols of f(x, q_d).
        k : int
            Index of the coordinate.

        Returns
        -------
        bool
            ``False`` only if d f/d x_k ≡ 0 by the free symbols.
        """
        if self.coordinates[k] in free:
            return True
        return any(d in free and self.gradient[i, k] != 0 for i, d in enumerate(self.dependent))

    def diff(self, expression: sp.Expr, k: int) -> sp.Expr:
        """d f/d x_k = ∂f/∂x_k + Σ_d ∂f/∂q_d ∂q_d/∂x_k.

        Parameters
        ----------
        expression : sympy.Expr
            f(x, q_d).
        k : int
            Index of the coordinate.

        Returns
        -------
        sympy.Expr
            The total derivative (``sp.diff`` without dependent coordinates).
        """
        result = sp.diff(expression, self.coordinates[k])
        for i, d in enumerate(self.dependent):
            if self.gradient[i, k] != 0 and d in expression.free_symbols:
                result += sp.diff(expression, d) * self.gradient[i, k]
        return result

    def jacobian(self, matrix: sp.MatrixBase) -> sp.Matrix:
        """The total Jacobian d X/d x of a column (or row) of functions.

        Parameters
        ----------
        matrix : sympy.MatrixBase
            X(x, q_d), a vector.

        Returns
        -------
        sympy.Matrix
            len(X)×len(x) (``Matrix.jacobian`` without dependent coordinates).
        """
        matrix = sp.Matrix(matrix)
        x = sp.Matrix(self.coordinates)
        if not self.dependent:
            return matrix.jacobian(x)
        return matrix.jacobian(x) + matrix.jacobian(sp.Matrix(self.dependent)) * self.gradient

    def hessian(self, expression: sp.Expr) -> sp.Matrix:
        """The total second derivatives d²f/dx_i dx_j (``sympy.hessian`` without q_d).

        Parameters
        ----------
        expression : sympy.Expr
            f(x, q_d).

        Returns
        -------
        sympy.Matrix
            Symmetric, len(x)×len(x).
        """
        if not self.dependent:
            return sp.hessian(expression, self.coordinates)
        n = len(self.coordinates)
        result = sp.zeros(n, n)
        for i in range(n):
            first = self.diff(expression, i)
            for j in range(i, n):
                result[i, j] = result[j, i] = self.diff(first, j)
        return result


#: What the functions of this module accept as coordinates: symbols or the total derivative.
Coordinates = TotalDerivative | Sequence[sp.Symbol]


def lie_derivative(phi: sp.Expr, v: sp.MatrixBase, coordinates: Coordinates) -> sp.Expr:
    """Lie derivative of a function along a vector field, L_v φ = Σᵢ (dφ/dxᵢ) vᵢ (eq. 20).

    Terms where vᵢ = 0 or φ does not depend on xᵢ are skipped, which keeps the derivatives of
    large drifts (the rover's has rows of ~10⁴ operations) cheap. With a
    :class:`TotalDerivative` the derivatives are total (dependent coordinates follow x).

    Parameters
    ----------
    phi : sympy.Expr
        The function φ(x).
    v : sympy.MatrixBase
        Column vector field over ``coordinates``.
    coordinates : TotalDerivative or sequence of sympy.Symbol
        The coordinates x.

    Returns
    -------
    sympy.Expr
        L_v φ (exactly ``0`` when φ does not depend on any coordinate along which v is
        non-zero).
    """
    phi = sp.sympify(phi)
    chart = TotalDerivative.of(coordinates)
    v = sp.Matrix(v)
    if v.rows != len(chart.coordinates):
        raise ValueError(f"a field of {v.rows} entries over {len(chart.coordinates)} coordinates")
    free = phi.free_symbols
    terms = [
        chart.diff(phi, k) * vi for k, vi in enumerate(v) if vi != 0 and chart.depends(free, k)
    ]
    return sp.Add(*terms) if terms else sp.S.Zero


def lie_bracket(f: sp.MatrixBase, g: sp.MatrixBase, coordinates: Coordinates) -> sp.Matrix:
    """Lie bracket of two vector fields, eq. (14): [f, g] = (dg/dx) f − (df/dx) g.

    Parameters
    ----------
    f, g : sympy.MatrixBase
        Column vector fields over ``coordinates``.
    coordinates : TotalDerivative or sequence of sympy.Symbol
        The coordinates x (total derivatives with dependent coordinates).

    Returns
    -------
    sympy.Matrix
        The bracket, a column vector field.
    """
    f, g = sp.Matrix(f), sp.Matrix(g)
    chart = TotalDerivative.of(coordinates)
    return sp.Matrix(
        [lie_derivative(g[i], f, chart) - lie_derivative(f[i], g, chart) for i in range(f.rows)]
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
