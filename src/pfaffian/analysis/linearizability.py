"""Full-state feedback linearizability (Proposition 2, eqs 16–17).

The system (9), ẋ = f(x) + G(x) τ, is full-state feedback linearizable by a smooth static
state feedback if and only if it is locally reachable and the nested distributions

    F_k = span{ ad_f^i G_j : i = 0, …, k − 1, j = 1, …, s }        (eq. 16 with j up to s,
                                                                  as eq. 17 uses im G)

are all involutive and of constant dimension. :func:`feedback_linearizability` builds F_1,
F_2, … and tests each at random sample states, stopping at the first failure or once F_k
is the whole state space.

Construction details (each exact on the open set where the ranks are locally constant):

* G has s columns but rank n − m; F_1 = im G is spanned by *pivot columns* G_p (chosen
  greedily from the left where they raise the rank at every sample). If G_j = Σ c_jp G_p
  then ad_f G_j = Σ c_jp ad_f G_p + (L_f c_jp) G_p, and inductively ad_f^i G_j lies in the
  span of ad_f^l G_p for l ≤ i, so F_k = span{ad_f^i G_p}.
* ad_f^i G_p is built symbolically (:func:`pfaffian.mechanics.lie.lie_bracket`); the
  involutivity test brackets [X_a, X_b] of basis fields are evaluated numerically by the
  complex step (exact to rounding), and F_k is involutive at a state when no bracket raises
  its rank there.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from pfaffian.analysis.evaluation import (
    CompiledColumns,
    bracket_at,
    numeric_parameters,
    row_rank,
    state_samples,
    total_derivative,
)
from pfaffian.analysis.reachability import Reachability, reachability
from pfaffian.mechanics.lie import Coordinates, TotalDerivative, lie_bracket
from pfaffian.mechanics.reduction import ReducedSystem


@dataclass
class DistributionTest:
    """Tests of one distribution F_k of eq. (16).

    Parameters
    ----------
    k : int
        The index k of F_k.
    labels : list of str
        Names of the spanning fields, e.g. ``"G_1"``, ``"ad_f G_1"``.
    ranks : list of int
        dim F_k at each sample state.
    involutive : bool
        Whether no bracket of two spanning fields leaves F_k at any sample state.
    failing_bracket : str or None
        The first bracket found outside F_k, e.g. ``"[ad_f G_1, ad_f G_2]"``.
    """

    k: int
    labels: list[str]
    ranks: list[int]
    involutive: bool
    failing_bracket: str | None = None

    @property
    def constant_rank(self) -> bool:
        """Whether dim F_k is the same at every sample state."""
        return min(self.ranks) == max(self.ranks)

    @property
    def name(self) -> str:
        """``"F_k"``."""
        return f"F_{self.k}"


@dataclass
class FeedbackLinearizability:
    """Outcome of the test of Proposition 2.

    Parameters
    ----------
    reachability : Reachability
        The reachability test of Proposition 1 (a necessary condition).
    tests : list of DistributionTest
        F_1, F_2, … as far as they were built.
    pivot_columns : list of int
        0-based indices of the columns of G that span im G.
    state_dimension : int
        2n − m.
    """

    reachability: Reachability
    tests: list[DistributionTest] = field(default_factory=list)
    pivot_columns: list[int] = field(default_factory=list)
    state_dimension: int = 0

    @property
    def failed(self) -> str | None:
        """Which condition failed first, e.g. ``"F_2 is not involutive"``; ``None`` if none."""
        if not self.reachability.reachable:
            return "not locally reachable"
        for test in self.tests:
            if not test.constant_rank:
                return f"{test.name} does not have constant rank"
            if not test.involutive:
                return f"{test.name} is not involutive"
        if not self.tests or max(self.tests[-1].ranks) < self.state_dimension:
            return "the distributions F_k do not reach the state dimension"
        return None

    @property
    def linearizable(self) -> bool:
        """Whether every condition held at the sample states."""
        return self.failed is None

    def as_dict(self) -> dict[str, object]:
        """JSON-serialisable summary.

        Returns
        -------
        dict
            Per distribution: ranks, constant rank, involutivity, failing bracket; the
            first failed condition.
        """
        return {
            "linearizable": self.linearizable,
            "failed": self.failed,
            "pivot_columns_of_G": [j + 1 for j in self.pivot_columns],
            "distributions": {
                t.name: {
                    "ranks": list(t.ranks),
                    "constant_rank": t.constant_rank,
                    "involutive": t.involutive,
                    "failing_bracket": t.failing_bracket,
                    "basis": list(t.labels),
                }
                for t in self.tests
            },
        }


def _pivot_columns(values: np.ndarray) -> list[int]:
    """Columns (from the left) that raise the rank at every state; values (k, n, s)."""
    chosen: list[int] = []
    for j in range(values.shape[2]):
        trial = [*chosen, j]
        if all(row_rank(v[:, trial].T) == len(trial) for v in values):
            chosen = trial
    return chosen


def _ad_label(i: int, j: int) -> str:
    if i == 0:
        return f"G_{j + 1}"
    power = "" if i == 1 else f"^{i}"
    return f"ad_f{power} G_{j + 1}"


def nested_distributions(
    f: sp.MatrixBase,
    G: sp.MatrixBase,
    coordinates: Coordinates,
    states: np.ndarray,
    max_k: int | None = None,
) -> tuple[list[DistributionTest], list[int]]:
    """Build and test F_1, F_2, … of eq. (16) for ẋ = f(x) + G(x) u at sample states.

    Parameters
    ----------
    f : sympy.MatrixBase
        Drift over ``coordinates`` (parameters substituted).
    G : sympy.MatrixBase
        Input matrix over ``coordinates``.
    coordinates : TotalDerivative or sequence of sympy.Symbol
        The state x (brackets by its total derivative).
    states : numpy.ndarray
        Sample states, shape ``(k, len(coordinates))``.
    max_k : int, optional
        Largest k (default: the state dimension).

    Returns
    -------
    tuple
        ``(tests, pivot_columns)``: one :class:`DistributionTest` per F_k built (stopping at
        the first failure or at full rank) and the 0-based pivot columns of G.
    """
    x = TotalDerivative.of(coordinates)
    n_x = len(x.coordinates)
    G = sp.Matrix(G)
    G_values = CompiledColumns(list(G), x)(states).real.reshape(len(states), n_x, G.cols)
    pivots = _pivot_columns(G_values)
    tests: list[DistributionTest] = []
    current = [G.col(j) for j in pivots]
    labels: list[str] = []
    compiled: list[CompiledColumns] = []
    for k in range(1, (max_k or n_x) + 1):
        labels += [_ad_label(k - 1, j) for j in pivots]
        compiled += [CompiledColumns(list(c), x) for c in current]
        basis_values = np.stack([c(states).real for c in compiled], axis=1)
        ranks = [row_rank(v) for v in basis_values]
        failing = None
        for a in range(len(compiled)):
            for b in range(a + 1, len(compiled)):
                value = bracket_at(compiled[a], compiled[b], states)
                extended = np.concatenate([basis_values, value[:, None, :]], axis=1)
                if any(row_rank(e) > r for e, r in zip(extended, ranks, strict=True)):
                    failing = f"[{labels[a]}, {labels[b]}]"
                    break
            if failing:
                break
        test = DistributionTest(k, list(labels), ranks, failing is None, failing)
        tests.append(test)
        if not test.involutive or not test.constant_rank or min(ranks) == n_x:
            break
        current = [lie_bracket(f, c, x) for c in current]
    return tests, pivots


def feedback_linearizability(
    reduced: ReducedSystem,
    samples: int = 8,
    seed: int = 0,
    max_k: int | None = None,
    reachability_result: Reachability | None = None,
) -> FeedbackLinearizability:
    """Test full-state feedback linearizability of the system (9) (Proposition 2).

    Parameters
    ----------
    reduced : ReducedSystem
        The reduced system (uses f and G of eq. 10).
    samples : int, optional
        Number of random sample states (η ≠ 0).
    seed : int, optional
        Seed of the sample states.
    max_k : int, optional
        Largest k to build (default 2n − m).
    reachability_result : Reachability, optional
        A reachability test already computed with the same samples (else computed here).

    Returns
    -------
    FeedbackLinearizability
        Ranks and tests of F_1, F_2, … and the first failed condition; for the rover
        ``failed == "F_2 is not involutive"``.
    """
    points = state_samples(reduced, samples, seed)
    values = numeric_parameters(reduced)
    f = reduced.f.xreplace(values)
    G = reduced.G.xreplace(values)
    reach = reachability_result or reachability(reduced, samples, seed)
    chart = total_derivative(reduced, reduced.state)
    tests, pivots = nested_distributions(f, G, chart, points.moving, max_k)
    return FeedbackLinearizability(
        reach, tests=tests, pivot_columns=pivots, state_dimension=len(reduced.state)
    )
