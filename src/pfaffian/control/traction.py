"""Traction-aware torque allocation (``[allocation] method = "load_weighted" | "traction"``).

The paper's allocation (Remark 8) takes the minimum-norm solution of B_r τ = b and lets a
lightly loaded wheel ask for as much torque as a heavily loaded one. A wheel i can transmit a
force |F_i| ≤ μ N_i (its friction circle, :mod:`pfaffian.sim.tyre`). In a turn with lateral
acceleration a_n (eq. A3, :func:`pfaffian.control.loads.lateral_acceleration` of the reference
output) the wheels with lateral friction carry m a_n in proportion to their loads,
F_y,i = N_i m |a_n| / Σ_lat N, and the longitudinal budget is what the circle leaves,

    F̄_i = √((μ N_i)² − F_y,i²)          (0 where the lateral share takes all of it)    (A4)

An input j that drives wheels with F_i = D_ij τ_j (D_ij = B̂[ψ_i, j]/R_i, the input matrix
row of the wheel's spin over its radius, 1/m) can therefore use at most the *traction torque*

    c_j = min_i F̄_i / |D_ij|            (over the wheels i that input j drives)      (A1)

and its motor at most the limit τ̄_j (``[actuators] input_limit``), so the box is
|τ_j| ≤ u_j = min(τ̄_j, c_j) (u_j = τ̄_j for an input that drives no wheel, e.g. steering).

* **Load-weighted minimum norm** (:class:`LoadWeightedAllocator`): minimise τᵀWτ subject to
  B_r τ = b with W_jj = (ĉ_j / c_j)², ĉ_j the traction torque at the mean load mg/n_w
  (W_jj = 1 for an input that drives no wheel): with equal loads W = I and the allocation
  is the paper's pseudo-inverse; a wheel carrying half the load costs four times as much.
* **Constrained** (:class:`TractionAllocator`): the same objective subject to B_r τ = b and
  the box (eq. A2), solved exactly by a primal active-set method (:func:`box_qp`; Nocedal &
  Wright, *Numerical Optimization*, 2nd ed., Alg. 16.3) in two phases: (1) the best fit
  min ‖B_r τ − b‖² + δ τᵀWτ over the box (δ = 10⁻¹² relative: strictly convex, so the fit is
  unique); (2) if the fit's residual is below 10⁻⁸ relative the demand is feasible and
  phase 2 minimises τᵀWτ subject to B_r τ = b and the box; otherwise the update is counted
  *infeasible* and phase 2 minimises τᵀWτ among the boxed torques that deliver the best fit
  B_r τ₁ (the best least-squares fit, with the least weighted effort).

The loads are the plant's law (:func:`pfaffian.control.loads.plane_loads`, eq. T5–T6) with the
acceleration the allocated forces cause and the lateral acceleration a_n: the first pass takes
the loads under a_n alone (the static loads on a straight), the second the loads transferred by
a_x = Σ_i F_i / m of the first pass's wheel forces and a_n (a Picard pass, as the slip plant's
step does). The lateral forces are constraint forces the rolling model does not resolve: a_n is
the reference's (feed-forward, eq. A3), shared in proportion to the loads (eq. A4). Nothing
here knows a vehicle: the wheel geometry comes in a :class:`WheelTraction` built from the
vehicle's contact description.
"""

from __future__ import annotations

import math
from abc import abstractmethod
from dataclasses import dataclass, field

import numpy as np

import pfaffian.checks as check
from pfaffian.control.allocation import Allocator, min_norm_solution
from pfaffian.control.loads import plane_loads, transferred_centre
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics import solver

__all__ = [
    "ALLOCATION_METHODS",
    "FEASIBLE_RTOL",
    "LoadWeightedAllocator",
    "TractionAllocator",
    "WheelTraction",
    "box_qp",
]

