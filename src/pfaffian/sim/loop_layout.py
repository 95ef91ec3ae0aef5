"""The layout of the compiled closed loop: the one table both sides of the loop read by name.

The compiled loop (``closed_loop.py.tmpl``, compiled by :mod:`pfaffian.sim.compiled`) and the
Python code that prepares its arguments and reads its results share this module and nothing
else: which accumulator sits in which metric slot (:class:`Slot`, :class:`MetricBlocks`),
which control signal in which row of a sample (:class:`Signal`), the status codes
(:class:`Status`), the parameter records (:class:`SwitchingParameters`,
:class:`MetricParameters`, :class:`LoopInputs`), the work arrays and logs with their shapes
(:class:`Workspace`, :class:`LoopLogs`, shapes written next to each field) and the outputs of
the model kernel the loop calls at every evaluation (:data:`LOOP_TERMS`). Numba compiles the
enums to constants and the records to structs, so reading by name costs nothing.
"""

from __future__ import annotations

from enum import IntEnum
from functools import cache
from typing import Annotated, Any, NamedTuple, get_type_hints

import numpy as np
from numpy.typing import NDArray

from pfaffian.sim.traction_layout import WheelAllocation

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.int64]


class Status(IntEnum):
    """What the loop returns."""

    FINISHED = 0
    DIVERGED = 1  #: a non-finite state
    SINGULAR = 2  #: F, B_r B_rᵀ or the true mass matrix singular (pfaffian.mechanics.solver)
    INCLUSION = 3  #: Newton's method for the dependent coordinates of an implicit ι_Q failed


class Slot(IntEnum):
    """Fixed accumulators of the metric vector (the per-channel blocks follow them)."""

    POS_MAX = 0  #: max position error in the steady state, m
    POS_SUMSQ = 1  #: sum of squared position errors, m²
    OUT_MAX = 2  #: max ‖e‖, m
    OUT_SUMSQ = 3  #: sum of ‖e‖², m²
    STEADY_COUNT = 4  #: steady-state steps
    CONVERGED_AT = 5  #: first time ‖e‖ ≤ tolerance, s (−1: never)
    LAST_OUTSIDE = 6  #: last step with ‖e‖ > tolerance (−1: none)
    SPEED_SUM = 7  #: sum of speeds in the speed window, m/s
    SPEED_COUNT = 8  #: steps in the speed window
    LAYER_COUNT = 9  #: steady-state steps inside the boundary layer
    A9_COUNT = 10  #: monitored steps where Assumption 9 held
    A11_COUNT = 11  #: monitored steps where Assumption 11 held
    MIN_EPS1 = 12  #: min ε₁ − ‖F M_r⁻¹ ΔM_r F⁻¹‖_F
    MIN_EPS2 = 13  #: min ε₂ − ‖σ_e‖, m/s²
    FAIL_TIME = 14  #: time of a divergence or singularity, s
    CHATTER_COUNT = 15  #: steady-state steps outside the chattering exclusions
    UPDATE_COUNT = 16  #: control updates (stage-0 evaluations or sampled updates)
    SATURATED_COUNT = 17  #: control updates with a motor at its torque or rate limit
    ALLOCATION_COUNT = 18  #: control updates by a traction-aware allocation (issue 13)
    INFEASIBLE_COUNT = 19  #: … of them whose demand the box of eq. (A2) could not meet


#: Values the accumulators start from (0 for the slots not listed).
INITIAL_SLOTS: dict[Slot, float] = {
    Slot.CONVERGED_AT: -1.0,
    Slot.LAST_OUTSIDE: -1.0,
    Slot.MIN_EPS1: 1e300,
    Slot.MIN_EPS2: 1e300,
}


class MetricBlocks(NamedTuple):
    """Offsets of the per-channel blocks of the metric vector, after the :class:`Slot` s.

    Parameters
    ----------
    angles : int
        Max |angle error| per metric angle, rad.
    peaks : int
        Peak |τ| per input.
    hp_sumsq : int
        Sum of squares of the high-passed torque per input.
    hp_peak : int
        Peak |high-passed torque| per input.
    size : int
        Length of the metric vector.
    """

    angles: int
    peaks: int
    hp_sumsq: int
    hp_peak: int
    size: int


def metric_blocks(n_angles: int, n_inputs: int) -> MetricBlocks:
    """The metric vector's block offsets for a number of angles and inputs.

    Parameters
    ----------
    n_angles : int
        Angles whose errors the metrics report.
    n_inputs : int
        Inputs s.

    Returns
    -------
    MetricBlocks
        The offsets.

    Examples
    --------
    >>> metric_blocks(3, 8)
    MetricBlocks(angles=20, peaks=23, hp_sumsq=31, hp_peak=39, size=47)
    """
    angles = len(Slot)
    peaks = angles + n_angles
    return MetricBlocks(angles, peaks, peaks + n_inputs, peaks + 2 * n_inputs, peaks + 3 * n_inputs)


