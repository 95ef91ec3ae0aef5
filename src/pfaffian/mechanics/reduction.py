"""Reduce a constrained system to its quasi-velocity state space (paper eqs 3–10).

:func:`reduce_system` takes a :class:`~pfaffian.mechanics.system.ConstrainedSystem` and
returns a :class:`ReducedSystem`. Every derived object is computed lazily on first use and
then kept, so that building a model and loading its compiled kernels from the disk cache
does no symbolic work.

Pipeline (each item a property of :class:`ReducedSystem`):

1. N̂ with Â N̂ = 0 (given, or solved for a choice of independent velocities);
2. the involutive closure D̄ of im N̂, hence p = n̂ − dim D̄ holonomic and m = r − p
   nonholonomic constraints;
3. the holonomic constraint functions (detected closed combinations of rows and/or given),
   the restricted coordinates q and the inclusion ι_Q (given or solved), all verified;
4. J = ∂ι_Q/∂q, the row selector E and A = E Â J (eq. 4), N with A N = 0 (eq. 6);
5. M = JᵀM̂J, C = Jᵀ(M̂J̇ + ĈJ), g, B (eq. 6) and M_r, C_r, g_r, B_r (eq. 8), the
   state-space fields f(x), G(x) (eqs 9–10) and the kinetic energy ½ηᵀM_rη;
6. for an output y = h(q): the decoupling matrix F = (∂h/∂q)N and the drift w (eqs 21, 23).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, cast

import numpy as np
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import Argument, Kernel
from pfaffian.mechanics.holonomic import (
    ClosedCombination,
    HolonomicConstraint,
    check_given_constraints,
    check_inclusion,
    closed_combinations,
    solve_inclusion,
)
from pfaffian.mechanics.implicit_inclusion import explicit_inclusion_source
from pfaffian.mechanics.lie import (
    Closure,
    TotalDerivative,
    certified_rank_at_rational_point,
    involutive_closure,
)
from pfaffian.mechanics.sampling import (
    SamplePoints,
    max_abs_at,
    numeric_rank,
    vanishes_identically,
)
from pfaffian.mechanics.system import ConstrainedSystem, fingerprint
from pfaffian.mechanics.uncertainty import Uncertainty

if TYPE_CHECKING:
    from pfaffian.mechanics.numeric import NumericModel

#: Absolute tolerance of numeric identity checks (A N = 0 and friends).
IDENTITY_ATOL = 1e-9


def pivot_columns(values: np.ndarray) -> list[int]:
    """Columns chosen greedily from the left that raise the rank at every sample point.

    Parameters
    ----------
    values : numpy.ndarray
        Samples of a matrix, shape ``(points, rows, cols)``.

    Returns
    -------
    list of int
        Indices of the pivot columns.
    """
    chosen: list[int] = []
    for j in range(values.shape[2]):
        trial = [*chosen, j]
        if all(numeric_rank(v[:, trial]) == len(trial) for v in values):
            chosen = trial
    return chosen


#: Expressions with more operations than this are left as the solver returns them: sympy's
#: trigonometric simplification is exponential in practice on large expressions.
SIMPLIFY_MAX_OPS = 400


def _tidy(expression: sp.Expr) -> sp.Expr:
    """Cancel and trigsimp small expressions (removes removable singularities such as sin/sin)."""
    if sp.count_ops(expression) > SIMPLIFY_MAX_OPS:
        return expression
    return sp.trigsimp(sp.cancel(expression))


def null_space_basis(
    matrix: sp.MatrixBase,
    independent: Sequence[int],
) -> sp.Matrix:
    """Basis of ker A that is the identity on the chosen independent velocities.

    The dependent velocities are solved from A q̇ = 0: q̇_D = −A_D⁻¹ A_I q̇_I. Entries up to
    :data:`SIMPLIFY_MAX_OPS` operations are simplified; larger ones are kept as solved, and
    may then carry removable singularities (where a pivot of the elimination vanishes): give
    the basis explicitly (``null_basis=``) for such systems, it is verified.

    Parameters
    ----------
    matrix : sympy.MatrixBase
        A, k×n with full row rank k.
    independent : sequence of int
        n − k column indices whose velocities are the quasi-velocities.

    Returns
    -------
    sympy.Matrix
        N, n×(n−k), with A N = 0 and N[independent, :] = I.
    """
    n = matrix.cols
    dependent = [j for j in range(n) if j not in independent]
    A_dep = matrix.extract(list(range(matrix.rows)), dependent)
    A_ind = matrix.extract(list(range(matrix.rows)), list(independent))
    solved = A_dep.LUsolve(-A_ind).applyfunc(_tidy)
    N = sp.zeros(n, len(independent))
    for row, j in enumerate(dependent):
        N[j, :] = solved[row, :]
    for col, j in enumerate(independent):
        N[j, col] = sp.S.One
    return N


@dataclass
class Classification:
    """What the reduction found about the constraints.

    Parameters
    ----------
    n_hat : int
        n̂, the number of generalized coordinates.
    r : int
        Number of constraint rows.
    closure : Closure
        The involutive closure of D = im N̂ with its numeric and certified ranks.
    holonomic : list of HolonomicConstraint
        The holonomic constraints used for the restriction.
    unintegrated : list of ClosedCombination
        Closed combinations detected but without a closed-form potential from sympy.
    restricted_coordinates : tuple of sympy.Symbol
        q, the coordinates of the restricted manifold Q.
    """

    n_hat: int
    r: int
    closure: Closure
    holonomic: list[HolonomicConstraint]
    unintegrated: list[ClosedCombination] = field(default_factory=list)
    restricted_coordinates: tuple[sp.Symbol, ...] = ()

    @property
    def closure_dimension(self) -> int:
        """dim D̄ (numeric; equal to the certified value when that exists)."""
        return self.closure.numeric_dimension

    @property
    def p(self) -> int:
        """Number of holonomic constraints, n̂ − dim D̄."""
        return self.n_hat - self.closure_dimension

    @property
    def m(self) -> int:
        """Number of nonholonomic constraints, r − p."""
        return self.r - self.p

    @property
    def n(self) -> int:
        """Dimension of the restricted configuration manifold, n̂ − p."""
        return self.n_hat - self.p

    def summary(self) -> str:
        """Multi-line human-readable summary of the classification.

        Returns
        -------
        str
            Closure dimensions, counts and the holonomic constraints.
        """
        c = self.closure
        certified = c.certified_dimension
        lines = [
            f"configuration dimension n̂ = {self.n_hat}, constraint rows r = {self.r}",
            f"involutive closure of D: numeric dim = {c.numeric_dimension} "
            f"(ranks at samples {c.numeric_ranks}), certified dim = "
            f"{certified if certified is not None else 'not proved'} "
            f"(exact bounds {c.certified_lower} ≤ dim ≤ {c.certified_upper})",
            f"closure basis: {', '.join(c.labels)}",
            f"holonomic constraints p = {self.p}, nonholonomic m = {self.m}, "
            f"restricted dimension n = {self.n}",
        ]
        lines += [f"  holonomic: {h.describe()}" for h in self.holonomic]
        lines += [
            f"  closed combination without closed-form potential: "
            f"{sp.sstr(list(u.coefficients))} · Â"
            for u in self.unintegrated
        ]
        lines.append(f"restricted coordinates q = {list(self.restricted_coordinates)}")
        return "\n".join(lines)


class ReducedSystem:
    """The holonomically restricted, quasi-velocity form of a constrained system.

    Construct with :func:`reduce_system`; see the module docstring for the pipeline. All
    properties are computed on first access.

    Parameters
    ----------
    system : ConstrainedSystem
        The unrestricted description.
    holonomic : sequence of sympy.Expr
        Holonomic constraint functions φ(q̂) given by the user (verified).
    inclusion : tuple or None
        ``(q, iota)``: restricted coordinates and ι_Q(q) given by the user (verified).
    eliminate : sequence of sympy.Symbol or None
        Coordinates to eliminate when ι_Q is solved from the holonomic constraints.
    quasi_velocities : sequence of sympy.Symbol or None
        Velocity symbols of the restricted coordinates chosen as η.
    null_basis : matrix-like or None
        N(q) given by the user (verified, A N = 0 and full rank). With ``quasi_velocities``
        the η are those velocities (N must then be the identity on their rows); otherwise
        they are named ``eta_k``.
    full_null_basis : matrix-like or None
        N̂(q̂) given by the user (verified, Â N̂ = 0 and full rank).
    output : sequence of sympy.Expr or None
        Output y = h(·) in q̂ (or q) coordinates (eq. 18).
    detect : bool
        Whether to look for holonomic constraints among the constraint rows.
    """

    def __init__(
        self,
        system: ConstrainedSystem,
        *,
        holonomic: Sequence[sp.Expr] = (),
        inclusion: tuple[Sequence[sp.Symbol], object] | None = None,
        eliminate: Sequence[sp.Symbol] | None = None,
        quasi_velocities: Sequence[sp.Symbol] | None = None,
        null_basis: object | None = None,
        full_null_basis: object | None = None,
        output: Sequence[sp.Expr] | None = None,
        detect: bool = True,
    ) -> None:
        self.system = system
        self._given_holonomic = tuple(sp.sympify(h) for h in holonomic)
        self._given_inclusion = inclusion
        self._eliminate = None if eliminate is None else tuple(eliminate)
        self._quasi_velocities = None if quasi_velocities is None else tuple(quasi_velocities)
        self._given_null_basis = null_basis
        self._given_full_null_basis = full_null_basis
        if isinstance(output, str):
            raise ValidationError(
                "output", "is a string", "a sequence of expressions, one per output"
            )
        try:
            self._output = None if output is None else sp.Matrix([sp.sympify(h) for h in output])
        except (TypeError, sp.SympifyError) as error:
            raise ValidationError("output", f"cannot be read as expressions ({error})") from None
        self._detect = detect
        if inclusion is not None and eliminate is not None:
            raise ValidationError("eliminate", "give either inclusion or eliminate, not both")

    # ------------------------------------------------------------------ identity
    @cached_property
    def fingerprint(self) -> str:
        """Hash of the system and of every reduction choice (cache key)."""
        inclusion = (
            None
            if self._given_inclusion is None
            else (tuple(self._given_inclusion[0]), sp.Matrix(self._given_inclusion[1]))
        )
        return fingerprint(
            self.system.fingerprint,
            self._given_holonomic,
            inclusion,
            self._eliminate,
            self._quasi_velocities,
            None if self._given_null_basis is None else sp.Matrix(self._given_null_basis),
            None if self._given_full_null_basis is None else sp.Matrix(self._given_full_null_basis),
            self._output,
            self._detect,
        )

    # ------------------------------------------------------------------ unrestricted space
    @cached_property
    def full_null_basis(self) -> sp.Matrix:
        """N̂(q̂): columns span D = ker Â (Assumption 1), eq. (78) for the rover."""
        system = self.system
        points = system.sample_points()
        if self._given_full_null_basis is not None:
            N_hat = sp.Matrix(self._given_full_null_basis)
            if N_hat.shape != (system.n_coordinates, system.n_coordinates - system.n_constraints):
                raise ValidationError(
                    "full_null_basis",
                    f"has shape {N_hat.rows}×{N_hat.cols}",
                    f"{system.n_coordinates}×{system.n_coordinates - system.n_constraints}",
                )
            self._check_null_basis("full_null_basis", system.constraints, N_hat, points)
            return N_hat
        values = points.evaluate(system.constraints)
        dependent = pivot_columns(values)
        independent = [j for j in range(system.n_coordinates) if j not in dependent]
        return null_space_basis(system.constraints, independent)

    @staticmethod
    def _check_null_basis(
        field: str, A: sp.MatrixBase, N: sp.MatrixBase, points: SamplePoints
    ) -> None:
        product = A * N
        if max_abs_at(points, product) > IDENTITY_ATOL:
            raise ValidationError(field, "is not in the kernel of the constraint matrix", "A N = 0")
        if min(numeric_rank(v) for v in points.evaluate(N)) < N.cols:
            raise ValidationError(field, "is rank deficient at a sample point", "full column rank")

    @cached_property
    def closed_combinations(self) -> list[ClosedCombination]:
        """Closed constant-coefficient combinations of the rows of Â (detected)."""
        if not self._detect:
            return []
        return closed_combinations(
            self.system.constraints, self.system.coordinates, self.system.sample_points()
        )

    @cached_property
    def holonomic_constraints(self) -> list[HolonomicConstraint]:
        """Holonomic constraints φ(q̂) = 0: the given ones, then the detected independent ones.

        Raises
        ------
        ValidationError
            If a given function fails verification, or fewer than p are known.
        """
        system = self.system
        points = system.sample_points()
        check_given_constraints(
            self._given_holonomic,
            system.constraints,
            self.full_null_basis,
            system.coordinates,
            points,
        )
        chosen = [HolonomicConstraint(f, None, "given") for f in self._given_holonomic]
        x = sp.Matrix(system.coordinates)
        gradients = [sp.Matrix([h.function]).jacobian(x) for h in chosen]
        for combination in self.closed_combinations:
            if combination.potential is None:
                continue
            trial = sp.Matrix.vstack(*gradients, combination.form)
            if min(numeric_rank(v) for v in points.evaluate(trial)) == trial.rows:
                gradients.append(combination.form)
                chosen.append(
                    HolonomicConstraint(combination.potential, combination.coefficients, "detected")
                )
        p = self.classification_counts[0]
        if len(chosen) > p:
            chosen = chosen[:p]
        if len(chosen) < p and self._given_inclusion is None:
            raise ValidationError(
                "holonomic",
                f"{len(chosen)} holonomic constraint functions are known but the closure "
                f"shows p = {p}",
                "give the missing functions with `holonomic=` or the map with `inclusion=`",
            )
        return chosen

    @cached_property
    def closure(self) -> Closure:
        """Involutive closure D̄ of im N̂, with numeric ranks and exact bounds."""
        system = self.system
        N_hat = self.full_null_basis
        points = system.sample_points()
        closure = involutive_closure(
            [N_hat.col(k) for k in range(N_hat.cols)], system.coordinates, points
        )
        closure.certified_lower = certified_rank_at_rational_point(
            closure.basis, system.coordinates, system.parameters
        )
        exact_forms = [c.form for c in self.closed_combinations]
        x = sp.Matrix(system.coordinates)
        exact_forms += [sp.Matrix([h]).jacobian(x) for h in self._given_holonomic]
        if exact_forms:
            stacked = points.evaluate(sp.Matrix.vstack(*exact_forms))
            if not np.all(np.isfinite(stacked)):
                raise ValidationError(
                    "holonomic",
                    "has a differential that is not finite at sample points of q̂ (a function "
                    "not defined on the coordinate ranges)",
                    "functions of q̂ defined on system.coordinate_ranges",
                )
            independent = max(numeric_rank(v) for v in stacked)
        else:
            independent = 0
        closure.certified_upper = system.n_coordinates - independent
        return closure

    @cached_property
    def classification_counts(self) -> tuple[int, int]:
        """(p, m): holonomic and nonholonomic constraint counts from dim D̄."""
        p = self.system.n_coordinates - self.closure.numeric_dimension
        return p, self.system.n_constraints - p

    @cached_property
    def classification(self) -> Classification:
        """The full classification report (closure, counts, constraints, coordinates)."""
        used = {h.combination for h in self.holonomic_constraints}
        return Classification(
            n_hat=self.system.n_coordinates,
            r=self.system.n_constraints,
            closure=self.closure,
            holonomic=self.holonomic_constraints,
            unintegrated=[
                c
                for c in self.closed_combinations
                if c.potential is None and c.coefficients not in used
            ],
            restricted_coordinates=self.coordinates,
        )

    # ------------------------------------------------------------------ restriction
    @cached_property
    def _restriction(self) -> tuple[tuple[sp.Symbol, ...], sp.Matrix]:
        system = self.system
        functions = [h.function for h in self.holonomic_constraints]
        if self._given_inclusion is not None:
            q, iota = self._given_inclusion
            q = tuple(q)
            entries = iota if isinstance(iota, sp.MatrixBase) else list(cast(Iterable[Any], iota))
            iota = sp.Matrix(entries)
            if iota.shape != (system.n_coordinates, 1):
                raise ValidationError(
                    "inclusion", f"ι_Q has {iota.rows} entries", f"{system.n_coordinates}"
                )
            p = self.classification_counts[0]
            if len(q) != system.n_coordinates - p:
                raise ValidationError(
                    "inclusion",
                    f"has {len(q)} restricted coordinates",
                    f"n = n̂ − p = {system.n_coordinates - p}",
                )
        else:
            q, iota = solve_inclusion(functions, system.coordinates, self._eliminate)
        points = SamplePoints.draw(
            q, system.parameters, 6, 3, {s: system.coordinate_ranges.get(s, (-1, 1)) for s in q}
        )
        check_inclusion(iota, q, functions, self.closure.basis, system.coordinates, points)
        return q, iota

    @property
    def coordinates(self) -> tuple[sp.Symbol, ...]:
        """q, the restricted coordinates (n of them)."""
        return self._restriction[0]

    @property
    def dependent_coordinates(self) -> tuple[sp.Symbol, ...]:
        """The coordinates of q̂ solved numerically from implicit holonomic constraints.

        None for an explicit ι_Q (see :class:`pfaffian.mechanics.implicit_reduced.
        ImplicitReducedSystem`, whose matrices are over q and these coordinates).
        """
        return ()

    def coordinate_arguments(self) -> tuple[Argument, ...]:
        """The kernel arguments that give the coordinates (``q``; a solved ``q_dep`` too).

        Returns
        -------
        tuple
            Argument specifications of :class:`~pfaffian.mechanics.codegen.Kernel`.
        """
        return (("q", self.coordinates),)

    def total_derivative(self, coordinates: Sequence[sp.Symbol]) -> TotalDerivative:
        """The derivative along some of x = [q, η] that every analysis uses (eqs 14, 20, 23).

        For an explicit ι_Q the terms are functions of q and η only, so it is the plain
        partial derivative; an implicit ι_Q adds the chain rule through q_d(q).

        Parameters
        ----------
        coordinates : sequence of sympy.Symbol
            The variables x (entries of :attr:`state`).

        Returns
        -------
        TotalDerivative
            Without dependent coordinates.
        """
        return TotalDerivative(tuple(coordinates))

    def inclusion_kernels(self) -> tuple[list[Kernel], str]:
        """Kernels and source of the dependent coordinates (Newton for an implicit ι_Q).

        Returns
        -------
        tuple
            ``(kernels, source)`` appended to every compiled model: for an explicit ι_Q
            ``dependent_start(q_dep)``, ``dependent_into(q, q_dep) -> True`` and
            ``dependent_coordinates(q)`` that do nothing
            (:mod:`pfaffian.mechanics.implicit_inclusion`).
        """
        return [], explicit_inclusion_source()

    @property
    def inclusion(self) -> sp.Matrix:
        """ι_Q(q): the full coordinates q̂ as functions of q (eq. 84 for the rover)."""
        return self._restriction[1]

    @cached_property
    def velocities(self) -> tuple[sp.Symbol, ...]:
        """q̇ symbols of the restricted coordinates."""
        index = {q: k for k, q in enumerate(self.system.coordinates)}
        return tuple(
            self.system.velocities[index[q]] if q in index else sp.Symbol(f"{q.name}_dot")
            for q in self.coordinates
        )

    @cached_property
    def sample_points(self) -> SamplePoints:
        """Random points over the restricted coordinates q (for numeric checks)."""
        system = self.system
        ranges = {q: system.coordinate_ranges.get(q, (-1.0, 1.0)) for q in self.coordinates}
        return SamplePoints.draw(self.coordinates, system.parameters, 6, 5, ranges)

    def on_Q(self, expression: sp.MatrixBase) -> sp.Matrix:
        """Substitute q̂ = ι_Q(q) into an expression over q̂ (eq. 5).

        Parameters
        ----------
        expression : sympy.MatrixBase
            A matrix over the unrestricted coordinates q̂.

        Returns
        -------
        sympy.Matrix
            The matrix over the restricted coordinates q.
        """
        substitution = dict(zip(self.system.coordinates, self.inclusion, strict=True))
        return sp.Matrix(expression).xreplace(substitution)

    @cached_property
    def J(self) -> sp.Matrix:
        """J(q) = ∂ι_Q/∂q, the n̂×n Jacobian of the inclusion (eq. 5, eq. 85)."""
        return self.inclusion.jacobian(sp.Matrix(self.coordinates))

    @cached_property
    def _constraint_rows_on_Q(self) -> sp.Matrix:
        return self.on_Q(self.system.constraints) * self.J

    @cached_property
    def E(self) -> sp.Matrix:
        """Constant m×r row selector with A = E Â J of full row rank m (eq. 4)."""
        rows = self._constraint_rows_on_Q
        values = self.sample_points.evaluate(rows.T)
        chosen = pivot_columns(values)
        E = sp.zeros(len(chosen), rows.rows)
        for i, k in enumerate(chosen):
            E[i, k] = 1
        return E

    @cached_property
    def A(self) -> sp.Matrix:
        """A(q) = E Â(ι_Q(q)) J(q), the m×n nonholonomic constraint matrix (eq. 4)."""
        return self.E * self._constraint_rows_on_Q

    @property
    def n(self) -> int:
        """n, the dimension of the restricted configuration manifold Q."""
        return len(self.coordinates)

    @property
    def m(self) -> int:
        """m, the number of (completely) nonholonomic constraints."""
        return int(self.A.rows)

    # ------------------------------------------------------------------ quasi-velocities
    @cached_property
    def _quasi(self) -> tuple[sp.Matrix, tuple[sp.Symbol, ...]]:
        A = self.A
        points = self.sample_points
        if self._given_null_basis is not None:
            N = sp.Matrix(self._given_null_basis)
            if N.shape != (self.n, self.n - self.m):
                raise ValidationError(
                    "null_basis", f"has shape {N.rows}×{N.cols}", f"{self.n}×{self.n - self.m}"
                )
            self._check_null_basis("null_basis", A, N, points)
            if self._quasi_velocities is None:
                return N, tuple(sp.Symbol(f"eta_{k + 1}", real=True) for k in range(N.cols))
            index = self._velocity_indices(self._quasi_velocities)
            if N.extract(index, list(range(N.cols))) != sp.eye(N.cols):
                raise ValidationError(
                    "null_basis",
                    "its rows of the named quasi-velocities are not the identity",
                    "N[rows of quasi_velocities, :] = I, so that η are those velocities",
                )
            return N, self._quasi_velocities
        if self._quasi_velocities is None:
            dependent = pivot_columns(points.evaluate(A))
            independent = [j for j in range(self.n) if j not in dependent]
        else:
            independent = self._velocity_indices(self._quasi_velocities)
            rest = [j for j in range(self.n) if j not in independent]
            if any(numeric_rank(v[:, rest]) < self.m for v in points.evaluate(A)):
                raise ValidationError(
                    "quasi_velocities",
                    "the remaining velocities cannot be solved from the constraints",
                    "independent velocities whose complement makes A invertible",
                )
        N = null_space_basis(A, independent)
        self._check_null_basis("quasi_velocities", A, N, points)
        return N, tuple(self.velocities[j] for j in independent)

    def _velocity_indices(self, chosen: Sequence[sp.Symbol]) -> list[int]:
        """Positions of chosen quasi-velocities among q̇, validated."""
        index = {v: k for k, v in enumerate(self.velocities)}
        unknown = [v for v in chosen if v not in index]
        if unknown:
            raise ValidationError(
                "quasi_velocities",
                f"{unknown} are not velocities of the restricted coordinates",
                f"a choice among {list(self.velocities)}",
            )
        if len(chosen) != self.n - self.m:
            raise ValidationError(
                "quasi_velocities", f"has {len(chosen)} entries", f"n − m = {self.n - self.m}"
            )
        return [index[v] for v in chosen]

    @property
    def N(self) -> sp.Matrix:
        """N(q): columns span ker A; q̇ = N(q) η (eq. 6, eq. 86 for the rover)."""
        return self._quasi[0]

    @property
    def quasi_velocities(self) -> tuple[sp.Symbol, ...]:
        """η symbols (n − m of them)."""
        return self._quasi[1]

    def time_derivative(self, matrix: sp.MatrixBase) -> sp.Matrix:
        """d/dt of a matrix over q along q̇ = N η (eqs 5 and 7).

        Parameters
        ----------
        matrix : sympy.MatrixBase
            A matrix over the restricted coordinates q.

        Returns
        -------
        sympy.Matrix
            Its time derivative over (q, η).
        """
        result = sp.zeros(*matrix.shape)
        for q, qdot in zip(
            self.coordinates, self.N * sp.Matrix(self.quasi_velocities), strict=True
        ):
            result += sp.Matrix(matrix).diff(q) * qdot
        return result

    # ------------------------------------------------------------------ dynamics
    @cached_property
    def full_velocities(self) -> sp.Matrix:
        """q̂̇ = J N η, the unrestricted velocities as functions of (q, η)."""
        return self.J * self.N * sp.Matrix(self.quasi_velocities)

    @cached_property
    def M(self) -> sp.Matrix:
        """M(q) = Jᵀ M̂(ι_Q(q)) J (eq. 6)."""
        return self.J.T * self.on_Q(self.system.mass_matrix) * self.J

    @cached_property
    def C(self) -> sp.Matrix:
        """C(q, q̇) = Jᵀ(M̂ J̇ + Ĉ(ι_Q, J q̇) J) along q̇ = N η (eq. 6)."""
        system = self.system
        C_hat = self.on_Q(system.coriolis_matrix).xreplace(
            dict(zip(system.velocities, self.full_velocities, strict=True))
        )
        J_dot = self.time_derivative(self.J)
        return self.J.T * (self.on_Q(system.mass_matrix) * J_dot + C_hat * self.J)

    @cached_property
    def M_r(self) -> sp.Matrix:
        """M_r(q) = Nᵀ M N, the reduced mass matrix (eq. 8)."""
        return self.N.T * self.M * self.N

    @cached_property
    def C_r(self) -> sp.Matrix:
        """C_r(q, η) = Nᵀ(M Ṅ + C N), the reduced Coriolis matrix (eq. 8)."""
        return self.N.T * (self.M * self.time_derivative(self.N) + self.C * self.N)

    @cached_property
    def g_r(self) -> sp.Matrix:
        """g_r(q) = Nᵀ Jᵀ ĝ(ι_Q(q)), reduced potential forces (eq. 8)."""
        return self.N.T * self.J.T * self.on_Q(self.system.potential_forces)

    @cached_property
    def B(self) -> sp.Matrix:
        """B(q) = Jᵀ B̂(ι_Q(q)) (eq. 6)."""
        return self.J.T * self.on_Q(self.system.inputs)

    @cached_property
    def B_r(self) -> sp.Matrix:
        """B_r(q) = Nᵀ Jᵀ B̂, reduced input matrix (eq. 8)."""
        return self.N.T * self.B

    @cached_property
    def bias(self) -> sp.Matrix:
        """C_r(q, η) η + g_r(q), the velocity and potential terms of eq. (8)."""
        return self.C_r * sp.Matrix(self.quasi_velocities) + self.g_r

    @cached_property
    def kinetic_energy(self) -> sp.Expr:
        """½ ηᵀ M_r η, the constrained kinetic energy (J)."""
        eta = sp.Matrix(self.quasi_velocities)
        return (eta.T * self.M_r * eta)[0, 0] / 2

    @cached_property
    def state(self) -> tuple[sp.Symbol, ...]:
        """x = [q, η] (eq. 9)."""
        return (*self.coordinates, *self.quasi_velocities)

    @cached_property
    def f(self) -> sp.Matrix:
        """Drift f(x) = [N η; −M_r⁻¹(C_r η + g_r)] (eq. 10)."""
        return sp.Matrix.vstack(
            self.N * sp.Matrix(self.quasi_velocities), -self.M_r.LUsolve(self.bias)
        )

    @cached_property
    def G(self) -> sp.Matrix:
        """Input matrix G(x) = [0; M_r⁻¹ B_r] (eq. 10)."""
        return sp.Matrix.vstack(sp.zeros(self.n, self.system.n_inputs), self.M_r.LUsolve(self.B_r))

    # ------------------------------------------------------------------ output
    @property
    def has_output(self) -> bool:
        """Whether an output function was given (so F and w exist)."""
        return self._output is not None

    @cached_property
    def output(self) -> sp.Matrix:
        """y = h(q), the output (eq. 18), with ι_Q substituted."""
        if self._output is None:
            raise ValidationError("output", "no output function was given to reduce_system")
        known = set(self.system.coordinates) | set(self.coordinates) | set(self.system.parameters)
        unknown = self._output.free_symbols - known
        if unknown:
            names = ", ".join(sorted(str(s) for s in unknown))
            raise ValidationError(
                "output", f"uses symbols without a value: {names}", "coordinates and parameters"
            )
        return self.on_Q(self._output)

    @cached_property
    def F(self) -> sp.Matrix:
        """Decoupling matrix F(q) = (∂h/∂q) N (eq. 23).

        Raises
        ------
        ValidationError
            If the output does not have b = n − m components (Assumption 4).
        """
        if self.output.rows != self.n - self.m:
            raise ValidationError(
                "output",
                f"has {self.output.rows} components",
                f"b = n − m = {self.n - self.m} (Assumption 4: F must be square)",
            )
        return self.jacobian_on_Q(self.output) * self.N

    def jacobian_on_Q(self, matrix: sp.MatrixBase) -> sp.Matrix:
        """∂X/∂q of a column over Q (eq. 23's ∂h/∂q).

        Parameters
        ----------
        matrix : sympy.MatrixBase
            A column over q (over q and the dependent coordinates of an implicit ι_Q).

        Returns
        -------
        sympy.Matrix
            Its Jacobian with respect to the restricted coordinates q.
        """
        return sp.Matrix(matrix).jacobian(sp.Matrix(self.coordinates))

    @cached_property
    def w(self) -> sp.Matrix:
        """Drift of the output acceleration, ÿ = w + F μ (eqs 21, 24): w = d/dt(F) η."""
        return self.time_derivative(self.F) * sp.Matrix(self.quasi_velocities)

    # ------------------------------------------------------------------ checks and compile
    def verify(self) -> Classification:
        """Run every check of the reduction and return the classification.

        Checks: N̂ spans ker Â; the holonomic constraints are closed combinations or verified
        given functions; p of them are known; ι_Q satisfies them and is tangent to D̄; the
        number of independent rows of Â J equals m = r − p; A N = 0 symbolically and N has
        full rank.

        Returns
        -------
        Classification
            The classification report.

        Raises
        ------
        ValidationError
            If any check fails.
        """
        classification = self.classification
        m = self.classification_counts[1]
        if self.m != m:
            raise ValidationError(
                "constraints",
                f"Â J has {self.m} independent rows on Q but the closure implies m = r − p = {m}",
                "consistent holonomic constraints",
            )
        variables = (*self.coordinates, *self.dependent_coordinates)
        if not vanishes_identically(self.A * self.N, variables, self.system.parameters):
            raise ValidationError("null_basis", "A N is not identically zero", "A N = 0")
        return classification

    def numeric(
        self,
        backend: str = "numba",
        cache: bool = True,
        uncertainty: Uncertainty | None = None,
    ) -> NumericModel:
        """Compile the reduced model to numeric kernels (see :mod:`pfaffian.mechanics.numeric`).

        Parameters
        ----------
        backend : {"numba", "python"}
            Compiled (numba ``njit``) or plain-Python scalar code from the same source.
        cache : bool
            Load from / store to the on-disk kernel cache.
        uncertainty : Uncertainty, optional
            Also compile the uncertain terms (``delta_M_r``, ``delta_bias``, ...), see
            :func:`pfaffian.mechanics.numeric.compile_reduced_system`.

        Returns
        -------
        NumericModel
            The compiled model.
        """
        from pfaffian.mechanics.numeric import compile_reduced_system

        return compile_reduced_system(self, uncertainty, backend=backend, cache=cache)


def reduce_system(system: ConstrainedSystem, **options: object) -> ReducedSystem:
    """Reduce a constrained system (eqs 3–10); see :class:`ReducedSystem` for the options.

    Parameters
    ----------
    system : ConstrainedSystem
        The unrestricted description.
    **options
        Keyword options of :class:`ReducedSystem` (``holonomic``, ``inclusion``,
        ``eliminate``, ``quasi_velocities``, ``null_basis``, ``full_null_basis``, ``output``,
        ``detect``).

    Returns
    -------
    ReducedSystem
        The lazily evaluated reduction.
    """
    allowed = (
        "holonomic", "inclusion", "eliminate", "quasi_velocities", "null_basis",
        "full_null_basis", "output", "detect",
    )  # fmt: skip
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValidationError(unknown[0], "is not an option of reduce_system", ", ".join(allowed))
    return ReducedSystem(system, **options)  # type: ignore[arg-type]
