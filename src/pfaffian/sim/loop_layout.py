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
from typing import Annotated, NamedTuple, get_type_hints

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
IndexArray = NDArray[np.int64]


class Status(IntEnum):
    """What the loop returns."""

    FINISHED = 0
    DIVERGED = 1  #: a non-finite state
    SINGULAR = 2  #: F, B_r B_rᵀ or the true mass matrix singular (pfaffian.mechanics.solver)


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
    MetricBlocks(angles=16, peaks=19, hp_sumsq=27, hp_peak=35, size=43)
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
    """The switching law of Theorem 1 as the loop reads it (zeros and ``False`` for OPID)."""

    enabled: bool
    eps1: float
    eps2: float  #: m/s²
    beta0: float  #: m/s²
    kappa: float  #: boundary layer, m/s


class MetricParameters(NamedTuple):
    """Windows and thresholds of the metrics accumulated in the loop (see MetricSpec)."""

    steady_state_start_s: float
    convergence_tolerance_m: float
    lowpass_a: float  #: first-order low-pass coefficient dt / (dt + 1/(2π f_c))
    speed_window_start_s: float
    kappa: float  #: boundary layer of the sliding fraction, m/s (−1: not counted)
    eps1: float
    eps2: float  #: m/s²


class LoopInputs(NamedTuple):
    """Everything the loop reads: initial state, reference tables, gains, settings."""

    z0: FloatArray  #: [q, η, ∫e, ∫∫e] at t = 0
    theta: FloatArray  #: uncertainty parameters of the true plant
    ref_y: FloatArray  #: y_d at spacing dt/2, (2 steps + 1, b)
    ref_y_dot: FloatArray
    ref_y_ddot: FloatArray
    ref_q: FloatArray  #: q_d, (2 steps + 1, n)
    K_I: FloatArray
    K_p: FloatArray
    K_d: FloatArray
    switching: SwitchingParameters
    metric: MetricParameters
    blocks: MetricBlocks
    position: IndexArray  #: full coordinates of the position, indices
    angles: IndexArray  #: full coordinates of the metric angles, indices
    exclusions: FloatArray  #: chattering exclusion windows [start, end), s, (k, 2)
    dt_s: float
    steps: int
    rk4: bool
    log_every: int


class LoopSizes(NamedTuple):
    """Sizes of a model's loop."""

    n: int  #: restricted coordinates
    b: int  #: quasi-velocities n − m (= outputs)
    s: int  #: inputs
    nfull: int  #: unrestricted coordinates n̂

    @property
    def nz(self) -> int:
        """Length of the integrated state [q, η, ∫e, ∫∫e]."""
        return self.n + 3 * self.b


#: Shapes are tuples of sizes: a number, or the name of a :class:`LoopSizes` field or
#: property (``rows`` is the number of logged steps).
Shape = tuple[int | str, ...]


class Workspace(NamedTuple):
    """Work arrays of one closed loop, allocated once by :func:`make_workspace`.

    ``kd`` holds the derivative of z at each Runge–Kutta stage (row 0: at the step itself);
    ``samples`` and ``taus`` the control signals of the step's own evaluation (stage 0) and
    of the later stages (1).
    """

    z: Annotated[FloatArray, ("nz",)]
    ztmp: Annotated[FloatArray, ("nz",)]
    kd: Annotated[FloatArray, (4, "nz")]
    q: Annotated[FloatArray, ("n",)]
    eta: Annotated[FloatArray, ("b",)]
    y: Annotated[FloatArray, ("b",)]
    F: Annotated[FloatArray, ("b", "b")]
    w: Annotated[FloatArray, ("b",)]
    M: Annotated[FloatArray, ("b", "b")]
    bias: Annotated[FloatArray, ("b",)]
    B: Annotated[FloatArray, ("b", "s")]
    mu: Annotated[FloatArray, ("b",)]
    force: Annotated[FloatArray, ("b",)]
    G: Annotated[FloatArray, ("b", "b")]
    work: Annotated[FloatArray, ("b", "b")]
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


class LoopLogs(NamedTuple):
    """What the loop logs every ``log_every``-th step (``rows`` rows)."""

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
#: :class:`Workspace` array it writes: y = h(q), F (23), w (21), M_r, C_r η + g_r, B_r (8),
#: ΔM_r, ΔC_r η + Δg_r − ϖ_r (35) and N (6), at one state with shared subexpressions.
LOOP_TERMS = ("y", "F", "w", "M", "bias", "B", "dM", "dbias", "N")


def _allocate(record: type, sizes: LoopSizes, rows: int = 0) -> dict[str, FloatArray]:
    """Zeroed arrays of a record's fields, shaped by their annotations."""
    values = {"n": sizes.n, "b": sizes.b, "s": sizes.s, "nfull": sizes.nfull, "nz": sizes.nz}
    values["rows"] = rows
    values["n + b"] = sizes.n + sizes.b
    hints = get_type_hints(record, include_extras=True)
    return {
        name: np.zeros(tuple(d if isinstance(d, int) else values[d] for d in hint.__metadata__[0]))
        for name, hint in hints.items()
    }


def make_workspace(sizes: LoopSizes) -> Workspace:
    """Allocate the work arrays of a loop.

    Parameters
    ----------
    sizes : LoopSizes
        The model's sizes.

    Returns
    -------
    Workspace
        Zeroed arrays, shaped as annotated.

    Examples
    --------
    >>> make_workspace(LoopSizes(n=7, b=2, s=8, nfull=9)).samples.shape
    (2, 7, 2)
    """
    return Workspace(**_allocate(Workspace, sizes))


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
