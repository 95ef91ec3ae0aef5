"""Benchmark of the sweep runner: cases per second and the overhead of Dask.

For a shortened (10 s) and the full (120 s) paper scenario, the same cases run

* in a plain loop in this process (the baseline: the workers' own code, no Dask), and
* through :func:`pfaffian.experiments.sweep.run_sweep` on an embedded local cluster with 1
  and with 2 worker processes, with the sweep's cluster settings
  (:data:`~pfaffian.experiments.cluster.LOCAL_CLUSTER_CONFIG`) and, for comparison, with
  Dask's defaults.

Reported per configuration: the execution time (first batch submitted to last result) and
the cases per second it gives, the whole call's wall time (cluster start-up and worker
preparation included), and the wall and CPU time the workers spent in the cases.

The overhead per case against the plain loop is the worker time per case (execution time
× workers / cases) minus the plain loop's time per case; its fraction is relative to the
plain loop. The CPU overhead compares the cases' CPU time in the workers with the plain
loop's (it does not depend on other jobs' load). "In the workers" is Dask's own share:
worker time (execution × workers) not spent in the cases. The scaling is the 1-worker over
the 2-worker execution time.

The machine may be shared, so every measurement is repeated, each repeat running all
configurations back to back in a rotating order; ratios are taken within a repeat (paired)
and their median over the repeats is reported, with the range, next to the medians of the
raw numbers and the load average.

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
from contextlib import contextmanager, nullcontext
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "scenarios" / "paper.toml"
TARGET_OVERHEAD = 0.05
TARGET_SCALING = 1.8
#: Configurations: (name, workers, with Dask's default cluster settings).
CONFIGS = (
    ("plain_loop", 0, False),
    ("dask_1_worker", 1, False),
    ("dask_2_workers", 2, False),
    ("dask_1_worker_dask_defaults", 1, True),
    ("dask_2_workers_dask_defaults", 2, True),
)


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
    from pfaffian.experiments.sweep_runner import run_in_process

    start = time.perf_counter()
    rows = run_in_process(spec)
    wall = time.perf_counter() - start
    return {
        "wall_s": wall,
        "simulation_s": sum(r["case_wall_s"] for r in rows),
        "simulation_cpu_s": sum(r["case_cpu_s"] for r in rows),
        "cases_per_s": len(rows) / wall,
    }


@contextmanager
def dask_defaults():
    """Run the embedded cluster with Dask's default settings (the state before the fix).

    Dask's nanny copies its worker environment into this process's (``MALLOC_TRIM_THRESHOLD_``
    among it), from where later clusters would inherit it; the environment is restored.
    """
    from pfaffian.experiments import cluster

    saved_config, saved_environ = cluster.LOCAL_CLUSTER_CONFIG, dict(os.environ)
    cluster.LOCAL_CLUSTER_CONFIG = {}
    try:
        yield
    finally:
        cluster.LOCAL_CLUSTER_CONFIG = saved_config
        for name in set(os.environ) - set(saved_environ):
            del os.environ[name]
        os.environ.update(saved_environ)


def dask_run(spec, workers: int, defaults: bool) -> dict:
    from pfaffian.experiments.sweep import run_sweep

    settings = dask_defaults() if defaults else nullcontext()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-") as folder, settings:
        summary = run_sweep(spec, Path(folder) / "out", workers=workers, progress=False)
    assert summary.complete and summary.run == len(spec.cases), summary.describe()
    return {
        "execution_s": summary.execution_s,
        "wall_s": summary.wall_s,
        "startup_s": summary.startup_s,
        "simulation_s": summary.simulation_s,
        "simulation_cpu_s": summary.simulation_cpu_s,
        "batch_size": summary.batch_size,
        "cases_per_s": summary.run / summary.execution_s,
        "cases_per_s_end_to_end": summary.run / summary.wall_s,
        "efficiency": summary.efficiency,
    }


def median_of(runs: list[dict]) -> dict:
    return {key: statistics.median(r[key] for r in runs) for key in runs[0]}


def paired(values: list[float]) -> dict:
    """Median and range over the repeats of a ratio taken within each repeat."""
    return {"median": statistics.median(values), "min": min(values), "max": max(values)}


def compare(plain: dict, run: dict, workers: int, cases: int) -> dict:
    """One repeat's overheads of a Dask run against the plain loop of the same repeat."""
    worker_time = run["execution_s"] * workers
    return {
        "overhead_fraction": worker_time / plain["wall_s"] - 1,
        "overhead_per_case_ms": 1e3 * (worker_time - plain["wall_s"]) / cases,
        "cpu_overhead_fraction": run["simulation_cpu_s"] / plain["simulation_cpu_s"] - 1,
        "dask_share_in_workers": 1 / run["efficiency"] - 1,
        "case_wall_over_cpu": run["simulation_s"] / run["simulation_cpu_s"],
    }


