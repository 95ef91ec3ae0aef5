"""A description in Kane form: generalized speeds that need not be coordinate rates.

Kane's method writes the velocities of a multibody system in generalized speeds u (o of
them) rather than in the coordinate rates: q̂̇ = W(q̂) u (the kinematic differential
equations), and a speed may have no coordinate at all (a wheel's spin rate when the wheel
angle is ignorable). With every speed free, Kane's equations Fr + Fr* = 0 (Kane & Levinson
1985, Ch. 6) read

    M_u(q̂) u̇ + h(q̂, u) + ĝ_u(q̂) = B_u(q̂) τ + Â_uᵀ λ,                      (K1)

with the generalized mass matrix M_u,rs = Σ m v_r·v_s + ω_r·I·ω_s over the partial
velocities, h the inertia forces that remain at u̇ = 0 (quadratic in u), ĝ_u the
generalized forces of gravity and springs with the sign of ĝ in eq. (2), and the velocity
constraints Â_u(q̂) u = 0 (linear and homogeneous in the speeds). Their constraint forces
do no work on admissible motions, so they enter (K1) as Â_uᵀ λ — the same argument that
gives eq. (2) for Pfaffian rows. A description with coordinates rates as speeds (W = I,
h = Ĉ q̂̇) is eq. (2) itself.

The reduction is that of eqs (6)–(8) with u in place of q̂̇: u = N_u(q̂) η with
Â_u N_u = 0, and M_r = N_uᵀ M_u N_u, C_r η + g_r = N_uᵀ (M_u Ṅ_u η + h + ĝ_u),
B_r = N_uᵀ B_u — Kane's nonholonomic equations F̃r + F̃r* = 0 — evaluated numerically by
:class:`~pfaffian.mechanics.implicit.ImplicitReduction`, which also solves dependent
coordinates of configuration constraints.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from pfaffian.errors import ValidationError
from pfaffian.mechanics.codegen import array_function
from pfaffian.mechanics.system import (
    ConstrainedSystem,
    SystemSizes,
    as_matrix,
    check_rows_and_inputs,
    parameter_values,
)

#: Relative tolerance of the numeric symmetry and homogeneity checks of a Kane description.
CHECK_RTOL = 1e-9


class KaneSystem(SystemSizes):
    """A constrained system described in Kane form (eq. K1 of :mod:`pfaffian.mechanics.kane`).

    Parameters
    ----------
    coordinates : sequence of sympy.Symbol
        Generalized coordinates q̂ (n̂), rad or m.
    speeds : sequence of sympy.Symbol
        Generalized speeds u (o), rad/s or m/s.
    kinematics : matrix-like
        W(q̂), n̂×o: q̂̇ = W u (the kinematic differential equations).
    constraints : matrix-like
        Â_u(q̂), r×o: the velocity constraints Â_u u = 0.
    mass_matrix : matrix-like
        M_u(q̂), o×o, symmetric positive definite (kg, kg·m, kg·m²).
    velocity_forces : matrix-like
        h(q̂, u), o entries, homogeneous quadratic in u (N or N·m): the generalized inertia
        forces at u̇ = 0, with the sign of M_u u̇.
    inputs : matrix-like
        B_u(q̂), o×s: the generalized active forces of the inputs per unit input;
        ``sympy.zeros(o, 0)`` for a passive system.
    potential_forces : matrix-like, optional
        ĝ_u(q̂), o entries (N or N·m): minus the input-free generalized active forces
        (gravity, springs); default zero.
    parameters : Mapping[sympy.Symbol, float], optional
        Values of every other symbol (SI units).
    name : str, optional
        Name of the system.
    input_names : sequence of str, optional
        Names of the inputs (default ``tau_1`` …).
    coordinate_ranges : Mapping[sympy.Symbol, tuple of float], optional
        Sampling interval per coordinate for the numeric checks (default (−1, 1)).
    samples : int, optional
        Number of random sample points for the numeric checks.

    Raises
    ------
    ValidationError
        Naming the field: shapes, symbols without a value, an M_u that is not symmetric
        positive definite or an h that is not quadratic in u at a sample point, dependent
        constraint rows, too few inputs, or an input column in im Â_uᵀ (Assumption 2).
    """

    #: The velocities are generalized speeds (read by the reduction).
    kane_form = True

    def __init__(
        self,
        coordinates: Sequence[sp.Symbol],
        speeds: Sequence[sp.Symbol],
        *,
        kinematics: object,
        constraints: object,
        mass_matrix: object,
        velocity_forces: object,
        inputs: object,
        potential_forces: object | None = None,
        parameters: Mapping[sp.Symbol, float] | None = None,
        name: str = "system",
        input_names: Sequence[str] | None = None,
        coordinate_ranges: Mapping[sp.Symbol, tuple[float, float]] | None = None,
        samples: int = 6,
    ) -> None:
        check = ConstrainedSystem._check_symbols
        self.name = name
        self.coordinates = check(coordinates, "coordinates")
        self.speeds = check(speeds, "speeds")
        if set(self.coordinates) & set(self.speeds):
            raise ValidationError("speeds", "share a symbol with the coordinates")
        n, o = len(self.coordinates), len(self.speeds)
        self.kinematics = as_matrix(kinematics, "kinematics", (n, o))
        self.constraints = as_matrix(constraints, "constraints", (None, o))
        self.mass_matrix = as_matrix(mass_matrix, "mass_matrix", (o, o))
        self.velocity_forces = as_matrix(velocity_forces, "velocity_forces", (o, 1))
        self.inputs = as_matrix(inputs, "inputs", (o, None))
        self.potential_forces = (
            sp.zeros(o, 1)
            if potential_forces is None
            else as_matrix(potential_forces, "potential_forces", (o, 1))
        )
        self.parameters = parameter_values(parameters)
        self._check_description(input_names, coordinate_ranges, samples)

    # ------------------------------------------------------------------ sizes (and SystemSizes)
    @property
    def velocities(self) -> tuple[sp.Symbol, ...]:
        """The generalized speeds u (the velocities of the reduction, eq. 6)."""
        return self.speeds

    @property
    def n_speeds(self) -> int:
        """o, the number of generalized speeds."""
        return len(self.speeds)

    def _described_terms(self) -> tuple[object, ...]:
        """q̂, u, W, Â_u, M_u, h, ĝ_u, B_u (hashed by :attr:`fingerprint`)."""
        return (
            self.coordinates,
            self.speeds,
            self.kinematics,
            self.constraints,
            self.mass_matrix,
            self.velocity_forces,
            self.potential_forces,
            self.inputs,
        )

    # ------------------------------------------------------------------ validation
    def _symbol_fields(self) -> dict[str, tuple[sp.MatrixBase, frozenset[sp.Symbol], str]]:
        """h may use the speeds too; every other matrix only coordinates and parameters."""
        allowed = "coordinates and parameters listed in `parameters`"
        fields: dict[str, tuple[sp.MatrixBase, frozenset[sp.Symbol], str]] = {
            "kinematics": (self.kinematics, frozenset(), allowed),
            "constraints": (self.constraints, frozenset(), allowed),
            "mass_matrix": (self.mass_matrix, frozenset(), allowed),
            "velocity_forces": (
                self.velocity_forces,
                frozenset(self.speeds),
                "coordinates, speeds and parameters listed in `parameters`",
            ),
            "potential_forces": (self.potential_forces, frozenset(), allowed),
            "inputs": (self.inputs, frozenset(), allowed),
        }
        return fields

    def _compile(self, matrix: sp.MatrixBase, speeds: bool = False) -> Callable[..., np.ndarray]:
        values = {k: sp.Float(v) for k, v in self.parameters.items()}
        expressions = sp.Matrix(matrix).xreplace(values)
        arguments = [*self.coordinates, *(self.speeds if speeds else ())]
        function = array_function(list(expressions), arguments)
        shape = expressions.shape
        return lambda point: np.array(function(*point), dtype=float).reshape(shape)

    def _validate_numerically(self) -> None:
        points = self.sample_points()
        r, o, s = self.n_constraints, self.n_speeds, self.n_inputs
        if 0 < s < o - r:
            raise ValidationError(
                "inputs",
                f"has {s} columns, fewer than the {o - r} independent speeds",
                f"s ≥ o − r = {o - r} (Assumption 2), or none for a passive system",
            )
        mass = self._compile(self.mass_matrix)
        rows = self._compile(self.constraints)
        inputs = self._compile(self.inputs)
        forces = self._compile(self.velocity_forces, speeds=True)
        rng = np.random.default_rng(3)
        for point in points.values:
            where = ", ".join(f"{q}={v:.3g}" for q, v in zip(self.coordinates, point, strict=True))
            M = mass(point)
            scale = np.max(np.abs(M)) if np.all(np.isfinite(M)) else np.inf
            if not np.isfinite(scale) or np.max(np.abs(M - M.T)) > CHECK_RTOL * scale:
                raise ValidationError("mass_matrix", f"is not symmetric at {where}", "M_u = M_uᵀ")
            if np.min(np.linalg.eigvalsh(M)) <= 0:
                raise ValidationError("mass_matrix", f"is not positive definite at {where}")
            u = rng.uniform(-1.0, 1.0, o)
            h1 = forces(np.concatenate([point, u]))[:, 0]
            h2 = forces(np.concatenate([point, 2.0 * u]))[:, 0]
            if np.max(np.abs(h2 - 4.0 * h1)) > CHECK_RTOL * max(1.0, np.max(np.abs(h2))):
                raise ValidationError(
                    "velocity_forces",
                    f"is not homogeneous quadratic in the speeds at {where}",
                    "h(q̂, 2u) = 4 h(q̂, u): velocity-dependent loads are not supported",
                )
            check_rows_and_inputs(rows(point), inputs(point), where)
