"""The records that the compiled slip loop shares with Python (``slip_compiled.py.tmpl``).

Numba reads named tuples of arrays and numbers as records; every array and number the
compiled slip loop (:mod:`pfaffian.sim.slip_compiled`) takes or fills is a field here, read
by name on both sides. Wheel arrays are in the contact description's wheel order; stacked
contact vectors hold the longitudinal entry of every wheel, then the lateral one (eq. S2).
"""

from __future__ import annotations

from enum import IntEnum
from typing import NamedTuple

import numpy as np
from numpy.typing import NDArray

from pfaffian.sim.loop_layout import (
    ActuatorParameters,
    ControlLaw,
    ControlScratch,
    ControlTerms,
    Monitor,
    ReferenceTables,
    SamplingParameters,
)

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.int64]


class SlipStatus(IntEnum):
    """How a compiled slip run ended (``SlipLogs.status[0]``)."""

    FINISHED = 0  #: every step ran
    DIVERGED = 1  #: the slip state became non-finite
    MEASUREMENT = 2  #: the measurement's least-squares matrix was singular
    CONTROLLER = 3  #: F or B_r B_rᵀ singular, or a non-finite control signal
    STEP = 4  #: the slip step matrix M + dt WᵀKW was singular


class TyreLaw(NamedTuple):
    """The numbers of the tyre law and of the loads (:mod:`pfaffian.sim.tyre`).

    Parameters
    ----------
    mu : float
        Friction coefficient μ.
    speed_floor : float
        v_ε of eq. (T1), m/s.
    C_x, C_y : numpy.ndarray
        Slip stiffnesses per wheel (N per unit slip ratio, N/rad; C_y = 0 without lateral
        friction).
    lateral : numpy.ndarray
        1.0 for a wheel with lateral friction, else 0.0.
    static_loads : numpy.ndarray
        N₀ per wheel, N.
    offsets : numpy.ndarray
        (n_w, 2) wheel positions minus their mean, m (d of eq. T5).
    mean : numpy.ndarray
        (2,) mean wheel position, m.
    inverse : numpy.ndarray
        (2, 2) pseudo-inverse of dᵀd, m⁻².
    weight : float
        mg, N.
    mass : float
        m, kg.
    centre : numpy.ndarray
        (x_c, y_c, h) of the centre of mass in the body frame, m.
    gravity : float
        g, m/s².
    """

    mu: float
    speed_floor: float
    C_x: FloatArray
    C_y: FloatArray
    lateral: FloatArray
    static_loads: FloatArray
    offsets: FloatArray
    mean: FloatArray
    inverse: FloatArray
    weight: float
    mass: float
    centre: FloatArray
    gravity: float


class SlipInputs(NamedTuple):
    """Everything a compiled slip run reads.

    Parameters
    ----------
    z0 : numpy.ndarray
        Initial [q_s, η_s, ∫e, ∫∫e].
    theta : numpy.ndarray
        The true plant's uncertainty parameters (slip model).
    law : ControlLaw
        The compiled controller's gains.
    reference : ReferenceTables
        y_d, ẏ_d, ÿ_d at spacing dt/2.
    ref_q : numpy.ndarray
        The reference's rolling coordinates at spacing dt/2.
    tyre : TyreLaw
        Tyre and load numbers.
    restricted : numpy.ndarray
        Index of each rolling coordinate in the full coordinates.
    weights : numpy.ndarray
        Weight of each full coordinate in the measurement (wheel spins 10⁻³).
    dt_s : float
        Step, s.
    steps : int
        Steps (rows logged: steps + 1).
    actuators : ActuatorParameters
        Motor limits (disabled: none).
    sampling : SamplingParameters
        The sampled-data controller (disabled: an update at every step on the measurement).
    slip_index : numpy.ndarray
        Index of each slip coordinate in the full coordinates (the rows of the rolling
        velocity columns that the slip velocities are).
    monitor_every : int
        The assumption monitors run every ``monitor_every``-th step (the rows in between
        repeat the last values).
    """

    z0: FloatArray
    theta: FloatArray
    law: ControlLaw
    reference: ReferenceTables
    ref_q: FloatArray
    tyre: TyreLaw
    restricted: IndexArray
    weights: FloatArray
    dt_s: float
    steps: int
    actuators: ActuatorParameters
    sampling: SamplingParameters
    slip_index: IndexArray
    monitor_every: int


