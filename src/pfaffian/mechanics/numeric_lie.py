"""Numeric Lie brackets at sample points: the involutive closure without expression swell.

The symbolic closure (:mod:`pfaffian.mechanics.lie`) builds every bracket as an expression;
on an eight-coordinate bicycle the first bracket already has ~10⁶ operations. Here the
distribution D = ker Â is given by a numeric basis q̂ ↦ N̂(q̂), and brackets are evaluated
only at points, [X, Y](q̂) = DY(q̂) X(q̂) − DX(q̂) Y(q̂) (eq. 14):

* the Jacobians of the basis fields are taken by the complex step (exact to rounding; the
  basis is an analytic function of q̂);
* the Jacobians of brackets, needed for the next level, by central differences
  (step :data:`DIFFERENCE_STEP`, error ~10⁻¹⁰ relative for one nesting).

The flag D₁ = D, D_{k+1} = D_k + [D, D_k] is grown level by level; at each level only
brackets of the basis fields with the newest independent fields are added. The dimension of
the closure is the rank at which the flag stops growing, decided from the singular values at
each sample point with the relative tolerance :data:`RANK_RTOL`, far above the differencing
error and far below the smallest genuine singular value of the benchmark systems.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

#: Relative singular-value tolerance of the numeric rank decisions.
RANK_RTOL = 1e-6
#: Relative central-difference step for Jacobians of brackets.
DIFFERENCE_STEP = 1e-5
#: Complex step for the Jacobians of the basis fields.
COMPLEX_STEP = 1e-30

VectorField = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class NumericClosure:
    """The closure dimension decided at sample points.

    Parameters
    ----------
    dimensions : tuple of int
        dim D̄ at each sample point.
    singular_values : tuple of numpy.ndarray
        Singular values of the stacked closure vectors at each point (normalised to the
        largest), the evidence for the rank.
    labels : tuple of str
        The brackets that were independent at the first point, e.g. ``"[X1,[X1,X2]]"``.
    rejected : float
        Largest relative singular value that a rejected bracket added at the first point
        (rounding and differencing error; 0 when none was rejected).
    """

    dimensions: tuple[int, ...]
    singular_values: tuple[np.ndarray, ...]
    labels: tuple[str, ...]
    rejected: float = 0.0

    @property
    def dimension(self) -> int:
        """The generic dimension (the largest over the sample points)."""
        return max(self.dimensions)

    @property
    def margin(self) -> float:
        """Smallest kept relative singular value over the largest rejected one (≫ 1)."""
        kept = min(
            values[d - 1] for values, d in zip(self.singular_values, self.dimensions, strict=True)
        )
        return float(kept / self.rejected) if self.rejected > 0 else float("inf")


def _complex_step_jacobian(field: VectorField, q: np.ndarray) -> np.ndarray:
    columns = []
    for j in range(q.size):
        z = q.astype(complex)
        z[j] += 1j * COMPLEX_STEP
        columns.append(np.imag(field(z)) / COMPLEX_STEP)
    return np.column_stack(columns)


def _difference_jacobian(field: VectorField, q: np.ndarray) -> np.ndarray:
    columns = []
    for j in range(q.size):
        h = DIFFERENCE_STEP * (1.0 + abs(q[j]))
        up, down = q.copy(), q.copy()
        up[j] += h
        down[j] -= h
        columns.append((field(up) - field(down)) / (2 * h))
    return np.column_stack(columns)


@dataclass(frozen=True)
class _Field:
    """A vector field with a label and whether it accepts complex arguments."""

    function: VectorField
    label: str
    analytic: bool

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """∂X/∂q̂ at a point (complex step for analytic fields, else central differences)."""
        if self.analytic:
            return _complex_step_jacobian(self.function, q)
        return _difference_jacobian(self.function, q)


def _column(
    basis: Callable[[np.ndarray], np.ndarray], j: int
) -> Callable[[np.ndarray], np.ndarray]:
    """The j-th column of a basis as a vector field."""

    def value(q: np.ndarray) -> np.ndarray:
        column: np.ndarray = np.asarray(basis(q))[:, j]
        return column

    return value


def _bracket(f: _Field, g: _Field) -> _Field:
    def value(q: np.ndarray) -> np.ndarray:
        result: np.ndarray = g.jacobian(q) @ f.function(q) - f.jacobian(q) @ g.function(q)
        return result

    return _Field(value, f"[{f.label},{g.label}]", analytic=False)


def _rank(vectors: list[np.ndarray]) -> tuple[int, np.ndarray]:
    matrix = np.column_stack(vectors)
    singular = np.linalg.svd(matrix, compute_uv=False)
    if singular.size == 0 or singular[0] == 0:
        return 0, singular
    normalised = singular / singular[0]
    return int(np.sum(normalised > RANK_RTOL)), normalised


def numeric_closure(
    basis: Callable[[np.ndarray], np.ndarray],
    points: Sequence[np.ndarray],
    max_level: int | None = None,
) -> NumericClosure:
    """Dimension of the involutive closure of D = im basis(q̂) at sample points.

    Parameters
    ----------
    basis : callable
        q̂ ↦ matrix whose columns span D (n̂×k), accepting complex arguments.
    points : sequence of numpy.ndarray
        Sample points q̂ (generic points: away from singularities of the basis).
    max_level : int, optional
        Deepest bracket level (default n̂ − k + 1, enough for any flag).

    Returns
    -------
    NumericClosure
        Dimensions, singular values and the independent brackets at the first point.
    """
    first = np.asarray(points[0], dtype=float)
    k = np.asarray(basis(first)).shape[1]
    n = first.size
    depth = n - k + 1 if max_level is None else max_level
    fields = [_Field(_column(basis, j), f"X{j + 1}", analytic=True) for j in range(k)]
    # the flag is grown at the first point; the same brackets are then evaluated elsewhere
    chosen = list(fields)
    values = [f.function(first) for f in chosen]
    newest = list(fields)
    rejected = 0.0
    for _ in range(depth - 1):
        added = []
        for f in fields:
            for g in newest:
                if f.label == g.label:
                    continue
                candidate = _bracket(f, g)
                vector = candidate.function(first)
                rank, normalised = _rank([*values, vector])
                if rank > len(values):
                    chosen.append(candidate)
                    values.append(vector)
                    added.append(candidate)
                elif normalised.size > len(values):
                    rejected = max(rejected, float(normalised[len(values)]))
                if len(values) == n:
                    break
            if len(values) == n:
                break
        if not added or len(values) == n:
            break
        newest = added
    dimensions, singular = [], []
    for point in points:
        q = np.asarray(point, dtype=float)
        rank, normalised = _rank([f.function(q) for f in chosen])
        dimensions.append(rank)
        singular.append(normalised)
    labels = tuple(f.label for f in chosen)
    return NumericClosure(tuple(dimensions), tuple(singular), labels, rejected)
