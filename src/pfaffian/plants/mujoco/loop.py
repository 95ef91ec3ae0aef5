"""Controllers and torque sequences on the MuJoCo plant.

:func:`run_closed_loop` is the reference loop of :func:`pfaffian.sim.simulate.simulate` with
MuJoCo as the plant: each control update (every MuJoCo step) reads MuJoCo's state, maps it
to (q, η) (:class:`~pfaffian.plants.mujoco.coordinates.CoordinateMap`), evaluates the
tracker (OPID or ORS, nominal model only) with the compiled loop's controller
(:class:`~pfaffian.sim.compiled.CompiledController`: same law, switching and allocation as
the loop), holds the torques over the step, and integrates the tracker's error integrals by
Euler. The log has the same signals as pfaffian's own runs;
the full coordinates are MuJoCo's measured ones, so the metrics measure the engine's
vehicle. The assumption monitors use MuJoCo's own mass matrix seen through the model's
velocity columns (Λ of Assumption 9 with the engine's true ΔM_r) and η̇ by a backward
difference (σ_e of Assumption 11).

:func:`run_open_loop` applies a given torque sequence and records MuJoCo's full state.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pfaffian.control.actuators import limit_in_place
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.plants.mujoco.coordinates import CoordinateMap
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.sim.compiled import CompiledController
from pfaffian.sim.loop_layout import Monitor, Signal, make_control_work
from pfaffian.sim.reference import ReferenceTable
from pfaffian.sim.result import SimulationResult
from pfaffian.sim.simulate import (
    Settings,
    SimulationDivergedError,
    component_names,
    run_attributes,
)


@dataclass(frozen=True)
class LoopTiming:
    """Where the wall time of a MuJoCo run went.

    Parameters
    ----------
    wall_s : float
        Whole loop, s.
    engine_s : float
        Inside ``mj_step``, s.
    simulated_s : float
        Simulated time, s.
    """

    wall_s: float
    engine_s: float
    simulated_s: float

    @property
    def real_time_factor(self) -> float:
        """Simulated time per wall time of the whole loop."""
        return self.simulated_s / self.wall_s

    @property
    def adapter_share(self) -> float:
        """Share of the wall time spent outside MuJoCo (map, controller, logging)."""
        return 1.0 - self.engine_s / self.wall_s


def _place(vehicle: MujocoVehicle, mapping: CoordinateMap, q0: np.ndarray, eta0: np.ndarray):
    model = mapping.model
    vehicle.set_state(model.full_coordinates(q0), model.full_velocities(q0, eta0))


def run_closed_loop(
    vehicle: MujocoVehicle,
    mapping: CoordinateMap,
    tracker: OutputTracker,
    reference: ReferenceTable,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
) -> tuple[SimulationResult, LoopTiming]:
    """Run a tracker on MuJoCo, logging every step (monitors every ``log_every``-th).

    The control update is the compiled loop's own
    (:class:`~pfaffian.sim.compiled.CompiledController`): the same law, switching and
    allocation as ``pfaffian simulate``, at machine speed.

    Parameters
    ----------
    vehicle : MujocoVehicle
        The engine's vehicle; its time step must be ``settings.dt_s``.
    mapping : CoordinateMap
        State map on the tracker's model.
    tracker : OutputTracker
        OPID or ORS on the nominal model (compiled with the closed loop, minimum-norm
        allocation).
    reference : ReferenceTable
        Reference at spacing ``settings.dt_s / 2``.
    q0, eta0 : numpy.ndarray
        Initial restricted coordinates and quasi-velocities (placed on Q).
    settings : Settings
        Step and length (the integrator is MuJoCo's; Euler for the error integrals).

    Returns
    -------
    result : SimulationResult
        Logged every step, attributes ``plant = "mujoco"``.
    timing : LoopTiming
        Wall time, time in MuJoCo, simulated time.

    Raises
    ------
    SimulationDivergedError
        If MuJoCo's state becomes non-finite.
    ValidationError
        If the step differs from MuJoCo's, the reference is short or the tracker is one the
        compiled controller does not implement.
    """
    model = tracker.model
    dt, steps = settings.dt_s, settings.steps
    if abs(vehicle.contact.timestep_s - dt) > 1e-12:
        raise ValidationError(
            "simulation.dt_s", f"is {dt}", f"MuJoCo's step {vehicle.contact.timestep_s}"
        )
    if reference.samples < 2 * steps + 1:
        raise ValidationError("reference", "does not cover the run at spacing dt/2")
    controller = CompiledController(tracker, reference)
    sample, tau = controller.sample, controller.tau
    sampling, actuators = settings.sampling, settings.actuators
    limits = actuators.arrays() if actuators is not None else None
    hold = sampling.hold_steps if sampling is not None else 1
    history: list[tuple[np.ndarray, np.ndarray]] = []
    held = np.zeros(model.n_inputs)
    terms = controller.terms if sampling is None else make_control_work(controller.sizes)[0]
    truth = model.module.control_terms  # the terms at MuJoCo's (q, η) with a noisy controller
    counts = {"control_updates": 0, "saturated": 0}
    _place(vehicle, mapping, q0, eta0)
    y_d0, y_dot_d0, _ = reference.at(0)
    b = model.n_eta
    integrals = np.concatenate(tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0))
    every = settings.log_every
    log = _MujocoLog(model, steps + 1)
    engine_s = 0.0
    eta_previous = np.array(eta0, dtype=float)
    ratio = sigma = 0.0
    monitors = model.module.closed_loop_monitors  # the compiled loop's (eqs 43–45)
    delta_mass, eta_dot, monitor = np.zeros((b, b)), np.zeros(b), np.zeros(len(Monitor))
    monitor_work = (np.zeros((b, b)), np.zeros(b), np.zeros((b, b)), np.zeros((b, b)),
                    np.zeros((b, b)))  # fmt: skip
    q_full, q_full_dot = vehicle.q_full, vehicle.q_full_dot  # buffers of vehicle.read()
    q, eta = mapping.q, mapping.eta  # buffers of mapping.update()
    step, update, read, record = vehicle.step, controller.update, vehicle.read, log.record
    y_ddot_d = reference.y_ddot
    start = time.perf_counter()
    for k in range(steps + 1):
        read()
        if not mapping.update(q_full, q_full_dot):
            raise SimulationDivergedError(k * dt, "non-finite MuJoCo state")
        if sampling is not None:  # the last delay + 1 states; [0] is step max(k - delay, 0)
            history.append((q.copy(), eta.copy()))
            del history[: -(sampling.delay_steps + 1)]
            truth(q, eta, terms.y, terms.F, terms.w, terms.M, terms.bias, terms.B)
        if k % hold == 0:  # a control update (every step without [sampling])
            q_c, eta_c = q, eta
            if sampling is not None:
                j = max(k - sampling.delay_steps, 0)
                measured = sampling.measure(j, history[0][0].tolist(), history[0][1].tolist())
                q_c, eta_c = np.array(measured[0]), np.array(measured[1])
            update(2 * k, q_c, eta_c, integrals)
            if limits is not None:
                counts["saturated"] += limit_in_place(tau, held, hold * dt, *limits, k == 0)
            counts["control_updates"] += 1
            held[:] = tau
            integrals[b:] += hold * dt * integrals[:b]  # d/dt ∫∫e = ∫e, d/dt ∫e = e (Euler)
            integrals[:b] += hold * dt * sample[Signal.E]
        if k % every == 0:  # Assumptions 9 and 11 with MuJoCo's mass matrix, η̇ backwards
            M_r = terms.M
            np.subtract(vehicle.reduced_mass_matrix(mapping.columns), M_r, out=delta_mass)
            np.subtract(eta, eta_previous, out=eta_dot)
            eta_dot /= dt
            monitors(terms.F, M_r, delta_mass, terms.w, eta_dot, *monitor_work, y_ddot_d, 2 * k,
                     sample[Signal.U], monitor)  # fmt: skip
            ratio, sigma = monitor[Monitor.UNCERTAINTY_RATIO], monitor[Monitor.SIGMA_E_NORM]
        signals = sample
        if sampling is not None:  # the true errors for the log and the metrics
            signals = sample.copy()
            signals[Signal.E] = terms.y - reference.y[2 * k]
            signals[Signal.E_DOT] = terms.F @ eta - reference.y_dot[2 * k]
        record(k, q, eta, q_full, q_full_dot, terms.y, signals, held, ratio, sigma)
        if k == steps:
            break
        tick = time.perf_counter()
        step(held)
        engine_s += time.perf_counter() - tick
        eta_previous[:] = eta
    series = log.series(reference, steps)
    wall = time.perf_counter() - start
    attributes = {**run_attributes(tracker, settings), "engine": "mujoco", "plant": "mujoco"}
    attributes["integrator"] = "mujoco-implicitfast"
    attributes.update(counts)
    result = SimulationResult(np.arange(steps + 1) * dt, series, component_names(model), attributes)
    return result, LoopTiming(wall, engine_s, settings.duration_s)


class _MujocoLog:
    """The signals of a MuJoCo run, one preallocated row per step."""

    def __init__(self, model: NumericModel, rows: int) -> None:
        self.model = model
        n, b, s, nfull = model.n, model.n_eta, model.n_inputs, len(model.full_coordinate_names)
        shapes = {
            "q": (n,), "eta": (b,), "q_full": (nfull,), "q_full_dot": (nfull,), "y": (b,),
            "tau": (s,), "signals": (len(Signal), b), "monitors": (2,),
        }  # fmt: skip
        self.arrays = {key: np.zeros((rows, *shape)) for key, shape in shapes.items()}
        a = self.arrays
        self._rows = (a["q"], a["eta"], a["q_full"], a["q_full_dot"], a["y"], a["signals"],
                      a["tau"])  # fmt: skip
        self._monitors = a["monitors"]

    def record(
        self,
        k: int,
        q: np.ndarray,
        eta: np.ndarray,
        q_full: np.ndarray,
        q_full_dot: np.ndarray,
        y: np.ndarray,
        sample: np.ndarray,
        tau: np.ndarray,
        ratio: float,
        sigma: float,
    ) -> None:
        rows = self._rows
        rows[0][k], rows[1][k], rows[2][k], rows[3][k] = q, eta, q_full, q_full_dot
        rows[4][k], rows[5][k], rows[6][k] = y, sample, tau
        monitors = self._monitors[k]
        monitors[0], monitors[1] = ratio, sigma

    def series(self, reference: ReferenceTable, steps: int) -> dict[str, np.ndarray]:
        a = self.arrays
        signals, monitors = a["signals"], a["monitors"]
        q_d = reference.q[: 2 * steps + 1 : 2]
        return {
            "q": a["q"],
            "eta": a["eta"],
            "q_full": a["q_full"],
            "q_desired": q_d,
            "q_full_desired": np.array([self.model.full_coordinates(row) for row in q_d]),
            "q_full_dot": a["q_full_dot"],
            "y": a["y"],
            "y_desired": reference.y[: 2 * steps + 1 : 2],
            "e": signals[:, Signal.E],
            "e_dot": signals[:, Signal.E_DOT],
            "s": signals[:, Signal.S],
            "v_eq": signals[:, Signal.V_EQ],
            "v_s": signals[:, Signal.V_S],
            "tau": a["tau"],
            "beta": signals[:, Signal.BETA, 0],
            "uncertainty_ratio": monitors[:, 0],
            "sigma_e_norm": monitors[:, 1],
        }


def run_open_loop(
    vehicle: MujocoVehicle,
    mapping: CoordinateMap,
    q0: np.ndarray,
    eta0: np.ndarray,
    torques: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Apply a torque sequence (held over each step) from a state on Q.

    Parameters
    ----------
    vehicle : MujocoVehicle
        The engine's vehicle.
    mapping : CoordinateMap
        State map (places the start on Q).
    q0, eta0 : numpy.ndarray
        Initial restricted coordinates and quasi-velocities.
    torques : numpy.ndarray
        Shape (steps, s), N·m.

    Returns
    -------
    q_full : numpy.ndarray
        Measured full coordinates, shape (steps + 1, n̂).
    q_full_dot : numpy.ndarray
        Measured full velocities, same shape.
    """
    _place(vehicle, mapping, q0, eta0)
    states = [vehicle.measure()]
    for tau in torques:
        vehicle.step(tau)
        states.append(vehicle.measure())
    return np.array([s[0] for s in states]), np.array([s[1] for s in states])
