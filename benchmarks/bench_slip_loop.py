"""Cost of the compiled slip loop against the compiled ideal (rolling) loop (issue 13, item 7).

In one process, on the paper's scenario (rover, Table I, uncertain plant, ORS, Euler at
1 ms) and on the car's figure-eight: the compiled loop of the rolling plant
(:mod:`pfaffian.sim.compiled`) and the compiled slip loop (:mod:`pfaffian.sim.slip_compiled`,
``[contact] model = "slip"``, μ = 0.6), each warmed up once and then run ``REPEATS`` times;
µs per step of the loop (``Metrics.wall_s``) and of the whole ``run_case`` call (the slip
loop evaluates its assumption monitors itself; its metrics and decimation happen in numpy
after the loop, from every step's row), medians, and their
ratios, with the plain-Python reference engine's µs per step on a short slip run beside
them. The issue's target is a slip step ≤ 3× an ideal step. The machine may be shared:
medians, and the load average is recorded. Run alone (``python benchmarks/bench_slip_loop.py``,
results in ``benchmarks/results_slip_loop.json``) or within ``make bench``.
"""

from __future__ import annotations

import json
import os
import statistics
import time
from pathlib import Path

from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parent.parent
REPEATS = 5
DURATION_S = 5.0  # 5000 steps
REFERENCE_DURATION_S = 0.3
SCENARIOS = {"rover": "scenarios/paper.toml", "car": "scenarios/vehicles/car.toml"}


def _scenario(path: str, contact: str, duration: float):
    return load_scenario(ROOT / path).with_changes(
        {"contact": {"model": contact, "friction_coefficient": 0.6},
         "simulation": {"duration_s": duration, "log_every": 10},
         "metrics": {"steady_state_start_s": 0.0}}
    )  # fmt: skip


def _per_step(case, engine: str, repeats: int) -> dict[str, float]:
    """Median µs per step of the loop and of the whole run_case call."""
    loop, whole = [], []
    for _ in range(repeats):
        started = time.perf_counter()
        _, metrics = run_case(case, engine)
        whole.append((time.perf_counter() - started) / metrics.steps * 1e6)
        loop.append(metrics.wall_s / metrics.steps * 1e6)
    return {
        "loop_us_per_step": statistics.median(loop),
        "run_us_per_step": statistics.median(whole),
    }


def measure(vehicle: str) -> dict[str, object]:
    """The measurements of one vehicle."""
    path = SCENARIOS[vehicle]
    rolling = build_case(_scenario(path, "rolling", DURATION_S), "ors")
    slip = build_case(_scenario(path, "slip", DURATION_S), "ors")
    started = time.perf_counter()
    run_case(slip, "compiled")  # compiles, or loads numba's cache
    first = time.perf_counter() - started
    run_case(rolling, "compiled")
    ideal = _per_step(rolling, "compiled", REPEATS)
    compiled = _per_step(slip, "compiled", REPEATS)
    short = build_case(_scenario(path, "slip", REFERENCE_DURATION_S), "ors")
    reference = _per_step(short, "reference", 1)
    return {
        "steps": slip.settings.steps,
        "ideal_compiled": ideal,
        "slip_compiled": compiled,
        "slip_reference": reference,
        "slip_first_run_s": first,
        "loop_ratio_slip_over_ideal": compiled["loop_us_per_step"] / ideal["loop_us_per_step"],
        "run_ratio_slip_over_ideal": compiled["run_us_per_step"] / ideal["run_us_per_step"],
        "reference_over_compiled_slip": reference["run_us_per_step"] / compiled["run_us_per_step"],
    }


def main() -> dict[str, object]:
    """Measure both vehicles; the record (also written to results_slip_loop.json)."""
    results: dict[str, object] = {
        "load_average_before": os.getloadavg(),
        "cpus": os.cpu_count(),
    }
    for vehicle in SCENARIOS:
        results[vehicle] = measure(vehicle)
    results["load_average_after"] = os.getloadavg()
    out = ROOT / "benchmarks" / "results_slip_loop.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    return results


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