class SlipWork(NamedTuple):
    """The work arrays of a compiled slip run (allocated once, :func:`make_slip_work`).

    Sizes: n_s slip coordinates (= velocities), n_w wheels, n and b the rolling model's
    coordinates and quasi-velocities, s inputs, n̂ full coordinates.

    Parameters
    ----------
    q_s, eta_s, q_next, eta_next : numpy.ndarray
        The slip state (n_s each) at the step and after it.
    integrals : numpy.ndarray
        The controller's ∫e and ∫∫e (2b).
    mass, dmass, bias, dbias : numpy.ndarray
        The slip model's M_r and its uncertainty ΔM_r (n_s×n_s), the bias and Δbias (n_s).
    B_s, N_s : numpy.ndarray
        Its input matrix (n_s×s) and velocity map N (n_s×n_s).
    W, pattern, counts : numpy.ndarray
        The slip Jacobian (2n_w×n_s), the columns of each row's nonzero entries and their
        number (the row-sparse W^T K W).
    R : numpy.ndarray
        The rolling rows (n_w×n_s): the spin part of each wheel's longitudinal slip.
    slip, point, v_r, K : numpy.ndarray
        The slip velocities s = W η (2n_w), the Picard pass's evaluation point, the
        reference speeds v_r (n_w) and the secant stiffnesses (2n_w).
    loads, used, steer : numpy.ndarray
        Normal loads, friction used |F|/(μN) and steering angles, per wheel (n_w).
    cos_steer, sin_steer : numpy.ndarray
        cos and sin of the steering angles (n_w each, once per step).
    drive, matrix, delta, applied, solve_work : numpy.ndarray
        The step's right-hand side, matrix M + dt WᵀKW, velocity change (n_s), contact forces
        (2n_w) and the solver's scratch.
    q, eta, q_full, q_dot : numpy.ndarray
        The measured rolling state (n, b) and the slip state's full coordinates and
        velocities (n̂).
    base, probe, shifted, unit, jacobian, target, normal, solution, ls_work : numpy.ndarray
        Scratch of the measurement map (forward differences of ι_Q, weighted least squares).
    terms : ControlTerms
        The controller's terms at the measured state.
    scratch : ControlScratch
        The controller's scratch.
    sample : numpy.ndarray
        The controller's signals (signals×b).
    tau : numpy.ndarray
        The input torques (s).
    held : numpy.ndarray
        The torques held between controller updates (zero-order hold, motor limits).
    history : numpy.ndarray
        Past outputs of the measurement map, read with the sampling delay.
    q_m, eta_m, q_dep_m : numpy.ndarray
        The measured (delayed, noisy) rolling state and its dependent coordinates.
    measured : ControlTerms
        The controller's terms at the measured state.
    columns : numpy.ndarray
        The rolling velocity columns J N(q) at the measured q (n̂×b).
    eta_prev, eta_dot : numpy.ndarray
        The previous step's measured η and its backward difference (b each, the monitors).
    dM, X, Finv, Lam : numpy.ndarray
        The monitors' ΔM_r seen through the columns and their scratch (b×b each).
    col : numpy.ndarray
        The monitors' scratch column (b).
    monitor : numpy.ndarray
        The last monitored values (:class:`~pfaffian.sim.loop_layout.Monitor`).
    """

    q_s: FloatArray
    eta_s: FloatArray
    q_next: FloatArray
    eta_next: FloatArray
    integrals: FloatArray
    mass: FloatArray
    dmass: FloatArray
    bias: FloatArray
    dbias: FloatArray
    B_s: FloatArray
    N_s: FloatArray
    W: FloatArray
    pattern: IndexArray
    counts: IndexArray
    R: FloatArray
    slip: FloatArray
    point: FloatArray
    v_r: FloatArray
    K: FloatArray
    loads: FloatArray
    used: FloatArray
    steer: FloatArray
    cos_steer: FloatArray
    sin_steer: FloatArray
    drive: FloatArray
    matrix: FloatArray
    delta: FloatArray
    applied: FloatArray
    solve_work: FloatArray
    q: FloatArray
    eta: FloatArray
    q_full: FloatArray
    q_dot: FloatArray
    base: FloatArray
    probe: FloatArray
    shifted: FloatArray
    unit: FloatArray
    jacobian: FloatArray
    target: FloatArray
    normal: FloatArray
    solution: FloatArray
    ls_work: FloatArray
    terms: ControlTerms
    scratch: ControlScratch
    sample: FloatArray
    tau: FloatArray
    held: FloatArray
    history: FloatArray
    q_m: FloatArray
    eta_m: FloatArray
    q_dep_m: FloatArray
    measured: ControlTerms
    columns: FloatArray
    eta_prev: FloatArray
    eta_dot: FloatArray
    dM: FloatArray
    X: FloatArray
    Finv: FloatArray
    Lam: FloatArray
    col: FloatArray
    monitor: FloatArray


