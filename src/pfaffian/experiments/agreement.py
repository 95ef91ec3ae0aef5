"""The ideal-limit agreement: one open-loop torque sequence on pfaffian's plant and on MuJoCo.

The torque sequence is the one pfaffian's own tracker (ORS) computes on pfaffian's rolling
plant for a figure-eight of the scenario's vehicle, logged at every step. Replayed open loop
on pfaffian's plant with the same Euler step it reproduces that run exactly; replayed on
MuJoCo (same parameters, same start on Q) it shows how far an independent contact engine's
vehicle drifts from the derivation under the same torques. Both plants carry the same
uncertainty values (by default none: no payload, no unbalance, no resistance), and for the
rover the rear-axle friction ϖ_r is set to μ times the rear wheels' normal load that MuJoCo
reports at rest — the force its rear contacts exert when they side-slip — so that both
plants model the same physics.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from pfaffian.experiments.case import build_case
from pfaffian.experiments.mujoco_case import scenario_vehicle
from pfaffian.experiments.scenario import Scenario, parse_scenario
from pfaffian.plants.mujoco.coordinates import CoordinateMap
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.plants.mujoco.loop import run_open_loop
from pfaffian.sim.simulate import Settings, simulate

#: Uncertainty values that switch every uncertain term off, per variant key present.
_NO_UNCERTAINTY = {
    "m_l": 0.0, "I_zl_mean": 0.0, "I_zl_amplitude": 0.0, "m_u_mean": 0.0, "m_u_amplitude": 0.0,
    "R_u": 0.0, "friction": 0.0, "drag": 0.0, "x_l_amplitude": 0.0, "y_l_amplitude": 0.0,
}  # fmt: skip


@dataclass(frozen=True)
class Agreement:
    """Gap between MuJoCo and pfaffian's plant under the same torques.

    Parameters
    ----------
    time : numpy.ndarray
        Times, s.
    position_gap : numpy.ndarray
        Distance between the two pose points, m.
    heading_gap : numpy.ndarray
        |θ_MuJoCo − θ_pfaffian|, rad.
    speed : numpy.ndarray
        Speed of pfaffian's pose point, m/s.
    lateral_acceleration : numpy.ndarray
        Speed times yaw rate on pfaffian's plant, m/s².
    rear_friction_N : float
        The rear-axle friction given to pfaffian's plant (0 for a vehicle without one), N.
    """

    time: np.ndarray
    position_gap: np.ndarray
    heading_gap: np.ndarray
    speed: np.ndarray
    lateral_acceleration: np.ndarray
    rear_friction_N: float

    def at(self, t_s: float) -> tuple[float, float]:
        """The gaps at the sample nearest to a time.

        Parameters
        ----------
        t_s : float
            Time, s.

        Returns
        -------
        tuple of float
            (position gap m, heading gap rad).
        """
        k = int(np.argmin(np.abs(self.time - t_s)))
        return float(self.position_gap[k]), float(self.heading_gap[k])


def figure_eight(scenario: Scenario, size_m: float, period_s: float, duration_s: float) -> Scenario:
    """The scenario's vehicle on a figure-eight, starting on the path, without uncertainty.

    Parameters
    ----------
    scenario : Scenario
        Source of the vehicle, controller, contact and step.
    size_m : float
        Half-length of the eight, m.
    period_s : float
        Time of one eight, s (sets the speed).
    duration_s : float
        Run length, s.

    Returns
    -------
    Scenario
        The validated scenario (log every step, metric windows inside the run).
    """
    raw: dict[str, Any] = {"name": f"{scenario.name}-eight"}
    raw.update({section: dict(values) for section, values in scenario.values.items()})
    raw["vehicle"]["name"] = scenario.model
    unc = raw["uncertainty"]
    raw["uncertainty"] = {k: (_NO_UNCERTAINTY.get(k, v)) for k, v in unc.items()}
    if "variant" in unc and "derived" in scenario.vehicle.variants:
        raw["uncertainty"]["variant"] = "derived"
    ramp = min(5.0, duration_s / 2)
    raw["reference"] = {
        "kind": "figure-eight", "size_m": size_m, "period_s": period_s, "ramp_s": ramp,
        "initial_lateral_offset_m": 0.0,
    }  # fmt: skip
    raw["simulation"] = {**raw["simulation"], "duration_s": duration_s, "log_every": 1}
    raw["metrics"] = {
        **raw["metrics"],
        "steady_state_start_s": duration_s / 2,
        "speed_window_start_s": duration_s / 2,
    }
    return parse_scenario(raw)


def rear_normal_load(
    vehicle: MujocoVehicle, wheels: tuple[str, ...], settle_s: float = 0.5
) -> float:
    """Sum of the normal forces on some wheels of the vehicle standing still, N.

    Parameters
    ----------
    vehicle : MujocoVehicle
        Placed at rest (the state is reset to where it was after settling).
    wheels : tuple of str
        Spin coordinates of the wheels.
    settle_s : float, optional
        Time standing before reading the contacts, s.

    Returns
    -------
    float
        N.
    """
    import mujoco

    model, data = vehicle.model, vehicle.data
    zero = np.zeros(len(vehicle.description.inputs))
    for _ in range(round(settle_s / model.opt.timestep)):
        vehicle.step(zero)
    geoms = {mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"contact_{w}") for w in wheels}
    total, force = 0.0, np.zeros(6)
    for i in range(data.ncon):
        contact = data.contact[i]
        if contact.geom1 in geoms or contact.geom2 in geoms:
            mujoco.mj_contactForce(model, data, i, force)
            total += force[0]
    return total


def open_loop_agreement(
    scenario: Scenario, extra_uncertainty: Mapping[str, float] | None = None
) -> Agreement:
    """Replay pfaffian's torque sequence on MuJoCo and measure the gap (module docstring).

    Parameters
    ----------
    scenario : Scenario
        From :func:`figure_eight` (or any scenario logging every step).
    extra_uncertainty : Mapping[str, float], optional
        Uncertainty values for both plants on top of the scenario's.

    Returns
    -------
    Agreement
        The gap over time.
    """
    extra = dict(extra_uncertainty or {})
    probe_case = build_case(scenario, "ors")
    model = probe_case.model
    probe = scenario_vehicle(scenario, model.full_coordinate_names, extra)
    rear = probe.description.side_slip_wheels
    friction = 0.0
    if rear:
        probe.set_state(model.full_coordinates(probe_case.q0), np.zeros(len(probe.names)))
        mu = scenario.values["contact"]["friction_coefficient"]
        friction = mu * rear_normal_load(probe, rear)
        extra["friction"] = friction
    scenario = scenario.with_changes({"uncertainty": extra})
    case = build_case(scenario, "ors")
    settings = Settings(case.settings.dt_s, case.settings.steps, "euler", 1)
    result, _ = simulate(case.plant, case.tracker, case.reference, case.q0, case.eta0, settings)
    vehicle = scenario_vehicle(scenario, model.full_coordinate_names, extra)
    mapping = CoordinateMap(model, [w.spin for w in vehicle.description.wheels])
    torques = result["tau"][:-1]
    q_full, _ = run_open_loop(vehicle, mapping, case.q0, case.eta0, torques)
    x, y, heading = (model.full_coordinate_names.index(p) for p in vehicle.description.pose)
    ours = result["q_full"]
    velocity = result["q_full_dot"]
    speed = np.hypot(velocity[:, x], velocity[:, y])
    return Agreement(
        time=result.time,
        position_gap=np.hypot(q_full[:, x] - ours[:, x], q_full[:, y] - ours[:, y]),
        heading_gap=np.abs(q_full[:, heading] - ours[:, heading]),
        speed=speed,
        lateral_acceleration=np.abs(speed * velocity[:, heading]),
        rear_friction_N=friction,
    )