def initial_metrics(blocks: MetricBlocks) -> FloatArray:
    """A fresh metric vector: every accumulator at its starting value.

    Parameters
    ----------
    blocks : MetricBlocks
        Its layout.

    Returns
    -------
    numpy.ndarray
        Length ``blocks.size``.
    """
    metrics = np.zeros(blocks.size)
    for slot, value in INITIAL_SLOTS.items():
        metrics[slot] = value
    return metrics


class Signal(IntEnum):
    """Rows of one evaluation's control signals (``Workspace.samples[stage]``)."""

    E = 0  #: output error e
    E_DOT = 1  #: ė
    S = 2  #: sliding variable s (58)
    V_EQ = 3  #: equivalent control v_eq (55)
    V_S = 4  #: switching control v_s (72)
    U = 5  #: linearized input u = ÿ_d + v_eq + v_s
    BETA = 6  #: switching gain β (entry 0)


#: The signals logged per output component, rows 0 … LOGGED_SIGNALS − 1 of :class:`Signal`.
LOGGED_SIGNALS = 5


class Scalar(IntEnum):
    """Columns of ``LoopLogs.scalars``."""

    BETA = 0  #: switching gain, m/s²
    UNCERTAINTY_RATIO = 1  #: ‖F M_r⁻¹ ΔM_r F⁻¹‖_F (Assumption 9)
    SIGMA_E_NORM = 2  #: ‖σ_e‖ (Assumption 11), m/s²


class Monitor(IntEnum):
    """Entries of ``Workspace.monitor``: the assumption monitors at the logged step."""

    UNCERTAINTY_RATIO = 0
    SIGMA_E_NORM = 1


class SwitchingParameters(NamedTuple):
    """The switching law of Theorem 1 as the loop reads it (zeros and ``False`` for OPID).

    Parameters
    ----------
    enabled : bool
        ORS (``True``) or OPID.
    eps1 : float
        ε₁ of Assumption 9.
    eps2 : float
        ε₂ of Assumption 11, m/s².
    beta0 : float
        β₀ of eq. (102), m/s².
    kappa : float
        Boundary layer κ of eq. (72), m/s.
    """

    enabled: bool
    eps1: float
    eps2: float
    beta0: float
    kappa: float


class MetricParameters(NamedTuple):
    """Windows and thresholds of the metrics accumulated in the loop (see MetricSpec).

    Parameters
    ----------
    steady_state_start_s : float
        Start of the steady state, s.
    convergence_tolerance_m : float
        Output-error threshold of the convergence and settling times, m.
    lowpass_a : float
        First-order low-pass coefficient dt / (dt + 1/(2π f_c)) of the chattering metric.
    speed_window_start_s : float
        Start of the circling-speed window, s.
    kappa : float
        Boundary layer of the sliding fraction, m/s (−1: not counted).
    eps1 : float
        Assumption 9 bound.
    eps2 : float
        Assumption 11 bound, m/s².
    """

    steady_state_start_s: float
    convergence_tolerance_m: float
    lowpass_a: float
    speed_window_start_s: float
    kappa: float
    eps1: float
    eps2: float


class ControlLaw(NamedTuple):
    """The tracker's constants as the compiled controller reads them.

    Parameters
    ----------
    K_I, K_p, K_d : numpy.ndarray
        Gains of the sliding manifold (eqs 55, 58), b×b.
    switching : SwitchingParameters
        The switching law (disabled for OPID).
    allocation : WheelAllocation
        The allocation method, its wheels and work arrays (:mod:`pfaffian.sim.traction_layout`).
    """

    K_I: FloatArray
    K_p: FloatArray
    K_d: FloatArray
    switching: SwitchingParameters
    allocation: WheelAllocation


class ReferenceTables(NamedTuple):
    """The reference output and its derivatives, sampled at spacing dt/2.

    Parameters
    ----------
    y, y_dot, y_ddot : numpy.ndarray
        y_d, ẏ_d, ÿ_d, shape (2·steps + 1, b); row ``index`` is the time index·dt/2.
    """

    y: FloatArray
    y_dot: FloatArray
    y_ddot: FloatArray