class SlipLogs(NamedTuple):
    """Every step's row of a compiled slip run (the series of the reference engine's log).

    Parameters
    ----------
    status : numpy.ndarray
        (:class:`SlipStatus`, rows written, the stopping step).
    counts : numpy.ndarray
        (control updates, updates with a limited motor, updates whose traction-aware
        allocation could not meet the demand).
    q_s, eta_s : numpy.ndarray
        The slip state per row.
    q, eta : numpy.ndarray
        The measured rolling state per row.
    q_full, q_full_dot, q_full_desired : numpy.ndarray
        Full coordinates and velocities of the slip state, and the desired full coordinates.
    y : numpy.ndarray
        The output per row.
    sample : numpy.ndarray
        The controller's signals per row.
    tau : numpy.ndarray
        The inputs per row.
    force : numpy.ndarray
        Contact forces (longitudinal, lateral) per wheel, N.
    load : numpy.ndarray
        Normal loads per wheel, N.
    slip_ratio, slip_angle : numpy.ndarray
        Slip ratio (1) and slip angle (rad) per wheel.
    utilisation : numpy.ndarray
        |F|/(μN) per wheel.
    dissipation : numpy.ndarray
        The contact power −fᵀs (W, ≥ 0).
    ratio, sigma : numpy.ndarray
        The assumption monitors ‖Λ − I‖_F and ‖σ_e‖ (m/s²) per row.
    """

    status: IndexArray
    counts: IndexArray
    q_s: FloatArray
    eta_s: FloatArray
    q: FloatArray
    eta: FloatArray
    q_full: FloatArray
    q_full_dot: FloatArray
    q_full_desired: FloatArray
    y: FloatArray
    sample: FloatArray
    tau: FloatArray
    force: FloatArray
    load: FloatArray
    slip_ratio: FloatArray
    slip_angle: FloatArray
    utilisation: FloatArray
    dissipation: FloatArray
    ratio: FloatArray
    sigma: FloatArray


class SlipSizes(NamedTuple):
    """Sizes of a slip run.

    Parameters
    ----------
    n_s : int
        Slip coordinates (= slip velocities, N_s = I).
    n_w : int
        Wheels.
    n : int
        Rolling coordinates.
    b : int
        Rolling quasi-velocities.
    s : int
        Inputs.
    nfull : int
        Full coordinates.
    signals : int
        Rows of a control sample (:class:`~pfaffian.sim.loop_layout.Signal`).
    """

    n_s: int
    n_w: int
    n: int
    b: int
    s: int
    nfull: int
    signals: int


