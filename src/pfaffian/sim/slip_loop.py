"""The closed loop on the slip plant, in plain Python (the reference engine's slip path).

The same algorithm as :func:`pfaffian.sim.simulate.simulate` with Euler: at every step the
controller sees the measured rolling state (:meth:`SlipPlant.measure`), evaluates the tracker
(nominal rolling model only), holds the torques over the step; the plant advances by its
linearly implicit step (:meth:`SlipPlant.step`) and the tracker's error integrals by Euler.
Motor limits and a sampled-data controller work as on the rolling plant: the limits at every
control update, and the sampled controller at every ``hold_steps``-th step on the measured
rolling state of ``delay_steps`` steps earlier plus the seeded noise (the noise is added
after the measurement map, as the rolling engines add it to their state).
The log has the signals of a rolling run – the full coordinates are the slip plant's true
ones – plus, per wheel, the slip ratio, slip angle, traction utilisation |F|/(μN) and
normal load, and the contact dissipation. The assumption monitors see the slip plant's mass
matrix through the rolling model's velocity columns (Λ of Assumption 9) and take η̇ as the
backward difference of the measured η (σ_e of Assumption 11), as for an external engine.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np

from pfaffian.control.actuators import ActuatorLimits, limit_in_place
from pfaffian.control.monitors import lambda_matrix, sigma_e
from pfaffian.control.sampling import Sampling
from pfaffian.control.tracker import ControlSample, OutputTracker
from pfaffian.errors import PfaffianError, ValidationError
from pfaffian.sim.reference import ReferenceTable
from pfaffian.sim.result import SimulationResult, stack_logs, tracking_row
from pfaffian.sim.slip_plant import ContactSample, SlipPlant

if TYPE_CHECKING:  # simulate imports this module
    from pfaffian.sim.simulate import Settings


class SlipDivergedError(PfaffianError):
    """The slip plant's state became non-finite.

    Parameters
    ----------
    time_s : float
        Time, s.
    detail : str
        What was observed.
    """

    def __init__(self, time_s: float, detail: str) -> None:
        self.time_s = time_s
        super().__init__(f"simulation diverged at t = {time_s:.4f} s: {detail}")


def check_slip_settings(settings: Settings) -> None:
    """Refuse what the slip engines do not run (one line, naming the field).

    Parameters
    ----------
    settings : Settings
        The run's settings.

    Raises
    ------
    ValidationError
        For RK4 (the slip plant's step is a linearly implicit Euler step).
    """
    if settings.integrator != "euler":
        raise ValidationError(
            "simulation.integrator", f"is {settings.integrator!r} on the slip plant", "euler"
        )


def check_reference_table(reference: ReferenceTable, dt: float, steps: int) -> None:
    """Refuse a reference whose spacing is not dt/2 or that is shorter than the run.

    Parameters
    ----------
    reference : ReferenceTable
        The reference.
    dt : float
        Step, s.
    steps : int
        Steps of the run.

    Raises
    ------
    ValidationError
        Naming ``reference``.
    """
    if not math.isclose(reference.spacing_s, dt / 2, rel_tol=1e-12):
        raise ValidationError("reference", f"spacing {reference.spacing_s} s", f"dt/2 = {dt / 2} s")
    if reference.samples < 2 * steps + 1:
        raise ValidationError(
            "reference", f"has {reference.samples} samples", f"≥ 2·steps + 1 = {2 * steps + 1}"
        )


def run_slip(
    plant: SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    q0: np.ndarray,
    eta0: np.ndarray,
    dt: float,
    steps: int,
    log_every: int,
    progress: Callable[[int, int], None] | None = None,
    integral_states: tuple[np.ndarray, np.ndarray] | None = None,
    monitor_every: int = 1,
    actuators: ActuatorLimits | None = None,
    sampling: Sampling | None = None,
) -> tuple[SimulationResult, float]:
    """Run the closed loop on a slip plant.

    Parameters
    ----------
    plant : SlipPlant
        The true plant.
    tracker : OutputTracker
        The controller (rolling model).
    reference : ReferenceTable
        Reference at spacing dt/2.
    q0, eta0 : numpy.ndarray
        Initial rolling state (the slip plant starts on it, without slip).
    dt : float
        Step, s.
    steps : int
        Number of steps.
    log_every : int
        Log decimation.
    progress : callable, optional
        ``progress(step, steps)`` every 1 %.
    integral_states : tuple of numpy.ndarray, optional
        Initial (∫e, ∫∫e) (default: Remark 9).
    monitor_every : int, optional
        Evaluate the assumption monitors every ``monitor_every``-th step (the metrics read
        those steps only); other rows repeat the last values.
    actuators : ActuatorLimits, optional
        Motor limits, applied at every control update (:func:`~pfaffian.control.actuators.
        limit_in_place`, the rolling engines' rule).
    sampling : Sampling, optional
        A sampled-data controller: it updates every ``hold_steps`` steps on the measured
        rolling state of ``delay_steps`` steps earlier plus the seeded noise of
        :meth:`~pfaffian.control.sampling.Sampling.measure` (added after the measurement
        map, as the rolling engines add it to their state), holds its torques in between and
        advances its integrals by Euler at its period; the logged e, ė are the true errors.

    Returns
    -------
    tuple
        (result, wall time of the loop in s). A run whose state leaves the region the models
        cover (a singular matrix, a non-finite state: the rover slid away and spun its
        steering past the linkage's singularity) ends there, a valid result: its attributes
        hold ``stopped_at_s`` and ``stop_reason``. The attributes count the control updates,
        those with a limited motor (``saturated``) and those whose allocation was infeasible.
    """
    model = tracker.model
    b = tracker.b
    check_reference_table(reference, dt, steps)
    y_d0, y_dot_d0, _ = reference.at(0)
    if integral_states is None:
        integral_states = tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0)
    int_e, int2_e = (np.array(v, dtype=float) for v in integral_states)
    q_s, eta_s = plant.initial_state(q0, eta0)
    logs: list[dict[str, np.ndarray]] = []
    times: list[float] = []
    eta_previous: np.ndarray | None = None
    monitors = (np.zeros(0), np.zeros(0))
    every = max(steps // 100, 1)
    start = time.perf_counter()
    stopped: tuple[float, str] | None = None
    counts = {"control_updates": 0, "saturated": 0, "allocation_infeasible": 0}
    limits = actuators.arrays() if actuators is not None else None
    held = np.zeros(model.n_inputs)  # the torques of the last control update
    hold = sampling.hold_steps if sampling is not None else 1
    history: list[tuple[np.ndarray, np.ndarray]] = []
    if sampling is not None:
        history = [(q0, eta0)] * (sampling.delay_steps + 1)
    update_sample: ControlSample | None = None
    for k in range(steps + 1):
        t = k * dt
        try:
            if not (np.all(np.isfinite(q_s)) and np.all(np.isfinite(eta_s))):
                raise SlipDivergedError(t, "non-finite state")
            q, eta = plant.measure(q_s, eta_s)
            y_d, y_dot_d, y_ddot_d = reference.at(2 * k)
            if sampling is not None:
                history[k % len(history)] = (q, eta)
            if k % hold == 0:
                q_c, eta_c = q, eta
                if sampling is not None:  # the delayed measurement plus its seeded noise
                    j = max(k - sampling.delay_steps, 0)
                    q_j, eta_j = history[j % len(history)]
                    q_list, eta_list = sampling.measure(j, q_j.tolist(), eta_j.tolist())
                    q_c, eta_c = np.array(q_list), np.array(eta_list)
                try:
                    update_sample = tracker.evaluate(
                        q_c, eta_c, int_e, int2_e, y_d, y_dot_d, y_ddot_d
                    )
                except ValidationError as error:
                    raise SlipDivergedError(t, f"controller failed: {error}") from None
                if limits is not None:
                    elapsed = hold * dt
                    saturated = limit_in_place(update_sample.tau, held, elapsed, *limits, k == 0)
                    counts["saturated"] += int(saturated)
                counts["control_updates"] += 1
                counts["allocation_infeasible"] += int(not update_sample.allocation_met)
                held[:] = update_sample.tau
                if sampling is not None:  # the controller's integrals, Euler at its period
                    period = hold * dt
                    int_e, int2_e = int_e + period * update_sample.e, int2_e + period * int_e
            assert update_sample is not None  # step 0 is an update
            sample = update_sample
            if sampling is not None:  # the held update; the true errors for the log
                e = model.output(q) - y_d
                sample = replace(sample, e=e, e_dot=model.F(q) @ eta - y_dot_d, tau=held.copy())
            if k < steps:
                q_next, eta_next, contact = plant.step(t, q_s, eta_s, sample.tau, dt)
            else:
                _, contact = plant.contact_forces(q_s, eta_s)
        except (PfaffianError, np.linalg.LinAlgError) as error:
            if not logs:
                raise
            stopped = (t, str(error))  # the vehicle left the modelled region: end the run
            break
        if k % log_every == 0:
            eta_dot = np.zeros(b) if eta_previous is None else (eta - eta_previous) / dt
            state = (q_s, eta_s, q, eta, eta_dot)
            if k % monitor_every == 0:
                monitors = slip_monitors(plant, tracker, reference, t, 2 * k, state, sample.u)
            times.append(t)
            logs.append(_log_row(plant, tracker, reference, 2 * k, state, sample, contact))
            logs[-1]["uncertainty_ratio"], logs[-1]["sigma_e_norm"] = monitors
        eta_previous = eta
        if k == steps:
            break
        q_s, eta_s = q_next, eta_next
        if sampling is None:
            int_e, int2_e = int_e + dt * sample.e, int2_e + dt * int_e
        if progress is not None and k % every == 0:
            progress(k, steps)
    wall = time.perf_counter() - start
    attributes: dict[str, object] = dict(counts)
    if stopped is not None:
        attributes.update({"stopped_at_s": stopped[0], "stop_reason": stopped[1]})
    return SimulationResult(np.array(times), stack_logs(logs), {}, attributes), wall


def slip_monitors(
    plant: SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    t: float,
    index: int,
    state: tuple[np.ndarray, ...],
    u: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """‖Λ − I‖ (Assumption 9) and ‖σ_e‖ (Assumption 11) seen through the rolling model.

    Parameters
    ----------
    plant : SlipPlant
        The true plant.
    tracker : OutputTracker
        The controller (its rolling model).
    reference : ReferenceTable
        The reference.
    t : float
        Time, s.
    index : int
        Reference row.
    state : tuple of numpy.ndarray
        (q_s, η_s, q, η, η̇): the slip state, the measured rolling state and the backward
        difference of the measured η.
    u : numpy.ndarray
        The controller's outer input u at the step.

    Returns
    -------
    tuple of numpy.ndarray
        The two norms (0-d arrays).
    """
    model = tracker.model
    q_s, eta_s, q, eta, eta_dot = state
    F, M_r = model.F(q), model.M_r(q)
    columns = plant.rolling_columns(q, q_s)
    mass, _ = plant.mass_and_bias(t, q_s, eta_s)
    Lambda = lambda_matrix(F, M_r, columns.T @ mass @ columns - M_r)
    y_ddot = model.w(q, eta) + F @ eta_dot
    _, _, y_ddot_d = reference.at(index)
    sigma = sigma_e(Lambda, y_ddot, u, y_ddot_d)
    return (
        np.asarray(np.linalg.norm(Lambda - np.eye(tracker.b))),
        np.asarray(np.linalg.norm(sigma)),
    )


def _log_row(
    plant: SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    index: int,
    state: tuple[np.ndarray, ...],
    sample: ControlSample,
    contact: ContactSample,
) -> dict[str, np.ndarray]:
    """One log row of a slip run (module docstring), without the monitors."""
    q_s, eta_s, q, eta, _ = state
    q_full, q_full_dot = plant.full_state(q_s, eta_s)
    return {
        **tracking_row(tracker.model, reference, index, (q, eta, q_full, q_full_dot), sample),
        "slip_ratio": contact.slip_ratio,
        "slip_angle": contact.slip_angle,
        "traction_utilisation": contact.utilisation,
        "normal_load": contact.load,
        "contact_dissipation": np.asarray(contact.dissipation),
    }
