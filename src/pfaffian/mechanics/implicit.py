"""Reduced dynamics with implicit holonomic constraints, evaluated numerically (eqs 3–10).

When a holonomic constraint φ(q̂) = 0 has no closed-form solution (the bicycle's pitch as a
function of lean and steer; a bead on x + sin x/2 + y + sin y/2 = 0), the inclusion
ι_Q: q ↦ q̂ is evaluated numerically: the dependent coordinates q_d are solved from
φ(q, q_d) = 0 by Newton's method from the previous value, and the Jacobian follows from the
implicit function theorem, J = [I; −(∂φ/∂q_d)⁻¹ ∂φ/∂q] (eq. 5).

The reduced equations of eq. (8) are then assembled at a state from the small symbolic
pieces of the description, never from the large products of the symbolic reduction:
with the admissible velocities q̂̇ = N̂(q̂) η (Â N̂ = 0, N̂ the identity on the rows of the
quasi-velocities η, eq. 6) and Ṅ̂ = −Â_D⁻¹ Â̇ N̂ on the dependent rows (from d/dt(Â N̂) = 0),

    M_r = N̂ᵀ M̂ N̂,   C_r η + g_r = N̂ᵀ (M̂ Ṅ̂ η + Ĉ q̂̇ + ĝ),   B_r = N̂ᵀ B̂,

which equal eq. (8) because dφ lies in the row space of Â, so that N̂ = J N. A description in
Kane form (:class:`~pfaffian.mechanics.kane.KaneSystem`: generalized speeds u with
q̂̇ = W(q̂) u, velocity constraints Â_u u = 0, Kane's M_u, h and ĝ_u) is reduced the same
way with u in place of q̂̇: N̂ spans ker Â_u, q̂̇ = W N̂ η, Ṅ̂ = −Â_D⁻¹ Â̇_u N̂ and the
velocity forces Ĉ q̂̇ become h(q̂, u). All arithmetic
is analytic, so every function here also accepts complex arguments: complex-step
derivatives through the Newton solve and the linear solves are exact to rounding
(:mod:`pfaffian.analysis.linearization`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from functools import cached_property

import numpy as np
import sympy as sp

from pfaffian.errors import ConvergenceError, SingularityError, ValidationError
from pfaffian.mechanics.codegen import array_function
from pfaffian.mechanics.holonomic import closed_combinations
from pfaffian.mechanics.implicit_kernels import Kernels, Piece, kernel_key, load_kernels
from pfaffian.mechanics.kane import KaneSystem
from pfaffian.mechanics.numeric_lie import NumericClosure, numeric_closure
from pfaffian.mechanics.sampling import numeric_rank
from pfaffian.mechanics.system import ConstrainedSystem

#: Newton's method stops when the largest |φ_i| is below this (units of φ).
NEWTON_TOLERANCE = 1e-14
#: Newton iterations before :class:`~pfaffian.errors.ConvergenceError`.
NEWTON_MAX_ITERATIONS = 50
#: ∂φ/∂q_d counts as singular when its smallest singular value is below this times |∂φ/∂q̂|.
SINGULAR_RCOND = 1e-12


def compile_matrix(
    matrix: sp.MatrixBase, arguments: Sequence[sp.Symbol], parameters: dict[sp.Symbol, float]
) -> Callable[..., np.ndarray]:
    """Compile a symbolic matrix to a numpy function of one flat argument vector.

    Parameters
    ----------
    matrix : sympy.MatrixBase
        Expressions in ``arguments`` and the parameters.
    arguments : sequence of sympy.Symbol
        The variables, in the order of the argument vector.
    parameters : dict
        Parameter values substituted before compiling.

    Returns
    -------
    callable
        ``f(values) -> ndarray`` of the matrix's shape; complex values give complex results.
    """
    values = {k: sp.Float(v) for k, v in parameters.items()}
    expressions = sp.Matrix(matrix).xreplace(values)
    shape = expressions.shape
    function = array_function(list(expressions), list(arguments))

    def evaluate(point: np.ndarray) -> np.ndarray:
        entries = function(*point)
        dtype = complex if np.iscomplexobj(point) else float
        return np.array(entries, dtype=dtype).reshape(shape)

    return evaluate


class ImplicitReduction:
    """Reduced quasi-velocity dynamics of a system with implicit holonomic constraints.

    Parameters
    ----------
    system : ConstrainedSystem or KaneSystem
        The unrestricted description, with the coordinate rates or Kane's generalized speeds
        as velocities; the time derivative of each holonomic constraint must vanish on every
        admissible velocity (dφ W N̂ = 0: for eq. (2), dφ in the row space of Â).
    holonomic : sequence of sympy.Expr
        The p holonomic constraint functions φ(q̂), zero on Q; none (p = 0) gives the
        numeric reduction of a purely nonholonomic system; ``None`` detects them as the
        closed constant-coefficient combinations of the rows of Â that sympy integrates
        (:func:`pfaffian.mechanics.holonomic.closed_combinations`).
    dependent : sequence of sympy.Symbol
        The p coordinates q_d solved from φ = 0 (∂φ/∂q_d invertible near the states used).
    quasi_velocities : sequence of sympy.Symbol
        n̂ − r velocity symbols (o − r speeds of a :class:`KaneSystem`) of ``system`` chosen
        as η (the remaining velocities must be solvable from the constraints).
    initial : sequence of float, optional
        Starting values of q_d for Newton's method (default zero: Assumption 12 puts
        q̂ = 0 on Q).
    samples : int, optional
        Sample points of Q at which the description is checked.
    cache : bool, optional
        Keep the generated numeric pieces in the kernel cache (keyed by the description;
        a second process skips the symbolic differentiation).

    Raises
    ------
    ValidationError
        Naming ``holonomic``, ``dependent`` or ``quasi_velocities``: wrong counts, unknown
        symbols, a dφ outside the row space of Â at a sample point, or dependent velocities
        that the constraints do not determine.
    """

    def __init__(
        self,
        system: ConstrainedSystem | KaneSystem,
        *,
        holonomic: Sequence[sp.Expr] | None,
        dependent: Sequence[sp.Symbol],
        quasi_velocities: Sequence[sp.Symbol],
        initial: Sequence[float] | None = None,
        samples: int = 4,
        cache: bool = True,
    ) -> None:
        self.system = system
        self._cache = cache
        #: Whether the velocities are Kane's generalized speeds (q̂̇ = W u).
        self.kane_form = bool(getattr(system, "kane_form", False))
        if isinstance(holonomic, sp.Basic) or isinstance(dependent, sp.Basic):
            raise ValidationError("holonomic", "is a single expression", "a sequence")
        if holonomic is None:
            holonomic = self._detected()
        self.holonomic = sp.Matrix(len(holonomic), 1, [sp.sympify(h) for h in holonomic])
        self.dependent = tuple(dependent)
        index = {q: k for k, q in enumerate(system.coordinates)}
        if len(self.dependent) != self.holonomic.rows:
            raise ValidationError(
                "dependent",
                f"lists {len(self.dependent)} coordinates for {self.holonomic.rows} constraints",
                "one dependent coordinate per holonomic constraint",
            )
        unknown = [q for q in self.dependent if q not in index]
        if unknown or len(set(self.dependent)) != len(self.dependent):
            raise ValidationError(
                "dependent", f"{list(self.dependent)} are not distinct coordinates of the system"
            )
        stray = self.holonomic.free_symbols - set(system.coordinates) - set(system.parameters)
        if stray:
            raise ValidationError(
                "holonomic",
                f"uses symbols without a value: {', '.join(sorted(map(str, stray)))}",
                "coordinates and parameters",
            )
        self._dependent_index = [index[q] for q in self.dependent]
        self._kept_index = [
            k for k in range(system.n_coordinates) if k not in self._dependent_index
        ]
        self.coordinates = tuple(system.coordinates[k] for k in self._kept_index)
        self.quasi_velocities = tuple(quasi_velocities)
        velocity_index = {v: k for k, v in enumerate(system.velocities)}
        wrong = [v for v in self.quasi_velocities if v not in velocity_index]
        n_free = len(system.velocities) - system.n_constraints
        if (
            wrong
            or len(set(self.quasi_velocities)) != n_free
            or len(self.quasi_velocities) != n_free
        ):
            raise ValidationError(
                "quasi_velocities",
                f"is {list(self.quasi_velocities)}",
                f"{n_free} distinct velocities among {list(system.velocities)}",
            )
        self._independent = [velocity_index[v] for v in self.quasi_velocities]
        self._dependent_velocities = [
            k for k in range(len(system.velocities)) if k not in self._independent
        ]
        start = np.zeros(len(self.dependent)) if initial is None else np.asarray(initial, float)
        if start.shape != (len(self.dependent),) or not np.all(np.isfinite(start)):
            raise ValidationError(
                "initial", f"is {initial!r}", f"{len(self.dependent)} finite numbers"
            )
        self._initial = start
        self._guess = start.copy()
        self._check(samples)

    def _detected(self) -> list[sp.Expr]:
        """Potentials of the closed combinations of the constraint rows."""
        system = self.system
        found = closed_combinations(system.constraints, system.coordinates, system.sample_points())
        potentials = [c.potential for c in found if c.potential is not None]
        if not potentials:
            raise ValidationError(
                "holonomic",
                "no closed combination of the constraint rows with a closed-form potential "
                "was detected",
                "give the holonomic constraint functions with holonomic=[...]",
            )
        return potentials

    # ------------------------------------------------------------------ sizes and names
    @property
    def initial(self) -> np.ndarray:
        """The starting values of the dependent coordinates for Newton's method."""
        return self._initial.copy()

    @property
    def n(self) -> int:
        """n = n̂ − p, the dimension of Q."""
        return len(self.coordinates)

    @property
    def state(self) -> tuple[sp.Symbol, ...]:
        """x = [q, η] (eq. 9)."""
        return (*self.coordinates, *self.quasi_velocities)

    @property
    def n_inputs(self) -> int:
        """s, the number of inputs."""
        return self.system.n_inputs

    @property
    def n_eta(self) -> int:
        """n̂ − r, the number of quasi-velocities."""
        return len(self.quasi_velocities)

    @property
    def coordinate_names(self) -> list[str]:
        """Names of q."""
        return [str(q) for q in self.coordinates]

    @property
    def quasi_velocity_names(self) -> list[str]:
        """Names of η."""
        return [str(v) for v in self.quasi_velocities]

    @property
    def full_coordinate_names(self) -> list[str]:
        """Names of q̂."""
        return [str(q) for q in self.system.coordinates]

    @property
    def input_names(self) -> list[str]:
        """Names of τ."""
        return list(self.system.input_names)

    # ------------------------------------------------------------------ compiled pieces
    def _pieces(self) -> list[Piece]:
        """The matrices evaluated numerically (generated once, see :mod:`.implicit_kernels`)."""
        system = self.system
        q = tuple(system.coordinates)
        pieces = [
            Piece("phi", self.holonomic, q),
            Piece("phi_gradient", self.holonomic.jacobian(sp.Matrix(q)), q),
            Piece("mass", system.mass_matrix, q),
            Piece("constraints", system.constraints, q),
            Piece("d_constraints", system.constraints, q, derivative="plain"),
            Piece("potential_forces", system.potential_forces, q),
            Piece("inputs", system.inputs, q),
        ]
        if isinstance(system, KaneSystem):  # (a restored record has no symbolic pieces)
            pieces += [
                Piece("kinematics", system.kinematics, q),
                Piece("kane_forces", system.velocity_forces, (*q, *system.speeds)),
            ]
        else:
            pieces.append(Piece("d_mass", system.mass_matrix, q, derivative="symmetric"))
        return pieces

    @cached_property
    def _kernels(self) -> Kernels:
        return load_kernels(
            self.kernel_key(),
            self._pieces,
            self.system.parameters,
            name=self.system.name,
            cache=self._cache,
        )

    def kernel_key(self) -> str:
        """The cache key of the numeric pieces: the description and the declarations.

        Returns
        -------
        str
            A hexadecimal digest (see :func:`~pfaffian.mechanics.implicit_kernels.kernel_key`).
        """
        return kernel_key(
            self.system.fingerprint,
            self.holonomic,
            [str(q) for q in self.dependent],
            self.kane_form,
        )

    def _phi(self, q_hat: np.ndarray) -> np.ndarray:
        return self._kernels.evaluate("phi", q_hat)

    def _phi_gradient(self, q_hat: np.ndarray) -> np.ndarray:
        return self._kernels.evaluate("phi_gradient", q_hat)

    def _mass(self, q_hat: np.ndarray) -> np.ndarray:
        return self._kernels.evaluate("mass", q_hat)

    def _constraints(self, q_hat: np.ndarray) -> np.ndarray:
        return self._kernels.evaluate("constraints", q_hat)

    def _potential_forces(self, q_hat: np.ndarray) -> np.ndarray:
        return self._kernels.evaluate("potential_forces", q_hat)

    def _inputs(self, q_hat: np.ndarray) -> np.ndarray:
        return self._kernels.evaluate("inputs", q_hat)

    def _constraints_rate(self, q_hat: np.ndarray, q_hat_dot: np.ndarray) -> np.ndarray:
        """Â̇ = Σ_k ∂Â/∂q̂_k q̂̇_k."""
        derivatives = self._kernels.derivatives("d_constraints", q_hat)
        rate: np.ndarray = np.einsum("kij,k->ij", derivatives, q_hat_dot)
        return rate

    def coordinate_rates(self, q_hat: np.ndarray, u: np.ndarray) -> np.ndarray:
        """q̂̇ = W(q̂) u (the identity for a description in coordinate rates).

        Parameters
        ----------
        q_hat : numpy.ndarray
            Full coordinates.
        u : numpy.ndarray
            Velocities of the description (coordinate rates or generalized speeds).

        Returns
        -------
        numpy.ndarray
            The coordinate rates, n̂ entries.
        """
        if not self.kane_form:
            return u
        rates: np.ndarray = self._kernels.evaluate("kinematics", q_hat) @ u
        return rates

    def _velocity_forces(self, q_hat: np.ndarray, u: np.ndarray) -> np.ndarray:
        """Ĉ q̂̇ of eq. (2), or Kane's h(q̂, u) (eq. K1 of :mod:`pfaffian.mechanics.kane`)."""
        if self.kane_form:
            point = np.concatenate([q_hat, u])
            forces: np.ndarray = self._kernels.evaluate("kane_forces", point)[:, 0]
            return forces
        return self._coriolis(q_hat, u)

    def _coriolis(self, q_hat: np.ndarray, q_hat_dot: np.ndarray) -> np.ndarray:
        """Ĉ(q̂, q̂̇) q̂̇ = (Σ_i ∂M̂/∂q̂_i q̂̇_i) q̂̇ − ½ ∂(q̂̇ᵀM̂q̂̇)/∂q̂ (Christoffel, eq. 2)."""
        dM = self._kernels.derivatives("d_mass", q_hat)
        rate: np.ndarray = np.einsum("kij,k,j->i", dM, q_hat_dot, q_hat_dot)
        gradient: np.ndarray = np.einsum("kij,i,j->k", dM, q_hat_dot, q_hat_dot)
        return rate - 0.5 * gradient

    # ------------------------------------------------------------------ the inclusion ι_Q
    def full_coordinates(self, q: np.ndarray, guess: np.ndarray | None = None) -> np.ndarray:
        """ι_Q(q): solve φ(q, q_d) = 0 for the dependent coordinates by Newton's method.

        Parameters
        ----------
        q : numpy.ndarray
            Restricted coordinates, n entries (real or complex).
        guess : numpy.ndarray, optional
            Starting value of q_d (default: the last solution found).

        Returns
        -------
        numpy.ndarray
            q̂, n̂ entries.

        Raises
        ------
        SingularityError
            If ∂φ/∂q_d is singular at an iterate.
        ConvergenceError
            If Newton's method does not reach :data:`NEWTON_TOLERANCE`.
        """
        q = np.asarray(q)
        dtype = complex if np.iscomplexobj(q) else float
        full = np.zeros(self.system.n_coordinates, dtype=dtype)
        full[self._kept_index] = q
        if not self.dependent:
            return full
        full[self._dependent_index] = self._guess if guess is None else guess
        for _ in range(NEWTON_MAX_ITERATIONS):
            residual = self._phi(full)[:, 0]
            gradient = self._phi_gradient(full)
            jacobian = gradient[:, self._dependent_index]
            scale = np.linalg.norm(gradient.real, 2)
            smallest = np.linalg.svd(jacobian.real, compute_uv=False)[-1]
            if not np.isfinite(scale) or smallest <= SINGULAR_RCOND * scale:
                raise SingularityError(
                    "∂φ/∂q_d of the holonomic constraints",
                    f"at q = {np.real(q).tolist()}: the dependent coordinates "
                    f"{list(self.dependent)} are not determined there",
                )
            step = np.linalg.solve(jacobian, residual)
            full[self._dependent_index] -= step
            if np.max(np.abs(residual)) < NEWTON_TOLERANCE and np.max(np.abs(step)) < 1e-12:
                break
        else:
            raise ConvergenceError(
                "Newton's method for the dependent coordinates",
                f"|φ| = {np.max(np.abs(residual)):.3g} after {NEWTON_MAX_ITERATIONS} "
                f"iterations at q = {np.real(q).tolist()}",
            )
        if not np.iscomplexobj(full):
            self._guess = full[self._dependent_index].copy()
        return full

    def inclusion_jacobian(self, q_hat: np.ndarray) -> np.ndarray:
        """J = ∂ι_Q/∂q by the implicit function theorem (eq. 5), n̂×n.

        Parameters
        ----------
        q_hat : numpy.ndarray
            A point of Q in the full coordinates.

        Returns
        -------
        numpy.ndarray
            J, with the identity on the kept rows.
        """
        J = np.zeros((self.system.n_coordinates, self.n), dtype=np.asarray(q_hat).dtype)
        J[self._kept_index, :] = np.eye(self.n)
        if not self.dependent:
            return J
        gradient = self._phi_gradient(q_hat)
        J[self._dependent_index, :] = -np.linalg.solve(
            gradient[:, self._dependent_index], gradient[:, self._kept_index]
        )
        return J

    # ------------------------------------------------------------------ quasi-velocities
    def full_null_basis(self, q_hat: np.ndarray) -> np.ndarray:
        """N̂(q̂) with Â N̂ = 0 and the identity on the rows of η (eq. 6).

        Parameters
        ----------
        q_hat : numpy.ndarray
            Full coordinates (real or complex; any point, not only on Q).

        Returns
        -------
        numpy.ndarray
            n̂×(n̂−r) (o×(o−r) over the speeds of a :class:`KaneSystem`).
        """
        A = self._constraints(q_hat)
        N = np.zeros((len(self.system.velocities), len(self._independent)), dtype=A.dtype)
        N[self._independent, :] = np.eye(len(self._independent))
        N[self._dependent_velocities, :] = -np.linalg.solve(
            A[:, self._dependent_velocities], A[:, self._independent]
        )
        return N

    def reduced_terms(
        self, q_hat: np.ndarray, eta: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """M_r, C_r η + g_r, B_r (eq. 8) and q̂̇ at a point of Q.

        Parameters
        ----------
        q_hat : numpy.ndarray
            Full coordinates on Q (from :meth:`full_coordinates`).
        eta : numpy.ndarray
            Quasi-velocities.

        Returns
        -------
        tuple of numpy.ndarray
            ``(M_r, bias, B_r, q_hat_dot)``.
        """
        N = self.full_null_basis(q_hat)
        u = N @ eta
        q_hat_dot = self.coordinate_rates(q_hat, u)
        A = self._constraints(q_hat)
        N_dot = np.zeros_like(N)
        N_dot[self._dependent_velocities, :] = -np.linalg.solve(
            A[:, self._dependent_velocities], self._constraints_rate(q_hat, q_hat_dot) @ N
        )
        M = self._mass(q_hat)
        forces = (
            M @ (N_dot @ eta)
            + self._velocity_forces(q_hat, u)
            + self._potential_forces(q_hat)[:, 0]
        )
        return N.T @ M @ N, N.T @ forces, N.T @ self._inputs(q_hat), q_hat_dot

    def rates(self, x: np.ndarray, tau: np.ndarray | None = None) -> np.ndarray:
        """ẋ = f(x) + G(x) τ (eqs 9–10) at x = [q, η].

        Parameters
        ----------
        x : numpy.ndarray
            State, n + (n̂ − r) entries (real or complex).
        tau : numpy.ndarray, optional
            Inputs (default zero), N·m or N.

        Returns
        -------
        numpy.ndarray
            [q̇, η̇].
        """
        x = np.asarray(x)
        q, eta = x[: self.n], x[self.n :]
        q_hat = self.full_coordinates(q)
        M_r, bias, B_r, q_hat_dot = self.reduced_terms(q_hat, eta)
        force = -bias if tau is None else B_r @ np.asarray(tau) - bias
        return np.concatenate([q_hat_dot[self._kept_index], np.linalg.solve(M_r, force)])

    def admissible_fields(self, q_hat: np.ndarray) -> np.ndarray:
        """The admissible directions in q̂: the columns of W N̂ (of N̂ for eq. 2).

        Parameters
        ----------
        q_hat : numpy.ndarray
            Full coordinates (real or complex).

        Returns
        -------
        numpy.ndarray
            n̂×(number of quasi-velocities).
        """
        N = self.full_null_basis(q_hat)
        if not self.kane_form:
            return N
        fields: np.ndarray = self._kernels.evaluate("kinematics", q_hat) @ N
        return fields

    # ------------------------------------------------------------------ classification
    def verify_classification(self, samples: int = 3, seed: int = 0) -> NumericClosure:
        """Check the declared p against the numeric involutive closure of D = ker Â.

        The closure is grown by numeric Lie brackets of N̂'s columns at random points of q̂
        (:func:`pfaffian.mechanics.numeric_lie.numeric_closure`); it must have dimension
        n̂ − p, so that the declared holonomic constraints are all there are and the other
        m = r − p constraints are completely nonholonomic.

        Parameters
        ----------
        samples : int, optional
            Number of random points.
        seed : int, optional
            Seed of the points.

        Returns
        -------
        NumericClosure
            Dimensions, singular values and the independent brackets.

        Raises
        ------
        ValidationError
            If dim D̄ ≠ n̂ − p at a sample point (field ``holonomic``).
        """
        system = self.system
        points = system.sample_points(samples, seed).values
        closure = numeric_closure(self.admissible_fields, list(points))
        p = len(self.dependent)
        expected = system.n_coordinates - p
        if any(d != expected for d in closure.dimensions):
            raise ValidationError(
                "holonomic",
                f"the numeric involutive closure has dimensions {list(closure.dimensions)} at "
                f"the sample points, so p = {system.n_coordinates - closure.dimension}, but "
                f"{p} holonomic constraints are declared",
                f"p = n̂ − dim D̄ constraints (dim D̄ = {expected} for the declared p = {p})",
            )
        return closure

    # ------------------------------------------------------------------ checks
    def _check(self, samples: int) -> None:
        """dφ in the row space of Â and η admissible, at sample points of Q."""
        system = self.system
        rng = np.random.default_rng(11)
        ranges = [system.coordinate_ranges.get(q, (-1.0, 1.0)) for q in self.coordinates]
        r = system.n_constraints
        for _ in range(samples):
            q = np.array([rng.uniform(0.5 * lo, 0.5 * hi) for lo, hi in ranges])
            q_hat = self.full_coordinates(q, self._initial)
            A = self._constraints(q_hat)
            where = ", ".join(
                f"{s}={v:.3g}" for s, v in zip(system.coordinates, q_hat, strict=True)
            )
            if numeric_rank(A[:, self._dependent_velocities]) < r:
                raise ValidationError(
                    "quasi_velocities",
                    f"the remaining velocities are not determined by the constraints at {where}",
                    "a choice whose complement makes the constraint columns invertible",
                )
            gradient = self._phi_gradient(q_hat)
            fields = self.admissible_fields(q_hat)
            leak = float(np.linalg.norm(gradient @ fields))
            size = float(np.linalg.norm(gradient)) * max(float(np.linalg.norm(fields)), 1.0)
            if self.dependent and leak > 1e-8 * size:
                raise ValidationError(
                    "holonomic",
                    f"dφ does not vanish on the admissible velocities at {where} "
                    f"(|dφ W N̂| = {leak:.3g})",
                    "holonomic constraints whose time derivatives are combinations of the "
                    "velocity constraints",
                )
        self._guess = self._initial.copy()
