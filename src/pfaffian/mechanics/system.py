"""Describe a mechanical system with Pfaffian constraints (paper Sec. II, eqs 1–2).

A :class:`ConstrainedSystem` is built from sympy objects: generalized coordinates q̂,
the kinetic energy T(q̂, q̂̇) or the mass matrix M̂(q̂), the potential V(q̂) or the
potential forces ĝ(q̂), the Pfaffian constraint rows Â(q̂) (eq. 1), the input matrix B̂(q̂)
and optional disturbance directions Ĵ_d(q̂) (eq. 34). It derives M̂ as the Hessian of T
in the velocities, Ĉ from the Christoffel symbols of the first kind (so that
d/dt M̂ − 2Ĉ is skew-symmetric) and ĝ = ∂V/∂q̂, and validates the description.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from functools import cached_property
from typing import ClassVar

import numpy as np
import sympy as sp

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import fingerprint as fingerprint  # re-exported
from pfaffian.mechanics.sampling import SamplePoints, numeric_rank


def velocity_symbols(coordinates: Sequence[sp.Symbol]) -> tuple[sp.Symbol, ...]:
    """Default velocity symbols ``<name>_dot`` for a list of coordinates.

    Parameters
    ----------
    coordinates : sequence of sympy.Symbol
        Generalized coordinates.

    Returns
    -------
    tuple of sympy.Symbol
        One real symbol per coordinate.
    """
    return tuple(sp.Symbol(f"{q.name}_dot", real=True) for q in coordinates)


def as_matrix(value: object, field: str, shape: tuple[int | None, int | None]) -> sp.Matrix:
    """Convert ``value`` to a sympy Matrix and check its shape.

    Parameters
    ----------
    value : object
        Anything ``sympy.Matrix`` accepts.
    field : str
        Name used in the error message.
    shape : tuple of (int or None)
        Required ``(rows, cols)``; ``None`` leaves a dimension free.

    Returns
    -------
    sympy.Matrix
        The converted matrix.

    Raises
    ------
    ValidationError
        If the conversion fails or the shape is wrong.
    """
    try:
        matrix = sp.Matrix(value)
    except (TypeError, ValueError, sp.SympifyError) as exc:
        raise ValidationError(field, f"cannot be read as a matrix ({exc})") from None
    rows, cols = shape
    want = f"{rows if rows is not None else 'any'}×{cols if cols is not None else 'any'}"
    if (rows is not None and matrix.rows != rows) or (cols is not None and matrix.cols != cols):
        raise ValidationError(field, f"has shape {matrix.rows}×{matrix.cols}", f"shape {want}")
    return matrix


def christoffel_matrix(
    mass_matrix: sp.MatrixBase,
    coordinates: Sequence[sp.Symbol],
    velocities: Sequence[sp.Symbol],
) -> sp.Matrix:
    """Coriolis/centrifugal matrix from Christoffel symbols of the first kind.

    ``C[k, j] = Σ_i Γ_kji q̇_i`` with ``Γ_kji = ½(∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k)``.
    With this choice ``d/dt M − 2C`` is skew-symmetric.

    Parameters
    ----------
    mass_matrix : sympy.MatrixBase
        Symmetric n×n mass matrix M(q).
    coordinates : sequence of sympy.Symbol
        The n coordinates q.
    velocities : sequence of sympy.Symbol
        The n velocity symbols q̇.

    Returns
    -------
    sympy.Matrix
        The n×n matrix C(q, q̇).
    """
    n = len(coordinates)
    dM = [mass_matrix.diff(q) for q in coordinates]
    C = sp.zeros(n, n)
    for k in range(n):
        for j in range(n):
            C[k, j] = sum(
                (
                    sp.Rational(1, 2) * (dM[i][k, j] + dM[j][k, i] - dM[k][i, j]) * velocities[i]
                    for i in range(n)
                ),
                sp.S.Zero,
            )
    return C


def parameter_values(parameters: Mapping[sp.Symbol, float] | None) -> dict[sp.Symbol, float]:
    """Check parameter values: finite real numbers (field ``parameters.<name>``).

    Parameters
    ----------
    parameters : Mapping[sympy.Symbol, float] or None
        Symbol → value.

    Returns
    -------
    dict
        Symbol → float.
    """
    values: dict[sp.Symbol, float] = {}
    for key, value in dict(parameters or {}).items():
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise ValidationError(f"parameters.{key}", f"is {value!r}", "a real number") from None
        if not np.isfinite(number):
            raise ValidationError(f"parameters.{key}", f"is {value}", "a finite number")
        values[sp.sympify(key)] = number
    return values


def checked_input_names(names: Sequence[str] | None, count: int) -> tuple[str, ...]:
    """Input names, one per input (default ``tau_1`` …; field ``input_names``).

    Parameters
    ----------
    names : sequence of str or None
        The given names.
    count : int
        The number of inputs.

    Returns
    -------
    tuple of str
        The names.
    """
    if isinstance(names, str) or (names is not None and not all(isinstance(x, str) for x in names)):
        raise ValidationError("input_names", f"is {names!r}", "a sequence of strings")
    result = tuple(f"tau_{k + 1}" for k in range(count)) if names is None else tuple(names)
    if len(result) != count:
        raise ValidationError("input_names", f"has {len(result)} names", f"{count}, one per input")
    return result


def checked_ranges(
    coordinates: Sequence[sp.Symbol], ranges: Mapping[sp.Symbol, tuple[float, float]] | None
) -> dict[sp.Symbol, tuple[float, float]]:
    """Sampling intervals per coordinate (field ``coordinate_ranges.<name>``).

    Parameters
    ----------
    coordinates : sequence of sympy.Symbol
        The coordinates.
    ranges : Mapping or None
        Coordinate → (low, high).

    Returns
    -------
    dict
        Coordinate → (low, high), finite with low < high.
    """
    checked: dict[sp.Symbol, tuple[float, float]] = {}
    for key, interval in dict(ranges or {}).items():
        field = f"coordinate_ranges.{key}"
        if key not in coordinates:
            raise ValidationError(field, "is not a coordinate", "a key of `coordinates`")
        try:
            low, high = (float(v) for v in interval)
        except (TypeError, ValueError):
            raise ValidationError(field, f"is {interval!r}", "(low, high) numbers") from None
        if not (np.isfinite(low) and np.isfinite(high) and low < high):
            raise ValidationError(field, f"is ({low}, {high})", "finite low < high")
        checked[key] = (low, high)
    return checked


def check_rows_and_inputs(A: np.ndarray, B: np.ndarray, where: str) -> None:
    """Independent constraint rows, and no input column in im Âᵀ (eq. 1, Assumption 2).

    Parameters
    ----------
    A : numpy.ndarray
        The constraint rows at a point, r×n.
    B : numpy.ndarray
        The input matrix at the point, n×s.
    where : str
        The point, for the message.

    Raises
    ------
    ValidationError
        Field ``constraints`` or ``inputs``.
    """
    r = A.shape[0]
    if numeric_rank(A) < r:
        raise ValidationError(
            "constraints",
            f"rows are linearly dependent at {where} (rank {numeric_rank(A)} < {r})",
            "r everywhere linearly independent rows (eq. 1)",
        )
    for j in range(B.shape[1]):
        if numeric_rank(np.column_stack([A.T, B[:, j]])) == numeric_rank(A.T):
            raise ValidationError(
                "inputs",
                f"column {j} lies in the image of Âᵀ at {where}: it is a constraint "
                "force direction and moves nothing",
                "no column of B̂ in im Âᵀ (Assumption 2)",
            )


class SystemSizes:
    """What every description shares: its sizes, sample points, fingerprint, symbol check.

    Shared by :class:`ConstrainedSystem` (rows Â over q̂̇) and
    :class:`~pfaffian.mechanics.kane.KaneSystem` (rows Â_u over the speeds u). A subclass
    lists the terms of its description in :meth:`_described_terms` (hashed by
    :attr:`fingerprint`) and the matrices and their allowed symbols in
    :meth:`_symbol_fields` (checked by :meth:`_check_free_symbols`).
    """

    coordinates: tuple[sp.Symbol, ...]
    constraints: sp.Matrix
    inputs: sp.Matrix
    input_names: tuple[str, ...]
    parameters: dict[sp.Symbol, float]
    coordinate_ranges: dict[sp.Symbol, tuple[float, float]]
    _samples: int

    def _check_description(
        self,
        input_names: Sequence[str] | None,
        coordinate_ranges: Mapping[sp.Symbol, tuple[float, float]] | None,
        samples: int,
    ) -> None:
        """Keep the input names, sampling ranges and count; check the symbols and numbers.

        Raises
        ------
        ValidationError
            Naming the field (see the subclass).
        """
        self.input_names = checked_input_names(input_names, self.inputs.cols)
        self.coordinate_ranges = checked_ranges(self.coordinates, coordinate_ranges)
        checks.whole(samples, "samples", "an integer, 1 ≤ samples ≤ 1000", lambda v: 1 <= v <= 1000)
        self._samples = samples
        self._check_free_symbols()
        self._validate_numerically()

    def _validate_numerically(self) -> None:
        """The checks of the description at its sample points (of each subclass)."""
        raise NotImplementedError

    def sample_points(self, count: int | None = None, seed: int = 0) -> SamplePoints:
        """Random points in configuration space, with parameter values substituted.

        Parameters
        ----------
        count : int, optional
            Number of points (default: the ``samples`` given at construction).
        seed : int, optional
            Random seed.

        Returns
        -------
        SamplePoints
            Points over the coordinates.
        """
        return SamplePoints.draw(
            self.coordinates, self.parameters, count or self._samples, seed, self.coordinate_ranges
        )

    def _described_terms(self) -> tuple[object, ...]:
        """The terms that define the description (symbols and matrices), in a fixed order."""
        raise NotImplementedError

    @cached_property
    def fingerprint(self) -> str:
        """Hash of the description (used to key caches of derived and compiled objects)."""
        return fingerprint(
            *self._described_terms(),
            self.input_names,
            sorted((str(k), v) for k, v in self.parameters.items()),
        )

    def _symbol_fields(self) -> dict[str, tuple[sp.MatrixBase, frozenset[sp.Symbol], str]]:
        """Field → (matrix, symbols it may use besides the coordinates and parameters,
        the allowed text of the error)."""
        raise NotImplementedError

    def _check_free_symbols(self) -> None:
        """Every symbol of every matrix is a coordinate, a parameter or allowed by its field.

        Raises
        ------
        ValidationError
            Naming the first field with a symbol without a value.
        """
        known = set(self.coordinates) | set(self.parameters)
        for field, (matrix, extra, allowed) in self._symbol_fields().items():
            unknown = matrix.free_symbols - known - extra
            if unknown:
                names = ", ".join(sorted(str(s) for s in unknown))
                raise ValidationError(field, f"uses symbols without a value: {names}", allowed)

    @property
    def n_coordinates(self) -> int:
        """n̂, the number of generalized coordinates."""
        return len(self.coordinates)

    @property
    def n_constraints(self) -> int:
        """r, the number of velocity constraint rows."""
        return int(self.constraints.rows)

    @property
    def n_inputs(self) -> int:
        """s, the number of inputs."""
        return int(self.inputs.cols)


class ConstrainedSystem(SystemSizes):
    """A mechanical system with Pfaffian constraints, eq. (2) of the paper.

    A subclass with ``plant_only = True`` describes a system that is only simulated, never
    given a tracking controller (the slip plant of :mod:`pfaffian.mechanics.contact`):
    fewer inputs than admissible directions are allowed there (Assumption 2 is a condition
    of the controller, not of the mechanics).

    Exactly one of ``kinetic_energy`` and ``mass_matrix`` must be given; at most one of
    ``potential`` and ``potential_forces``.

    Parameters
    ----------
    coordinates : sequence of sympy.Symbol
        Generalized coordinates q̂ (n̂ of them).
    constraints : matrix-like
        Pfaffian rows Â(q̂), shape r×n̂ (eq. 1): Â q̂̇ = 0.
    inputs : matrix-like
        Input matrix B̂(q̂), shape n̂×s (columns are the directions of the inputs τ);
        ``sympy.zeros(n̂, 0)`` describes a passive system (analysis, linearization and
        open-loop simulation; a tracking controller needs s ≥ n̂ − r inputs).
    kinetic_energy : sympy.Expr, optional
        T(q̂, q̂̇), quadratic in the velocities; M̂ is its Hessian in the velocities.
    mass_matrix : matrix-like, optional
        M̂(q̂), symmetric positive definite n̂×n̂.
    potential : sympy.Expr, optional
        V(q̂); ĝ = ∂V/∂q̂.
    potential_forces : matrix-like, optional
        ĝ(q̂) directly (n̂ entries).
    disturbance_directions : matrix-like, optional
        Ĵ_d(q̂), shape n̂×w (eq. 34): the generalized directions of disturbance forces.
    parameters : Mapping[sympy.Symbol, float], optional
        Numeric values of every symbol other than coordinates and velocities (lengths in m,
        masses in kg, inertias in kg·m²). Used for validation at sample points and when
        compiling numeric kernels.
    velocities : sequence of sympy.Symbol, optional
        Symbols for q̂̇; default ``<coordinate>_dot``.
    name : str, optional
        Human-readable name.
    input_names : sequence of str, optional
        Names of the inputs τ (default ``tau_1`` ... ``tau_s``).
    coordinate_ranges : Mapping[sympy.Symbol, tuple of float], optional
        Sampling interval per coordinate for the numeric checks (default (−1, 1)).
    samples : int, optional
        Number of random sample points for the numeric checks.

    Raises
    ------
    ValidationError
        On a shape mismatch, an unknown symbol, a mass matrix that is not symmetric positive
        definite at a sample point, linearly dependent constraint rows, fewer inputs than
        admissible directions, or an input column in the image of Âᵀ (Assumption 2).
    """

    #: Whether the system is only simulated (see the class docstring).
    plant_only: ClassVar[bool] = False

    def __init__(
        self,
        coordinates: Sequence[sp.Symbol],
        *,
        constraints: object,
        inputs: object,
        kinetic_energy: sp.Expr | None = None,
        mass_matrix: object | None = None,
        potential: sp.Expr | None = None,
        potential_forces: object | None = None,
        disturbance_directions: object | None = None,
        parameters: Mapping[sp.Symbol, float] | None = None,
        velocities: Sequence[sp.Symbol] | None = None,
        name: str = "system",
        input_names: Sequence[str] | None = None,
        coordinate_ranges: Mapping[sp.Symbol, tuple[float, float]] | None = None,
        samples: int = 6,
    ) -> None:
        self.name = name
        self.coordinates = self._check_symbols(coordinates, "coordinates")
        n = len(self.coordinates)
        self.velocities = (
            velocity_symbols(self.coordinates)
            if velocities is None
            else self._check_symbols(velocities, "velocities")
        )
        if len(self.velocities) != n:
            raise ValidationError(
                "velocities", f"has {len(self.velocities)} symbols", f"{n}, one per coordinate"
            )
        self.parameters = parameter_values(parameters)

        if (kinetic_energy is None) == (mass_matrix is None):
            raise ValidationError(
                "kinetic_energy", "give exactly one of kinetic_energy and mass_matrix"
            )
        if kinetic_energy is not None:
            T = sp.sympify(kinetic_energy)
            self._check_quadratic(T)
            self.mass_matrix = sp.hessian(T, self.velocities)
        else:
            self.mass_matrix = as_matrix(mass_matrix, "mass_matrix", (n, n))

        if potential is not None and potential_forces is not None:
            raise ValidationError("potential", "give at most one of potential and potential_forces")
        #: V(q̂) in J, or ``None`` when only ĝ was given.
        self.potential: sp.Expr | None
        if potential_forces is not None:
            self.potential = None
            self.potential_forces = as_matrix(potential_forces, "potential_forces", (n, 1))
        else:
            self.potential = sp.S.Zero if potential is None else sp.sympify(potential)
            self.potential_forces = sp.Matrix([self.potential.diff(q) for q in self.coordinates])

        self.constraints = as_matrix(constraints, "constraints", (None, n))
        self.inputs = as_matrix(inputs, "inputs", (n, None))
        self.disturbance_directions = (
            sp.zeros(n, 0)
            if disturbance_directions is None
            else as_matrix(disturbance_directions, "disturbance_directions", (n, None))
        )
        self._check_description(input_names, coordinate_ranges, samples)

    # ------------------------------------------------------------------ derived terms
    @cached_property
    def coriolis_matrix(self) -> sp.Matrix:
        """Ĉ(q̂, q̂̇) from Christoffel symbols of the first kind (eq. 2)."""
        return christoffel_matrix(self.mass_matrix, self.coordinates, self.velocities)

    @cached_property
    def kinetic_energy(self) -> sp.Expr:
        """T = ½ q̂̇ᵀ M̂ q̂̇, joules."""
        qd = sp.Matrix(self.velocities)
        return (qd.T * self.mass_matrix * qd)[0, 0] / 2

    def _described_terms(self) -> tuple[object, ...]:
        """q̂, q̂̇, M̂, V, ĝ, Â, B̂, Ĵ_d (hashed by :attr:`fingerprint`)."""
        return (
            self.coordinates,
            self.velocities,
            self.mass_matrix,
            self.potential,
            self.potential_forces,
            self.constraints,
            self.inputs,
            self.disturbance_directions,
        )

    # ------------------------------------------------------------------ validation
    @staticmethod
    def _check_symbols(symbols: Sequence[sp.Symbol], field: str) -> tuple[sp.Symbol, ...]:
        symbols = tuple(symbols)
        if not symbols:
            raise ValidationError(field, "is empty", "at least one sympy Symbol")
        for s in symbols:
            if not isinstance(s, sp.Symbol):
                raise ValidationError(field, f"entry {s!r} is not a sympy Symbol")
        if len(set(symbols)) != len(symbols):
            raise ValidationError(field, "contains a symbol twice", "distinct symbols")
        return symbols

    def _check_quadratic(self, T: sp.Expr) -> None:
        if not T.free_symbols & set(self.velocities):
            raise ValidationError("kinetic_energy", "does not depend on any velocity symbol")
        scale = sp.Symbol("_scale")
        scaled = T.xreplace({v: scale * v for v in self.velocities})
        if sp.expand(scaled - scale**2 * T) != 0:
            raise ValidationError(
                "kinetic_energy",
                "is not a homogeneous quadratic form in the velocities",
                "T = ½ q̂̇ᵀ M̂(q̂) q̂̇",
            )

    def _symbol_fields(self) -> dict[str, tuple[sp.MatrixBase, frozenset[sp.Symbol], str]]:
        """Every matrix in the coordinates and the parameters only."""
        allowed = "coordinates, or parameters listed in `parameters`"
        matrices = {
            "mass_matrix": self.mass_matrix,
            "potential_forces": self.potential_forces,
            "constraints": self.constraints,
            "inputs": self.inputs,
            "disturbance_directions": self.disturbance_directions,
        }
        return {field: (matrix, frozenset(), allowed) for field, matrix in matrices.items()}

    def _validate_numerically(self) -> None:
        if sp.expand(self.mass_matrix - self.mass_matrix.T) != sp.zeros(*self.mass_matrix.shape):
            raise ValidationError("mass_matrix", "is not symmetric", "M̂ = M̂ᵀ")
        points = self.sample_points()
        r, n, s = self.n_constraints, self.n_coordinates, self.n_inputs
        # s = 0: a passive system (no inputs), for analysis and open loop
        if 0 < s < n - r and not self.plant_only:
            raise ValidationError(
                "inputs",
                f"has {s} columns, fewer than the {n - r} admissible directions",
                f"s ≥ n̂ − r = {n - r} (Assumption 2)",
            )
        mass = points.evaluator(self.mass_matrix)
        A_hat = points.evaluator(self.constraints)
        B_hat = points.evaluator(self.inputs)
        for point in points.values:
            where = ", ".join(f"{q}={v:.3g}" for q, v in zip(self.coordinates, point, strict=True))
            M = mass(point)
            if not np.all(np.isfinite(M)) or np.min(np.linalg.eigvalsh(M)) <= 0:
                raise ValidationError(
                    "mass_matrix", f"is not positive definite at {where}", "M̂ ≻ 0"
                )
            check_rows_and_inputs(A_hat(point), B_hat(point), where)
