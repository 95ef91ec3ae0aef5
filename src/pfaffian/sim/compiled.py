"""The compiled closed loop: one numba function over the whole horizon.

:func:`compile_plant_model` generates, for a reduced system and an uncertainty, a module
holding the nominal kernels, the uncertain kernels and the closed-loop template
(``pfaffian/sim/closed_loop.py.tmpl``) – all scalar code compiled together by numba and cached
on disk, so a warm process neither derives nor compiles anything.

:func:`run_compiled` takes the same modular objects as the reference path
(:func:`pfaffian.sim.simulate.simulate`) – plant, tracker, reference table, settings,
metric spec – packs their numbers into arrays, runs the loop, and returns the same
:class:`~pfaffian.sim.result.SimulationResult` and :class:`~pfaffian.sim.metrics.Metrics`.
The loop allocates nothing per step, logs every ``log_every``-th step and accumulates
the metrics that need every step inside the loop; the assumption monitors (which need the
true plant's Λ and σ_e) run on the logged steps. :func:`run_batch` runs many cases of one
model in one call without recompiling.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, NamedTuple

import numpy as np

from pfaffian.control.allocation import PseudoInverseAllocator
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ConvergenceError, SingularityError, ValidationError
from pfaffian.mechanics.codegen import JointKernel, Kernel, fingerprint, read_template
from pfaffian.mechanics.numeric import KernelExtension, NumericModel, compile_reduced_system
from pfaffian.sim import traction_compiled
from pfaffian.sim.loop_layout import (
    CONTROL_TERMS,
    LOOP_TERMS,
    ActuatorParameters,
    ControlLaw,
    LoopInputs,
    LoopLogs,
    LoopSizes,
    MetricBlocks,
    MetricParameters,
    ReferenceTables,
    SamplingParameters,
    Scalar,
    Signal,
    Slot,
    Status,
    SwitchingParameters,
    initial_metrics,
    make_control_work,
    make_workspace,
    metric_blocks,
)
from pfaffian.sim.metrics import Metrics, MetricSpec
from pfaffian.sim.plant import UncertainPlant
from pfaffian.sim.reference import ReferenceSource, ReferenceTable
from pfaffian.sim.result import SimulationResult
from pfaffian.sim.simulate import (
    Settings,
    SimulationDivergedError,
    SimulationRun,
    component_names,
    run_attributes,
)
from pfaffian.sim.streaming import (
    CHUNK_STEPS,
    Chunk,
    ChunkCallback,
    LogSink,
    SeriesCollector,
    logged_steps,
    run_chunks,
)
from pfaffian.sim.traction_layout import wheel_allocation

if TYPE_CHECKING:  # the symbolic types: a warm run loads its model without sympy
    from pfaffian.mechanics.reduction import ReducedSystem
    from pfaffian.mechanics.uncertainty import ReducedUncertainty, Uncertainty

_HERE = Path(__file__).parent

#: Sources that shape the loop's generated code: this module (the kernels of the compiled
#: model), the layout both sides read and the loop itself (without its stub header). They
#: are part of the cache key and of the generated text, so editing one recompiles.
_BUILD_SOURCES = tuple((_HERE / name).read_text() for name in ("compiled.py", "loop_layout.py"))
_BUILD_SOURCES += (traction_compiled.SOURCE, *traction_compiled.SOURCES)  # issue 13: allocation
LOOP_SOURCE = traction_compiled.SOURCE + "\n\n" + read_template(_HERE / "closed_loop.py.tmpl")

_STATUS_TEXT = {
    Status.DIVERGED: "non-finite state",
    Status.SINGULAR: "singular decoupling or mass matrix",
    Status.INCLUSION: "singular ∂φ/∂q_d or no root near the last step's values",
}


def compile_plant_model(
    reduced: ReducedSystem,
    uncertainty: Uncertainty,
    backend: str = "numba",
    cache: bool = True,
) -> NumericModel:
    """Compile nominal kernels, uncertain kernels and the closed loop into one module.

    Parameters
    ----------
    reduced : ReducedSystem
        The nominal reduction (with an output).
    uncertainty : Uncertainty
        The uncertain terms of the true plant.
    backend : {"numba", "python"}
        Code backend (the python backend runs the loop interpreted: slow, for debugging).
    cache : bool
        Use the disk cache.

    Returns
    -------
    NumericModel
        Kernels of :mod:`pfaffian.mechanics.numeric` and :mod:`pfaffian.mechanics.uncertainty`
        plus ``closed_loop`` (its records: :mod:`pfaffian.sim.loop_layout`).
    """
    return compile_reduced_system(
        reduced, uncertainty, extension=CLOSED_LOOP, backend=backend, cache=cache
    )


def _closed_loop_kernels(
    reduced: ReducedSystem, uncertainty: Uncertainty | None, terms: ReducedUncertainty | None
) -> tuple[list[Kernel | JointKernel], dict[str, Any], str]:
    """The joint kernel ``loop_terms``, the loop's sizes and the loop (a KernelExtension)."""
    if uncertainty is None or terms is None:
        raise ValidationError("uncertainty", "the closed loop needs the true plant's terms")
    eta = reduced.quasi_velocities
    # the loop solves the dependent coordinates of an implicit ι_Q itself (Newton from the
    # last step's values, dependent_into) and passes them as q_dep (empty for an explicit ι_Q)
    coordinates = (("q", reduced.coordinates), ("q_dep", reduced.dependent_coordinates))
    arguments = (
        *coordinates,
        ("eta", eta),
        ("t", uncertainty.time),
        ("theta", tuple(uncertainty.parameters)),
    )
    values = {
        "y": reduced.output,
        "F": reduced.F,
        "w": reduced.w,
        "M": reduced.M_r,
        "bias": reduced.bias,
        "B": reduced.B_r,
        "dM": terms.delta_M_r,
        "dbias": terms.delta_bias(eta),
        "N": reduced.N,
    }
    outputs = tuple((name, values[name]) for name in LOOP_TERMS)
    nominal = tuple((name, values[name]) for name in CONTROL_TERMS)
    sizes = (  # compile-time constants of the loop: numba unrolls the loops over them
        f"# closed loop {_LOOP_FINGERPRINT}\n"
        f"N_COORDINATES = {len(reduced.coordinates)}\nN_ETA = {len(eta)}\n"
        f"N_INPUTS = {reduced.system.n_inputs}\nN_FULL = {len(reduced.system.coordinates)}\n"
    )
    kernels: list[Kernel | JointKernel] = [
        JointKernel("loop_terms", arguments, outputs),
        JointKernel("control_terms", (*reduced.coordinate_arguments(), arguments[2]), nominal),
        JointKernel("control_terms_at", arguments[:3], nominal),
        Kernel("loop_inclusion", coordinates, reduced.inclusion),
        Kernel("loop_velocities", arguments[:3], reduced.full_velocities),
    ]
    return kernels, {"closed_loop": True}, sizes + LOOP_SOURCE


