"""The closed loop in plain Python: plant, tracker, reference, integrator, logging.

This is the reference path – built from the modular objects (:class:`UncertainPlant`,
:class:`~pfaffian.control.tracker.OutputTracker`, :class:`ReferenceTable`) and readable
step by step. It is the oracle for the compiled loop (:mod:`pfaffian.sim.compiled`); both
engines take the same arguments and return a :class:`SimulationRun`.

The integrated state is z = [q, η, ∫e, ∫∫e]: the controller's integral states are
integrated with the plant by the same rule (Euler as in the paper, or RK4), so the
controller is the continuous-time law of Sec. IV sampled at the integrator's stages. With
Euler the torque is held over each step (zero-order hold at dt). With a switching law (sign
function) the right-hand side is discontinuous on s = 0: Euler then chatters at the step
scale, and RK4 loses its fourth order near switching instants (it stays first order there);
the boundary layer (eq. 72) makes the right-hand side Lipschitz and restores the nominal
orders. Every ``log_every``-th step the stage-one evaluation is logged, together with the
assumption monitors, which use the true plant (known in simulation only).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, replace
from typing import NamedTuple

import numpy as np

import pfaffian.checks as checks
from pfaffian.control.actuators import ActuatorLimits, limit_in_place
from pfaffian.control.monitors import lambda_matrix, sigma_e
from pfaffian.control.sampling import Sampling
from pfaffian.control.tracker import ControlSample, OutputTracker
from pfaffian.errors import PfaffianError, ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.sim.metrics import Metrics, MetricSpec, compute_metrics
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.reference import ReferenceTable
from pfaffian.sim.result import SimulationResult, stack_logs, tracking_row
from pfaffian.sim.slip_loop import check_slip_settings, run_slip
from pfaffian.sim.slip_plant import SlipPlant

INTEGRATORS = ("euler", "rk4")


class SimulationDivergedError(PfaffianError):
    """The state became non-finite or left the admissible region.

    Parameters
    ----------
    time_s : float
        Time at which it happened, s.
    detail : str
        What was observed.
    """

    def __init__(self, time_s: float, detail: str) -> None:
        self.time_s = time_s
        super().__init__(f"simulation diverged at t = {time_s:.4f} s: {detail}")


@dataclass(frozen=True)
class Settings:
    """Integration settings.

    Parameters
    ----------
    dt_s : float
        Step, s (paper: 1e-3).
    steps : int
        Number of steps.
    integrator : str
        ``"euler"`` (paper) or ``"rk4"``.
    log_every : int
        Log every ``log_every``-th step (1: every step).
    actuators : ActuatorLimits, optional
        Motor torque and rate limits (none by default).
    sampling : Sampling, optional
        A sampled-data controller (zero-order hold, delay, measurement noise); by default
        the continuous law evaluated at every integrator stage on the true state.
    """

    dt_s: float = 1e-3
    steps: int = 1000
    integrator: str = "euler"
    log_every: int = 1
    actuators: ActuatorLimits | None = None
    sampling: Sampling | None = None

    def __post_init__(self) -> None:
        checks.number(self.dt_s, "simulation.dt_s", "0 < dt_s ≤ 0.01 s", lambda v: 0 < v <= 0.01)
        steps = checks.whole(self.steps, "simulation.steps", "an integer ≥ 2", lambda v: v >= 2)
        if self.integrator not in INTEGRATORS:
            raise ValidationError(
                "simulation.integrator", f"is {self.integrator!r}", " or ".join(INTEGRATORS)
            )
        checks.whole(
            self.log_every,
            "simulation.log_every",
            "1 ≤ log_every ≤ steps",
            lambda v: 1 <= v <= steps,
        )

    @property
    def duration_s(self) -> float:
        """Simulated time, s."""
        return self.dt_s * self.steps


class SimulationRun(NamedTuple):
    """What both engines return: the logged run and, with a metric spec, its metrics.

    Parameters
    ----------
    result : SimulationResult
        Logged every ``settings.log_every`` steps; ``result.attributes["wall_s"]`` is the
        wall time of the loop, s.
    metrics : Metrics or None
        Computed from every step (``None`` when no :class:`MetricSpec` was given).
    """

    result: SimulationResult
    metrics: Metrics | None


#: The counters of a run's attributes that become metrics (removed from the result).
_COUNTS = ("control_updates", "saturated", "allocation_infeasible")


def simulate(
    plant: NominalPlant | SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    spec: MetricSpec | None = None,
    progress: Callable[[int, int], None] | None = None,
    integral_states: tuple[np.ndarray, np.ndarray] | None = None,
) -> SimulationRun:
    """Run the closed loop in plain Python (the reference engine).

    Parameters
    ----------
    plant : NominalPlant or SlipPlant
        The true dynamics (nominal or uncertain; or the slip plant, run by
        :func:`pfaffian.sim.slip_loop.run_slip` with Euler).
    tracker : OutputTracker
        The controller (holds the nominal model only).
    reference : ReferenceTable
        Reference sampled at spacing ``settings.dt_s / 2``.
    q0 : numpy.ndarray
        Initial restricted coordinates.
    eta0 : numpy.ndarray
        Initial quasi-velocities.
    settings : Settings
        Step, length, integrator and logging.
    spec : MetricSpec, optional
        Metric definitions; with one, every step is logged for the metrics and the result
        decimated to ``settings.log_every`` afterwards.
    progress : callable, optional
        Called as ``progress(step, steps)`` every 1 % of the run.
    integral_states : tuple of numpy.ndarray, optional
        Initial (∫e, ∫∫e); by default those that start the motion on the sliding manifold
        (Remark 9).

    Returns
    -------
    SimulationRun
        The logged run and its metrics (``None`` without ``spec``).

    Raises
    ------
    SimulationDivergedError
        If the state becomes non-finite.
    ValidationError
        If the reference is too short or its spacing does not match.
    """
    if spec is None:
        run = _run(plant, tracker, reference, q0, eta0, settings, progress, integral_states)
        for count in _COUNTS:
            run.attributes.pop(count, None)
        return SimulationRun(run, None)
    every_step = replace(settings, log_every=1)
    full = _run(
        plant, tracker, reference, q0, eta0, every_step, progress, integral_states,
        settings.log_every,
    )  # fmt: skip
    return finish_run(full, spec, settings, tracker.allocator.bounded)


def finish_run(
    full: SimulationResult, spec: MetricSpec, settings: Settings, bounded_allocation: bool = False
) -> SimulationRun:
    """The metrics of a run logged at every step, and the run decimated to ``log_every``.

    Parameters
    ----------
    full : SimulationResult
        Every step's row (attributes ``wall_s``; ``control_updates`` and ``saturated``
        with motor limits), monitors evaluated every ``settings.log_every``-th step.
    spec : MetricSpec
        Metric definitions.
    settings : Settings
        The run's settings.
    bounded_allocation : bool, optional
        Whether the allocation had bounds (traction): then the attribute
        ``allocation_infeasible`` gives ``allocation_infeasible_fraction``.

    Returns
    -------
    SimulationRun
        The decimated run and its metrics.
    """
    wall = float(full.attributes["wall_s"])
    metrics = compute_metrics(full, spec, wall, settings.steps, settings.log_every)
    updates = full.attributes.pop("control_updates", None)
    saturated = full.attributes.pop("saturated", None)
    infeasible = full.attributes.pop("allocation_infeasible", None)
    if settings.actuators is not None and saturated is not None:
        metrics = replace(metrics, saturated_fraction=float(saturated) / float(updates))
    if bounded_allocation and infeasible is not None and updates:
        fraction = float(infeasible) / float(updates)
        metrics = replace(metrics, allocation_infeasible_fraction=fraction)
    every = settings.log_every
    decimated = SimulationResult(
        full.time[::every],
        {k: v[::every] for k, v in full.series.items()},
        full.names,
        {**full.attributes, "log_every": every},
        [spec.input_unit(name) for name in full.names["input"]],
    )
    return SimulationRun(decimated, metrics)


def _run(
    plant: NominalPlant | SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    progress: Callable[[int, int], None] | None,
    integral_states: tuple[np.ndarray, np.ndarray] | None,
    monitor_every: int = 1,
) -> SimulationResult:
    """The loop of :func:`simulate`, logged as the settings say (slip: monitors every
    ``monitor_every``-th step, the ones the metrics read)."""
    model = tracker.model
    if isinstance(plant, SlipPlant):
        check_slip_settings(settings)
        run, wall = run_slip(
            plant, tracker, reference, q0, eta0, settings.dt_s, settings.steps,
            settings.log_every, progress, integral_states, monitor_every,
            settings.actuators, settings.sampling,
        )  # fmt: skip
        names = {**component_names(model), "wheel": [w.name for w in plant.contact.wheels]}
        attributes = {
            **run_attributes(tracker, settings), "engine": "reference", "wall_s": wall,
            "contact": "slip",
            **run.attributes,
        }  # fmt: skip
        return SimulationResult(run.time, run.series, names, attributes)
    n, b = model.n, tracker.b
    dt = settings.dt_s
    if not math.isclose(reference.spacing_s, dt / 2, rel_tol=1e-12):
        raise ValidationError("reference", f"spacing {reference.spacing_s} s", f"dt/2 = {dt / 2} s")
    if reference.samples < 2 * settings.steps + 1:
        raise ValidationError(
            "reference",
            f"has {reference.samples} samples",
            f"≥ 2·steps + 1 = {2 * settings.steps + 1}",
        )
    y_d0, y_dot_d0, _ = reference.at(0)
    if integral_states is None:
        integral_states = tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0)
    z = np.concatenate([q0, eta0, *integral_states])

    def split(state: np.ndarray) -> tuple[np.ndarray, ...]:
        return state[:n], state[n : n + b], state[n + b : n + 2 * b], state[n + 2 * b :]

    sampling, actuators = settings.sampling, settings.actuators
    limits = actuators.arrays() if actuators is not None else None
    held = np.zeros(model.n_inputs)  # the torques of the last control update
    held_sample: list[ControlSample] = []
    counts = {"control_updates": 0, "saturated": 0, "allocation_infeasible": 0}

    def actuate(sample: ControlSample, elapsed: float, first: bool, update: bool) -> None:
        """Limit the update's torques (in place); count the update's saturation."""
        if limits is not None:
            saturated = limit_in_place(sample.tau, held, elapsed, *limits, first)
            if update:
                counts["saturated"] += int(saturated)
        if update:
            counts["control_updates"] += 1
            counts["allocation_infeasible"] += int(not sample.allocation_met)
            held[:] = sample.tau

    def derivative(
        index: int, state: np.ndarray, update: bool = False, elapsed: float = settings.dt_s
    ) -> tuple[np.ndarray, ControlSample]:
        t = index * reference.spacing_s
        if not np.all(np.isfinite(state)):
            raise SimulationDivergedError(t, "non-finite state")
        q, eta, int_e, int2_e = split(state)
        y_d, y_dot_d, y_ddot_d = reference.at(index)
        if sampling is not None:  # the held update of the sampled-data controller
            sample = held_sample[0]
            e = model.output(q) - y_d  # the true errors, for the log and the metrics
            sample = replace(sample, e=e, e_dot=model.F(q) @ eta - y_dot_d, tau=held.copy())
            rates = np.zeros(2 * b)
        else:
            try:
                sample = tracker.evaluate(q, eta, int_e, int2_e, y_d, y_dot_d, y_ddot_d)
            except ValidationError as error:  # an internal non-finite value, not bad input
                raise SimulationDivergedError(t, f"controller failed: {error}") from None
            first = index == 0
            actuate(sample, elapsed, first, update)
            rates = np.concatenate([sample.e, int_e])
        eta_dot = plant.acceleration(t, q, eta, sample.tau)
        if not np.all(np.isfinite(eta_dot)):
            raise SimulationDivergedError(t, "non-finite acceleration")
        return np.concatenate([model.N(q) @ eta, eta_dot, rates]), sample

    def control_update(k: int) -> None:
        """The sampled-data controller's update at step k (measurement, ZOH, integrals)."""
        assert sampling is not None
        j = max(k - sampling.delay_steps, 0)
        q_true, eta_true = history[j % len(history)]
        qm, em = sampling.measure(j, q_true.tolist(), eta_true.tolist())
        int_e, int2_e = z[n + b : n + 2 * b].copy(), z[n + 2 * b :].copy()
        y_d, y_dot_d, y_ddot_d = reference.at(2 * k)
        try:
            sample = tracker.evaluate(
                np.array(qm), np.array(em), int_e, int2_e, y_d, y_dot_d, y_ddot_d
            )
        except ValidationError as error:
            raise SimulationDivergedError(k * dt, f"controller failed: {error}") from None
        period = sampling.hold_steps * dt
        actuate(sample, period, k == 0, True)
        held_sample[:] = [sample]
        z[n + 2 * b :] = int2_e + period * int_e  # the controller's integrals (Euler at T)
        z[n + b : n + 2 * b] = int_e + period * sample.e

    history = [(z[:n], z[n : n + b])] * ((sampling.delay_steps + 1) if sampling else 1)
    logs = []
    log_times = []
    every = max(settings.steps // 100, 1)
    start = time.perf_counter()
    for k in range(settings.steps + 1):
        t = k * dt
        if sampling is not None:
            history[k % len(history)] = (z[:n].copy(), z[n : n + b].copy())
            if k % sampling.hold_steps == 0:
                control_update(k)
        dz, sample = derivative(2 * k, z, update=True)
        if k % settings.log_every == 0:
            log_times.append(t)
            logs.append(_log_row(plant, tracker, reference, t, 2 * k, z, dz, sample))
        if k == settings.steps:
            break
        if settings.integrator == "euler":
            z = z + dt * dz
        else:
            k2, _ = derivative(2 * k + 1, z + dt / 2 * dz, elapsed=0.5 * dt)
            k3, _ = derivative(2 * k + 1, z + dt / 2 * k2, elapsed=0.5 * dt)
            k4, _ = derivative(2 * k + 2, z + dt * k3, elapsed=dt)
            z = z + dt / 6 * (dz + 2 * k2 + 2 * k3 + k4)
        if not np.all(np.isfinite(z)):
            raise SimulationDivergedError(t + dt, "non-finite state")
        if progress is not None and k % every == 0:
            progress(k, settings.steps)
    wall = time.perf_counter() - start
    series = stack_logs(logs)
    names = component_names(model)
    attributes = {**run_attributes(tracker, settings), "engine": "reference", "wall_s": wall}
    attributes.update(counts)
    return SimulationResult(np.array(log_times), series, names, attributes)


def component_names(model: NumericModel) -> dict[str, list[str]]:
    """Component names of a result's signal families for a model.

    Parameters
    ----------
    model : NumericModel
        The compiled model.

    Returns
    -------
    dict
        ``coordinate``, ``full_coordinate``, ``quasi_velocity``, ``output`` and ``input`` names.
    """
    return {
        "coordinate": model.coordinate_names,
        "full_coordinate": model.full_coordinate_names,
        "quasi_velocity": model.quasi_velocity_names,
        "output": [f"y_{k + 1}" for k in range(model.n_eta)],
        "input": model.input_names,
    }


def run_attributes(tracker: OutputTracker, settings: Settings) -> dict[str, object]:
    """Description of a run stored with its result.

    Parameters
    ----------
    tracker : OutputTracker
        The controller.
    settings : Settings
        The integration settings.

    Returns
    -------
    dict
        Controller, integrator, step, length, log decimation and model name.
    """
    return {
        "controller": tracker.kind,
        "integrator": settings.integrator,
        "dt_s": settings.dt_s,
        "steps": settings.steps,
        "log_every": settings.log_every,
        "model": tracker.model.metadata.get("name", ""),
    }


def _log_row(
    plant: NominalPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    t: float,
    index: int,
    z: np.ndarray,
    dz: np.ndarray,
    sample: ControlSample,
) -> dict[str, np.ndarray]:
    """One log row, with the monitors of Assumptions 9 and 11 (true plant known)."""
    model = tracker.model
    n, b = model.n, tracker.b
    q, eta = z[:n], z[n : n + b]
    eta_dot = dz[n : n + b]
    F, M_r = model.F(q), model.M_r(q)
    true_mass, _ = plant.mass_and_bias(t, q, eta)
    Lambda = lambda_matrix(F, M_r, true_mass - M_r)
    y_ddot = model.w(q, eta) + F @ eta_dot
    _, _, y_ddot_d = reference.at(index)
    sigma = sigma_e(Lambda, y_ddot, sample.u, y_ddot_d)
    state = (q, eta, model.full_coordinates(q), model.full_velocities(q, eta))
    return {
        **tracking_row(model, reference, index, state, sample),
        "uncertainty_ratio": np.asarray(np.linalg.norm(Lambda - np.eye(b))),
        "sigma_e_norm": np.asarray(np.linalg.norm(sigma)),
    }