class ControlTerms(NamedTuple):
    """The nominal model terms the controller reads at the measured state (:data:`CONTROL_TERMS`).

    Parameters
    ----------
    y, F, w : numpy.ndarray
        Output h(q), decoupling matrix F (23) and drift w (21).
    M, bias, B : numpy.ndarray
        M_r, C_r η + g_r and B_r (8).
    """

    y: Annotated[FloatArray, ("b",)]
    F: Annotated[FloatArray, ("b", "b")]
    w: Annotated[FloatArray, ("b",)]
    M: Annotated[FloatArray, ("b", "b")]
    bias: Annotated[FloatArray, ("b",)]
    B: Annotated[FloatArray, ("b", "s")]


class ControlScratch(NamedTuple):
    """Work arrays of one control update.

    Parameters
    ----------
    mu : numpy.ndarray
        μ = F⁻¹(u − w) (25).
    force : numpy.ndarray
        The required generalized force (11), then the multipliers of the allocation.
    G : numpy.ndarray
        B_r B_rᵀ.
    work : numpy.ndarray
        The solver's scratch.
    """

    mu: Annotated[FloatArray, ("b",)]
    force: Annotated[FloatArray, ("b",)]
    G: Annotated[FloatArray, ("b", "b")]
    work: Annotated[FloatArray, ("b", "b")]


class ActuatorParameters(NamedTuple):
    """Motor limits as the loop reads them (pfaffian.control.actuators).

    Parameters
    ----------
    enabled : bool
        Limits present.
    limit : numpy.ndarray
        |τ| limit per input (``inf``: none), N·m.
    rate : numpy.ndarray
        |dτ/dt| limit per input (``inf``: none), N·m/s.
    """

    enabled: bool
    limit: FloatArray
    rate: FloatArray


class SamplingParameters(NamedTuple):
    """The sampled-data controller as the loop reads it (pfaffian.control.sampling).

    Parameters
    ----------
    enabled : bool
        Sampled-data control (``False``: the continuous law at every stage).
    hold_steps : int
        Plant steps per update.
    delay_steps : int
        Measurement delay, plant steps (the history has ``delay_steps + 1`` rows).
    q_sigma, eta_sigma : numpy.ndarray
        Noise standard deviation per restricted coordinate and quasi-velocity.
    seed : int
        Noise stream.
    """

    enabled: bool
    hold_steps: int
    delay_steps: int
    q_sigma: FloatArray
    eta_sigma: FloatArray
    seed: int


class LoopInputs(NamedTuple):
    """Everything the loop reads: initial state, reference tables, gains, settings.

    Parameters
    ----------
    z0 : numpy.ndarray
        [q, η, ∫e, ∫∫e] at t = 0.
    theta : numpy.ndarray
        Uncertainty parameters of the true plant.
    reference : ReferenceTables
        y_d, ẏ_d, ÿ_d from step ``first_step`` on, ``ref_step`` samples per step, shape
        (ref_step·(stop_step − first_step) + 1, b) (one row fewer for the last chunk).
    ref_q : numpy.ndarray
        q_d on the same samples, shape (…, n).
    law : ControlLaw
        Gains and switching law of the controller.
    metric : MetricParameters
        Metric windows and thresholds.
    blocks : MetricBlocks
        Layout of the metric vector.
    position, angles : numpy.ndarray
        Indices of the position and metric-angle coordinates among the full coordinates.
    exclusions : numpy.ndarray
        Chattering exclusion windows [start, end), s, shape (k, 2).
    dt_s : float
        Step, s.
    steps : int
        Number of steps.
    rk4 : bool
        RK4 (``True``) or Euler.
    log_every : int
        Log decimation.
    actuators : ActuatorParameters
        Motor limits.
    sampling : SamplingParameters
        Sampled-data control and measurement.
    first_step : int
        First step of this call (0: z starts from z0; else z, the low-pass state and the
        metrics carry over from the call that ended there).
    stop_step : int
        The call returns after integrating to this step (``steps + 1``: run to the end).
    ref_step : int
        Reference samples per step: 2 (spacing dt/2, needed by RK4) or 1 (spacing dt).
    """

    z0: FloatArray
    theta: FloatArray
    reference: ReferenceTables
    ref_q: FloatArray
    law: ControlLaw
    metric: MetricParameters
    blocks: MetricBlocks
    position: IndexArray
    angles: IndexArray
    exclusions: FloatArray
    dt_s: float
    steps: int
    rk4: bool
    log_every: int
    actuators: ActuatorParameters
    sampling: SamplingParameters
    first_step: int = 0
    stop_step: int = -1
    ref_step: int = 2