_LOOP_FINGERPRINT = fingerprint(LOOP_SOURCE, *_BUILD_SOURCES)

#: The closed loop as an extension of a compiled model.
CLOSED_LOOP = KernelExtension((_LOOP_FINGERPRINT,), _closed_loop_kernels)


def control_law(tracker: OutputTracker) -> ControlLaw:
    """The tracker's gains and switching law as the compiled controller reads them.

    Parameters
    ----------
    tracker : OutputTracker
        OPID (no switching law) or ORS with a boundary layer κ.

    Returns
    -------
    ControlLaw
        K_I, K_p, K_d (eqs 55, 58) and the switching parameters (eqs 59–62, 72).

    Raises
    ------
    ValidationError
        If the switching law has no boundary layer (the compiled controller needs one).
    """
    manifold, law = tracker.manifold, tracker.switching
    if law is None:
        switching = SwitchingParameters(False, 0.0, 0.0, 0.0, 0.0)
    elif law.kappa is None:
        raise ValidationError("switching.kappa", "the compiled loop needs a boundary layer", "> 0")
    else:
        switching = SwitchingParameters(True, law.eps1, law.eps2, law.beta0, law.kappa)
    # writable C-contiguous copies: the compiled code is specialised to one array layout
    K_I, K_p, K_d = (
        np.array(K, dtype=np.float64, order="C") for K in (manifold.K_I, manifold.K_p, manifold.K_d)
    )
    allocation = wheel_allocation(tracker.allocator, tracker.model.n_inputs, tracker.model.n_eta)
    return ControlLaw(K_I, K_p, K_d, switching, allocation)


