"""Tracking-error zero dynamics of observable internal states and their local stability.

Construction (eqs 27–33 and 94–97, for any reduced system with a square non-singular F):

1. Internal coordinates z = z(q) (functions of the configuration, so (∂z/∂x) G = 0 and
   eq. (28) holds). For the rover the paper takes z₁ᵒ = [θ, δ_p] with θ = R_w(ψ₂ − ψ₁)/(2c).
   Functions may be given over q̂; they are composed with ι_Q.
2. With the output tracking the reference exactly, y ≡ y_d, the output velocity is
   ẏ = F(q) η = ẏ_d, so η = F(q)⁻¹ ẏ_d and the configuration moves by q̇ = N F⁻¹ ẏ_d.
   The internal coordinates then obey

       ż = Ω(q) := (∂z/∂q) N(q) F(q)⁻¹ ẏ_d = N^z(q) F(q)⁻¹ ẏ_d        (eqs 95–96, N^o = N^z)

3. z is a *closed* (observable) internal subsystem when Ω depends on q only through z and
   y: dΩ = A_z dz + A_y dh. This is checked at the reference (least squares, residual
   ``closure_residual``); it fails, with a :class:`~pfaffian.errors.ValidationError`, for
   coordinates whose rates depend on unobservable states.
4. Tracking-error zero dynamics (eq. 33): with z_e = z − z_d and y − y_d ≡ 0,
   ż_e = Ω(z_d + z_e, y_d) − Ω(z_d, y_d); its linearization about z_e = 0 is ż_e = A_z z_e.
5. Lyapunov's indirect method: all eigenvalues of A_z in the open left half-plane → locally
   asymptotically stable; one in the open right half-plane → unstable. A_z must be
   constant along the reference for this to apply directly; the reference is integrated for
   ``horizon_s`` and A_z recomputed there (``time_variation``).

:func:`straight_reference` builds the reference of a vehicle moving straight at constant
speed: at the reference configuration q_d, the direction η_d spanning the null space of
N^z(q_d) (so ż = 0: heading and steering stay constant), scaled so that |ẏ_d| = |v|;
"forward" has the largest-magnitude component of η_d positive (the wheels spin forward),
"backward" is its negative. The eigenvalues do not depend on the choice of observable
internal coordinates (a change of coordinates at fixed y conjugates A_z).

For the rover at q_d = 0 (θ = δ_p = 0) and speed v of the look-ahead point:
A_z = [[0, v/L], [−v/l, −v(L + l)/(l L)]] in (θ, δ_p), whose characteristic polynomial
(λ + v/L)(λ + v/l) gives the eigenvalues −v/L and −v/l: stable for v > 0 and unstable for
v < 0 (the paper's claim, after [30]). With Table I (L = l = 1 m) the eigenvalue −v is double
and A_z is not diagonalisable, so the computed pair carries a ~1e-8 splitting.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from pfaffian.analysis.evaluation import (
    CompiledColumns,
    numeric_parameters,
    row_rank,
    substitute_on_Q,
    total_derivative,
)
from pfaffian.analysis.io_linearization import SINGULAR_COND
from pfaffian.analysis.observability import Observability, require_output
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.reduction import SIMPLIFY_MAX_OPS, ReducedSystem

#: Eigenvalues with |Re λ| below this times max(1, ‖A_z‖) count as on the imaginary axis.
EIGENVALUE_RTOL = 1e-9

#: Largest accepted closure residual (relative) of dΩ = A_z dz + A_y dh.
CLOSURE_RTOL = 1e-8

Internal = Mapping[str, sp.Expr] | Sequence[sp.Expr]


def _internal_functions(
    reduced: ReducedSystem, internal: Internal
) -> tuple[list[str], list[sp.Expr]]:
    """Names and q-expressions of internal coordinates given by name→expression or a list."""
    if isinstance(internal, Mapping):
        names = [str(k) for k in internal]
        expressions = list(internal.values())
    else:
        expressions = list(internal)
        names = [str(e) for e in expressions]
    if not expressions:
        raise ValidationError("internal", "is empty", "one or more functions of q")
    functions = substitute_on_Q(reduced, [sp.sympify(e) for e in expressions])
    allowed = (
        set(reduced.coordinates)
        | set(reduced.dependent_coordinates)
        | set(reduced.system.parameters)
    )
    for name, function in zip(names, functions, strict=True):
        stray = function.free_symbols - allowed
        if stray:
            raise ValidationError(
                f"internal.{name}",
                f"depends on {sorted(map(str, stray))}",
                "a function of the coordinates q̂ or q",
            )
    return names, functions


def _simplify(expression: sp.Expr) -> sp.Expr:
    """Simplify small expressions; keep the original if simplification is not shorter or
    introduces non-analytic functions (sympy turns some atan/tan compositions into Abs)."""
    if sp.count_ops(expression) > SIMPLIFY_MAX_OPS:
        return expression
    simplified = sp.simplify(expression)
    if simplified.has(sp.Abs, sp.sign) or sp.count_ops(simplified) >= sp.count_ops(expression):
        return expression
    return simplified


def internal_velocity_matrix(reduced: ReducedSystem, internal: Internal) -> sp.Matrix:
    """N^z(q) = (∂z/∂q) N(q): the rates ż = N^z η of internal coordinates (eq. 96).

    Parameters
    ----------
    reduced : ReducedSystem
        The system.
    internal : mapping or sequence of sympy.Expr
        Functions z of q̂ or q (for the rover ``[theta, delta_p]`` gives the paper's N^o).

    Returns
    -------
    sympy.Matrix
        a×(n − m), simplified where small.
    """
    _, functions = _internal_functions(reduced, internal)
    z = sp.Matrix(functions)
    q = reduced.total_derivative(reduced.coordinates)
    return (q.jacobian(z) * reduced.N).applyfunc(_simplify)


@dataclass
class ZeroDynamics:
    """Linearized tracking-error zero dynamics ż_e = A_z z_e about one reference.

    Parameters
    ----------
    internal : list of str
        Names of the internal coordinates z.
    q_ref : numpy.ndarray
        Reference configuration q_d (at t = 0).
    y_dot_ref : numpy.ndarray
        Constant reference output velocity ẏ_d.
    eta_ref : numpy.ndarray
        Quasi-velocities F(q_d)⁻¹ ẏ_d at the reference.
    jacobian : numpy.ndarray
        A_z, a×a.
    eigenvalues : numpy.ndarray
        Eigenvalues of A_z (complex).
    closure_residual : float
        Relative residual of dΩ = A_z dz + A_y dh at the reference.
    internal_rate : float
        max |ż| at the reference (0 for a steady motion of z).
    time_variation : float
        max |A_z(horizon) − A_z(0)| along the reference.
    horizon_s : float
        Length of the reference integrated for that check, s.
    """

    internal: list[str]
    q_ref: np.ndarray
    y_dot_ref: np.ndarray
    eta_ref: np.ndarray
    jacobian: np.ndarray
    eigenvalues: np.ndarray
    closure_residual: float
    internal_rate: float
    time_variation: float
    horizon_s: float

    @property
    def stability(self) -> str:
        """``"stable"``, ``"unstable"``, ``"marginal"`` or ``"inconclusive"`` (A_z varies)."""
        scale = max(1.0, float(np.linalg.norm(self.jacobian)))
        if self.time_variation > 1e-6 * scale:
            return "inconclusive"
        real = self.eigenvalues.real
        if np.all(real < -EIGENVALUE_RTOL * scale):
            return "stable"
        if np.any(real > EIGENVALUE_RTOL * scale):
            return "unstable"
        return "marginal"

    def as_dict(self) -> dict[str, object]:
        """JSON-serialisable summary.

        Returns
        -------
        dict
            Stability, eigenvalues as [real, imaginary] pairs, A_z and the reference.
        """
        return {
            "stability": self.stability,
            "eigenvalues": [[float(e.real), float(e.imag)] for e in self.eigenvalues],
            "jacobian": self.jacobian.tolist(),
            "internal": list(self.internal),
            "q_ref": self.q_ref.tolist(),
            "y_dot_ref": self.y_dot_ref.tolist(),
            "eta_ref": self.eta_ref.tolist(),
            "closure_residual": self.closure_residual,
            "internal_rate": self.internal_rate,
            "time_variation": self.time_variation,
        }


class _ZeroDynamicsModel:
    """Compiled pieces of ż = Ω(q) for one constant ẏ_d."""

    def __init__(
        self, reduced: ReducedSystem, functions: list[sp.Expr], y_dot_ref: np.ndarray
    ) -> None:
        values = numeric_parameters(reduced)
        q = total_derivative(reduced, reduced.coordinates)
        z = sp.Matrix(functions).xreplace(values)
        h = require_output(reduced).xreplace(values)
        F = reduced.F.xreplace(values)
        N = reduced.N.xreplace(values)
        eta = F.LUsolve(sp.Matrix([sp.Float(v) for v in y_dot_ref]))
        qdot = N * eta
        self.z = CompiledColumns(list(z), q)
        self.h = CompiledColumns(list(h), q)
        self.F = CompiledColumns(list(F), q)
        self.qdot = CompiledColumns(list(qdot), q)
        self.omega = CompiledColumns(list(q.jacobian(z) * qdot), q)
        self.b = h.rows

    def linearization(self, q_point: np.ndarray) -> tuple[np.ndarray, float]:
        """A_z at a configuration and the relative closure residual."""
        point = q_point[None, :]
        dz = self.z.jacobian(point)[0]
        dh = self.h.jacobian(point)[0]
        dOmega = self.omega.jacobian(point)[0]
        basis = np.vstack([dz, dh])
        if row_rank(basis) < basis.shape[0]:
            raise ValidationError(
                "internal",
                "the internal coordinates are not independent of the output at the reference",
                "functions z with [dz; dh] of full rank",
            )
        coefficients, *_ = np.linalg.lstsq(basis.T, dOmega.T, rcond=None)
        residual = np.linalg.norm(basis.T @ coefficients - dOmega.T)
        relative = float(residual) / max(1.0, float(np.linalg.norm(dOmega)))
        return coefficients.T[:, : dz.shape[0]], relative


def tracking_error_zero_dynamics(
    reduced: ReducedSystem,
    internal: Internal,
    q_ref: ArrayLike,
    y_dot_ref: ArrayLike,
    horizon_s: float = 1.0,
) -> ZeroDynamics:
    """Linearized tracking-error zero dynamics of internal coordinates (eqs 33, 97).

    See the module docstring for the construction.

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output and square F.
    internal : mapping or sequence of sympy.Expr
        Internal coordinates z (functions of q̂ or q), e.g. ``{"theta": theta,
        "delta_p": delta_p}`` for the rover.
    q_ref : sequence of float
        Reference configuration q_d at t = 0 (length n).
    y_dot_ref : sequence of float
        Constant reference output velocity ẏ_d (length b).
    horizon_s : float, optional
        Duration of the reference integrated to check that A_z is constant, s.

    Returns
    -------
    ZeroDynamics
        A_z, its eigenvalues and the stability verdict.

    Raises
    ------
    ValidationError
        For wrong shapes, coordinates not independent of the output, or coordinates whose
        dynamics are not closed (they depend on other internal states).
    SingularityError
        If F is singular at the reference.
    """
    require_output(reduced)
    names, functions = _internal_functions(reduced, internal)
    q_ref = np.asarray(q_ref, dtype=float)
    y_dot_ref = np.asarray(y_dot_ref, dtype=float)
    if q_ref.shape != (reduced.n,) or not np.all(np.isfinite(q_ref)):
        raise ValidationError("q_ref", f"has shape {q_ref.shape}", f"{reduced.n} finite numbers")
    b = reduced.output.rows
    if y_dot_ref.shape != (b,) or not np.all(np.isfinite(y_dot_ref)):
        raise ValidationError("y_dot_ref", f"has shape {y_dot_ref.shape}", f"{b} finite numbers")
    if reduced.F.rows != reduced.F.cols:
        raise ValidationError("output", f"gives a {reduced.F.shape} F", "b = n − m (Assumption 4)")
    model = _ZeroDynamicsModel(reduced, functions, y_dot_ref)
    F_ref = model.F(q_ref[None, :]).real.reshape(b, b)
    cond = float(np.linalg.cond(F_ref))
    if not cond < SINGULAR_COND:
        raise SingularityError(
            "decoupling matrix F", f"condition number {cond:.3g} at the reference q = {q_ref}"
        )
    A_z, residual = model.linearization(q_ref)
    if residual > CLOSURE_RTOL:
        raise ValidationError(
            "internal",
            f"the rates of {names} depend on other states than these and the output "
            f"(closure residual {residual:.2g}): not a closed observable subsystem",
            "observable internal coordinates (see observability(...).unobservable)",
        )
    rate = float(np.max(np.abs(model.omega(q_ref[None, :]).real)))
    solution = solve_ivp(
        lambda _t, q: model.qdot(q[None, :]).real[0],
        (0.0, horizon_s),
        q_ref,
        rtol=1e-10,
        atol=1e-12,
    )
    A_end, residual_end = model.linearization(solution.y[:, -1])
    return ZeroDynamics(
        internal=names,
        q_ref=q_ref,
        y_dot_ref=y_dot_ref,
        eta_ref=np.linalg.solve(F_ref, y_dot_ref),
        jacobian=A_z,
        eigenvalues=np.linalg.eigvals(A_z),
        closure_residual=max(residual, residual_end),
        internal_rate=rate,
        time_variation=float(np.max(np.abs(A_end - A_z))),
        horizon_s=horizon_s,
    )


def straight_reference(
    reduced: ReducedSystem, internal: Internal, q_ref: ArrayLike, speed: float
) -> tuple[np.ndarray, np.ndarray]:
    """Quasi-velocities and output velocity of a straight motion at constant speed.

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output.
    internal : mapping or sequence of sympy.Expr
        Internal coordinates that must stay constant (heading, steering).
    q_ref : sequence of float
        Reference configuration (length n).
    speed : float
        Speed of the output point, m/s: > 0 forward, < 0 backward.

    Returns
    -------
    tuple of numpy.ndarray
        ``(eta_ref, y_dot_ref)`` with N^z(q_ref) η_ref = 0 and |ẏ_ref| = |speed|.

    Raises
    ------
    ValidationError
        If ``speed`` is zero or not finite, or the straight motion is not unique (the null
        space of N^z(q_ref) is not one-dimensional).
    """
    require_output(reduced)
    if not np.isfinite(speed) or speed == 0:
        raise ValidationError("speed", f"is {speed}", "a non-zero finite speed, m/s")
    _, functions = _internal_functions(reduced, internal)
    values = numeric_parameters(reduced)
    q = total_derivative(reduced, reduced.coordinates)
    Nz = (q.jacobian(sp.Matrix(functions)) * reduced.N).xreplace(values)
    q_ref = np.asarray(q_ref, dtype=float)
    if q_ref.shape != (reduced.n,):
        raise ValidationError("q_ref", f"has shape {q_ref.shape}", f"{reduced.n} numbers")
    k = reduced.N.cols
    matrix = CompiledColumns(list(Nz), q)(q_ref[None, :]).real.reshape(len(functions), k)
    _, singular, vt = np.linalg.svd(matrix)
    rank = int(np.sum(singular > 1e-9 * max(1.0, singular.max(initial=0.0))))
    if k - rank != 1:
        raise ValidationError(
            "q_ref",
            f"the internal coordinates stay constant along a {k - rank}-dimensional set of "
            "quasi-velocities there",
            "a configuration with exactly one straight-motion direction",
        )
    direction = vt[-1]
    direction *= np.sign(direction[np.argmax(np.abs(direction))])
    F = CompiledColumns(list(reduced.F.xreplace(values)), q)(q_ref[None, :]).real
    F = F.reshape(k, k)
    y_dot = F @ direction
    scale = speed / np.linalg.norm(y_dot)
    return direction * scale, y_dot * scale


def observable_internal_coordinates(
    reduced: ReducedSystem, observability_result: Observability, relative_degrees: Sequence[int]
) -> dict[str, sp.Expr]:
    """Choose observable internal coordinates among the full coordinates q̂ ∘ ι_Q.

    The number is a = (observability rank at moving states) − Σ r_i (the output and its
    derivatives up to r_i − 1 take Σ r_i). The candidates are the entries of ι_Q(q), named
    by q̂, scanned from the last to the first (configuration vectors conventionally list
    positions first and orientation/shape last); a candidate is taken when its differential
    lies in the observability codistribution and is independent of dh and of those taken,
    at every moving sample state. The rover gives {θ, δ_p}, the paper's z₁ᵒ.

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output.
    observability_result : Observability
        The codistribution at moving states (its rows and states are used).
    relative_degrees : sequence of int
        r_i per output.

    Returns
    -------
    dict
        Name → function of q, in the order of q̂.
    """
    a = observability_result.rank_moving - sum(relative_degrees)
    if a <= 0:
        return {}
    rows = observability_result.rows_moving
    states = observability_result.states_moving
    n = reduced.n
    values = numeric_parameters(reduced)
    q = total_derivative(reduced, reduced.coordinates)
    h_rows = CompiledColumns(list(require_output(reduced).xreplace(values)), q).jacobian(
        states[:, :n]
    )
    ranks = [row_rank(r) for r in rows]
    chosen: list[tuple[int, sp.Expr, np.ndarray]] = []
    entries = list(zip(reduced.system.coordinates, reduced.inclusion, strict=True))
    for index in range(len(entries) - 1, -1, -1):
        _, function = entries[index]
        gradient = CompiledColumns([function.xreplace(values)], q).jacobian(states[:, :n])
        covector = np.concatenate([gradient, np.zeros((len(states), 1, rows.shape[2] - n))], 2)
        observable = all(
            row_rank(np.vstack([r, c])) == k for r, c, k in zip(rows, covector, ranks, strict=True)
        )
        if not observable:
            continue
        base = [h_rows, *[c[2] for c in chosen]]
        before = [row_rank(np.vstack([b[i] for b in base])) for i in range(len(states))]
        after = [
            row_rank(np.vstack([*[b[i] for b in base], gradient[i]])) for i in range(len(states))
        ]
        if all(x > y for x, y in zip(after, before, strict=True)):
            chosen.append((index, function, gradient))
        if len(chosen) == a:
            break
    chosen.sort(key=lambda item: item[0])
    return {str(entries[i][0]): function for i, function, _ in chosen}


def zero_dynamics_stability(
    reduced: ReducedSystem,
    internal: Internal,
    speed: float = 1.0,
    q_ref: ArrayLike | None = None,
) -> dict[str, ZeroDynamics]:
    """Zero dynamics about straight motion forward and backward at the given speed.

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output.
    internal : mapping or sequence of sympy.Expr
        Observable internal coordinates (see :func:`observable_internal_coordinates`).
    speed : float, optional
        Speed of the output point, m/s (its sign is ignored).
    q_ref : sequence of float, optional
        Reference configuration (default: all coordinates zero).

    Returns
    -------
    dict
        ``{"forward": ZeroDynamics, "backward": ZeroDynamics}``; the rover is stable
        forward and unstable backward.
    """
    q_ref = np.zeros(reduced.n) if q_ref is None else np.asarray(q_ref, dtype=float)
    result = {}
    for name, sign in (("forward", 1.0), ("backward", -1.0)):
        _, y_dot = straight_reference(reduced, internal, q_ref, sign * abs(speed))
        result[name] = tracking_error_zero_dynamics(reduced, internal, q_ref, y_dot)
    return result
