"""Sweeps of the full 120 s paper scenario: throughput and client memory against case count.

Runs ``pfaffian sweep`` (embedded cluster, ``--workers W``) on specifications of the full
paper scenario (120 s, dt = 1 ms: 120 000 steps per case; OPID and ORS at κ = 0.3 and 0.55,
``samples`` = N / 3 draws of the payload mass and friction) for each case count N given, one
after the other, each into a fresh folder. While each runs, the resident memory (VmRSS) of the
``pfaffian`` process – the client and the embedded scheduler, not the workers – is sampled
every ``--every`` s. Reported per N: the wall time, the sweep's own start-up and execution
times (``sweep.json``), throughput (cases/s, and per worker: one worker per core), the peak and
last client RSS, and the ratios to the smallest N (memory flat in the number of cases: ratio
≈ 1); plus the extrapolated time of a 10⁵-case sweep at the measured throughput (an
extrapolation, not a run).

Run::

    PYTHONPATH=src python benchmarks/bench_sweep_scale.py --cases 150 600 3000 --workers 2
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from bench_sweep_memory import rss_mb  # the same sampling as the 300 000-case benchmark

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper.toml"
SPEC = """name = "scale-{n}"
scenario = "{scenario}"
samples = {samples}
seed = 7
[grid]
controller = ["opid", "ors"]
kappa = [0.3, 0.55]
[distributions]
m_l = {{ kind = "truncated_normal", mean = 250.0, std = 25.0, low = 200.0, high = 300.0 }}
friction = {{ kind = "uniform", low = 120.0, high = 160.0 }}
"""
POINTS = 3  # OPID, ORS κ = 0.3, ORS κ = 0.55


def run_one(cases: int, workers: int, every: float, folder: Path) -> dict:
    """One sweep of about ``cases`` cases; its timings and the client's memory."""
    samples = max(1, round(cases / POINTS))
    spec = folder / f"scale-{cases}.toml"
    spec.write_text(SPEC.format(n=cases, scenario=SCENARIO, samples=samples))
    out = folder / f"out-{cases}"
    command = [sys.executable, "-m", "pfaffian.cli", "sweep", str(spec), "--out", str(out),
               "--workers", str(workers), "--json"]  # fmt: skip
    start = time.monotonic()
    process = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    samples_mb: list[tuple[float, float]] = []
    first_part = table = None  # when the first batch was stored, and the table written
    while process.poll() is None:
        mb = rss_mb(process.pid)
        now = round(time.monotonic() - start, 1)
        if mb is not None:
            samples_mb.append((now, round(mb, 1)))
        if first_part is None and (out / "parts").is_dir():
            first_part = now
        if table is None and (out / "cases.parquet").exists():
            table = now
        time.sleep(every)
    stdout, stderr = process.communicate()
    wall = time.monotonic() - start
    if process.returncode != 0:
        raise SystemExit(f"sweep of {cases} cases failed: {stderr.decode()[-2000:]}")
    summary = json.loads(stdout)
    run = summary["run"]
    execution = summary["execution_s"]
    # the memory while the batches run: from the first stored batch until the table is
    # written (the summary and figures after it import pandas and matplotlib)
    low, high = first_part or 0.0, table or wall
    running = [mb for t, mb in samples_mb if low <= t < high] or [mb for _, mb in samples_mb]
    return {
        "cases": summary["cases"],
        "workers": summary["workers"],
        "wall_s": round(wall, 2),
        "startup_s": round(summary["startup_s"], 2),
        "execution_s": round(execution, 2),
        "cases_per_s": round(run / execution, 3),
        "cases_per_s_per_worker": round(run / execution / summary["workers"], 3),
        "simulation_cpu_s_per_case": round(summary["simulation_cpu_s"] / run, 4),
        "client_rss_mb_peak": max(mb for _, mb in samples_mb),
        "client_rss_mb_running_max": max(running),
        "running_window_s": [low, high],
        "client_rss_mb_last": samples_mb[-1][1],
        "client_rss_mb": samples_mb,
        "load_average": os.getloadavg(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, nargs="+", default=[150, 600, 3000])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--every", type=float, default=1.0, help="RSS sampling interval, s")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory(prefix="bench-sweep-scale-") as tmp:
        runs = [run_one(n, args.workers, args.every, Path(tmp)) for n in sorted(args.cases)]
    first = runs[0]
    for entry in runs:
        entry["ratio_client_rss_running_max"] = round(
            entry["client_rss_mb_running_max"] / first["client_rss_mb_running_max"], 3
        )
        entry["ratio_cases_per_s"] = round(entry["cases_per_s"] / first["cases_per_s"], 3)
    largest = runs[-1]
    result = {
        "scenario": "paper.toml, full 120 s (120 000 steps per case)",
        "runs": runs,
        "extrapolated_1e5_cases_h": round(1e5 / largest["cases_per_s"] / 3600, 2),
        "extrapolation_note": "10^5 cases at the throughput of the largest run; not a run",
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
