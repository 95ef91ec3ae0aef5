"""Benchmark of the sweep runner: cases per second and the overhead of Dask.

For a shortened (10 s) and the full (120 s) paper scenario, the same cases run

* in a plain loop in this process (the baseline: the workers' own code, no Dask), and
* through :func:`pfaffian.experiments.sweep.run_sweep` on an embedded local cluster with 1
  and with 2 worker processes.

Reported per configuration: the execution time (first batch submitted to last result) and
the cases per second it gives, the whole call's wall time (cluster start-up and worker
preparation included), and the simulation time the workers spent in the cases. The Dask
overhead is the 1-worker execution time against the baseline; the scaling is the 1-worker
over the 2-worker execution time. The machine may be shared, so every measurement is repeated,
interleaved; both the best run (the least disturbed: the estimate of the undisturbed cost,
used for the targets) and the median are kept, with the load average. "In the workers" is
Dask's own share: worker time (execution × workers) not spent in the cases.

Run::

    PYTHONPATH=src python benchmarks/bench_sweep.py          # -> benchmarks/results_sweep.json
    PYTHONPATH=src python benchmarks/bench_sweep.py --quick  # fewer cases, one repeat
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "paper.toml"
TARGET_OVERHEAD = 0.05
TARGET_SCALING = 1.8


def make_spec(duration_s: float, cases: int):
    from pfaffian.experiments.sweep_spec import parse_sweep_spec

    kappas = [0.2, 0.55, 1.0]
    samples = max(1, cases // (1 + len(kappas)))
    raw = {
        "name": f"bench-{duration_s:g}s",
        "scenario": str(SCENARIO),
        "samples": samples,
        "seed": 1,
        "grid": {"controller": ["opid", "ors"], "kappa": kappas},
        "distributions": {
            "m_l": {"kind": "uniform", "low": 200.0, "high": 300.0},
            "friction": {"kind": "uniform", "low": 120.0, "high": 160.0},
        },
    }
    if duration_s < 120:
        raw["duration_s"] = duration_s
        raw["overrides"] = {"metrics": {"steady_state_start_s": min(5.0, duration_s / 2)}}
    return parse_sweep_spec(raw)


def plain_loop(spec) -> dict:
    from pfaffian.experiments.sweep import run_in_process

    start = time.perf_counter()
    rows = run_in_process(spec)
    wall = time.perf_counter() - start
    return {
        "wall_s": wall,
        "simulation_s": sum(r["case_wall_s"] for r in rows),
        "cases_per_s": len(rows) / wall,
    }


def dask_run(spec, workers: int) -> dict:
    from pfaffian.experiments.sweep import run_sweep

    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as folder:
        summary = run_sweep(spec, Path(folder) / "out", workers=workers, progress=False)
    assert summary.complete and summary.run == len(spec.cases), summary.describe()
    return {
        "execution_s": summary.execution_s,
        "wall_s": summary.wall_s,
        "startup_s": summary.startup_s,
        "simulation_s": summary.simulation_s,
        "batch_size": summary.batch_size,
        "cases_per_s": summary.run / summary.execution_s,
        "cases_per_s_end_to_end": summary.run / summary.wall_s,
        "efficiency": summary.efficiency,
    }


def median_of(runs: list[dict]) -> dict:
    return {
        key: statistics.median(r[key] for r in runs) if runs[0][key] is not None else None
        for key in runs[0]
    }


def best_of(runs: list[dict], time_key: str) -> dict:
    """The least disturbed run (shortest time): the estimate of the undisturbed cost."""
    return min(runs, key=lambda r: r[time_key])  # fmt: skip


def bench(duration_s: float, cases: int, repeats: int) -> dict:
    from pfaffian.experiments.sweep import worker_template

    spec = make_spec(duration_s, cases)
    worker_template(spec.base, spec.base_fingerprint)  # warm this process (baseline)
    plain, one, two = [], [], []
    for _ in range(repeats):
        plain.append(plain_loop(spec))
        one.append(dask_run(spec, 1))
        two.append(dask_run(spec, 2))
    n = len(spec.cases)

    def summary(base: dict, w1: dict, w2: dict) -> dict:
        overhead = w1["execution_s"] - base["wall_s"]
        return {
            "plain_loop": base,
            "dask_1_worker": w1,
            "dask_2_workers": w2,
            "overhead_fraction_1_worker": overhead / base["wall_s"],
            "overhead_per_case_ms": 1e3 * overhead / n,
            "dask_overhead_fraction_in_workers_1": 1 / w1["efficiency"] - 1,
            "dask_overhead_fraction_in_workers_2": 1 / w2["efficiency"] - 1,
            "scaling_1_to_2_workers": w1["execution_s"] / w2["execution_s"],
        }

    return {
        "duration_s": duration_s,
        "steps_per_case": round(duration_s / spec.base.values["simulation"]["dt_s"]),
        "cases": n,
        "repeats": repeats,
        "best": summary(
            best_of(plain, "wall_s"), best_of(one, "execution_s"), best_of(two, "execution_s")
        ),
        "median": summary(median_of(plain), median_of(one), median_of(two)),
        "raw": {"plain_loop": plain, "dask_1_worker": one, "dask_2_workers": two},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer cases, one repeat")
    parser.add_argument("--repeats", type=int, default=5, help="repeats (interleaved)")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results_sweep.json"))
    args = parser.parse_args()
    repeats = 1 if args.quick else args.repeats
    configs = [(10.0, 80 if args.quick else 400), (120.0, 16 if args.quick else 120)]
    load_before = os.getloadavg()
    started = time.perf_counter()
    results = {}
    for duration, cases in configs:
        key = "full_120s" if duration >= 120 else f"short_{duration:g}s"
        results[key] = bench(duration, cases, repeats)
        for label in ("best", "median"):
            r = results[key][label]
            print(
                f"{key} ({label} of {repeats}): {results[key]['cases']} cases; plain "
                f"{r['plain_loop']['cases_per_s']:.1f} cases/s, dask 1 worker "
                f"{r['dask_1_worker']['cases_per_s']:.1f}, 2 workers "
                f"{r['dask_2_workers']['cases_per_s']:.1f} cases/s; overhead vs plain "
                f"{100 * r['overhead_fraction_1_worker']:.1f} % "
                f"({r['overhead_per_case_ms']:.2f} ms/case), in the workers "
                f"{100 * r['dask_overhead_fraction_in_workers_1']:.1f} % (1) / "
                f"{100 * r['dask_overhead_fraction_in_workers_2']:.1f} % (2); scaling "
                f"{r['scaling_1_to_2_workers']:.2f}x; start-up "
                f"{r['dask_2_workers']['startup_s']:.1f} s (2 workers)",
                flush=True,
            )
    full = results["full_120s"]["best"]
    record = {
        "machine": {
            "cpus": os.cpu_count(),
            "usable_cpus": len(os.sched_getaffinity(0)),
            "python": platform.python_version(),
            "load_average_before": load_before,
            "load_average_after": os.getloadavg(),
        },
        "targets": {
            "overhead_fraction_full": TARGET_OVERHEAD,
            "scaling_1_to_2": TARGET_SCALING,
            "overhead_met": full["overhead_fraction_1_worker"] < TARGET_OVERHEAD,
            "scaling_met": full["scaling_1_to_2_workers"] >= TARGET_SCALING,
        },
        "results": results,
        "bench_wall_s": time.perf_counter() - started,
    }
    Path(args.out).write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
