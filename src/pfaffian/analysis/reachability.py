"""Local reachability of the partially linearized system (Proposition 1, eqs 11–15).

The input transformation B_r τ = C_r η + g_r + M_r μ (eq. 11) turns the system (9) into

    ẋ = f¹(x) + G¹ μ,   f¹ = [N η; 0],   G¹ = [0; I]          (eq. 12)

Its reachability distribution H₀ is the smallest distribution that contains im G¹, is
invariant under f¹ and the columns of G¹, and is involutive. It is built by
:func:`invariant_distribution`: starting from the columns of G¹, brackets [v, X] with v ∈
{f¹, G¹ⱼ} and brackets between basis fields are added while they raise the rank at the
sample states (random q and η ≠ 0). The system is locally reachable where dim H₀ = 2n − m.

Dropping a bracket that does not raise the rank is sound on the open set where the rank is
locally constant: if X = Σ cₖ Xₖ with smooth cₖ then [v, X] = Σ cₖ[v, Xₖ] + (v cₖ) Xₖ, so it
adds nothing that the brackets of the kept fields do not.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from pfaffian.analysis.evaluation import (
    CompiledColumns,
    numeric_parameters,
    row_rank,
    state_samples,
    total_derivative,
)
from pfaffian.mechanics.lie import Closure, Coordinates, TotalDerivative, lie_bracket
from pfaffian.mechanics.reduction import ReducedSystem


def partially_linearized_fields(reduced: ReducedSystem) -> tuple[sp.Matrix, sp.Matrix]:
    """The drift and input matrix of the partially linearized system, eq. (12).

    Parameters
    ----------
    reduced : ReducedSystem
        The reduced system (provides N and η).

    Returns
    -------
    tuple of sympy.Matrix
        ``(f1, G1)``: f¹ = [N η; 0] and G¹ = [0; I], over x = [q, η].
    """
    k = len(reduced.quasi_velocities)
    f1 = sp.Matrix.vstack(reduced.N * sp.Matrix(reduced.quasi_velocities), sp.zeros(k, 1))
    G1 = sp.Matrix.vstack(sp.zeros(reduced.n, k), sp.eye(k))
    return f1, G1


def _ranks(columns: list[np.ndarray]) -> list[int]:
    """Rank at each state of stacked field values (each entry has shape (k, n))."""
    stacked = np.stack(columns, axis=1)
    return [row_rank(v) for v in stacked]


def invariant_distribution(
    generators: Sequence[sp.MatrixBase],
    fields: Sequence[sp.MatrixBase],
    coordinates: Coordinates,
    states: np.ndarray,
    labels: Sequence[str],
    field_labels: Sequence[str],
    max_rounds: int = 10,
) -> Closure:
    """Smallest involutive distribution containing the generators and invariant under fields.

    Parameters
    ----------
    generators : sequence of sympy.MatrixBase
        Column vector fields the distribution must contain.
    fields : sequence of sympy.MatrixBase
        Vector fields it must be invariant under ([v, X] in it for every X in it).
    coordinates : TotalDerivative or sequence of sympy.Symbol
        The coordinates (the fields must have no other free symbols than them and their
        dependent coordinates); the brackets take total derivatives along them.
    states : numpy.ndarray
        Sample states, shape ``(k, len(coordinates))``.
    labels : sequence of str
        Names of the generators.
    field_labels : sequence of str
        Names of the fields.
    max_rounds : int, optional
        Safety bound on the number of rounds.

    Returns
    -------
    Closure
        The basis with its labels and ranks at the states (``numeric_ranks``; no
        certification).
    """
    chart = TotalDerivative.of(coordinates)
    n = len(chart.coordinates)
    basis = [sp.Matrix(g) for g in generators]
    names = list(labels)
    values = [CompiledColumns(list(b), chart)(states).real for b in basis]
    ranks = _ranks(values)
    newest = list(range(len(basis)))
    examined: set[tuple[str, str]] = set()

    def consider(candidate: sp.Matrix, name: str) -> bool:
        nonlocal ranks
        if candidate.is_zero_matrix:
            return False
        value = CompiledColumns(list(candidate), chart)(states).real
        trial = _ranks([*values, value])
        if any(t > r for t, r in zip(trial, ranks, strict=True)):
            basis.append(candidate)
            names.append(name)
            values.append(value)
            ranks = trial
            return True
        return False

    for _ in range(max_rounds):
        added: list[int] = []
        for j in newest:
            for v, v_name in zip(fields, field_labels, strict=True):
                if min(ranks) == n:
                    break
                key = (v_name, names[j])
                if key in examined:
                    continue
                examined.add(key)
                if consider(lie_bracket(v, basis[j], chart), f"[{v_name},{names[j]}]"):
                    added.append(len(basis) - 1)
            for i in range(len(basis)):
                if min(ranks) == n or i == j:
                    continue
                a, b = sorted((i, j))
                key = (names[a], names[b])
                if key in examined:
                    continue
                examined.add(key)
                if consider(lie_bracket(basis[a], basis[b], chart), f"[{names[a]},{names[b]}]"):
                    added.append(len(basis) - 1)
        if not added or min(ranks) == n:
            break
        newest = added
    return Closure(basis, names, ranks, n)


@dataclass
class Reachability:
    """Result of the reachability test of Proposition 1.

    Parameters
    ----------
    distribution : Closure
        H₀ with its basis labels and ranks at the sample states.
    state_dimension : int
        2n − m.
    """

    distribution: Closure
    state_dimension: int

    @property
    def ranks(self) -> list[int]:
        """dim H₀ at each sample state."""
        return self.distribution.numeric_ranks

    @property
    def generic_rank(self) -> int:
        """dim H₀ (largest over the samples)."""
        return self.distribution.numeric_dimension

    @property
    def reachable(self) -> bool:
        """Whether dim H₀ = 2n − m at every sample state (locally reachable there)."""
        return min(self.ranks) == self.state_dimension

    def as_dict(self) -> dict[str, object]:
        """JSON-serialisable summary.

        Returns
        -------
        dict
            Ranks, generic rank, state dimension, basis labels.
        """
        return {
            "ranks": list(self.ranks),
            "generic_rank": self.generic_rank,
            "state_dimension": self.state_dimension,
            "reachable": self.reachable,
            "basis": list(self.distribution.labels),
        }


def reachability(reduced: ReducedSystem, samples: int = 8, seed: int = 0) -> Reachability:
    """Reachability distribution H₀ of the system (12) and its rank (Proposition 1).

    Parameters
    ----------
    reduced : ReducedSystem
        The reduced system.
    samples : int, optional
        Number of random sample states (q random, η random and non-zero).
    seed : int, optional
        Seed of the sample states.

    Returns
    -------
    Reachability
        Ranks at each state and the generic rank; the rover gives 9 = 2n − m.
    """
    points = state_samples(reduced, samples, seed)
    f1, G1 = partially_linearized_fields(reduced)
    values = numeric_parameters(reduced)
    f1 = f1.xreplace(values)
    columns = [G1.col(j) for j in range(G1.cols)]
    names = [f"G1_{j + 1}" for j in range(G1.cols)]
    chart = total_derivative(reduced, reduced.state)
    distribution = invariant_distribution(
        columns, [f1, *columns], chart, points.moving, names, ["f1", *names]
    )
    return Reachability(distribution, len(reduced.state))