#: The ``[allocation] method`` values: the paper's pseudo-inverse (default), eq. (A1) weights,
#: the constrained allocation (eq. A2).
ALLOCATION_METHODS = ("pseudo_inverse", "load_weighted", "traction")
#: A demand is feasible when the best boxed fit leaves ‖B_r τ − b‖ ≤ FEASIBLE_RTOL·scale.
FEASIBLE_RTOL = 1e-8
#: Relative weight δ of the effort term in phase 1 (makes the fit strictly convex).
FIT_REGULARIZATION = 1e-12
#: Largest weight, for a lifted wheel (no load: no traction).
MAX_WEIGHT = 1e12
#: Picard passes of the load estimate (static loads, then the transferred ones).
LOAD_PASSES = 2


@dataclass(frozen=True)
class WheelTraction:
    """What the allocation knows of the wheels (from a vehicle's contact description).

    Parameters
    ----------
    drive : numpy.ndarray
        (n_w, s) longitudinal force at wheel i per unit of input j, D_ij = B̂[ψ_i, j]/R_i, 1/m.
    positions : numpy.ndarray
        (n_w, 2) contact positions in the body frame, m.
    mass : float
        Mass carried by the wheels, kg.
    centre : tuple of float
        (forward, left, height) of the centre of mass in the body frame, m.
    gravity_mps2 : float
        g, m/s².
    friction_coefficient : float
        μ.
    torque_limits : numpy.ndarray
        (s,) motor limits τ̄_j (``inf``: unlimited), N·m.
    lateral : numpy.ndarray, optional
        (n_w,) whether each wheel has lateral friction (carries the lateral force of eq. A4;
        default: every wheel).

    Raises
    ------
    ValidationError
        On a non-finite geometry, a non-positive mass, g or μ, or a limit ≤ 0.
    """

    drive: np.ndarray
    positions: np.ndarray
    mass: float
    centre: tuple[float, float, float]
    gravity_mps2: float
    friction_coefficient: float
    torque_limits: np.ndarray
    lateral: np.ndarray | None = None
    #: The static loads (:meth:`loads` without torques), set once.
    _static: np.ndarray = field(init=False, repr=False, compare=False)
    #: The traction torques at equal loads: the unit of :meth:`weights`, set once.
    _nominal: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        drive = check.matrix(self.drive, "allocation.drive")
        positions = check.matrix(self.positions, "allocation.positions")
        if positions.shape != (drive.shape[0], 2):
            raise ValidationError(
                "allocation.positions", f"has shape {positions.shape}", f"({drive.shape[0]}, 2)"
            )
        for name in ("mass", "gravity_mps2", "friction_coefficient"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValidationError(f"allocation.{name}", f"is {value!r}", "a number > 0")
        limits = np.asarray(self.torque_limits, dtype=float)
        if limits.shape != (drive.shape[1],) or np.any(np.isnan(limits)) or np.any(limits <= 0):
            raise ValidationError(
                "actuators.input_limit", f"is {limits.tolist()}", f"{drive.shape[1]} limits > 0"
            )
        object.__setattr__(self, "drive", drive)
        object.__setattr__(self, "positions", positions)
        object.__setattr__(self, "torque_limits", limits)
        lateral = np.ones(drive.shape[0]) if self.lateral is None else self.lateral
        lateral = np.asarray(lateral, dtype=bool).astype(float)
        if lateral.shape != (drive.shape[0],):
            raise ValidationError(
                "allocation.lateral", f"has shape {lateral.shape}", f"({drive.shape[0]},)"
            )
        object.__setattr__(self, "lateral", lateral)
        static = plane_loads(positions, self.weight, self.centre[:2])
        mean = np.full(len(static), self.weight / len(static))
        object.__setattr__(self, "_static", static)  # cached: the same every update
        object.__setattr__(self, "_nominal", self.traction_torques(mean))

    @property
    def weight(self) -> float:
        """mg, N."""
        return self.mass * self.gravity_mps2

    @property
    def n_inputs(self) -> int:
        """Number of inputs s."""
        return int(self.drive.shape[1])

    def loads(self, tau: np.ndarray | None = None, lateral_mps2: float = 0.0) -> np.ndarray:
        """Normal loads (eqs T5–T6) under the torques' wheel forces and a lateral acceleration.

        Parameters
        ----------
        tau : numpy.ndarray, optional
            Inputs (``None``: no longitudinal force).
        lateral_mps2 : float, optional
            Body-frame lateral acceleration a_n (left > 0), m/s².

        Returns
        -------
        numpy.ndarray
            N_i, N (the static loads without either).
        """
        if tau is None and lateral_mps2 == 0.0:
            return self._static
        a_x = 0.0 if tau is None else float(np.sum(self.drive @ tau)) / self.mass
        centre = transferred_centre(self.centre, a_x, lateral_mps2, self.gravity_mps2)
        return plane_loads(self.positions, self.weight, centre)

    def budgets(self, loads: np.ndarray, lateral_mps2: float = 0.0) -> np.ndarray:
        """F̄_i of eq. (A4): the friction circle less the wheel's share of m |a_n|.

        Parameters
        ----------
        loads : numpy.ndarray
            Normal loads N_i, N.
        lateral_mps2 : float, optional
            Lateral acceleration a_n, m/s².

        Returns
        -------
        numpy.ndarray
            The longitudinal force budget per wheel, N (μ N_i on a straight).
        """
        circle: np.ndarray = self.friction_coefficient * loads
        if lateral_mps2 == 0.0:
            return circle
        assert self.lateral is not None  # set in __post_init__
        carried = float(np.sum(loads * self.lateral))
        share = self.mass * abs(lateral_mps2) / carried if carried > 0 else 0.0
        side = loads * share * self.lateral
        result: np.ndarray = np.sqrt(np.maximum(circle * circle - side * side, 0.0))
        return result

    def traction_torques(self, loads: np.ndarray, lateral_mps2: float = 0.0) -> np.ndarray:
        """c_j of eq. (A1) per input.

        Parameters
        ----------
        loads : numpy.ndarray
            Normal loads N_i, N.
        lateral_mps2 : float, optional
            Lateral acceleration a_n (eq. A4), m/s².

        Returns
        -------
        numpy.ndarray
            c_j (``inf`` for an input that drives no wheel), N·m.
        """
        magnitude = np.abs(self.drive)
        budgets = self.budgets(loads, lateral_mps2)
        capacity = budgets[:, None] / np.where(magnitude > 0, magnitude, 1)
        result: np.ndarray = np.min(np.where(magnitude > 0, capacity, np.inf), axis=0)
        return result

    def weights(self, loads: np.ndarray, lateral_mps2: float = 0.0) -> np.ndarray:
        """W_jj of the load-weighted norm (module docstring).

        Parameters
        ----------
        loads : numpy.ndarray
            Normal loads N_i, N.
        lateral_mps2 : float, optional
            Lateral acceleration a_n (eq. A4), m/s².

        Returns
        -------
        numpy.ndarray
            The diagonal of W (1 at equal loads, 1 for an input that drives no wheel).
        """
        nominal = self._nominal
        actual = self.traction_torques(loads, lateral_mps2)
        driven = np.isfinite(nominal)
        ratio = np.full(len(nominal), math.inf)
        np.divide(nominal, actual, out=ratio, where=driven & (actual > 0))
        result: np.ndarray = np.where(driven, np.minimum(ratio**2, MAX_WEIGHT), 1.0)
        return result

    def bounds(self, loads: np.ndarray, lateral_mps2: float = 0.0) -> np.ndarray:
        """The box of eq. (A2), u_j = min(τ̄_j, c_j).

        Parameters
        ----------
        loads : numpy.ndarray
            Normal loads N_i, N.
        lateral_mps2 : float, optional
            Lateral acceleration a_n (eq. A4), m/s².

        Returns
        -------
        numpy.ndarray
            u_j, N·m.
        """
        limits = self.traction_torques(loads, lateral_mps2)
        result: np.ndarray = np.minimum(self.torque_limits, limits)
        return result


def _subproblem(
    H: np.ndarray, g: np.ndarray, E: np.ndarray, d: np.ndarray, fixed: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Minimiser of ½xᵀHx − gᵀx s.t. Ex = d, x_j = v_j (j fixed); returns (x, multipliers λ)."""
    free = ~fixed
    x = np.where(fixed, v, 0.0)
    nf, rows = int(free.sum()), E.shape[0]
    kkt = np.zeros((nf + rows, nf + rows))
    kkt[:nf, :nf] = H[np.ix_(free, free)]
    kkt[:nf, nf:] = -E[:, free].T
    kkt[nf:, :nf] = E[:, free]
    rhs = np.concatenate([g[free] - H[np.ix_(free, fixed)] @ v[fixed], d - E[:, fixed] @ v[fixed]])
    solution = rhs
    if nf + rows:
        # regular unless the fixed inputs pin an equality row (then least squares); the
        # singularity rule is the solver's (pfaffian.mechanics.solver), as in the compiled twin
        try:
            solution = solver.solve(kkt, rhs, "the working set's KKT matrix", "")
        except SingularityError:
            solution = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
        if not np.all(np.isfinite(solution)):
            solution = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
    x[free] = solution[:nf]
    return x, solution[nf:]


def box_qp(
    H: np.ndarray,
    g: np.ndarray,
    E: np.ndarray,
    d: np.ndarray,
    upper: np.ndarray,
    x0: np.ndarray,
    max_iterations: int = 200,
) -> np.ndarray:
    """Exact primal active-set solution of a small strictly convex QP with a symmetric box.

    Minimise ½ xᵀHx − gᵀx subject to E x = d and −u ≤ x ≤ u (Nocedal & Wright Alg. 16.3,
    with the working set's subproblem solved for its minimiser through its KKT system).

    Parameters
    ----------
    H : numpy.ndarray
        (s, s) symmetric positive definite Hessian.
    g : numpy.ndarray
        (s,) linear term.
    E : numpy.ndarray
        (k, s) equality rows (k may be 0).
    d : numpy.ndarray
        (k,) right-hand side; ``x0`` must satisfy E x0 = d up to rounding.
    upper : numpy.ndarray
        (s,) bounds u ≥ 0 (``inf``: unbounded).
    x0 : numpy.ndarray
        A feasible start (inside the box).
    max_iterations : int, optional
        Safeguard; an optimal set is found in far fewer steps for these sizes.

    Returns
    -------
    numpy.ndarray
        The minimiser x: KKT holds (stationarity, E x = d, the box, multipliers of the active
        bounds of the right sign).
    """
    x = np.clip(x0, -upper, upper)
    tol = 1e-12 * (1.0 + np.where(np.isfinite(upper), upper, 0.0))
    at_upper = np.isfinite(upper) & (x >= upper - tol)
    at_lower = np.isfinite(upper) & (x <= -upper + tol) & ~at_upper
    stuck = np.zeros(len(x), dtype=bool)  # releases that gave no step from this point
    released, was = -1, (False, False)
    for _ in range(max_iterations):
        fixed = at_upper | at_lower
        v = np.where(at_upper, upper, np.where(at_lower, -upper, 0.0))
        target, lam = _subproblem(H, g, E, d, fixed, v)
        step = target - x
        moved = np.max(np.abs(step), initial=0.0) > 1e-13 * (1.0 + np.max(np.abs(x)))
        if released >= 0 and not moved:
            # a degenerate release: the equality rows pin the released input; undo it
            at_upper[released], at_lower[released] = was
            stuck[released] = True
            fixed = at_upper | at_lower
            v = np.where(at_upper, upper, np.where(at_lower, -upper, 0.0))
            target, lam = _subproblem(H, g, E, d, fixed, v)
            step = target - x
        released = -1
        alpha, blocking = 1.0, -1
        for j in np.flatnonzero(~fixed & (np.abs(step) > 0)):
            bound = upper[j] if step[j] > 0 else -upper[j]
            if math.isfinite(bound) and (bound - x[j]) / step[j] < alpha:
                alpha, blocking = max((bound - x[j]) / step[j], 0.0), int(j)
        if moved:
            stuck[:] = False
        if blocking >= 0:  # step to the first bound on the way and hold it
            x = x + alpha * step
            up = bool(step[blocking] > 0)
            at_upper[blocking], at_lower[blocking] = up, not up
            x[blocking] = upper[blocking] if up else -upper[blocking]
            continue
        x = target
        gradient = H @ x - g - E.T @ lam  # the multipliers of the fixed bounds
        wrong = np.where(at_upper, gradient, np.where(at_lower, -gradient, -np.inf))
        wrong[stuck] = -np.inf
        worst = int(np.argmax(wrong))
        size = 1.0 + float(np.max(np.abs(g))) + float(np.max(np.abs(H @ x)))
        if not (fixed[worst] and wrong[worst] > 1e-10 * size):
            return x
        released, was = worst, (bool(at_upper[worst]), bool(at_lower[worst]))
        at_upper[worst] = at_lower[worst] = False
    result: np.ndarray = x
    return result


def _scale(B: np.ndarray, b: np.ndarray, upper: np.ndarray) -> float:
    """The size against which a residual of B τ = b is judged."""
    finite = np.where(np.isfinite(upper), upper, 0.0)
    return max(float(np.linalg.norm(b)), float(np.linalg.norm(np.abs(B) @ finite)), 1e-300)


class _WheelAllocator(Allocator):
    """An allocator that knows the wheels (:class:`WheelTraction`) and has bounds.

    Parameters
    ----------
    traction : WheelTraction
        The wheels (drive matrix, geometry, μ, g, limits).
    """

    bounded = True

    def __init__(self, traction: WheelTraction) -> None:
        self.traction = traction

    @abstractmethod
    def allocate_checked(
        self, B_r: object, b: object, lateral_mps2: float = 0.0
    ) -> tuple[np.ndarray, bool]:
        """Torques and whether they meet the demand within the box (eq. A2).

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix (eq. 8).
        b : array_like, shape (k,)
            Required reduced generalized force (eq. 11), N·m.
        lateral_mps2 : float, optional
            Lateral acceleration a_n of the reference (eq. A3), m/s².

        Returns
        -------
        tuple
            τ (N·m) and whether the demand was met within the box.
        """

    def allocate(self, B_r: object, b: object) -> np.ndarray:
        """The torques of :meth:`allocate_checked`.

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix (eq. 8).
        b : array_like, shape (k,)
            Required reduced generalized force (eq. 11), N·m.

        Returns
        -------
        numpy.ndarray
            τ, N·m.
        """
        return self.allocate_checked(B_r, b)[0]


class LoadWeightedAllocator(_WheelAllocator):
    """Minimum of τᵀWτ subject to B_r τ = b, W from the normal loads (module docstring).

    Parameters
    ----------
    traction : WheelTraction
        The wheels (drive matrix, geometry, μ, g, limits).
    """

    def allocate_checked(
        self, B_r: object, b: object, lateral_mps2: float = 0.0
    ) -> tuple[np.ndarray, bool]:
        """Torques and whether they stay within the traction/torque box (eq. A2).

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix (eq. 8).
        b : array_like, shape (k,)
            Required reduced generalized force (eq. 11), N·m.
        lateral_mps2 : float, optional
            Lateral acceleration a_n of the reference (eq. A3), m/s².

        Returns
        -------
        tuple
            τ (N·m) and ``True`` when |τ_j| ≤ u_j for every input.
        """
        B = check.matrix(B_r, "B_r")
        rhs = check.vector(b, "b", B.shape[0])
        tau = np.zeros(self.traction.n_inputs)
        a_n = float(lateral_mps2)
        loads = self.traction.loads(None, a_n)
        for _ in range(LOAD_PASSES):
            weights = self.traction.weights(loads, a_n)
            root = np.sqrt(weights)  # W diagonal: τ = W^-1/2 (B W^-1/2)⁺ b
            tau = min_norm_solution(B / root, rhs, "B_r W^-1 B_r^T") / root
            loads = self.traction.loads(tau, a_n)
        upper = self.traction.bounds(loads, a_n)
        return tau, bool(np.all(np.abs(tau) <= upper * (1 + 1e-12)))


class TractionAllocator(_WheelAllocator):
    """Minimum of τᵀWτ subject to B_r τ = b and |τ_j| ≤ u_j (eq. A2; module docstring).

    Parameters
    ----------
    traction : WheelTraction
        The wheels (drive matrix, geometry, μ, g, limits).
    """

    def solve(
        self, B: np.ndarray, b: np.ndarray, weights: np.ndarray, upper: np.ndarray
    ) -> tuple[np.ndarray, bool]:
        """The two phases of the constrained allocation for fixed weights and bounds.

        Parameters
        ----------
        B : numpy.ndarray
            (k, s) B_r.
        b : numpy.ndarray
            (k,) demand.
        weights : numpy.ndarray
            (s,) diagonal of W.
        upper : numpy.ndarray
            (s,) bounds u.

        Returns
        -------
        tuple
            τ and whether B τ = b was met within the box.
        """
        W = np.diag(weights)
        BtB = B.T @ B
        delta = FIT_REGULARIZATION * max(float(np.trace(BtB)), 1e-300) / float(np.trace(W))
        empty = np.zeros((0, B.shape[1]))
        start = np.zeros(B.shape[1])
        fit = box_qp(BtB + delta * W, B.T @ b, empty, np.zeros(0), upper, start)
        residual = float(np.linalg.norm(B @ fit - b))
        feasible = residual <= FEASIBLE_RTOL * _scale(B, b, upper)
        target = b if feasible else B @ fit
        return box_qp(W, np.zeros(B.shape[1]), B, target, upper, fit), feasible

    def allocate_checked(
        self, B_r: object, b: object, lateral_mps2: float = 0.0
    ) -> tuple[np.ndarray, bool]:
        """Torques and whether the demand was met within the box (eq. A2).

        Parameters
        ----------
        B_r : array_like, shape (k, s)
            Reduced input matrix (eq. 8).
        b : array_like, shape (k,)
            Required reduced generalized force (eq. 11), N·m.
        lateral_mps2 : float, optional
            Lateral acceleration a_n of the reference (eq. A3), m/s².

        Returns
        -------
        tuple
            τ (N·m; the best boxed least-squares fit when infeasible) and ``True`` when
            B_r τ = b holds within the box.

        Raises
        ------
        ValidationError
            If the shapes do not match the wheels' inputs or an entry is not finite.
        """
        B = check.matrix(B_r, "B_r")
        rhs = check.vector(b, "b", B.shape[0])
        if B.shape[1] != self.traction.n_inputs:
            raise ValidationError(
                "B_r", f"has {B.shape[1]} columns", f"{self.traction.n_inputs} inputs"
            )
        a_n = float(lateral_mps2)
        loads = self.traction.loads(None, a_n)
        tau, feasible = np.zeros(B.shape[1]), True
        for _ in range(LOAD_PASSES):
            tau, feasible = self.solve(
                B, rhs, self.traction.weights(loads, a_n), self.traction.bounds(loads, a_n)
            )
            loads = self.traction.loads(tau, a_n)
        return tau, feasible
