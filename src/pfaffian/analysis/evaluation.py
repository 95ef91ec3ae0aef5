"""Evaluate symbolic fields and their derivatives at sample states; decide ranks.

The analyses of this package build vector fields, functions and covector fields symbolically
(Lie derivatives, brackets) and decide ranks numerically at random sample states
x = [q, η]. This module holds the numeric half of that job:

* :func:`state_samples` draws sample states ("moving": random η; "at rest": η = 0);
* :class:`CompiledColumns` evaluates a list of sympy expressions at many states at once, with
  real or complex arguments (compiled by :func:`pfaffian.mechanics.codegen.array_function`,
  the generator of the compiled kernels with a numpy printer);
* :meth:`CompiledColumns.jacobian` and :meth:`CompiledColumns.derivative` differentiate
  them by the **complex step**: for an analytic φ, ∂φ/∂x · v = Im φ(x + i h v) / h + O(h²)
  with no subtractive cancellation, so with h = 1e-20 the derivative is exact to rounding.
  This replaces the symbolic differentiation of very large expressions (the rover's drift
  has ~10⁴ operations per entry; its symbolic Hessian-type derivatives would have ~10⁶).
  Expressions containing non-analytic functions (``Abs``, ``sign``, ``Piecewise``, ...) are
  differentiated symbolically instead;
* every derivative along the coordinates is the total one of
  :class:`~pfaffian.mechanics.lie.TotalDerivative` (:func:`total_derivative`): for an
  implicit ι_Q the expressions hold the dependent coordinates q_d, which
  :class:`CompiledColumns` solves at each state (Newton) and, under the complex step,
  extends to first order, q_d(x + i h v) = q_d(x) + i h (∂q_d/∂x) v;
* :func:`row_rank` decides the rank of a set of covectors (row-normalized, singular values),
  :func:`null_space_rref` gives the annihilator in reduced row-echelon form and
  :func:`direction_label` prints a constant direction as ``"psi_1 + psi_2"``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy as sp

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import array_function
from pfaffian.mechanics.lie import Coordinates, TotalDerivative
from pfaffian.mechanics.reduction import ReducedSystem
from pfaffian.mechanics.sampling import RANK_RTOL

#: Imaginary step of the complex-step derivative (dimensionless; states are O(1)).
COMPLEX_STEP = 1e-20

#: A covector whose norm is below this fraction of the largest one in the same set is zero.
ZERO_ROW_RTOL = 1e-12

#: Two reduced row-echelon bases agree (the null space is constant) within this tolerance.
CONSTANT_ATOL = 1e-8

#: Functions that are not complex-analytic: expressions with them are differentiated
#: symbolically rather than by the complex step.
NON_ANALYTIC = (
    sp.Abs,
    sp.sign,
    sp.re,
    sp.im,
    sp.arg,
    sp.conjugate,
    sp.Piecewise,
    sp.Max,
    sp.Min,
    sp.floor,
    sp.ceiling,
    sp.Heaviside,
    sp.atan2,
)


def numeric_parameters(reduced: ReducedSystem) -> dict[sp.Symbol, sp.Float]:
    """Substitution of every physical parameter by its value.

    Parameters
    ----------
    reduced : ReducedSystem
        The system whose ``system.parameters`` are used.

    Returns
    -------
    dict
        ``{symbol: sympy.Float(value)}``.
    """
    return {k: sp.Float(v) for k, v in reduced.system.parameters.items()}


@dataclass(frozen=True)
class StateSamples:
    """Sample states x = [q, η] of a reduced system, moving and at rest.

    Parameters
    ----------
    symbols : tuple of sympy.Symbol
        The state symbols x = [q, η] (eq. 9).
    moving : numpy.ndarray
        Shape ``(count, 2n − m)``: q in the coordinate ranges, η uniform in (−1, 1).
    rest : numpy.ndarray
        The same configurations with η = 0.
    n : int
        Number of configuration coordinates (the first ``n`` columns).
    """

    symbols: tuple[sp.Symbol, ...]
    moving: np.ndarray
    rest: np.ndarray
    n: int

    @property
    def count(self) -> int:
        """Number of sample states."""
        return self.moving.shape[0]


def total_derivative(reduced: ReducedSystem, coordinates: Sequence[sp.Symbol]) -> TotalDerivative:
    """The one derivative along ``coordinates`` of the analyses, parameters substituted.

    Parameters
    ----------
    reduced : ReducedSystem
        The system (its :meth:`~pfaffian.mechanics.reduction.ReducedSystem.total_derivative`).
    coordinates : sequence of sympy.Symbol
        x: the state [q, η] or q.

    Returns
    -------
    TotalDerivative
        The plain partial derivative for an explicit ι_Q; the chain rule through q_d(q)
        for an implicit one.
    """
    return reduced.total_derivative(coordinates).substituted(numeric_parameters(reduced))


def state_samples(reduced: ReducedSystem, count: int = 8, seed: int = 0) -> StateSamples:
    """Draw random sample states of the reduced system.

    q is drawn uniformly in ``system.coordinate_ranges`` (default (−1, 1)), η uniformly in
    (−1, 1); the rest states share the configurations and have η = 0.

    Parameters
    ----------
    reduced : ReducedSystem
        The system.
    count : int, optional
        Number of states (≥ 1).
    seed : int, optional
        Seed of the generator (≥ 0).

    Returns
    -------
    StateSamples
        The states.
    """
    count = checks.integer(count, "samples", minimum=1)
    seed = checks.integer(seed, "seed", minimum=0)
    rng = np.random.default_rng(seed)
    ranges = reduced.system.coordinate_ranges
    q = np.column_stack(
        [rng.uniform(*ranges.get(s, (-1.0, 1.0)), size=count) for s in reduced.coordinates]
    )
    eta = rng.uniform(-1.0, 1.0, size=(count, len(reduced.quasi_velocities)))
    return StateSamples(
        tuple(reduced.state), np.hstack([q, eta]), np.hstack([q, np.zeros_like(eta)]), q.shape[1]
    )


def is_analytic(expressions: Sequence[sp.Expr]) -> bool:
    """Whether no expression contains a non-analytic function (see :data:`NON_ANALYTIC`).

    Parameters
    ----------
    expressions : sequence of sympy.Expr
        The expressions.

    Returns
    -------
    bool
        ``True`` if the complex-step derivative applies.
    """
    return not any(e.has(*NON_ANALYTIC) for e in expressions)


class CompiledColumns:
    """A list of sympy expressions compiled for evaluation at many states.

    Parameters
    ----------
    expressions : sequence of sympy.Expr
        The expressions (parameters already substituted).
    symbols : sequence of sympy.Symbol
        Their variables, in the order of the columns of the state arrays.
    """

    def __init__(self, expressions: Sequence[sp.Expr], symbols: Coordinates) -> None:
        self.expressions = [sp.sympify(e) for e in expressions]
        self.chart = TotalDerivative.of(symbols)
        self.symbols = self.chart.coordinates
        stray = set().union(*(e.free_symbols for e in self.expressions)) - set(self.chart.symbols)
        if stray:
            raise ValidationError(
                "expressions",
                f"contain symbols {sorted(map(str, stray))} that are not state variables",
                "substitute the parameters first",
            )
        self.analytic = is_analytic(self.expressions)
        self._function: Callable[..., Sequence[object]] = array_function(
            self.expressions, self.chart.symbols
        )
        self._symbolic_jacobian: CompiledColumns | None = None

    def __len__(self) -> int:
        return len(self.expressions)

    def _arguments(self, states: np.ndarray) -> np.ndarray:
        """States with the dependent coordinates appended, q_d(Re x) + i (∂q_d/∂x) Im x."""
        if not self.chart.dependent or self.chart.solve is None:
            return states
        dependent, gradient = self.chart.solve(states.real)
        if np.iscomplexobj(states):
            dependent = dependent + 1j * np.einsum("kpn,kn->kp", gradient, states.imag)
        return np.hstack([states, dependent])

    def __call__(self, states: np.ndarray) -> np.ndarray:
        """Evaluate at states.

        Parameters
        ----------
        states : numpy.ndarray
            Shape ``(k, len(symbols))``, real or complex (a complex step: the dependent
            coordinates of an implicit ι_Q follow to first order).

        Returns
        -------
        numpy.ndarray
            Shape ``(k, len(expressions))``.
        """
        states = np.atleast_2d(states)
        values = self._function(*self._arguments(states).T)
        columns = [np.broadcast_to(np.asarray(v), (states.shape[0],)) for v in values]
        if not columns:
            return np.zeros((states.shape[0], 0), dtype=states.dtype)
        return np.stack(columns, axis=1)

    def derivative(self, states: np.ndarray, directions: np.ndarray) -> np.ndarray:
        """Directional derivatives (∂φ/∂x)·v at each state (complex step, or symbolic).

        Parameters
        ----------
        states : numpy.ndarray
            Shape ``(k, n)``, real.
        directions : numpy.ndarray
            Shape ``(k, n)`` (one direction per state) or ``(n,)`` (the same for all).

        Returns
        -------
        numpy.ndarray
            Shape ``(k, len(expressions))``.
        """
        states = np.atleast_2d(np.asarray(states, dtype=float))
        directions = np.broadcast_to(np.asarray(directions, dtype=float), states.shape)
        if not self.analytic:
            return np.einsum("kmn,kn->km", self.jacobian(states), directions)
        scale = np.maximum(np.max(np.abs(directions), axis=1, keepdims=True), 1.0)
        step = COMPLEX_STEP / scale
        return np.imag(self(states + 1j * step * directions)) / step

    def jacobian(self, states: np.ndarray) -> np.ndarray:
        """Jacobians ∂φ/∂x at each state.

        Parameters
        ----------
        states : numpy.ndarray
            Shape ``(k, n)``, real.

        Returns
        -------
        numpy.ndarray
            Shape ``(k, len(expressions), n)``.
        """
        states = np.atleast_2d(np.asarray(states, dtype=float))
        k, n = states.shape
        if not self.analytic:
            if self._symbolic_jacobian is None:
                entries = self.chart.jacobian(sp.Matrix(self.expressions))
                self._symbolic_jacobian = CompiledColumns(list(entries), self.chart)
            flat = self._symbolic_jacobian(states)
            return flat.reshape(k, len(self.expressions), n)
        perturbed = np.repeat(states[:, None, :], n, axis=1).astype(complex)
        perturbed[:, np.arange(n), np.arange(n)] += 1j * COMPLEX_STEP
        values = self(perturbed.reshape(k * n, n)).reshape(k, n, len(self.expressions))
        return np.transpose(np.imag(values), (0, 2, 1)) / COMPLEX_STEP


def bracket_at(X: CompiledColumns, Y: CompiledColumns, states: np.ndarray) -> np.ndarray:
    """Lie bracket [X, Y] = (∂Y/∂x) X − (∂X/∂x) Y (eq. 14) of two compiled fields at states.

    Parameters
    ----------
    X, Y : CompiledColumns
        Vector fields (one expression per state coordinate).
    states : numpy.ndarray
        Shape ``(k, n)``.

    Returns
    -------
    numpy.ndarray
        Shape ``(k, n)``.
    """
    return Y.derivative(states, X(states).real) - X.derivative(states, Y(states).real)


def row_rank(rows: np.ndarray, rtol: float = RANK_RTOL) -> int:
    """Rank of a set of covectors (rows), scale-invariant per row.

    Rows whose norm is below :data:`ZERO_ROW_RTOL` times the largest row norm are zero;
    the others are normalized to unit length before the singular values are compared
    with ``rtol`` (relative to the largest).

    Parameters
    ----------
    rows : numpy.ndarray
        Shape ``(r, n)``.
    rtol : float, optional
        Relative singular-value threshold.

    Returns
    -------
    int
        The rank.
    """
    singular = _singular(normalized_rows(rows))
    if singular[0] == 0.0:
        return 0
    return int(np.sum(singular > rtol * singular[0]))


def _singular(rows: np.ndarray) -> np.ndarray:
    if rows.size == 0:
        return np.zeros(1)
    return np.linalg.svd(rows, compute_uv=False)


def normalized_rows(rows: np.ndarray) -> np.ndarray:
    """Drop (numerically) zero rows and scale the others to unit norm.

    Parameters
    ----------
    rows : numpy.ndarray
        Shape ``(r, n)``.

    Returns
    -------
    numpy.ndarray
        Shape ``(r', n)`` with r' ≤ r.
    """
    rows = np.atleast_2d(np.asarray(rows, dtype=float))
    if rows.size == 0:
        return rows.reshape(0, rows.shape[-1] if rows.ndim == 2 else 0)
    norms = np.linalg.norm(rows, axis=1)
    largest = float(np.max(norms))
    if largest == 0.0:
        return rows[:0]
    keep = norms > ZERO_ROW_RTOL * largest
    return rows[keep] / norms[keep, None]


def singular_gap(rows: np.ndarray, rank: int) -> tuple[float, float]:
    """The smallest kept and the largest dropped normalized singular value.

    Parameters
    ----------
    rows : numpy.ndarray
        Covectors, shape ``(r, n)``.
    rank : int
        The decided rank.

    Returns
    -------
    tuple of float
        ``(σ_rank / σ_1, σ_(rank+1) / σ_1)``; the second is 0 if none was dropped. A wide gap
        (e.g. 1e-4 against 1e-16) shows the rank decision is clear.
    """
    singular = _singular(normalized_rows(rows))
    if singular[0] == 0 or rank == 0:
        return 0.0, float(singular[0])
    kept = float(singular[rank - 1] / singular[0])
    dropped = float(singular[rank] / singular[0]) if rank < singular.size else 0.0
    return kept, dropped


def rref(matrix: np.ndarray, atol: float = 1e-10) -> np.ndarray:
    """Reduced row-echelon form of the row space of a numeric matrix.

    Parameters
    ----------
    matrix : numpy.ndarray
        Shape ``(r, n)`` with linearly independent rows.
    atol : float, optional
        Pivots below this are treated as zero.

    Returns
    -------
    numpy.ndarray
        The canonical basis of the row space (unique for a given subspace).
    """
    A = np.array(matrix, dtype=float, copy=True)
    rows, cols = A.shape
    pivot_row = 0
    for col in range(cols):
        if pivot_row == rows:
            break
        best = pivot_row + int(np.argmax(np.abs(A[pivot_row:, col])))
        if abs(A[best, col]) <= atol:
            continue
        A[[pivot_row, best]] = A[[best, pivot_row]]
        A[pivot_row] /= A[pivot_row, col]
        for r in range(rows):
            if r != pivot_row:
                A[r] -= A[r, col] * A[pivot_row]
        pivot_row += 1
    A = A[:pivot_row]
    A[np.abs(A) < atol] = 0.0
    return A


def null_space_rref(rows: np.ndarray, rank: int) -> np.ndarray:
    """Annihilator of a set of covectors as a reduced row-echelon basis of directions.

    Parameters
    ----------
    rows : numpy.ndarray
        Covectors, shape ``(r, n)``.
    rank : int
        Their decided rank.

    Returns
    -------
    numpy.ndarray
        Shape ``(n − rank, n)``: each row a direction v with ω·v = 0 for every row ω.
    """
    normalized = normalized_rows(rows)
    n = np.atleast_2d(rows).shape[1]
    if normalized.shape[0] == 0:
        return np.eye(n)
    _, _, vt = np.linalg.svd(normalized)
    return rref(vt[rank:])


def direction_label(direction: np.ndarray, symbols: Sequence[sp.Symbol]) -> str:
    """A constant direction Σ cᵢ ∂/∂xᵢ written as the linear combination ``"psi_1 + psi_2"``.

    Coefficients within 1e-8 of a fraction with denominator ≤ 1000 are printed exactly,
    others with 8 significant digits.

    Parameters
    ----------
    direction : numpy.ndarray
        The coefficients cᵢ.
    symbols : sequence of sympy.Symbol
        The state symbols xᵢ.

    Returns
    -------
    str
        The sympy string of Σ cᵢ xᵢ.
    """
    terms = sp.S.Zero
    for value, symbol in zip(direction, symbols, strict=True):
        if value == 0:
            continue
        frac = Fraction(float(value)).limit_denominator(1000)
        if abs(float(frac) - value) < 1e-8:
            coefficient: sp.Expr = sp.Rational(frac.numerator, frac.denominator)
        else:
            coefficient = sp.Float(float(value), 8)
        terms += coefficient * symbol
    return str(terms)


def substitute_on_Q(reduced: ReducedSystem, expressions: Sequence[sp.Expr]) -> list[sp.Expr]:
    """Express functions given over q̂ (or already over q) in the restricted coordinates q.

    Parameters
    ----------
    reduced : ReducedSystem
        Provides ι_Q (``inclusion``).
    expressions : sequence of sympy.Expr
        Functions of q̂ and/or q.

    Returns
    -------
    list of sympy.Expr
        The functions composed with ι_Q.
    """
    substitution: Mapping[sp.Symbol, sp.Expr] = dict(
        zip(reduced.system.coordinates, reduced.inclusion, strict=True)
    )
    return [sp.sympify(e).xreplace(substitution) for e in expressions]
