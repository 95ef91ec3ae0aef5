"""A symbolic reduction whose ι_Q is implicit: q_d solved from φ(q, q_d) = 0 in the kernels.

:class:`~pfaffian.mechanics.reduction.ReducedSystem` needs ι_Q in closed form. When a
holonomic constraint φ(q̂) = 0 cannot be solved for the coordinates it removes, the
matrices of the reduction can still be written over q̂ on Q: the dependent coordinates q_d
stay symbols, and every derivative along Q is taken through the implicit function theorem,

    J = ∂ι_Q/∂q = [I; −(∂φ/∂q_d)⁻¹ ∂φ/∂q]          (eq. 5, the dependent rows),

    d/dt X(q̂) = Σ_k ∂X/∂q̂_k q̂̇_k,   q̂̇ = J N η     (eq. 7 along Q),

    F = ∂h/∂q̂ J N                                   (eq. 23, h over q̂).

M, C, B, N, M_r, C_r, g_r, B_r, F, w and the uncertain terms (eqs 6–8, 21, 35–40) are
then those of :class:`ReducedSystem` with this J and this time derivative; they equal the
closed-form ones wherever ι_Q has a closed form (the tests compare a differential drive
reduced both ways). The compiled kernels receive q and solve q_d numerically: the closed
loop by Newton's method from the previous step's value (``dependent_into``), the kernels
called from Python from the declared start (``dependent_coordinates``; see
:mod:`pfaffian.mechanics.implicit_inclusion`). The symbolic inverse of ∂φ/∂q_d is affordable
for a few dependent coordinates; for the bicycle's large description use the numeric
:class:`~pfaffian.mechanics.implicit.ImplicitReduction`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cached_property

import numpy as np
import sympy as sp

from pfaffian.errors import ConvergenceError, SingularityError, ValidationError
from pfaffian.mechanics.codegen import Argument, Kernel, Solved
from pfaffian.mechanics.holonomic import HolonomicConstraint
from pfaffian.mechanics.implicit_inclusion import (
    NEWTON_ITERATIONS,
    NEWTON_STEP_TOLERANCE,
    implicit_inclusion_source,
)
from pfaffian.mechanics.lie import TotalDerivative
from pfaffian.mechanics.reduction import IDENTITY_ATOL, Classification, ReducedSystem
from pfaffian.mechanics.sampling import SamplePoints, max_abs_at
from pfaffian.mechanics.system import ConstrainedSystem, fingerprint


class ImplicitReducedSystem(ReducedSystem):
    """The reduction of eqs (3)–(10) with ι_Q given implicitly by φ(q, q_d) = 0.

    Parameters
    ----------
    system : ConstrainedSystem
        The unrestricted description.
    holonomic : sequence of sympy.Expr
        The p holonomic constraint functions φ(q̂) (verified as for ``reduce_system``:
        dφ in the row space of Â, independent).
    dependent : sequence of sympy.Symbol
        The p coordinates q_d solved from φ = 0 (∂φ/∂q_d invertible on the states used).
    initial : sequence of float, optional
        Starting values of q_d for Newton's method (default zero).
    **options
        ``quasi_velocities``, ``null_basis``, ``full_null_basis``, ``output``, ``detect``
        of :class:`ReducedSystem` (not ``inclusion`` or ``eliminate``).

    Raises
    ------
    ValidationError
        Naming ``dependent`` or ``initial`` for wrong counts or symbols, or the option
        that cannot be combined with an implicit ι_Q.
    """

    def __init__(
        self,
        system: ConstrainedSystem,
        *,
        holonomic: Sequence[sp.Expr],
        dependent: Sequence[sp.Symbol],
        initial: Sequence[float] | None = None,
        **options: object,
    ) -> None:
        for name in ("inclusion", "eliminate"):
            if name in options:
                raise ValidationError(
                    name, "is not an option of an implicit reduction", "holonomic and dependent"
                )
        if isinstance(holonomic, sp.Basic) or isinstance(dependent, sp.Basic):
            raise ValidationError("holonomic", "is a single expression", "a sequence")
        super().__init__(system, holonomic=holonomic, **options)  # type: ignore[arg-type]
        self._dependent = tuple(dependent)
        if len(self._dependent) != len(self._given_holonomic):
            raise ValidationError(
                "dependent",
                f"lists {len(self._dependent)} coordinates for "
                f"{len(self._given_holonomic)} constraints",
                "one dependent coordinate per holonomic constraint",
            )
        coordinates = set(system.coordinates)
        if any(q not in coordinates for q in self._dependent) or len(set(self._dependent)) != len(
            self._dependent
        ):
            raise ValidationError(
                "dependent", f"{list(self._dependent)} are not distinct coordinates of the system"
            )
        start = np.zeros(len(self._dependent)) if initial is None else np.asarray(initial, float)
        if start.shape != (len(self._dependent),) or not np.all(np.isfinite(start)):
            raise ValidationError(
                "initial", f"is {initial!r}", f"{len(self._dependent)} finite numbers"
            )
        self._initial = start

    # ------------------------------------------------------------------ identity
    @cached_property
    def fingerprint(self) -> str:
        """Hash of the system, the reduction choices and the implicit declaration."""
        return fingerprint(
            super().fingerprint, "implicit ι_Q", self._dependent, self._initial.tolist()
        )

    @property
    def dependent_coordinates(self) -> tuple[sp.Symbol, ...]:
        """q_d, solved numerically from φ(q, q_d) = 0."""
        return self._dependent

    @property
    def initial(self) -> np.ndarray:
        """The starting values of q_d for Newton's method."""
        return self._initial.copy()

    @cached_property
    def phi(self) -> sp.Matrix:
        """φ(q̂), the p implicit holonomic constraint functions."""
        return sp.Matrix(len(self._given_holonomic), 1, list(self._given_holonomic))

    def coordinate_arguments(self) -> tuple[Argument, ...]:
        """``q`` and ``q_dep = dependent_coordinates(q)`` (solved in the kernel).

        Returns
        -------
        tuple
            Argument specifications of :class:`~pfaffian.mechanics.codegen.Kernel`.
        """
        return (
            ("q", self.coordinates),
            Solved("q_dep", "dependent_coordinates(q)", self._dependent),
        )

    def total_derivative(self, coordinates: Sequence[sp.Symbol]) -> TotalDerivative:
        """The chain rule through q_d(q) along some of x = [q, η] (eq. 5).

        d f/d x_k = ∂f/∂x_k + Σ_d ∂f/∂q_d ∂q_d/∂x_k, with ∂q_d/∂q the dependent rows of
        :attr:`J` (implicit function theorem) and ∂q_d/∂η = 0; numerically q_d is solved by
        :meth:`solve_dependent` and ∂q_d/∂q is J's rows evaluated there.

        Parameters
        ----------
        coordinates : sequence of sympy.Symbol
            The variables x; they must contain every coordinate of q.

        Returns
        -------
        TotalDerivative
            With the dependent coordinates, their gradient and the numeric solver.

        Raises
        ------
        ValidationError
            If a coordinate of q is missing from ``coordinates``.
        """
        coordinates = tuple(coordinates)
        missing = [q for q in self.coordinates if q not in coordinates]
        if missing:
            raise ValidationError(
                "coordinates",
                f"lack {[str(q) for q in missing]}: q_d depends on every coordinate of q",
                "a selection of the state containing q",
            )
        positions = [coordinates.index(q) for q in self.coordinates]
        gradient = sp.zeros(len(self._dependent), len(coordinates))
        for column, k in enumerate(positions):
            gradient[:, k] = self._dependent_gradient[:, column]
        evaluate = self._dependent_gradient_function
        width = len(coordinates)

        def solve(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            points = np.atleast_2d(np.asarray(points, dtype=float))
            unique, inverse = np.unique(points[:, positions], axis=0, return_inverse=True)
            q_dep = np.array([self.solve_dependent(q) for q in unique]).reshape(len(unique), -1)
            values = np.zeros((len(unique), len(self._dependent), width))
            for i, (q, d) in enumerate(zip(unique, q_dep, strict=True)):
                values[i][:, positions] = evaluate(np.concatenate([q, d]))
            index = np.asarray(inverse).reshape(-1)
            return q_dep[index], values[index]

        return TotalDerivative(coordinates, self._dependent, gradient, solve)

    @cached_property
    def _dependent_gradient(self) -> sp.Matrix:
        """∂q_d/∂q = −(∂φ/∂q_d)⁻¹ ∂φ/∂q: the dependent rows of J, over (q, q_d)."""
        rows = [list(self.system.coordinates).index(q) for q in self._dependent]
        return self.J.extract(rows, list(range(self.J.cols)))

    @cached_property
    def _dependent_gradient_function(self) -> Callable[[np.ndarray], np.ndarray]:
        symbols = (*self.coordinates, *self._dependent)
        points = SamplePoints(tuple(symbols), np.zeros((0, len(symbols))), self.system.parameters)
        return points.evaluator(self._dependent_gradient)

    def inclusion_kernels(self) -> tuple[list[Kernel], str]:
        """φ, ∂φ/∂q_d and Newton's method (:mod:`pfaffian.mechanics.implicit_inclusion`).

        Returns
        -------
        tuple
            ``(kernels, source)``.
        """
        arguments = (("q", self.coordinates), ("q_dep", self._dependent))
        kernels = [
            Kernel("phi", arguments, self.phi),
            Kernel("phi_dependent", arguments, self.phi.jacobian(sp.Matrix(self._dependent))),
        ]
        return kernels, implicit_inclusion_source(self._initial.tolist())

    # ------------------------------------------------------------------ numeric ι_Q
    def solve_dependent(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """q_d at q by Newton's method (the rule of the compiled ``dependent_into``).

        Parameters
        ----------
        q : numpy.ndarray
            Restricted coordinates, n entries.
        guess : numpy.ndarray, optional
            Start (default: :attr:`initial`).

        Returns
        -------
        numpy.ndarray
            q_d, p entries.

        Raises
        ------
        SingularityError
            If ∂φ/∂q_d is singular at an iterate.
        ConvergenceError
            If the iteration does not converge.
        """
        residual, jacobian = self._newton_functions
        q_dep = np.array(self._initial if guess is None else guess, dtype=float)
        for _ in range(NEWTON_ITERATIONS):
            point = np.concatenate([q, q_dep])
            matrix = jacobian(point)
            if not np.all(np.isfinite(matrix)) or np.linalg.matrix_rank(matrix) < len(q_dep):
                raise SingularityError(
                    "∂φ/∂q_d of the holonomic constraints",
                    f"at q = {np.asarray(q).tolist()}: {list(self._dependent)} are not determined",
                )
            step = np.linalg.solve(matrix, residual(point)[:, 0])
            q_dep = q_dep - step
            if np.max(np.abs(step)) <= NEWTON_STEP_TOLERANCE * max(1.0, np.max(np.abs(q_dep))):
                return q_dep
        raise ConvergenceError(
            "Newton's method for the dependent coordinates",
            f"no convergence after {NEWTON_ITERATIONS} iterations at q = {np.asarray(q).tolist()}",
        )

    @cached_property
    def _newton_functions(
        self,
    ) -> tuple[Callable[[np.ndarray], np.ndarray], Callable[[np.ndarray], np.ndarray]]:
        symbols = (*self.coordinates, *self._dependent)
        points = SamplePoints(tuple(symbols), np.zeros((0, len(symbols))), self.system.parameters)
        return (
            points.evaluator(self.phi),
            points.evaluator(self.phi.jacobian(sp.Matrix(self._dependent))),
        )

    # ------------------------------------------------------------------ restriction
    @cached_property
    def _restriction(self) -> tuple[tuple[sp.Symbol, ...], sp.Matrix]:
        system = self.system
        p = self.classification_counts[0]
        if p != len(self._dependent):
            raise ValidationError(
                "dependent",
                f"lists {len(self._dependent)} coordinates but the closure shows p = {p}",
                f"{p} holonomic constraints and dependent coordinates",
            )
        kept = tuple(q for q in system.coordinates if q not in self._dependent)
        return kept, sp.Matrix(system.coordinates)

    @cached_property
    def holonomic_constraints(self) -> list[HolonomicConstraint]:
        """The given φ, verified on Q: dφ annihilates D = im N̂ at the sample points of Q.

        An implicit constraint need not have dφ in the row space of Â off Q (φ = f(θ) −
        f(g) has dφ = f'(θ) dθ − f'(g) dg, a multiple of the row dθ − dg only where θ = g),
        so the check of ``reduce_system`` over all of q̂ is made on Q.

        Raises
        ------
        ValidationError
            Naming ``holonomic[k]`` if dφ_k does not annihilate D on Q.
        """
        N_hat = self.full_null_basis
        gradient = self.phi.jacobian(sp.Matrix(self.system.coordinates))
        for k in range(self.phi.rows):
            leak = max_abs_at(self.sample_points, gradient[k, :] * N_hat)
            if leak > IDENTITY_ATOL:
                raise ValidationError(
                    f"holonomic[{k}]",
                    f"dφ of {sp.sstr(self.phi[k])} does not annihilate the admissible "
                    f"velocities on Q (|dφ N̂| = {leak:.3g})",
                    "φ whose differential is a combination of the constraint rows on Q",
                )
        return [HolonomicConstraint(f, None, "given") for f in self.phi]

    @cached_property
    def sample_points(self) -> SamplePoints:
        """Random points of Q: q drawn as for ``ReducedSystem``, q_d solved, over (q, q_d)."""
        system = self.system
        ranges = {q: system.coordinate_ranges.get(q, (-1.0, 1.0)) for q in self.coordinates}
        drawn = SamplePoints.draw(self.coordinates, system.parameters, 6, 5, ranges)
        rows = [np.concatenate([q, self.solve_dependent(q)]) for q in drawn.values]
        return SamplePoints(
            (*self.coordinates, *self._dependent), np.array(rows), dict(system.parameters)
        )

    @cached_property
    def J(self) -> sp.Matrix:
        """J = ∂ι_Q/∂q by the implicit function theorem (eq. 5), over (q, q_d).

        Raises
        ------
        ValidationError
            If a given φ fails :attr:`holonomic_constraints`' check (every term uses J).
        """
        self.holonomic_constraints  # noqa: B018  (verifies φ on Q before it is used)
        q_hat = sp.Matrix(self.system.coordinates)
        gradient = self.phi.jacobian(q_hat)
        columns = [list(self.system.coordinates).index(q) for q in self.coordinates]
        rows = [list(self.system.coordinates).index(q) for q in self._dependent]
        dependent = -gradient.extract(list(range(self.phi.rows)), rows).LUsolve(
            gradient.extract(list(range(self.phi.rows)), columns)
        )
        J = sp.zeros(q_hat.rows, len(columns))
        for j, k in enumerate(columns):
            J[k, j] = 1
        for i, k in enumerate(rows):
            J[k, :] = dependent[i, :]
        return J.applyfunc(sp.cancel)

    def time_derivative(self, matrix: sp.MatrixBase) -> sp.Matrix:
        """d/dt of a matrix over q̂ along Q: Σ_k ∂X/∂q̂_k q̂̇_k with q̂̇ = J N η (eq. 7).

        Parameters
        ----------
        matrix : sympy.MatrixBase
            A matrix over q̂ (on Q).

        Returns
        -------
        sympy.Matrix
            Its time derivative over (q, q_d, η).
        """
        result = sp.zeros(*matrix.shape)
        for q, q_dot in zip(self.system.coordinates, self.full_velocities, strict=True):
            result += sp.Matrix(matrix).diff(q) * q_dot
        return result

    def jacobian_on_Q(self, matrix: sp.MatrixBase) -> sp.Matrix:
        """∂X/∂q along Q: ∂X/∂q̂ J (so that F = ∂h/∂q̂ J N, eq. 23).

        Parameters
        ----------
        matrix : sympy.MatrixBase
            A column over q̂.

        Returns
        -------
        sympy.Matrix
            Its Jacobian with respect to q, over (q, q_d).
        """
        return sp.Matrix(matrix).jacobian(sp.Matrix(self.system.coordinates)) * self.J

    def verify(self) -> Classification:
        """The checks of :meth:`ReducedSystem.verify`, plus φ = 0 and dφ J = 0 on Q.

        Returns
        -------
        Classification
            The classification report.

        Raises
        ------
        ValidationError
            If any check fails.
        """
        classification = super().verify()
        tangent = self.jacobian_on_Q(self.phi)
        if max_abs_at(self.sample_points, sp.Matrix.vstack(self.phi, tangent.T)) > IDENTITY_ATOL:
            raise ValidationError("holonomic", "φ or dφ J does not vanish on Q", "φ = 0, dφ J = 0")
        return classification


def reduce_implicit(
    system: ConstrainedSystem,
    *,
    holonomic: Sequence[sp.Expr],
    dependent: Sequence[sp.Symbol],
    **options: object,
) -> ImplicitReducedSystem:
    """Reduce a system whose holonomic constraints are kept implicit (see the module).

    Parameters
    ----------
    system : ConstrainedSystem
        The unrestricted description.
    holonomic : sequence of sympy.Expr
        φ(q̂), p functions.
    dependent : sequence of sympy.Symbol
        q_d, p coordinates solved numerically.
    **options
        ``initial`` and the options of ``reduce_system`` except ``inclusion`` and
        ``eliminate``.

    Returns
    -------
    ImplicitReducedSystem
        The lazily evaluated reduction.
    """
    allowed = (
        "initial", "quasi_velocities", "null_basis", "full_null_basis", "output", "detect",
    )  # fmt: skip
    unknown = sorted(set(options) - set(allowed))
    if unknown:
        raise ValidationError(unknown[0], "is not an option of reduce_implicit", ", ".join(allowed))
    return ImplicitReducedSystem(
        system,
        holonomic=holonomic,
        dependent=dependent,
        **options,  # type: ignore[arg-type]
    )