class LoopSizes(NamedTuple):
    """Sizes of a model's loop.

    Parameters
    ----------
    n : int
        Restricted coordinates.
    b : int
        Quasi-velocities n − m (= outputs).
    s : int
        Inputs.
    nfull : int
        Unrestricted coordinates n̂.
    """

    n: int
    b: int
    s: int
    nfull: int

    @property
    def nz(self) -> int:
        """Length of the integrated state [q, η, ∫e, ∫∫e]."""
        return self.n + 3 * self.b


#: Shapes are tuples of sizes: a number, or the name of a :class:`LoopSizes` field or
#: property (``rows`` is the number of logged steps).
Shape = tuple[int | str, ...]


class Workspace(NamedTuple):
    """Work arrays of one closed loop, allocated once by :func:`make_workspace`.

    Each field's shape is written in its annotation. The loop owns their contents; the
    names say what the closed loop keeps there.

    Parameters
    ----------
    z, ztmp : numpy.ndarray
        The integrated state [q, η, ∫e, ∫∫e] and the state of the current stage.
    kd : numpy.ndarray
        Derivative of z at each Runge–Kutta stage (row 0: at the step itself).
    q, eta, q_d : numpy.ndarray
        The stage's q and η, the desired q.
    terms : ControlTerms
        The controller's model terms at the stage (y, F, w, M, bias, B: the first of
        :data:`LOOP_TERMS`).
    dM, dbias, N : numpy.ndarray
        The other model terms at the stage (the rest of :data:`LOOP_TERMS`).
    scratch : ControlScratch
        The controller's scratch: μ, the required force, B_r B_rᵀ, the solver's scratch.
    eta_dot, Mt : numpy.ndarray
        η̇ and the true mass matrix.
    col, X, Finv, Lam : numpy.ndarray
        Scratch of the assumption monitors (M_r⁻¹ΔM_r, F⁻¹, Λ).
    full, full_d, velocity : numpy.ndarray
        ι_Q(q), ι_Q(q_d) and q̂̇.
    samples, taus : numpy.ndarray
        Control signals (:class:`Signal` rows) and torques of the step's own evaluation
        (stage 0) and of the later stages (1).
    lowpass, monitor : numpy.ndarray
        The torques' low-pass state, the monitors (:class:`Monitor`).
    held : numpy.ndarray
        The torques of the last control update (zero-order hold, rate limit).
    history : numpy.ndarray
        True [q, η] of the last ``delay_steps + 1`` steps (row: step mod rows).
    q_m, eta_m : numpy.ndarray
        The measured q and η of a sampled update.
    measured : ControlTerms
        The controller's terms at the measured state.
    q_dep, q_dep_d, q_dep_m : numpy.ndarray
        The dependent coordinates of an implicit ι_Q at q, q_d and the measured q, each
        the warm start of the next Newton solve (unused for an explicit ι_Q).
    """

    z: Annotated[FloatArray, ("nz",)]
    ztmp: Annotated[FloatArray, ("nz",)]
    kd: Annotated[FloatArray, (4, "nz")]
    q: Annotated[FloatArray, ("n",)]
    eta: Annotated[FloatArray, ("b",)]
    terms: ControlTerms
    scratch: ControlScratch
    dM: Annotated[FloatArray, ("b", "b")]
    dbias: Annotated[FloatArray, ("b",)]
    eta_dot: Annotated[FloatArray, ("b",)]
    Mt: Annotated[FloatArray, ("b", "b")]
    N: Annotated[FloatArray, ("n", "b")]
    col: Annotated[FloatArray, ("b",)]
    X: Annotated[FloatArray, ("b", "b")]
    Finv: Annotated[FloatArray, ("b", "b")]
    Lam: Annotated[FloatArray, ("b", "b")]
    full: Annotated[FloatArray, ("nfull",)]
    full_d: Annotated[FloatArray, ("nfull",)]
    velocity: Annotated[FloatArray, ("nfull",)]
    q_d: Annotated[FloatArray, ("n",)]
    samples: Annotated[FloatArray, (2, len(Signal), "b")]
    taus: Annotated[FloatArray, (2, "s")]
    lowpass: Annotated[FloatArray, ("s",)]
    monitor: Annotated[FloatArray, (len(Monitor),)]
    held: Annotated[FloatArray, ("s",)]
    history: Annotated[FloatArray, ("history", "n + b")]
    q_m: Annotated[FloatArray, ("n",)]
    eta_m: Annotated[FloatArray, ("b",)]
    measured: ControlTerms
    q_dep: Annotated[FloatArray, ("p",)]
    q_dep_d: Annotated[FloatArray, ("p",)]
    q_dep_m: Annotated[FloatArray, ("p",)]