def _check_tracker(tracker: OutputTracker) -> NumericModel:
    """The tracker's model, if the compiled controller implements the tracker."""
    model = tracker.model
    if type(tracker.allocator) is not PseudoInverseAllocator:
        # the compiled traction allocation (sim/traction_allocation.py.tmpl) is not called
        # from the loops: numba compiles every callee of the loop with it, and its box QP
        # tripled a first run's JIT for every case (docs/performance.md, issue 13)
        raise ValidationError(
            "tracker.allocator",
            f"is {type(tracker.allocator).__name__}; the compiled loop implements the "
            "minimum-norm allocation only",
            "PseudoInverseAllocator, or run the reference engine",
        )
    if not model.metadata.get("closed_loop"):
        raise ValidationError(
            "model", "was not compiled with the closed loop (compile_plant_model)"
        )
    return model


def _check(plant: UncertainPlant, tracker: OutputTracker) -> NumericModel:
    model = _check_tracker(tracker)
    if plant.model is not model:
        raise ValidationError("plant", "the plant and the tracker must share one compiled model")
    return model


def run_compiled(
    plant: UncertainPlant,
    tracker: OutputTracker,
    reference: ReferenceSource,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    spec: MetricSpec,
    chunk_steps: int = CHUNK_STEPS,
) -> SimulationRun:
    """Run one case in the compiled loop (same arguments and result as ``simulate``).

    Parameters
    ----------
    plant : UncertainPlant
        True dynamics (its model must come from :func:`compile_plant_model`).
    tracker : OutputTracker
        Controller on the same model, with the default pseudo-inverse allocator.
    reference : ReferenceSource
        Reference at spacing ``settings.dt_s / 2`` (a :class:`ReferenceTable` or a source of
        windows, :mod:`pfaffian.sim.streaming`).
    q0 : numpy.ndarray
        Initial restricted coordinates.
    eta0 : numpy.ndarray
        Initial quasi-velocities.
    settings : Settings
        Step, length, integrator, logging decimation.
    spec : MetricSpec
        Metric definitions.
    chunk_steps : int, optional
        Steps per call of the loop (the result does not depend on it).

    Returns
    -------
    SimulationRun
        The run logged every ``settings.log_every`` steps (``attributes["wall_s"]``: the
        loop's wall time, s) and the metrics, accumulated at every step inside the loop.

    Raises
    ------
    SimulationDivergedError
        If the state became non-finite.
    SingularityError
        If F or the true mass matrix became singular.
    """
    collector = SeriesCollector()
    metrics, attributes = stream_compiled(
        plant, tracker, reference, q0, eta0, settings, spec, collector, chunk_steps
    )
    times, series = collector.concatenated()
    result = SimulationResult(times, series, component_names(tracker.model), attributes)
    result.input_units = [spec.input_unit(name) for name in tracker.model.input_names]
    return SimulationRun(result, metrics)


