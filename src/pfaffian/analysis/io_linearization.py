"""Input–output linearization of the system (9) with output y = h(q) (eqs 18–26).

* :func:`relative_degree` – the relative degree of each output of the system (9):
  the smallest r with L_{G_j} L_f^{r−1} h_i ≠ 0 for some input j (decided at sample states);
  mechanical outputs h(q) with a non-singular F have r_i = 2;
* :func:`decoupling_determinant` – det F (eq. 23) simplified (``R_w*l`` for the rover);
* :func:`output_acceleration_check` – an independent check of ÿ = w + F μ (eq. 24): ÿ is
  differentiated symbolically by the chain rule along q̇ = N η, η̇ = μ and compared with
  the core's w and F at random states and inputs; w is also compared with eq. (21);
* :func:`linearizing_feedback` – μ = F⁻¹(u − w) (eq. 25), which gives ÿ = u (eq. 26);
* :func:`reduced_force_target` – the right-hand side b = C_r η + g_r + M_r μ that B_r τ must
  equal (eq. 11).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from pfaffian.analysis.evaluation import (
    CompiledColumns,
    numeric_parameters,
    state_samples,
    total_derivative,
)
from pfaffian.analysis.observability import require_output
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.lie import lie_derivative
from pfaffian.mechanics.reduction import SIMPLIFY_MAX_OPS, ReducedSystem

#: F counts as singular when its 2-norm condition number exceeds this (the same threshold
#: as the controllers of :mod:`pfaffian.control`).
SINGULAR_COND = 1e12

#: L_G L_f^k h counts as zero where it is below this times ‖d L_f^k h‖ ‖G‖.
RELATIVE_DEGREE_RTOL = 1e-9


def relative_degree(
    reduced: ReducedSystem, samples: int = 8, seed: int = 0, max_order: int | None = None
) -> list[int | None]:
    """Relative degree of each output of the system (9) (eqs 19–24).

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output.
    samples : int, optional
        Number of random sample states (η ≠ 0).
    seed : int, optional
        Seed of the sample states.
    max_order : int, optional
        Largest relative degree looked for (default 2n − m).

    Returns
    -------
    list of (int or None)
        r_i per output; ``None`` where L_G L_f^{k−1} h_i vanished at every sample for every
        k ≤ ``max_order``. The rover gives ``[2, 2]``.
    """
    h = require_output(reduced)
    points = state_samples(reduced, samples, seed)
    x = total_derivative(reduced, reduced.state)
    n_x = len(x.coordinates)
    values = numeric_parameters(reduced)
    f = reduced.f.xreplace(values)
    G = reduced.G.xreplace(values)
    G_at = CompiledColumns(list(G), x)(points.moving).real.reshape(points.count, n_x, G.cols)
    limit = max_order if max_order is not None else n_x
    degrees: list[int | None] = []
    for hi in h.xreplace(values):
        phi = hi
        found: int | None = None
        for k in range(1, limit + 1):
            gradient = CompiledColumns([phi], x).jacobian(points.moving)[:, 0, :]
            products = np.einsum("kn,kns->ks", gradient, G_at)
            scale = np.linalg.norm(gradient, axis=1) * np.linalg.norm(G_at, axis=(1, 2))
            if np.any(np.abs(products).max(axis=1) > RELATIVE_DEGREE_RTOL * np.maximum(scale, 1)):
                found = k
                break
            phi = lie_derivative(phi, f, x)
        degrees.append(found)
    return degrees


def decoupling_determinant(reduced: ReducedSystem) -> sp.Expr:
    """det F of the decoupling matrix F = (∂h/∂q) N (eq. 23), simplified.

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output.

    Returns
    -------
    sympy.Expr
        det F; for the rover ``R_w*l`` (the paper, below eq. 88). Expressions larger than
        :data:`pfaffian.mechanics.reduction.SIMPLIFY_MAX_OPS` are returned as computed.
    """
    require_output(reduced)
    det = reduced.F.det(method="berkowitz")
    if sp.count_ops(det) > 4 * SIMPLIFY_MAX_OPS:
        return det
    return sp.simplify(sp.trigsimp(det))


@dataclass
class OutputAccelerationCheck:
    """Residuals of the independent check of ÿ = w + F μ (eq. 24).

    Parameters
    ----------
    residual : float
        max |ÿ − (w + F μ)| over the samples, ÿ by the chain rule along q̇ = Nη, η̇ = μ.
    residual_eq21 : float
        max |w_eq21 − w|, w_eq21 from the Hessian form of eq. (21).
    decoupling_residual : float
        max |∂ẏ/∂η − F|, the decoupling matrix as L_{G¹} L_{f¹} h (eqs 22–23).
    scale : float
        max |ÿ| over the samples, to judge the residuals.
    samples : int
        Number of (state, μ) samples.
    """

    residual: float
    residual_eq21: float
    decoupling_residual: float
    scale: float
    samples: int

    @property
    def relative(self) -> float:
        """Largest residual divided by max(1, scale)."""
        worst = max(self.residual, self.residual_eq21, self.decoupling_residual)
        return worst / max(1.0, self.scale)


def output_acceleration_check(
    reduced: ReducedSystem, samples: int = 8, seed: int = 0
) -> OutputAccelerationCheck:
    """Check ÿ = w + F μ (eq. 24) by differentiating h twice along q̇ = N η, η̇ = μ.

    Parameters
    ----------
    reduced : ReducedSystem
        The system with an output.
    samples : int, optional
        Number of random (x, μ) samples, μ uniform in (−1, 1).
    seed : int, optional
        Seed.

    Returns
    -------
    OutputAccelerationCheck
        The residuals; all at rounding level for the shipped models.
    """
    h = require_output(reduced)
    points = state_samples(reduced, samples, seed)
    q = total_derivative(reduced, reduced.coordinates)  # d/dq, through q_d(q) if implicit
    eta = sp.Matrix(reduced.quasi_velocities)
    mu = sp.Matrix(sp.symbols(f"mu_1:{len(eta) + 1}", real=True))
    N = reduced.N
    qdot = N * eta
    ydot = q.jacobian(h) * qdot
    yddot = q.jacobian(ydot) * qdot + ydot.jacobian(eta) * mu
    eq21 = []
    for i in range(h.rows):
        hessian = q.hessian(h[i])
        gradient = q.jacobian(h[i : i + 1, :])
        term = (qdot.T * hessian * qdot)[0, 0]
        term += sum(
            ((gradient * q.jacobian(N.col(j)) * qdot)[0, 0] * eta[j] for j in range(len(eta))),
            sp.S.Zero,
        )
        eq21.append(term)
    predicted = reduced.w + reduced.F * mu
    values = numeric_parameters(reduced)
    symbols = total_derivative(reduced, (*reduced.state, *mu))
    expressions = [*yddot, *predicted, *eq21, *reduced.w, *ydot.jacobian(eta), *reduced.F]
    compiled = CompiledColumns([sp.sympify(e).xreplace(values) for e in expressions], symbols)
    rng = np.random.default_rng(seed + 1)
    states = np.hstack([points.moving, rng.uniform(-1, 1, (points.count, len(mu)))])
    out = compiled(states).real
    b = h.rows
    blocks = np.split(out, np.cumsum([b, b, b, b, b * len(eta)]), axis=1)
    chain, model, w21, w, dydeta, F = blocks
    return OutputAccelerationCheck(
        residual=float(np.max(np.abs(chain - model))),
        residual_eq21=float(np.max(np.abs(w21 - w))),
        decoupling_residual=float(np.max(np.abs(dydeta - F))),
        scale=float(np.max(np.abs(chain))),
        samples=points.count,
    )


def _numeric(value: object, field: str, shape: tuple[int, ...] | None = None) -> np.ndarray:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValidationError(field, f"cannot be read as a real array ({value!r})") from None
    if shape is not None and array.shape != shape:
        want = "×".join(map(str, shape))
        raise ValidationError(field, f"has shape {array.shape}", f"shape {want}")
    if not np.all(np.isfinite(array)):
        raise ValidationError(field, "contains NaN or infinity", "finite numbers")
    return array


def _describe_state(state: Sequence[float] | Mapping[str, float] | None) -> str:
    if state is None:
        return "at the given state"
    if isinstance(state, Mapping):
        return "at state " + ", ".join(f"{k} = {float(v):.6g}" for k, v in state.items())
    return "at state x = [" + ", ".join(f"{float(v):.6g}" for v in state) + "]"


def linearizing_feedback(
    F: object,
    w: object,
    u: object,
    state: Sequence[float] | Mapping[str, float] | None = None,
) -> np.ndarray:
    """The input–output linearizing feedback μ = F⁻¹(u − w) (eq. 25), so that ÿ = u (eq. 26).

    Parameters
    ----------
    F : array_like
        Decoupling matrix F(q), b×b (eq. 23).
    w : array_like
        Output drift w(q, η), length b (eq. 21).
    u : array_like
        New input u, output acceleration (m/s² for a position output), length b.
    state : sequence of float or mapping, optional
        The state x at which F and w were evaluated; named in the error message.

    Returns
    -------
    numpy.ndarray
        μ, the quasi-velocity rates (length b = n − m, Assumption 4).

    Raises
    ------
    ValidationError
        If a shape is wrong or a value is not finite (field ``F``, ``w`` or ``u``).
    SingularityError
        If the 2-norm condition number of F exceeds :data:`SINGULAR_COND` (Assumption 5
        violated), naming the state.
    """
    F = _numeric(F, "F")
    if F.ndim != 2 or F.shape[0] != F.shape[1] or F.shape[0] == 0:
        raise ValidationError("F", f"has shape {F.shape}", "a non-empty square matrix (b = n − m)")
    b = F.shape[0]
    w = _numeric(w, "w", (b,))
    u = _numeric(u, "u", (b,))
    cond = float(np.linalg.cond(F))
    if not cond < SINGULAR_COND:
        raise SingularityError(
            "decoupling matrix F",
            f"condition number {cond:.3g} exceeds {SINGULAR_COND:.0e} {_describe_state(state)}",
        )
    return np.linalg.solve(F, u - w)


def reduced_force_target(
    M_r: object, C_r: object, g_r: object, eta: object, mu: object
) -> np.ndarray:
    """The generalized force b = C_r η + g_r + M_r μ that B_r τ must equal (eq. 11).

    Parameters
    ----------
    M_r : array_like
        Reduced mass matrix M_r(q), k×k with k = n − m.
    C_r : array_like
        Reduced Coriolis matrix C_r(q, η), k×k.
    g_r : array_like
        Reduced potential forces g_r(q), length k.
    eta : array_like
        Quasi-velocities η, length k.
    mu : array_like
        Desired η̇ (e.g. from :func:`linearizing_feedback`), length k.

    Returns
    -------
    numpy.ndarray
        b, length k; any τ with B_r τ = b (Remark 8) realizes η̇ = μ.

    Raises
    ------
    ValidationError
        If a shape is wrong or a value is not finite (naming the argument).
    """
    M_r = _numeric(M_r, "M_r")
    if M_r.ndim != 2 or M_r.shape[0] != M_r.shape[1]:
        raise ValidationError("M_r", f"has shape {M_r.shape}", "a square matrix")
    k = M_r.shape[0]
    C_r = _numeric(C_r, "C_r", (k, k))
    g_r = _numeric(g_r, "g_r", (k,))
    eta = _numeric(eta, "eta", (k,))
    mu = _numeric(mu, "mu", (k,))
    return C_r @ eta + g_r + M_r @ mu