def make_slip_work(sizes: SlipSizes, history: int = 1) -> SlipWork:
    """Allocate the work arrays of a compiled slip run.

    Parameters
    ----------
    sizes : SlipSizes
        The run's sizes.
    history : int, optional
        Rows of the measurement history (delay in steps + 1).

    Returns
    -------
    SlipWork
        Zeroed arrays.
    """
    ns, nw, n, b, s, nf = sizes.n_s, sizes.n_w, sizes.n, sizes.b, sizes.s, sizes.nfull
    big = max(ns, n, b)

    def z(*shape: int) -> FloatArray:
        return np.zeros(shape)

    terms = ControlTerms(z(b), z(b, b), z(b), z(b, b), z(b), z(b, s))
    measured = ControlTerms(z(b), z(b, b), z(b), z(b, b), z(b), z(b, s))
    scratch = ControlScratch(z(b), z(b), z(b, b), z(b, b))
    return SlipWork(
        q_s=z(ns), eta_s=z(ns), q_next=z(ns), eta_next=z(ns), integrals=z(2 * b),
        mass=z(ns, ns), dmass=z(ns, ns), bias=z(ns), dbias=z(ns), B_s=z(ns, s), N_s=z(ns, ns),
        W=z(2 * nw, ns), pattern=np.zeros((2 * nw, ns), dtype=np.int64),
        counts=np.zeros(2 * nw, dtype=np.int64), R=z(nw, ns), slip=z(2 * nw),
        point=z(2 * nw), v_r=z(nw), K=z(2 * nw),
        loads=z(nw), used=z(nw), steer=z(nw), cos_steer=z(nw), sin_steer=z(nw), drive=z(ns),
        matrix=z(ns, ns), delta=z(ns),
        applied=z(2 * nw), solve_work=z(ns, ns), q=z(n), eta=z(b), q_full=z(nf), q_dot=z(nf),
        base=z(nf), probe=z(n), shifted=z(nf), unit=z(b), jacobian=z(nf, big),
        target=z(nf), normal=z(big, big), solution=z(big), ls_work=z(big, big),
        terms=terms, scratch=scratch, sample=z(sizes.signals, b), tau=z(s), held=z(s),
        history=z(history, n + b), q_m=z(n), eta_m=z(b), q_dep_m=z(nf - n), measured=measured,
        columns=z(nf, b), eta_prev=z(b), eta_dot=z(b), dM=z(b, b), X=z(b, b), Finv=z(b, b),
        Lam=z(b, b), col=z(b), monitor=z(len(Monitor)),
    )  # fmt: skip


def make_slip_logs(sizes: SlipSizes, rows: int) -> SlipLogs:
    """Allocate the logs of a compiled slip run.

    Parameters
    ----------
    sizes : SlipSizes
        The run's sizes.
    rows : int
        Rows (steps + 1).

    Returns
    -------
    SlipLogs
        Zeroed arrays.
    """
    ns, nw, n, b, s, nf = sizes.n_s, sizes.n_w, sizes.n, sizes.b, sizes.s, sizes.nfull
    return SlipLogs(
        status=np.zeros(3, dtype=np.int64), counts=np.zeros(3, dtype=np.int64),
        q_s=np.zeros((rows, ns)), eta_s=np.zeros((rows, ns)),
        q=np.zeros((rows, n)), eta=np.zeros((rows, b)), q_full=np.zeros((rows, nf)),
        q_full_dot=np.zeros((rows, nf)), q_full_desired=np.zeros((rows, nf)),
        y=np.zeros((rows, b)), sample=np.zeros((rows, sizes.signals, b)),
        tau=np.zeros((rows, s)), force=np.zeros((rows, nw, 2)), load=np.zeros((rows, nw)),
        slip_ratio=np.zeros((rows, nw)), slip_angle=np.zeros((rows, nw)),
        utilisation=np.zeros((rows, nw)), dissipation=np.zeros(rows), ratio=np.zeros(rows),
        sigma=np.zeros(rows),
    )  # fmt: skip
