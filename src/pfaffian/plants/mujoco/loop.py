"""Controllers and torque sequences on the MuJoCo plant.

:func:`run_closed_loop` is the reference loop of :func:`pfaffian.sim.simulate.simulate` with
MuJoCo as the plant: each control update (every MuJoCo step) reads MuJoCo's state, maps it
to (q, η) (:class:`~pfaffian.plants.mujoco.coordinates.CoordinateMap`), evaluates the
tracker (OPID or ORS, nominal model only), holds the torques over the step, and integrates
the tracker's error integrals by Euler. The log has the same signals as pfaffian's own runs;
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

from pfaffian.control.monitors import lambda_matrix, sigma_e
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.plants.mujoco.coordinates import CoordinateMap
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.sim.reference import ReferenceTable
from pfaffian.sim.result import SimulationResult, stack_logs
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

    Parameters
    ----------
    vehicle : MujocoVehicle
        The engine's vehicle; its time step must be ``settings.dt_s``.
    mapping : CoordinateMap
        State map on the tracker's model.
    tracker : OutputTracker
        OPID or ORS on the nominal model.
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
    """
    model = tracker.model
    dt = settings.dt_s
    if abs(vehicle.contact.timestep_s - dt) > 1e-12:
        raise ValidationError(
            "simulation.dt_s", f"is {dt}", f"MuJoCo's step {vehicle.contact.timestep_s}"
        )
    if reference.samples < 2 * settings.steps + 1:
        raise ValidationError("reference", "does not cover the run at spacing dt/2")
    _place(vehicle, mapping, q0, eta0)
    y_d0, y_dot_d0, _ = reference.at(0)
    int_e, int2_e = tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0)
    every = settings.log_every
    logs, engine_s = [], 0.0
    eta_previous = np.array(eta0, dtype=float)
    ratio = sigma = 0.0
    start = time.perf_counter()
    for k in range(settings.steps + 1):
        q_full, q_full_dot = vehicle.measure()
        if not (np.all(np.isfinite(q_full)) and np.all(np.isfinite(q_full_dot))):
            raise SimulationDivergedError(k * dt, "non-finite MuJoCo state")
        q, eta = mapping.reduce(q_full, q_full_dot)
        y_d, y_dot_d, y_ddot_d = reference.at(2 * k)
        sample = tracker.evaluate(q, eta, int_e, int2_e, y_d, y_dot_d, y_ddot_d)
        if k % every == 0:
            F, M_r = model.F(q), model.M_r(q)
            true_mass = vehicle.reduced_mass_matrix(mapping.velocity_columns(q))
            Lambda = lambda_matrix(F, M_r, true_mass - M_r)
            y_ddot = model.w(q, eta) + F @ ((eta - eta_previous) / dt)
            ratio = float(np.linalg.norm(Lambda - np.eye(model.n_eta)))
            sigma = float(np.linalg.norm(sigma_e(Lambda, y_ddot, sample.u, y_ddot_d)))
        logs.append(_row(model, reference, k, q, eta, q_full, q_full_dot, sample, ratio, sigma))
        if k == settings.steps:
            break
        tick = time.perf_counter()
        vehicle.step(sample.tau)
        engine_s += time.perf_counter() - tick
        int_e, int2_e = int_e + dt * sample.e, int2_e + dt * int_e
        eta_previous = eta
    wall = time.perf_counter() - start
    attributes = {**run_attributes(tracker, settings), "engine": "mujoco", "plant": "mujoco"}
    attributes["integrator"] = "mujoco-implicitfast"
    result = SimulationResult(
        np.arange(settings.steps + 1) * dt, stack_logs(logs), component_names(model), attributes
    )
    return result, LoopTiming(wall, engine_s, settings.duration_s)


def _row(model, reference, k, q, eta, q_full, q_full_dot, sample, ratio, sigma):
    q_d = reference.q[2 * k]
    return {
        "q": q,
        "eta": eta,
        "q_full": q_full,
        "q_desired": q_d,
        "q_full_desired": model.full_coordinates(q_d),
        "q_full_dot": q_full_dot,
        "y": model.output(q),
        "y_desired": reference.y[2 * k],
        "e": sample.e,
        "e_dot": sample.e_dot,
        "s": sample.s,
        "v_eq": sample.v_eq,
        "v_s": sample.v_s,
        "tau": sample.tau,
        "beta": np.float64(sample.beta),
        "uncertainty_ratio": np.float64(ratio),
        "sigma_e_norm": np.float64(sigma),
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