def stream_compiled(
    plant: UncertainPlant,
    tracker: OutputTracker,
    reference: ReferenceSource,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    spec: MetricSpec,
    sink: LogSink | None,
    chunk_steps: int = CHUNK_STEPS,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[Metrics, dict[str, Any]]:
    """Run one case in the compiled loop, streaming its logs chunk by chunk to a sink.

    Memory does not grow with the horizon: the loop runs in chunks
    (:func:`pfaffian.sim.streaming.run_chunks`), the reference is read window by window and
    the logged rows go to ``sink`` (nowhere if ``None``: the metrics only).

    Parameters
    ----------
    plant, tracker, reference, q0, eta0, settings, spec
        As for :func:`run_compiled`.
    sink : LogSink or None
        Receives the series of each chunk (the keys and order of a
        :class:`~pfaffian.sim.result.SimulationResult` of the compiled engine).
    chunk_steps : int, optional
        Steps per call of the loop.
    progress : callable, optional
        ``progress(step, steps)`` after each chunk.

    Returns
    -------
    tuple
        The metrics and the run's attributes (``wall_s``: the loop's wall time, s).

    Raises
    ------
    SimulationDivergedError
        If the state became non-finite.
    SingularityError
        If F or the true mass matrix became singular.
    """
    model = tracker.model
    inputs = _loop_inputs(plant, tracker, reference, q0, eta0, settings, spec)
    blocks = inputs.blocks
    sizes = LoopSizes(model.n, model.n_eta, model.n_inputs, len(model.full_coordinate_names))
    on_chunk = None if sink is None else _series_to(sink, model.n, settings.log_every)
    metrics = initial_metrics(blocks)
    status, wall = run_chunks(
        model.module.closed_loop, inputs, sizes,
        make_workspace(sizes, inputs.sampling.delay_steps + 1), reference, metrics,
        on_chunk, chunk_steps, progress,
    )  # fmt: skip
    fail_time = float(metrics[Slot.FAIL_TIME])
    if status == Status.DIVERGED:
        raise SimulationDivergedError(fail_time, _STATUS_TEXT[Status.DIVERGED])
    if status == Status.SINGULAR:
        raise SingularityError(
            "closed loop", f"{_STATUS_TEXT[Status.SINGULAR]} at t = {fail_time:.4f} s"
        )
    if status == Status.INCLUSION:
        raise ConvergenceError(
            "Newton's method for the dependent coordinates of ι_Q in the closed loop",
            f"{_STATUS_TEXT[Status.INCLUSION]} at t = {fail_time:.4f} s",
        )
    attributes = {**run_attributes(tracker, settings), "engine": "compiled", "wall_s": wall}
    steps, every = settings.steps, settings.log_every
    limited = settings.actuators is not None
    return (
        _metrics(
            metrics,
            blocks,
            spec,
            model,
            steps,
            wall,
            settings.dt_s,
            every,
            limited,
            tracker.allocator.bounded,
        ),
        attributes,
    )


def _loop_inputs(
    plant: UncertainPlant,
    tracker: OutputTracker,
    reference: ReferenceSource,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    spec: MetricSpec,
) -> LoopInputs:
    """The loop's inputs for a case (the reference windows are filled in per chunk)."""
    model = _check(plant, tracker)
    dt, steps = settings.dt_s, settings.steps
    if not math.isclose(reference.spacing_s, dt / 2, rel_tol=1e-12) or (
        reference.samples < 2 * steps + 1
    ):
        raise ValidationError("reference", "does not cover the run at spacing dt/2")
    start = reference.window(0, 0)
    y_d0, y_dot_d0, _ = start.at(0)
    int_e0, int2_e0 = tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0)
    full_names = model.full_coordinate_names
    blocks = metric_blocks(len(spec.angles), model.n_inputs)
    return LoopInputs(
        z0=np.concatenate([q0, eta0, int_e0, int2_e0]).astype(float),
        theta=plant.theta,
        reference=ReferenceTables(start.y, start.y_dot, start.y_ddot),
        ref_q=start.q,
        law=control_law(tracker),
        metric=MetricParameters(
            steady_state_start_s=spec.steady_state_start_s,
            convergence_tolerance_m=spec.convergence_tolerance_m,
            lowpass_a=dt / (dt + 1 / (2 * math.pi * spec.chattering_corner_hz)),
            speed_window_start_s=spec.speed_window_start_s,
            kappa=spec.kappa if spec.kappa is not None else -1.0,
            eps1=spec.eps1,
            eps2=spec.eps2,
        ),
        blocks=blocks,
        position=np.array([full_names.index(p) for p in spec.position], dtype=np.int64),
        angles=np.array([full_names.index(a) for a in spec.angles], dtype=np.int64),
        exclusions=np.array(spec.chattering_exclusions, dtype=float).reshape(-1, 2),
        dt_s=float(dt),
        steps=int(steps),
        rk4=settings.integrator == "rk4",
        log_every=int(settings.log_every),
        actuators=_actuator_parameters(settings, model.n_inputs),
        sampling=_sampling_parameters(settings, model.n, model.n_eta),
    )


def _actuator_parameters(settings: Settings, inputs: int) -> ActuatorParameters:
    """The settings' motor limits as the loop reads them (disabled without limits)."""
    if settings.actuators is None:
        return ActuatorParameters(False, np.full(inputs, np.inf), np.full(inputs, np.inf))
    limit, rate = settings.actuators.arrays()
    if limit.shape != (inputs,) or rate.shape != (inputs,):
        raise ValidationError("actuators", f"has {limit.size} limits", f"{inputs}, one per input")
    return ActuatorParameters(True, limit, rate)


def _sampling_parameters(settings: Settings, n: int, b: int) -> SamplingParameters:
    """The settings' sampled-data controller as the loop reads it (disabled without one)."""
    sampling = settings.sampling
    if sampling is None:
        return SamplingParameters(False, 1, 0, np.zeros(n), np.zeros(b), 0)
    q_sigma, eta_sigma = np.array(sampling.q_sigma, float), np.array(sampling.eta_sigma, float)
    if q_sigma.shape != (n,) or eta_sigma.shape != (b,):
        raise ValidationError("sampling", "noise levels do not match the model", f"{n} and {b}")
    return SamplingParameters(
        True, sampling.hold_steps, sampling.delay_steps, q_sigma, eta_sigma, sampling.seed
    )


