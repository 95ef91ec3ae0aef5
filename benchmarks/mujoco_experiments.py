"""The experiments of docs/mujoco.md: OPID vs ORS on MuJoCo next to pfaffian's own plant.

Run with ``.venv/bin/python benchmarks/mujoco_experiments.py``. For each scenario and
controller it runs the case on pfaffian's plant (compiled loop) and on MuJoCo, records the
metrics or the time at which the run diverged, writes ``benchmarks/results_mujoco_experiments
.json``, a path figure per scenario (both plants, both controllers) into ``docs/figures`` and
the ORS animation of the slow lunar figure-eight (``docs/figures/mujoco_rover_eight.gif``).
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.mujoco_case import run_mujoco_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.plotting.animation import write_animation
from pfaffian.plotting.diagnostics import path_figure
from pfaffian.plotting.files import save_figure
from pfaffian.sim.simulate import SimulationDivergedError

ROOT = Path(__file__).resolve().parent.parent
SCENARIOS = {
    "paper-30s": ("scenarios/paper.toml", 30.0, None),
    "paper-40s": ("scenarios/paper.toml", 40.0, None),
    "paper-40s-mu0.5": ("scenarios/mujoco/paper-40s-low-mu.toml", None, None),
    "rover-eight": ("scenarios/mujoco/rover-figure-eight.toml", None, None),
    "rover-eight-mu0.3": ("scenarios/mujoco/rover-figure-eight-low-mu.toml", None, None),
    "car-lane-change": ("scenarios/vehicles/car-lane-change.toml", None, None),
    "car-lane-change-mu0.2": ("scenarios/mujoco/car-lane-change-low-mu.toml", None, None),
    "rover-eight-mu0.6": ("scenarios/mujoco/rover-figure-eight.toml", None, 0.6),
    "car-lane-change-mu0.35": ("scenarios/vehicles/car-lane-change.toml", None, 0.35),
    "car-lane-change-mu0.6": ("scenarios/vehicles/car-lane-change.toml", None, 0.6),
}
KEYS = (
    "max_position_error_m", "rms_position_error_m", "max_output_error_m", "chattering_rms",
    "peak_wheel_input", "peak_steering_input", "assumption9_fraction",
    "assumption11_fraction",
)  # fmt: skip


def main() -> None:
    only = set(sys.argv[1:])
    out = ROOT / "benchmarks/results_mujoco_experiments.json"
    table = json.loads(out.read_text()) if out.exists() else {}
    for name, (path, duration, mu) in SCENARIOS.items():
        if only and name not in only:
            continue
        scenario = load_scenario(ROOT / path)
        if duration is not None:
            scenario = scenario.with_changes({"simulation": {"duration_s": duration}})
        if mu is not None:
            scenario = scenario.with_changes({"contact": {"friction_coefficient": mu}})
        rows, results = {}, {}
        for controller in ("opid", "ors"):
            case = build_case(scenario, controller)
            result, metrics = run_case(case)
            label = controller.upper()
            results[f"{label} pfaffian"] = result
            rows[f"{label} pfaffian"] = {k: getattr(metrics, k) for k in KEYS}
            try:
                result, metrics, timing = run_mujoco_case(case)
            except SimulationDivergedError as error:
                rows[f"{label} MuJoCo"] = {"diverged_at_s": error.time_s}
                print(f"{name} {label} MuJoCo diverged at {error.time_s:.2f} s", file=sys.stderr)
                continue
            results[f"{label} MuJoCo"] = result
            rows[f"{label} MuJoCo"] = {
                **{k: getattr(metrics, k) for k in KEYS},
                "real_time_factor": timing.real_time_factor,
                "adapter_share": timing.adapter_share,
            }
            print(name, label, json.dumps(rows[f"{label} MuJoCo"]), file=sys.stderr)
        table[name] = {"contact": scenario.section("contact"), "runs": rows}
        out.write_text(json.dumps(table, indent=2) + "\n")
        if not any("MuJoCo" in label for label in results):
            continue  # both diverged: the figure would show pfaffian's runs only
        figure = path_figure(
            results,
            steady_state_start_s=scenario.values["metrics"]["steady_state_start_s"],
            position=scenario.vehicle.position,
        )
        for written in save_figure(figure, ROOT / "docs/figures", f"mujoco_{name}_path"):
            if written.suffix == ".svg":
                written.unlink()  # the docs show the PNG
        if name == "rover-eight" and "ORS MuJoCo" in results:
            vehicle = scenario.vehicle
            write_animation(
                ROOT / "docs/figures/mujoco_rover_eight.gif",
                {"ORS MuJoCo": results["ORS MuJoCo"]},
                vehicle.outline(scenario.values["vehicle"]),
                vehicle.position,
                title="ORS on MuJoCo",
                frames=120,
            )


if __name__ == "__main__":
    main()