class LoopLogs(NamedTuple):
    """What the loop logs every ``log_every``-th step (``rows`` rows).

    Parameters
    ----------
    t : numpy.ndarray
        Times, s.
    z : numpy.ndarray
        [q, η].
    full, full_d, full_dot : numpy.ndarray
        ι_Q(q), ι_Q(q_d), q̂̇.
    y, y_d : numpy.ndarray
        Output and desired output.
    sample : numpy.ndarray
        The first :data:`LOGGED_SIGNALS` rows of :class:`Signal`.
    tau : numpy.ndarray
        Torques/forces.
    scalars : numpy.ndarray
        Columns of :class:`Scalar`.
    """

    t: Annotated[FloatArray, ("rows",)]
    z: Annotated[FloatArray, ("rows", "n + b")]
    full: Annotated[FloatArray, ("rows", "nfull")]
    full_d: Annotated[FloatArray, ("rows", "nfull")]
    full_dot: Annotated[FloatArray, ("rows", "nfull")]
    y: Annotated[FloatArray, ("rows", "b")]
    y_d: Annotated[FloatArray, ("rows", "b")]
    sample: Annotated[FloatArray, ("rows", LOGGED_SIGNALS, "b")]
    tau: Annotated[FloatArray, ("rows", "s")]
    scalars: Annotated[FloatArray, ("rows", len(Scalar))]


#: Outputs of the ``loop_terms`` kernel in the order of its trailing parameters – each the
#: :class:`Workspace` array it writes (the first six those of ``Workspace.terms``): y = h(q),
#: F (23), w (21), M_r, C_r η + g_r, B_r (8), ΔM_r, ΔC_r η + Δg_r − ϖ_r (35) and N (6), at
#: one state with shared subexpressions.
LOOP_TERMS = ("y", "F", "w", "M", "bias", "B", "dM", "dbias", "N")

#: Outputs of the ``control_terms`` kernel (the nominal terms only, for a controller evaluated
#: at a measured state): the fields of :class:`ControlTerms`, the first of :data:`LOOP_TERMS`.
CONTROL_TERMS = ControlTerms._fields


@cache
def _shapes(record: type) -> dict[str, Shape | type]:
    """Each field's annotated shape, or the record a field holds (read once per record)."""
    hints = get_type_hints(record, include_extras=True)
    return {name: getattr(hint, "__metadata__", (hint,))[0] for name, hint in hints.items()}


def _allocate(record: type, sizes: LoopSizes, rows: int = 0, history: int = 1) -> dict[str, Any]:
    """Zeroed arrays of a record's fields, shaped by their annotations (records nested)."""
    values = {"n": sizes.n, "b": sizes.b, "s": sizes.s, "nfull": sizes.nfull, "nz": sizes.nz}
    values["rows"] = rows
    values["history"] = history
    values["n + b"] = sizes.n + sizes.b
    values["p"] = sizes.nfull - sizes.n
    return {
        name: shape(**_allocate(shape, sizes, rows, history))
        if isinstance(shape, type)
        else np.zeros(tuple(d if isinstance(d, int) else values[d] for d in shape))
        for name, shape in _shapes(record).items()
    }


def make_workspace(sizes: LoopSizes, history: int = 1) -> Workspace:
    """Allocate the work arrays of a loop.

    Parameters
    ----------
    sizes : LoopSizes
        The model's sizes.
    history : int, optional
        Rows of the measurement history (delay in steps + 1).

    Returns
    -------
    Workspace
        Zeroed arrays, shaped as annotated.

    Examples
    --------
    >>> make_workspace(LoopSizes(n=7, b=2, s=8, nfull=9)).samples.shape
    (2, 7, 2)
    """
    return Workspace(**_allocate(Workspace, sizes, history=history))


def make_control_work(sizes: LoopSizes) -> tuple[ControlTerms, ControlScratch]:
    """Allocate the arrays of one compiled controller (its model terms and scratch).

    Parameters
    ----------
    sizes : LoopSizes
        The model's sizes.

    Returns
    -------
    tuple of ControlTerms and ControlScratch
        Zeroed arrays, shaped as annotated.
    """
    return ControlTerms(**_allocate(ControlTerms, sizes)), ControlScratch(
        **_allocate(ControlScratch, sizes)
    )


def make_logs(sizes: LoopSizes, rows: int) -> LoopLogs:
    """Allocate the logs of a loop.

    Parameters
    ----------
    sizes : LoopSizes
        The model's sizes.
    rows : int
        Logged steps.

    Returns
    -------
    LoopLogs
        Zeroed arrays, shaped as annotated.
    """
    return LoopLogs(**_allocate(LoopLogs, sizes, rows))
