"""Numeric evaluation of symbolic matrices at random sample points.

The reduction decides ranks and checks identities both symbolically and numerically; the
numeric side evaluates sympy matrices at random points of configuration (and velocity)
space with every physical parameter replaced by its value. This module holds that one job.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import sympy as sp

from pfaffian.mechanics.codegen import array_function

#: Relative tolerance (against the largest singular value) below which a singular value
#: counts as zero when a numeric rank is decided.
RANK_RTOL = 1e-9


@dataclass(frozen=True)
class SamplePoints:
    """Random points at which symbolic expressions are evaluated.

    Parameters
    ----------
    symbols : tuple of sympy.Symbol
        The variables that are sampled (coordinates, and velocities where needed).
    values : numpy.ndarray
        Array of shape ``(count, len(symbols))``; row ``k`` is the ``k``-th point.
    parameters : Mapping[sympy.Symbol, float]
        Numeric values substituted for every physical parameter.
    """

    symbols: tuple[sp.Symbol, ...]
    values: np.ndarray
    parameters: Mapping[sp.Symbol, float]

    @classmethod
    def draw(
        cls,
        symbols: Sequence[sp.Symbol],
        parameters: Mapping[sp.Symbol, float],
        count: int = 6,
        seed: int = 0,
        ranges: Mapping[sp.Symbol, tuple[float, float]] | None = None,
    ) -> SamplePoints:
        """Draw ``count`` points uniformly in a box.

        Parameters
        ----------
        symbols : sequence of sympy.Symbol
            Variables to sample.
        parameters : Mapping[sympy.Symbol, float]
            Values of the physical parameters.
        count : int, optional
            Number of points.
        seed : int, optional
            Seed of the random generator, so that checks are reproducible.
        ranges : Mapping[sympy.Symbol, tuple of float], optional
            Per-variable sampling interval; the default interval is ``(-1, 1)``, which keeps
            angles away from the singularities of ``tan`` at ±π/2.

        Returns
        -------
        SamplePoints
            The drawn points.
        """
        rng = np.random.default_rng(seed)
        ranges = dict(ranges or {})
        values = np.empty((count, len(symbols)))
        for j, symbol in enumerate(symbols):
            low, high = ranges.get(symbol, (-1.0, 1.0))
            values[:, j] = rng.uniform(low, high, size=count)
        return cls(tuple(symbols), values, dict(parameters))

    def evaluator(self, matrix: sp.MatrixBase) -> Callable[[np.ndarray], np.ndarray]:
        """Compile ``matrix`` to a function of one point (a row of :attr:`values`).

        The code comes from :func:`pfaffian.mechanics.codegen.array_function` (the one
        expression-to-code generator of the package).

        Parameters
        ----------
        matrix : sympy.MatrixBase
            Expression in :attr:`symbols` and the parameters.

        Returns
        -------
        callable
            ``f(point) -> ndarray`` of the matrix's shape.
        """
        substituted = sp.Matrix(matrix).xreplace(
            {k: sp.Float(v) for k, v in self.parameters.items()}
        )
        fn = array_function(list(substituted), self.symbols)
        shape = substituted.shape

        def evaluate(point: np.ndarray) -> np.ndarray:
            return np.asarray(fn(*point), dtype=float).reshape(shape)

        return evaluate

    def evaluate(self, matrix: sp.MatrixBase) -> np.ndarray:
        """Evaluate ``matrix`` at every point.

        Parameters
        ----------
        matrix : sympy.MatrixBase
            Expression in :attr:`symbols` and the parameters.

        Returns
        -------
        numpy.ndarray
            Array of shape ``(count, rows, cols)``.
        """
        fn = self.evaluator(matrix)
        return np.stack([fn(point) for point in self.values])


def numeric_rank(matrix: np.ndarray, rtol: float = RANK_RTOL) -> int:
    """Rank of a numeric matrix from its singular values.

    Parameters
    ----------
    matrix : numpy.ndarray
        Any 2-D array.
    rtol : float, optional
        Singular values below ``rtol`` times the largest one count as zero.

    Returns
    -------
    int
        The numeric rank.
    """
    if matrix.size == 0:
        return 0
    singular = np.linalg.svd(matrix, compute_uv=False)
    if singular[0] == 0.0:
        return 0
    return int(np.sum(singular > rtol * singular[0]))


def max_abs_at(points: SamplePoints, matrix: sp.MatrixBase) -> float:
    """Largest absolute entry of a symbolic matrix over all sample points.

    Parameters
    ----------
    points : SamplePoints
        Where to evaluate.
    matrix : sympy.MatrixBase
        Expression in the sampled symbols and the parameters.

    Returns
    -------
    float
        ``max |matrix|`` over points and entries (0 for an empty matrix).
    """
    values = points.evaluate(matrix)
    return float(np.max(np.abs(values))) if values.size else 0.0


def rational_point(
    symbols: Sequence[sp.Symbol],
    parameters: Mapping[sp.Symbol, float],
    seed: int,
) -> dict[sp.Symbol, sp.Rational]:
    """An exact rational point: symbols uniform in (−0.9, 0.9), parameters rationalised.

    Parameters
    ----------
    symbols : sequence of sympy.Symbol
        Variables to place at random rationals with denominator 1000.
    parameters : Mapping[sympy.Symbol, float]
        Parameter values, replaced by the nearest rational with denominator ≤ 10⁶.
    seed : int
        Seed of the point.

    Returns
    -------
    dict
        Substitution mapping every symbol and parameter to an exact rational.
    """
    rng = np.random.default_rng(seed)
    point: dict[sp.Symbol, sp.Rational] = {
        s: sp.Rational(int(rng.integers(-900, 900)), 1000) for s in symbols
    }
    for key, value in parameters.items():
        frac = Fraction(value).limit_denominator(10**6)
        point[key] = sp.Rational(frac.numerator, frac.denominator)
    return point


def vanishes_identically(
    matrix: sp.MatrixBase,
    symbols: Sequence[sp.Symbol],
    parameters: Mapping[sp.Symbol, float],
    trials: int = 3,
    digits: int = 50,
) -> bool:
    """Whether every entry of an expression is identically zero.

    Each entry is evaluated with sympy's adaptive-precision ``evalf`` at ``trials`` exact
    random rational points; it counts as zero where ``|value| < 10^(−digits/2)``. Where
    symbolic simplification of large trigonometric expressions is too slow to be usable,
    this decides the identity with a false-positive probability that is negligible (an
    analytic function that is not identically zero vanishes at random points with
    probability zero) and a numeric margin of about 25 digits.

    Parameters
    ----------
    matrix : sympy.MatrixBase
        The expressions.
    symbols : sequence of sympy.Symbol
        Their variables.
    parameters : Mapping[sympy.Symbol, float]
        Parameter values.
    trials : int, optional
        Number of random points.
    digits : int, optional
        Working precision in decimal digits.

    Returns
    -------
    bool
        ``True`` if every entry vanished at every point.
    """
    entries = [e for e in sp.Matrix(matrix) if e != 0]
    if not entries:
        return True
    threshold = sp.Float(10) ** (-(digits // 2))
    for trial in range(trials):
        point = rational_point(symbols, parameters, seed=1000 + trial)
        for entry in entries:
            value = sp.N(entry.xreplace(point), digits)
            if abs(value) > threshold:
                return False
    return True
