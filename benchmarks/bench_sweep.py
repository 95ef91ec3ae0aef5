"""Benchmark of the sweep runner: cases per second and the overhead of Dask.

For a shortened (10 s) and the full (120 s) paper scenario, the same cases run

* in a plain loop in this process (the baseline: the workers' own code, no Dask), and
* through :func:`pfaffian.experiments.sweep.run_sweep` on an embedded local cluster with 1
  and with 2 worker processes.

Reported per configuration: the execution time (first batch submitted to last result) and
the cases per second it gives, the whole call's wall time (cluster start-up and worker
preparation included), and the simulation time the workers spent in the cases. The Dask
overhead is the 1-worker execution time against the baseline; the scaling is the 1-worker
over the 2-worker execution time. The machine is shared, so every measurement is repeated,
interleaved, and the median is kept; the load average is recorded.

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
    keys = runs[0].keys()
    return {k: statistics.median(r[k] for r in runs) if runs[0][k] is not None else None
            for k in keys}  # fmt: skip


def bench(duration_s: float, cases: int, repeats: int) -> dict:
    from pfaffian.experiments.sweep import worker_template

    spec = make_spec(duration_s, cases)
    worker_template(spec.base, spec.base_fingerprint)  # warm this process (baseline)
    plain, one, two = [], [], []
    for _ in range(repeats):
        plain.append(plain_loop(spec))
        one.append(dask_run(spec, 1))
        two.append(dask_run(spec, 2))
    base, w1, w2 = median_of(plain), median_of(one), median_of(two)
    n = len(spec.cases)
    overhead = w1["execution_s"] - base["wall_s"]
    return {
        "duration_s": duration_s,
        "steps_per_case": round(duration_s / spec.base.values["simulation"]["dt_s"]),
        "cases": n,
        "repeats": repeats,
        "plain_loop": base,
        "dask_1_worker": w1,
        "dask_2_workers": w2,
        "overhead_fraction_1_worker": overhead / base["wall_s"],
        "overhead_per_case_ms": 1e3 * overhead / n,
        "scaling_1_to_2_workers": w1["execution_s"] / w2["execution_s"],
        "raw": {"plain_loop": plain, "dask_1_worker": one, "dask_2_workers": two},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer cases, one repeat")
    parser.add_argument("--out", default=str(ROOT / "benchmarks" / "results_sweep.json"))
    args = parser.parse_args()
    repeats = 1 if args.quick else 3
    configs = [(10.0, 80 if args.quick else 400), (120.0, 16 if args.quick else 60)]
    load_before = os.getloadavg()
    started = time.perf_counter()
    results = {}
    for duration, cases in configs:
        key = "full_120s" if duration >= 120 else f"short_{duration:g}s"
        results[key] = bench(duration, cases, repeats)
        r = results[key]
        print(
            f"{key}: {r['cases']} cases; plain {r['plain_loop']['cases_per_s']:.1f} cases/s, "
            f"dask 1 worker {r['dask_1_worker']['cases_per_s']:.1f}, 2 workers "
            f"{r['dask_2_workers']['cases_per_s']:.1f} cases/s; overhead "
            f"{100 * r['overhead_fraction_1_worker']:.1f} % "
            f"({r['overhead_per_case_ms']:.2f} ms/case); scaling "
            f"{r['scaling_1_to_2_workers']:.2f}x; start-up "
            f"{r['dask_2_workers']['startup_s']:.1f} s (2 workers)",
            flush=True,
        )
    full = results["full_120s"]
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
