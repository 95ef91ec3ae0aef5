"""Observability codistribution of the system (9) with output y = h(q) (Proposition 6).

The codistribution starts from 𝒢₀ = span{dh₁, …, dh_b} (eq. 89) and is made invariant under
vector fields by adding Lie derivatives of covectors (eqs 90–92, L_f ω of eq. 91). Two
constructions are provided:

* **A, ``"drift"``** – invariant under the drift f only, as in the proof of Proposition 6
  (eqs 90–92 use only L_f);
* **B, ``"drift_and_inputs"``** – invariant under f and every column G_j of G: the smallest
  codistribution of the family 𝒮 as the proposition defines it.

**Exact differentials.** Every covector generated is exact: L_v dφ = d(L_v φ) (Cartan), so
the codistribution is spanned by the differentials of the functions L_{v_1}⋯L_{v_k} h_i with
v ∈ {f} (A) or {f, G_1, …, G_s} (B). Those functions are built symbolically (small compared
to their differentials) and their differentials are evaluated at sample states by the
complex step (:mod:`pfaffian.analysis.evaluation`). The test
``test_covector_lie_derivative_of_exact_form`` checks eq. (91) against d(L_f φ).

**Involutive closure.** A codistribution Ω spanned by exact differentials dφ_i is involutive
(its annihilator Ω^⊥ is an involutive distribution): for X, Y ∈ Ω^⊥,
dφ_i([X, Y]) = X(Yφ_i) − Y(Xφ_i) = 0. So the involutive closure the paper takes adds nothing;
the rank 6 the paper reports comes from the invariance, i.e. from Lie derivatives of order
2 (d L_f² h), not from the closure of 𝒢₂ (which is already involutive, of dimension 4).

**Ranks.** Decided numerically at random states, separately for *moving* states (η random)
and states *at rest* (η = 0). The construction goes order by order; a new function whose
differential does not raise the rank at any moving sample is not differentiated further
(sound on the open set of constant rank: if dψ = Σ c_k dφ_k, L_v dψ = Σ c_k L_v dφ_k +
(L_v c_k) dφ_k). It stops when both ranks are settled:

* moving rank settled when an order adds nothing (Ω is then invariant), or when the rank
  equals n_x minus the number of *symmetries*: constant directions v in the annihilator
  with [v, f] = 0, [v, G_j] = 0 (for B) and L_v h = 0, checked at the sample states. Such a
  v annihilates every L_{v_1}⋯L_{v_k} h (by induction), so the rank cannot grow further;
* rest rank settled when it equals the moving rank (the rank of a codistribution is lower
  semicontinuous, so the rest rank cannot exceed the nearby generic rank), or, for A, when
  the drift is a *spray* (g_r ≡ 0: f_q is linear and f_η quadratic in η, checked at the
  samples): then L_f^k h is homogeneous of degree k in η and its differential vanishes at
  η = 0 for k ≥ 2, so orders 0 and 1 give the rest rank exactly. Otherwise the rest rank
  found is a lower bound (``rest_exact`` is ``False``).

**Unobservable directions.** The annihilator at moving states, in reduced row-echelon form
over the state coordinates; when it is the same at every sample (constant directions) each
basis vector is printed as a linear combination, e.g. ``"psi_1 + psi_2"`` for
∂/∂ψ_1 + ∂/∂ψ_2 (eq. 93).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
import sympy as sp

from pfaffian.analysis.evaluation import (
    CONSTANT_ATOL,
    CompiledColumns,
    StateSamples,
    direction_label,
    null_space_rref,
    numeric_parameters,
    row_rank,
    singular_gap,
    state_samples,
    total_derivative,
)
from pfaffian.errors import ValidationError
from pfaffian.mechanics.lie import lie_derivative
from pfaffian.mechanics.reduction import ReducedSystem

Construction = Literal["drift", "drift_and_inputs"]
CONSTRUCTIONS: tuple[str, ...] = ("drift", "drift_and_inputs")

#: A directional derivative below this (relative to the field's size, at least 1) is zero
#: in the symmetry and spray checks.
SYMMETRY_RTOL = 1e-9


def require_output(reduced: ReducedSystem) -> sp.Matrix:
    """The output h(q) of a reduced system, or a clear error if it has none.

    Parameters
    ----------
    reduced : ReducedSystem
        The system.

    Returns
    -------
    sympy.Matrix
        y = h(q).

    Raises
    ------
    ValidationError
        With field ``output`` if no output was given to ``reduce_system``.
    """
    if not reduced.has_output:
        raise ValidationError(
            "output",
            f"the model {reduced.system.name!r} has no output y = h(q), needed for "
            "input-output linearization, observability and zero dynamics",
            "pass output=[h_1, ..., h_b] to reduce_system",
        )
    return reduced.output


@dataclass
class Observability:
    """The observability codistribution of one construction, at the sample states.

    Parameters
    ----------
    construction : str
        ``"drift"`` (A) or ``"drift_and_inputs"`` (B).
    state : tuple of str
        Names of the state coordinates x = [q, η].
    words : list of str
        Every function generated, e.g. ``"h_1"``, ``"L_f h_2"``, ``"L_G3 L_f h_1"``.
    kept : list of str
        Those whose differential raised the rank at a moving state (differentiated further).
    ranks_moving : list of int
        Rank at each moving sample state.
    ranks_rest : list of int
        Rank at each sample state at rest (η = 0).
    order : int
        Highest order of Lie derivative built.
    moving_exact : bool
        Whether the moving rank is settled (see the module docstring).
    moving_reason : str
        Why (or why not).
    rest_exact : bool
        Whether the rest rank is settled rather than a lower bound.
    rest_reason : str
        Why (or why not).
    annihilator : numpy.ndarray
        Unobservable directions at the first moving sample, RREF rows over the state.
    constant_annihilator : bool
        Whether the annihilator is the same at every moving sample.
    symmetries : bool
        Whether those constant directions were verified to be symmetries (see module).
    annihilator_rest : numpy.ndarray
        Unobservable directions at the first rest sample (RREF).
    constant_annihilator_rest : bool
        Whether it is the same at every rest sample.
    gap_moving : tuple of float
        Worst (smallest kept, largest dropped) normalized singular values over the moving
        samples.
    rows_moving : numpy.ndarray
        The covectors at the moving samples, shape ``(samples, words, 2n − m)``.
    states_moving : numpy.ndarray
        The moving sample states, shape ``(samples, 2n − m)``.
    """

    construction: str
    state: tuple[str, ...]
    words: list[str]
    kept: list[str]
    ranks_moving: list[int]
    ranks_rest: list[int]
    order: int
    moving_exact: bool
    moving_reason: str
    rest_exact: bool
    rest_reason: str
    annihilator: np.ndarray
    constant_annihilator: bool
    symmetries: bool
    annihilator_rest: np.ndarray
    constant_annihilator_rest: bool
    gap_moving: tuple[float, float] = (0.0, 0.0)
    rows_moving: np.ndarray = field(default_factory=lambda: np.zeros((0, 0, 0)), repr=False)
    states_moving: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)), repr=False)

    @property
    def rank_moving(self) -> int:
        """Generic rank at moving states (largest over the samples)."""
        return max(self.ranks_moving)

    @property
    def rank_rest(self) -> int:
        """Rank at rest (largest over the rest samples)."""
        return max(self.ranks_rest)

    @property
    def unobservable(self) -> list[str] | None:
        """The constant unobservable directions at moving states, e.g. ``"psi_1 + psi_2"``.

        ``None`` when the annihilator varies with the state.
        """
        if not self.constant_annihilator:
            return None
        symbols = sp.symbols(self.state)
        return [direction_label(row, symbols) for row in self.annihilator]

    @property
    def unobservable_rest(self) -> list[str] | None:
        """The unobservable directions at rest, when constant across the rest samples."""
        if not self.constant_annihilator_rest:
            return None
        symbols = sp.symbols(self.state)
        return [direction_label(row, symbols) for row in self.annihilator_rest]

    def as_dict(self) -> dict[str, object]:
        """JSON-serialisable summary.

        Returns
        -------
        dict
            Ranks (per sample and generic), exactness with reasons, unobservable directions.
        """
        return {
            "construction": self.construction,
            "rank_moving": self.rank_moving,
            "rank_rest": self.rank_rest,
            "ranks_moving": list(self.ranks_moving),
            "ranks_rest": list(self.ranks_rest),
            "moving_exact": self.moving_exact,
            "moving_reason": self.moving_reason,
            "rest_exact": self.rest_exact,
            "rest_reason": self.rest_reason,
            "order": self.order,
            "kept": list(self.kept),
            "unobservable_moving": self.unobservable,
            "unobservable_rest": self.unobservable_rest,
            "singular_value_gap_moving": list(self.gap_moving),
        }


def _annihilators(rows: np.ndarray, ranks: Sequence[int]) -> tuple[np.ndarray, bool]:
    """RREF annihilator at the first state and whether it is the same at every state."""
    bases = [null_space_rref(r, k) for r, k in zip(rows, ranks, strict=True)]
    first = bases[0]
    constant = all(
        b.shape == first.shape and np.max(np.abs(b - first), initial=0.0) < CONSTANT_ATOL
        for b in bases
    )
    return first, constant


def _is_symmetry(
    direction: np.ndarray, fields: Sequence[CompiledColumns], states: np.ndarray
) -> bool:
    """Whether a constant direction v has [v, X] = ∂X/∂x v = 0 for every field X at states."""
    for X in fields:
        size = max(1.0, float(np.max(np.abs(X(states)))))
        if np.max(np.abs(X.derivative(states, direction)), initial=0.0) > SYMMETRY_RTOL * size:
            return False
    return True


def drift_is_spray(f: CompiledColumns, points: StateSamples) -> bool:
    """Whether f_q is linear and f_η quadratic in η at the sample states (g_r ≡ 0).

    Tested as f_q(q, sη) = s f_q(q, η) and f_η(q, sη) = s² f_η(q, η) for s = 2 and −1/2.

    Parameters
    ----------
    f : CompiledColumns
        The compiled drift of eq. (10).
    points : StateSamples
        The sample states.

    Returns
    -------
    bool
        ``True`` if the homogeneity holds at every sample.
    """
    n = points.n
    base = f(points.moving).real
    size = max(1.0, float(np.max(np.abs(base))))
    for s in (2.0, -0.5):
        scaled = points.moving.copy()
        scaled[:, n:] *= s
        value = f(scaled).real
        expected = np.hstack([s * base[:, :n], s * s * base[:, n:]])
        if np.max(np.abs(value - expected)) > SYMMETRY_RTOL * size * 4:
            return False
    return True


def observability(
    reduced: ReducedSystem,
    construction: Construction = "drift",
    samples: int = 8,
    seed: int = 0,
    max_order: int = 4,
) -> Observability:
    """Observability codistribution of the system (9) with its output (Proposition 6).

    Parameters
    ----------
    reduced : ReducedSystem
        The system, with an output y = h(q).
    construction : {"drift", "drift_and_inputs"}
        A: invariant under f only (the paper's proof); B: under f and every column of G.
    samples : int, optional
        Number of random sample states (each used moving and at rest).
    seed : int, optional
        Seed of the sample states.
    max_order : int, optional
        Highest order of Lie derivative to build if the ranks do not settle earlier.

    Returns
    -------
    Observability
        Ranks moving and at rest, exactness and the unobservable directions. For the rover:
        6 moving, annihilator ``["psi_s", "psi_1 + psi_2", "psi_p"]`` (eq. 93); at rest 4 (A)
        and 6 (B).

    Raises
    ------
    ValidationError
        If the system has no output or ``construction`` is unknown.
    """
    h = require_output(reduced)
    if construction not in CONSTRUCTIONS:
        raise ValidationError(
            "construction", f"is {construction!r}", " or ".join(repr(c) for c in CONSTRUCTIONS)
        )
    points = state_samples(reduced, samples, seed)
    x = total_derivative(reduced, reduced.state)
    n_x = len(x.coordinates)
    values = numeric_parameters(reduced)
    h = h.xreplace(values)
    f = reduced.f.xreplace(values)
    fields: list[tuple[str, sp.Matrix]] = [("f", f)]
    if construction == "drift_and_inputs":
        G = reduced.G.xreplace(values)
        fields += [(f"G{j + 1}", G.col(j)) for j in range(G.cols)]
    compiled_fields = [CompiledColumns(list(v), x) for _, v in fields]
    spray = construction == "drift" and drift_is_spray(compiled_fields[0], points)
    h_compiled = CompiledColumns(list(h), x)

    words: list[str] = []
    kept: list[str] = []
    rows_moving = np.zeros((points.count, 0, n_x))
    rows_rest = np.zeros((points.count, 0, n_x))
    ranks_moving = [0] * points.count
    frontier: list[tuple[str, sp.Expr]] = [(f"h_{i + 1}", e) for i, e in enumerate(h)]
    order = 0
    moving_exact = rest_exact = False
    moving_reason = rest_reason = ""
    annihilator = np.eye(n_x)
    constant = symmetric = False
    while True:
        candidates = frontier
        if candidates:
            compiled = CompiledColumns([e for _, e in candidates], x)
            new_moving = compiled.jacobian(points.moving)
            new_rest = compiled.jacobian(points.rest)
        next_frontier: list[tuple[str, sp.Expr]] = []
        for index, (name, expression) in enumerate(candidates):
            words.append(name)
            trial = np.concatenate([rows_moving, new_moving[:, index : index + 1]], axis=1)
            trial_ranks = [row_rank(r) for r in trial]
            rows_moving = trial
            rows_rest = np.concatenate([rows_rest, new_rest[:, index : index + 1]], axis=1)
            if any(t > r for t, r in zip(trial_ranks, ranks_moving, strict=True)):
                kept.append(name)
                next_frontier.append((name, expression))
            ranks_moving = trial_ranks
        ranks_rest = [row_rank(r) for r in rows_rest]
        annihilator, constant = _annihilators(rows_moving, ranks_moving)
        generic = max(ranks_moving)
        symmetric = constant and all(
            _is_symmetry(v, [*compiled_fields, h_compiled], points.moving) for v in annihilator
        )
        if order > 0 and not next_frontier:
            moving_exact = True
            moving_reason = f"no Lie derivative of order {order} raised the rank (invariant)"
        elif generic == n_x:
            moving_exact = True
            moving_reason = f"full rank {n_x} (every state is observable)"
        elif symmetric and generic + annihilator.shape[0] == n_x:
            moving_exact = True
            moving_reason = (
                f"rank {generic} = {n_x} − {annihilator.shape[0]} constant symmetry directions "
                f"of ({', '.join(n for n, _ in fields[:2])}{', …' if len(fields) > 2 else ''}, h) "
                "in the annihilator (upper bound reached)"
            )
        if max(ranks_rest) == generic and moving_exact:
            rest_exact = True
            rest_reason = "equals the generic rank (upper bound by lower semicontinuity)"
        elif spray and order >= 1:
            rest_exact = True
            rest_reason = (
                "drift is a spray (g_r = 0): L_f^k h is homogeneous of degree k in η, so its "
                "differential vanishes at η = 0 for k ≥ 2"
            )
        if (moving_exact and rest_exact) or order == max_order:
            break
        order += 1
        frontier = []
        for name, expression in next_frontier:
            for v_name, v in fields:
                derivative = lie_derivative(expression, v, x)
                if derivative != 0:
                    frontier.append((f"L_{v_name} {name}", derivative))
    if not moving_exact:
        moving_reason = f"not settled up to order {max_order} (lower bound)"
    if not rest_exact:
        rest_reason = f"lower bound from Lie derivatives up to order {order}"
    ranks_rest = [row_rank(r) for r in rows_rest]
    rest_annihilator, rest_constant = _annihilators(rows_rest, ranks_rest)
    gaps = [singular_gap(r, k) for r, k in zip(rows_moving, ranks_moving, strict=True)]
    return Observability(
        construction=construction,
        state=tuple(str(s) for s in x.coordinates),
        words=words,
        kept=kept,
        ranks_moving=ranks_moving,
        ranks_rest=ranks_rest,
        order=order,
        moving_exact=moving_exact,
        moving_reason=moving_reason,
        rest_exact=rest_exact,
        rest_reason=rest_reason,
        annihilator=annihilator,
        constant_annihilator=constant,
        symmetries=symmetric,
        annihilator_rest=rest_annihilator,
        constant_annihilator_rest=rest_constant,
        gap_moving=(min(g[0] for g in gaps), max(g[1] for g in gaps)),
        rows_moving=rows_moving,
        states_moving=points.moving,
    )
