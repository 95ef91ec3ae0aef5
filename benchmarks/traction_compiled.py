"""Compiled vs Python traction allocation, per call and inside the compiled loop (issue 13).

Per call: the paper rover's B_r at its start state and the demands of its first update, at
μ = 1 (feasible, no bound active) and μ = 0.05 (infeasible: every wheel at its traction
bound); the Python allocators of :mod:`pfaffian.control.traction` against the compiled
``allocate_wheels`` (:mod:`pfaffian.sim.traction_compiled`), called from compiled code in a
loop (no Python dispatch) and from Python (``compiled_allocate``). Medians of 7 repeats, all
in one process.

In the loop: µs per step (the loop's own wall time over its steps) of the compiled rolling loop
on ``scenarios/paper.toml`` (ORS, RK4, 2 s) with ``[allocation] method`` pseudo-inverse,
load-weighted and traction, at μ = 1 and 0.05, medians of 5 runs, the same process.
Writes ``benchmarks/results_traction_compiled.json``.

Usage: ``python benchmarks/traction_compiled.py``.
"""

from __future__ import annotations

import json
import statistics
import time
import timeit
import warnings
from pathlib import Path

import numba
import numpy as np

from pfaffian.control.traction import LoadWeightedAllocator, TractionAllocator
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import Scenario, load_scenario
from pfaffian.sim.traction_compiled import allocation_module, compiled_allocate
from pfaffian.sim.traction_layout import wheel_allocation
from traction_allocation import first_demand  # the benchmarks' folder (run as a script)

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 7
CALLS = 200


@numba.njit(cache=False)
def _repeat(allocate, record, B, b, tau, calls):  # type: ignore[no-untyped-def]
    for _ in range(calls):
        allocate(record, B, b, tau, 0.0)


def _time(allocator, allocate, B: np.ndarray, b: np.ndarray) -> dict[str, float | bool]:  # type: ignore[no-untyped-def]
    """Median µs per call of one allocator: Python, compiled in a loop, compiled from Python."""
    record = wheel_allocation(allocator, B.shape[1], B.shape[0])
    tau = np.zeros(B.shape[1])
    _repeat(allocate, record, B, b, tau, 1)  # compile
    python = timeit.repeat(lambda: allocator.allocate_checked(B, b), number=20, repeat=REPEATS)
    inner = timeit.repeat(
        lambda: _repeat(allocate, record, B, b, tau, CALLS), number=1, repeat=REPEATS
    )  # fmt: skip
    outer = timeit.repeat(lambda: compiled_allocate(record, B, b), number=CALLS, repeat=REPEATS)
    expected, met = allocator.allocate_checked(B, b)
    result = compiled_allocate(record, B, b)
    assert result is not None
    row: dict[str, float | bool] = {
        "python_us": statistics.median(python) / 20 * 1e6,
        "compiled_us": statistics.median(inner) / CALLS * 1e6,
        "compiled_from_python_us": statistics.median(outer) / CALLS * 1e6,
        "max_difference": float(np.max(np.abs(result[0] - expected))),
        "feasible": bool(met),
    }
    row["speedup"] = float(row["python_us"]) / float(row["compiled_us"])
    return row


def per_call(mu: float, base: Scenario) -> dict[str, float | bool]:
    """Median µs per call, Python and compiled, of both allocators at μ."""
    case = build_case(base.with_changes({"contact": {"friction_coefficient": mu}}), "ors")
    traction = case.tracker.allocator.traction
    B, b = first_demand(case)
    allocate = allocation_module().allocate_wheels
    row: dict[str, float | bool] = {}
    for name, kind in (("load_weighted", LoadWeightedAllocator), ("traction", TractionAllocator)):
        for key, value in _time(kind(traction), allocate, B, b).items():
            row[f"{name}_{key}"] = value
    return row


def in_loop(base: Scenario) -> dict[str, float]:
    """Median µs per step of the compiled loop by method and μ."""
    row: dict[str, float] = {}
    for mu in (1.0, 0.05):
        for method in ("pseudo_inverse", "load_weighted", "traction"):
            scenario = base.with_changes(
                {"contact": {"friction_coefficient": mu}, "allocation": {"method": method},
                 "simulation": {"duration_s": 2.0}}
            )  # fmt: skip
            case = build_case(scenario, "ors")
            run_case(case, "compiled")  # warm: compile and load
            walls = []
            for _ in range(5):
                start = time.perf_counter()
                _, metrics = run_case(case, "compiled")
                walls.append((time.perf_counter() - start, metrics.wall_s, metrics.steps))
            whole = statistics.median(w[0] / w[2] for w in walls) * 1e6
            loop = statistics.median(w[1] / w[2] for w in walls) * 1e6
            row[f"mu={mu:g} {method} loop_us_per_step"] = loop
            row[f"mu={mu:g} {method} run_case_us_per_step"] = whole
    return row


def main() -> None:
    warnings.simplefilter("ignore")
    base = load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {"simulation": {"duration_s": 0.2}, "allocation": {"method": "traction"},
         "metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0}}
    )  # fmt: skip
    results: dict[str, object] = {}
    for mu in (1.0, 0.05):
        results[f"per_call mu={mu:g}"] = row = per_call(mu, base)
        print(mu, {k: round(v, 2) if isinstance(v, float) else v for k, v in row.items()})
    results["in_loop"] = loop = in_loop(base)
    for key, value in loop.items():
        print(f"{key}: {value:.2f}")
    out = ROOT / "benchmarks" / "results_traction_compiled.json"
    out.write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