def bench(duration_s: float, cases: int, repeats: int) -> dict:
    from pfaffian.experiments.sweep_runner import worker_template

    spec = make_spec(duration_s, cases)
    worker_template(spec.base, spec.base_fingerprint)  # warm this process (baseline)
    runs: dict[str, list[dict]] = {name: [] for name, _, _ in CONFIGS}
    for repeat in range(repeats):
        shift = repeat % len(CONFIGS)
        for name, workers, defaults in CONFIGS[shift:] + CONFIGS[:shift]:
            runs[name].append(
                plain_loop(spec) if workers == 0 else dask_run(spec, workers, defaults)
            )
    n = len(spec.cases)
    comparisons = {}
    for name, workers, _ in CONFIGS[1:]:
        per_repeat = [
            compare(p, r, workers, n) for p, r in zip(runs["plain_loop"], runs[name], strict=True)
        ]
        comparisons[name] = {key: paired([c[key] for c in per_repeat]) for key in per_repeat[0]}
    scaling = {
        label: paired(
            [a["execution_s"] / b["execution_s"] for a, b in zip(runs[one], runs[two], strict=True)]
        )
        for label, one, two in (
            ("sweep_settings", "dask_1_worker", "dask_2_workers"),
            ("dask_defaults", "dask_1_worker_dask_defaults", "dask_2_workers_dask_defaults"),
        )
    }
    return {
        "duration_s": duration_s,
        "steps_per_case": round(duration_s / spec.base.values["simulation"]["dt_s"]),
        "cases": n,
        "repeats": repeats,
        "median": {name: median_of(r) for name, r in runs.items()},
        "vs_plain_loop": comparisons,
        "scaling_1_to_2_workers": scaling,
        "raw": runs,
    }


def report(key: str, result: dict) -> None:
    median, versus = result["median"], result["vs_plain_loop"]
    print(
        f"{key}: {result['cases']} cases, medians of {result['repeats']}; plain loop "
        f"{median['plain_loop']['cases_per_s']:.1f} cases/s"
    )
    for name, _, _ in CONFIGS[1:]:
        c = versus[name]
        print(
            f"  {name}: {median[name]['cases_per_s']:.1f} cases/s; overhead vs plain "
            f"{100 * c['overhead_fraction']['median']:+.1f} % "
            f"({c['overhead_per_case_ms']['median']:+.2f} ms/case; range "
            f"{100 * c['overhead_fraction']['min']:+.1f}…{100 * c['overhead_fraction']['max']:+.1f}"
            f" %), CPU per case {100 * c['cpu_overhead_fraction']['median']:+.1f} %, in the "
            f"workers {100 * c['dask_share_in_workers']['median']:.1f} %",
            flush=True,
        )
    for label, s in result["scaling_1_to_2_workers"].items():
        print(f"  scaling 1 -> 2 workers ({label}): {s['median']:.2f}x")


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
        report(key, results[key])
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
            "overhead_met": full["vs_plain_loop"]["dask_1_worker"]["overhead_fraction"]["median"]
            < TARGET_OVERHEAD,
            "scaling_met": full["scaling_1_to_2_workers"]["sweep_settings"]["median"]
            >= TARGET_SCALING,
        },
        "results": results,
        "bench_wall_s": time.perf_counter() - started,
    }
    Path(args.out).write_text(json.dumps(record, indent=2) + "\n")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
