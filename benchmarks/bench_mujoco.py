"""MuJoCo plant: engine speed, adapter overhead and the open-loop agreement (issue 14).

Run with ``.venv/bin/python benchmarks/bench_mujoco.py [--agreement]``. Measures, in one run
on this machine:

(a) MuJoCo's steps per second for the rover (Table I, with payload and unbalance) at 1 ms,
    rolling at 1 m/s with constant torques: ``mj_step`` alone, median of 5 repeats;
(b) the closed loop of the paper's scenario (ORS, 5 s) on MuJoCo: wall time per step, the
    share inside ``mj_step`` and the adapter's share (state map, tracker, logging), and the
    same case on pfaffian's plant in the plain-Python reference path (the same tracker code
    per step) as a baseline;
(c) with ``--agreement``: the open-loop agreement of docs/mujoco.md (same torque sequence on
    both plants, figure-eights of increasing speed), rover and car;
(d) with ``--side-by-side``: OPID and ORS on MuJoCo in ``scenarios/realistic/rover.toml``
    (μ = 0.6, lunar g, 60 s), the scenario whose rolling and slip-plant runs are in
    docs/realism.md (``benchmarks/results_slip_rover_0.6.json``).

Results go to ``benchmarks/results_mujoco.json`` (a run without ``--agreement`` keeps the
stored agreement table). Timings are medians on a shared machine.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from pfaffian.experiments.agreement import figure_eight, open_loop_agreement
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.comparison import shortened
from pfaffian.experiments.mujoco_case import run_mujoco_case, scenario_vehicle
from pfaffian.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
STEPS = 5000


def engine_steps_per_second() -> float:
    """(a): mj_step alone for the rover at 1 ms, median of 5 repeats."""
    scenario = load_scenario(ROOT / "scenarios/paper.toml")
    case = build_case(scenario, "ors")
    model = case.model
    vehicle = scenario_vehicle(scenario, model.full_coordinate_names)
    import mujoco

    rates = []
    for _ in range(5):
        eta = np.array([1.0 / scenario.rover.R_w, 0.0])
        vehicle.set_state(model.full_coordinates(case.q0), model.full_velocities(case.q0, eta))
        vehicle.data.ctrl[: len(vehicle.description.inputs)] = 5.0
        start = time.perf_counter()
        for _ in range(STEPS):
            mujoco.mj_step(vehicle.model, vehicle.data)
        rates.append(STEPS / (time.perf_counter() - start))
    return statistics.median(rates)


def closed_loop_costs() -> dict[str, float]:
    """(b): per-step cost of the MuJoCo closed loop against pfaffian's reference path."""
    scenario = shortened(load_scenario(ROOT / "scenarios/paper.toml"), 5.0)
    case = build_case(scenario, "ors")
    runs = [run_mujoco_case(case)[2] for _ in range(3)]
    wall = statistics.median(t.wall_s for t in runs)
    engine = statistics.median(t.engine_s for t in runs)
    reference = statistics.median(run_case(case, "reference")[1].wall_s for _ in range(3))
    steps = case.settings.steps
    return {
        "mujoco_loop_us_per_step": 1e6 * wall / steps,
        "mj_step_us_per_step": 1e6 * engine / steps,
        "adapter_us_per_step": 1e6 * (wall - engine) / steps,
        "adapter_share": 1 - engine / wall,
        "real_time_factor": case.settings.duration_s / wall,
        "pfaffian_reference_path_us_per_step": 1e6 * reference / steps,
    }


def agreement_table() -> list[dict[str, float]]:
    """(c): the gap after 5, 10, 20, 30 s and its maximum, per vehicle and speed."""
    rows = []
    cases = (
        ("rover", "scenarios/paper.toml", 10.0, (120.0, 60.0, 30.0)),
        ("car", "scenarios/vehicles/car-lane-change.toml", 40.0, (120.0, 60.0, 30.0, 20.0)),
    )
    for name, path, size, periods in cases:
        base = load_scenario(ROOT / path)
        for period in periods:
            agreement = open_loop_agreement(figure_eight(base, size, period, 30.0))
            row = {"vehicle": name, "size_m": size, "period_s": period}
            row["max_speed_mps"] = float(agreement.speed.max())
            row["max_lateral_acceleration_mps2"] = float(agreement.lateral_acceleration.max())
            row["rear_friction_N"] = agreement.rear_friction_N
            for t in (5.0, 10.0, 20.0, 30.0):
                row[f"position_gap_{t:g}s_m"], row[f"heading_gap_{t:g}s_rad"] = agreement.at(t)
            rows.append(row)
            print(json.dumps(row), file=sys.stderr)
    return rows


def side_by_side() -> dict[str, dict[str, float | None]]:
    """(d): the realistic rover on MuJoCo, the same controllers and scenario as the slip plant."""
    from pfaffian.sim.simulate import SimulationDivergedError

    scenario = load_scenario(ROOT / "scenarios/realistic/rover.toml")
    scenario = scenario.with_changes({"contact": {"model": "rolling"}})  # MuJoCo is the contact
    rows: dict[str, dict[str, float | None]] = {}
    for controller in ("opid", "ors"):
        case = build_case(scenario, controller)
        try:
            result, metrics, timing = run_mujoco_case(case)
        except SimulationDivergedError as error:  # where it ended, then the run up to there
            ended = error.time_s
            short = shortened(scenario, max(round(ended - 0.5, 1), 0.1))
            result, metrics, timing = run_mujoco_case(build_case(short, controller))
        else:
            ended = None
        x, y = scenario.vehicle.position
        error_m = np.hypot(
            result.component("q_full", x) - result.component("q_full_desired", x),
            result.component("q_full", y) - result.component("q_full_desired", y),
        )
        beyond = np.flatnonzero(error_m > 1.0)
        rows[controller] = {
            "diverged_at_s": ended,
            "error_above_1m_from_s": float(result.time[beyond[0]]) if beyond.size else None,
            "max_position_error_m": float(error_m.max()),
            "position_error_at_end_m": float(error_m[-1]),
            "end_s": float(result.time[-1]),
            "max_output_error_m": metrics.max_output_error_m,
            "real_time_factor": timing.real_time_factor,
        }
        print(controller, json.dumps(rows[controller]), file=sys.stderr)
    return rows


def main() -> None:
    path = ROOT / "benchmarks/results_mujoco.json"
    summary: dict[str, object] = json.loads(path.read_text()) if path.exists() else {}
    if "--side-by-side" in sys.argv:  # only this part (the others are kept)
        summary["realistic_rover_mu_0.6"] = side_by_side()
    else:
        summary["mj_steps_per_second_rover_1ms"] = engine_steps_per_second()
        summary.update(closed_loop_costs())
    if "--agreement" in sys.argv:  # otherwise the stored table is kept
        summary["agreement"] = agreement_table()
    text = json.dumps(summary, indent=2)
    print(text)
    path.write_text(text + "\n")


if __name__ == "__main__":
    main()