def _series_to(sink: LogSink, n: int, log_every: int) -> ChunkCallback:
    """The chunk callback that hands a chunk's logged series to ``sink``."""

    def on_chunk(
        chunk: Chunk, logs: LoopLogs, rows: int, window: ReferenceTable, ref_step: int
    ) -> None:
        sample, scalars = logs.sample, logs.scalars
        desired = ref_step * (logged_steps(chunk, log_every) - chunk.first)
        series = {
            "q": logs.z[:rows, :n],
            "eta": logs.z[:rows, n:],
            "q_full": logs.full[:rows],
            "q_desired": window.q[desired],
            "q_full_desired": logs.full_d[:rows],
            "q_full_dot": logs.full_dot[:rows],
            "y": logs.y[:rows],
            "y_desired": logs.y_d[:rows],
            "e": sample[:rows, Signal.E],
            "e_dot": sample[:rows, Signal.E_DOT],
            "s": sample[:rows, Signal.S],
            "v_eq": sample[:rows, Signal.V_EQ],
            "v_s": sample[:rows, Signal.V_S],
            "tau": logs.tau[:rows],
            "beta": scalars[:rows, Scalar.BETA],
            "uncertainty_ratio": scalars[:rows, Scalar.UNCERTAINTY_RATIO],
            "sigma_e_norm": scalars[:rows, Scalar.SIGMA_E_NORM],
        }
        sink.append(logs.t[:rows], series)

    return on_chunk


def _metrics(
    acc: np.ndarray,
    blocks: MetricBlocks,
    spec: MetricSpec,
    model: NumericModel,
    steps: int,
    wall: float,
    dt: float,
    log_every: int,
    limited: bool,
    bounded: bool = False,
) -> Metrics:
    count = acc[Slot.STEADY_COUNT]
    logged = steps // log_every + 1
    s = model.n_inputs
    inputs = model.input_names
    peaks = acc[blocks.peaks : blocks.peaks + s]
    chatter_count = acc[Slot.CHATTER_COUNT]
    hp_sum = acc[blocks.hp_sumsq : blocks.hp_sumsq + s]
    hp_rms = np.sqrt(hp_sum / chatter_count) if chatter_count else None
    hp_peak = acc[blocks.hp_peak : blocks.hp_peak + s]
    groups = {
        name: (float(max(peaks[inputs.index(m)] for m in members)) if count else None)
        for name, members in spec.torque_groups.items()
    }
    wheel = [v for k, v in groups.items() if k != "steering" and v is not None]
    last_outside = int(acc[Slot.LAST_OUTSIDE])
    if last_outside < 0:
        settling: float | None = 0.0
    elif last_outside == steps:
        settling = None
    else:
        settling = (last_outside + 1) * dt
    converged_at = acc[Slot.CONVERGED_AT]
    speed_count = acc[Slot.SPEED_COUNT]
    return Metrics(
        max_position_error_m=float(acc[Slot.POS_MAX]) if count else None,
        rms_position_error_m=float(np.sqrt(acc[Slot.POS_SUMSQ] / count)) if count else None,
        max_output_error_m=float(acc[Slot.OUT_MAX]) if count else None,
        rms_output_error_m=float(np.sqrt(acc[Slot.OUT_SUMSQ] / count)) if count else None,
        max_angle_error_rad={
            name: (float(acc[blocks.angles + i]) if count else None)
            for i, name in enumerate(spec.angles)
        },
        peak_input=groups,
        peak_wheel_input=max(wheel) if wheel else None,
        peak_steering_input=groups.get("steering"),
        chattering_rms=float(np.max(hp_rms)) if hp_rms is not None else None,
        chattering_peak=float(np.max(hp_peak)) if chatter_count else None,
        convergence_time_s=float(converged_at) if converged_at >= 0 else None,
        settling_time_s=settling,
        circling_speed_mps=(float(acc[Slot.SPEED_SUM] / speed_count) if speed_count else None),
        boundary_layer_fraction=(
            float(acc[Slot.LAYER_COUNT] / count) if spec.kappa is not None and count else None
        ),
        assumption9_fraction=float(acc[Slot.A9_COUNT] / logged),
        assumption11_fraction=float(acc[Slot.A11_COUNT] / logged),
        min_eps1_margin=float(acc[Slot.MIN_EPS1]),
        min_eps2_margin=float(acc[Slot.MIN_EPS2]),
        wall_s=wall,
        steps=steps,
        saturated_fraction=(
            float(acc[Slot.SATURATED_COUNT] / acc[Slot.UPDATE_COUNT]) if limited else None
        ),
        allocation_infeasible_fraction=(
            float(acc[Slot.INFEASIBLE_COUNT] / acc[Slot.ALLOCATION_COUNT])
            if bounded and acc[Slot.ALLOCATION_COUNT]
            else None
        ),
        units=spec.metric_units(inputs),
    )


