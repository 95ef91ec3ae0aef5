"""The records of the compiled traction allocation (``traction_allocation.py.tmpl``).

The compiled loops (rolling: ``closed_loop.py.tmpl``; slip: ``slip_compiled.py.tmpl``, through
the same ``control_update``) allocate B_r τ = b by the method of ``[allocation] method``
(:mod:`pfaffian.control.traction`): the paper's pseudo-inverse, the load-weighted minimum norm
(eq. A1) or the constrained allocation (eq. A2, the two-phase box QP). What the compiled
allocator reads and writes is one record, :class:`WheelAllocation` (a field of
:class:`pfaffian.sim.loop_layout.ControlLaw`): its constants (:class:`AllocationParameters`,
from a :class:`~pfaffian.control.traction.WheelTraction`) and its work arrays
(:class:`AllocationWork`, allocated once per run: the compiled allocator allocates nothing).
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pfaffian.control.allocation import Allocator, PseudoInverseAllocator
from pfaffian.control.traction import (
    FEASIBLE_RTOL,
    FIT_REGULARIZATION,
    LOAD_PASSES,
    MAX_WEIGHT,
    LoadWeightedAllocator,
    TractionAllocator,
)
from pfaffian.errors import ValidationError

__all__ = [
    "MAX_QP_ITERATIONS",
    "AllocationMethod",
    "AllocationParameters",
    "AllocationStatus",
    "AllocationWork",
    "WheelAllocation",
    "wheel_allocation",
]

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.int64]

#: Iterations of one active-set solve (``box_qp``'s default; the status says when exhausted).
MAX_QP_ITERATIONS = 200


class AllocationMethod(IntEnum):
    """``[allocation] method`` as the compiled loop reads it."""

    PSEUDO_INVERSE = 0
    LOAD_WEIGHTED = 1
    TRACTION = 2


class AllocationStatus(IntEnum):
    """Entries of ``AllocationWork.status`` after an allocation."""

    INFEASIBLE = 0  #: 1 if the demand was not met within the box (eq. A2), else 0
    EXHAUSTED = 1  #: 1 if an active-set solve stopped at MAX_QP_ITERATIONS
    FALLBACKS = 2  #: KKT systems solved by the least-squares fallback (degenerate sets)


class AllocationParameters(NamedTuple):
    """The wheels as the compiled allocator reads them (:class:`WheelTraction`).

    Parameters
    ----------
    method : int
        An :class:`AllocationMethod`.
    drive : numpy.ndarray
        (n_w, s) D_ij, 1/m.
    positions : numpy.ndarray
        (n_w, 2) contact positions in the body frame, m.
    static : numpy.ndarray
        (n_w,) static loads, N.
    nominal : numpy.ndarray
        (s,) traction torques at the mean load (``inf``: drives no wheel), N·m.
    torque_limits : numpy.ndarray
        (s,) motor limits (``inf``: none), N·m.
    lateral : numpy.ndarray
        (n_w,) 1 for a wheel with lateral friction (eq. A4), else 0.
    mass, weight : float
        m (kg) and mg (N).
    centre : numpy.ndarray
        (forward, left, height) of the centre of mass, m.
    gravity, mu : float
        g (m/s²) and μ.
    fit_regularization, feasible_rtol, max_weight : float
        δ, the feasibility tolerance and the largest weight (:mod:`pfaffian.control.traction`).
    passes : int
        Picard passes of the load estimate.
    """

    method: int
    drive: FloatArray
    positions: FloatArray
    static: FloatArray
    nominal: FloatArray
    torque_limits: FloatArray
    lateral: FloatArray
    mass: float
    weight: float
    centre: FloatArray
    gravity: float
    mu: float
    fit_regularization: float
    feasible_rtol: float
    max_weight: float
    passes: int


class AllocationWork(NamedTuple):
    """Work arrays of one allocation (s inputs, k = b rows, n_w wheels, m = s + k).

    Parameters
    ----------
    loads, capacity : numpy.ndarray
        (n_w,) loads N_i and a scratch, N.
    weights, upper, fit, x, target, step, v, gradient, scaled : numpy.ndarray
        (s,) W_jj, u_j and the active-set iterates.
    rhs_k, lam : numpy.ndarray
        (k,) a right-hand side and the multipliers of the equality rows.
    H, BtB : numpy.ndarray
        (s, s) the QP's Hessian and BᵀB.
    g : numpy.ndarray
        (s,) its linear term.
    kkt, lu, V : numpy.ndarray
        (m, m) the working set's KKT matrix, the solver's and the SVD's scratch.
    rhs, sol : numpy.ndarray
        (m,) its right-hand side and solution.
    Bs : numpy.ndarray
        (s, k) B W^-1/2 transposed (the load-weighted SVD).
    Vk : numpy.ndarray
        (k, k) its right singular vectors.
    at_upper, at_lower, stuck, free : numpy.ndarray
        (s,) the working set (0/1) and the free inputs' indices.
    status : numpy.ndarray
        (len(AllocationStatus),) :class:`AllocationStatus` entries.
    """

    loads: FloatArray
    capacity: FloatArray
    weights: FloatArray
    upper: FloatArray
    fit: FloatArray
    x: FloatArray
    target: FloatArray
    step: FloatArray
    v: FloatArray
    gradient: FloatArray
    scaled: FloatArray
    rhs_k: FloatArray
    lam: FloatArray
    H: FloatArray
    BtB: FloatArray
    g: FloatArray
    kkt: FloatArray
    lu: FloatArray
    V: FloatArray
    rhs: FloatArray
    sol: FloatArray
    Bs: FloatArray
    Vk: FloatArray
    at_upper: IndexArray
    at_lower: IndexArray
    stuck: IndexArray
    free: IndexArray
    status: IndexArray


class WheelAllocation(NamedTuple):
    """The compiled allocator's record: constants and work arrays.

    Parameters
    ----------
    parameters : AllocationParameters
        The method and the wheels.
    work : AllocationWork
        Its work arrays.
    """

    parameters: AllocationParameters
    work: AllocationWork


def _work(s: int, k: int, wheels: int) -> AllocationWork:
    """Zeroed work arrays for s inputs, k rows and a number of wheels."""
    m = s + k
    f = np.zeros

    def i(size: int) -> IndexArray:
        return np.zeros(size, dtype=np.int64)

    return AllocationWork(
        loads=f(wheels), capacity=f(wheels), weights=f(s), upper=f(s), fit=f(s), x=f(s),
        target=f(s), step=f(s), v=f(s), gradient=f(s), scaled=f(s), rhs_k=f(k), lam=f(k),
        H=f((s, s)), BtB=f((s, s)), g=f(s), kkt=f((m, m)), lu=f((m, m)), V=f((m, m)),
        rhs=f(m), sol=f(m), Bs=f((s, k)), Vk=f((k, k)), at_upper=i(s), at_lower=i(s),
        stuck=i(s), free=i(s), status=i(len(AllocationStatus)),
    )  # fmt: skip


def wheel_allocation(allocator: Allocator, s: int, k: int) -> WheelAllocation:
    """The compiled allocator's record of an allocator.

    Parameters
    ----------
    allocator : Allocator
        :class:`PseudoInverseAllocator`, :class:`LoadWeightedAllocator` or
        :class:`TractionAllocator`.
    s, k : int
        Inputs and rows of B_r.

    Returns
    -------
    WheelAllocation
        Its record (for the pseudo-inverse: one dummy wheel, never read).

    Raises
    ------
    ValidationError
        Naming ``tracker.allocator`` for another allocator, or when its wheels have a
        different number of inputs.
    """
    if type(allocator) is PseudoInverseAllocator:
        nothing = np.zeros((1, s))
        parameters = AllocationParameters(
            int(AllocationMethod.PSEUDO_INVERSE), nothing, np.zeros((1, 2)), np.zeros(1),
            np.zeros(s), np.full(s, np.inf), np.zeros(1), 1.0, 1.0, np.zeros(3), 1.0, 1.0,
            FIT_REGULARIZATION, FEASIBLE_RTOL, MAX_WEIGHT, LOAD_PASSES,
        )  # fmt: skip
        return WheelAllocation(parameters, _work(s, k, 1))
    if type(allocator) not in (LoadWeightedAllocator, TractionAllocator):
        raise ValidationError(
            "tracker.allocator",
            f"is {type(allocator).__name__}; the compiled loop implements the pseudo-inverse, "
            "load-weighted and traction allocations",
            "PseudoInverseAllocator, LoadWeightedAllocator or TractionAllocator, or run the "
            "reference engine",
        )
    assert isinstance(allocator, LoadWeightedAllocator | TractionAllocator)
    traction = allocator.traction
    if traction.n_inputs != s:
        raise ValidationError("tracker.allocator", f"drives {traction.n_inputs} inputs", f"{s}")
    method = (
        AllocationMethod.LOAD_WEIGHTED
        if isinstance(allocator, LoadWeightedAllocator)
        else AllocationMethod.TRACTION
    )
    wheels = traction.drive.shape[0]
    nominal = traction.traction_torques(np.full(wheels, traction.weight / wheels))
    parameters = AllocationParameters(
        method=int(method),
        drive=np.ascontiguousarray(traction.drive, dtype=float),
        positions=np.ascontiguousarray(traction.positions, dtype=float),
        static=np.array(traction.loads(), dtype=float),
        nominal=np.asarray(nominal, dtype=float),
        torque_limits=np.asarray(traction.torque_limits, dtype=float),
        lateral=np.asarray(traction.lateral, dtype=float),
        mass=float(traction.mass),
        weight=float(traction.weight),
        centre=np.array(traction.centre, dtype=float),
        gravity=float(traction.gravity_mps2),
        mu=float(traction.friction_coefficient),
        fit_regularization=FIT_REGULARIZATION,
        feasible_rtol=FEASIBLE_RTOL,
        max_weight=MAX_WEIGHT,
        passes=LOAD_PASSES,
    )
    return WheelAllocation(parameters, _work(s, k, traction.drive.shape[0]))