class CompiledController:
    """The compiled loop's controller, one update at a time, for a caller outside the loop.

    Runs ``control_step`` of the compiled model: the nominal terms at the measured state
    and the same update as the closed loop (``control_update``: eqs 55, 58, 59–62, 72, 25,
    11 and the minimum-norm allocation), at machine speed. The integral states are the
    caller's (the controller holds no hidden state).

    Parameters
    ----------
    tracker : OutputTracker
        OPID or ORS (with a boundary layer) on a model from :func:`compile_plant_model`,
        with the default pseudo-inverse allocator.
    reference : ReferenceTable
        The reference, read by row index (spacing dt/2).

    Attributes
    ----------
    sample : numpy.ndarray
        The last update's signals, rows of :class:`~pfaffian.sim.loop_layout.Signal`, (7, b).
    tau : numpy.ndarray
        The last update's torques/forces, (s,).

    Raises
    ------
    ValidationError
        If the tracker is one the compiled controller does not implement.
    """

    def __init__(self, tracker: OutputTracker, reference: ReferenceTable) -> None:
        model = _check_tracker(tracker)
        self.law = control_law(tracker)
        self.reference = ReferenceTables(reference.y, reference.y_dot, reference.y_ddot)
        sizes = LoopSizes(model.n, model.n_eta, model.n_inputs, len(model.full_coordinate_names))
        self.sizes = sizes
        self.terms, self.scratch = make_control_work(sizes)
        self.sample = np.zeros((len(Signal), model.n_eta))
        self.tau = np.zeros(model.n_inputs)
        self._step = model.module.control_step

    def update(self, index: int, q: np.ndarray, eta: np.ndarray, integrals: np.ndarray) -> None:
        """One control update; the result is in :attr:`sample` and :attr:`tau`.

        Parameters
        ----------
        index : int
            Reference row (time index·dt/2).
        q, eta : numpy.ndarray
            Measured restricted coordinates and quasi-velocities (float64, contiguous).
        integrals : numpy.ndarray
            [∫e, ∫∫e], length 2b.

        Raises
        ------
        SingularityError
            If F or B_r B_rᵀ is singular at q (rule of :mod:`pfaffian.mechanics.solver`).
        """
        if not self._step(
            self.law, self.reference, index, q, eta, integrals, self.terms, self.scratch,
            self.sample, self.tau,
        ):  # fmt: skip
            raise SingularityError("controller", f"F or B_r B_rᵀ singular at q = {q.tolist()}")


class CompiledCase(NamedTuple):
    """The arguments of :func:`run_compiled` for one case of a batch.

    Parameters
    ----------
    plant : UncertainPlant
        True dynamics.
    tracker : OutputTracker
        Controller.
    reference : ReferenceTable
        Reference at spacing dt/2.
    q0, eta0 : numpy.ndarray
        Initial state.
    settings : Settings
        Integration settings.
    spec : MetricSpec
        Metric definitions.
    """

    plant: UncertainPlant
    tracker: OutputTracker
    reference: ReferenceTable
    q0: np.ndarray
    eta0: np.ndarray
    settings: Settings
    spec: MetricSpec


def run_batch(cases: Sequence[CompiledCase]) -> list[SimulationRun | Exception]:
    """Run many cases of compiled models in one call (no recompilation between cases).

    Parameters
    ----------
    cases : sequence of CompiledCase
        Arguments of :func:`run_compiled` per case.

    Returns
    -------
    list
        Per case, the :class:`SimulationRun` or the exception it raised (a failing case
        does not stop the batch).
    """
    outcomes: list[SimulationRun | Exception] = []
    for case in cases:
        try:
            outcomes.append(run_compiled(*case))
        except (SimulationDivergedError, SingularityError, ValidationError) as error:
            outcomes.append(error)
    return outcomes
