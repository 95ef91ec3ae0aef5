"""Benchmark of the bicycle's classification: numeric Lie brackets vs the symbolic closure.

One run, on this machine:

* the time to build the description (:func:`pfaffian.models.whipple.whipple_system`) and
  the implicit reduction (its checks compile Â and φ);
* the numeric classification (:meth:`ImplicitReduction.verify_classification`: N̂ and
  numeric brackets at three points), median of 5 repeats;
* the baseline: the core's symbolic :func:`pfaffian.mechanics.lie.involutive_closure` on the
  same N̂, in a subprocess stopped after ``--baseline-limit`` seconds (issue 15 saw it run
  more than 30 min), so the ratio is a lower bound;
* for reference, the time for the Table 2 eigenvalues (11 speeds) and the two mode speeds.

Run::

    PYTHONPATH=src python benchmarks/bench_whipple.py      # -> benchmarks/results_whipple.json
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SYMBOLIC = """
from pfaffian.mechanics import reduce_system
from pfaffian.models.whipple import whipple_system
reduce_system(whipple_system(), detect=False).closure
"""


def symbolic_closure_seconds(limit: float) -> tuple[float, bool]:
    """Wall time of the symbolic closure in a subprocess, and whether it finished."""
    start = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    try:
        subprocess.run([sys.executable, "-c", SYMBOLIC], env=env, timeout=limit, check=True)
    except subprocess.TimeoutExpired:
        return time.perf_counter() - start, False
    return time.perf_counter() - start, True


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline-limit", type=float, default=300.0, help="seconds")
    args = parser.parse_args()
    from pfaffian.benchmarks.whipple import TABLE_2, WhippleBenchmark
    from pfaffian.models.whipple import whipple_system

    start = time.perf_counter()
    whipple_system()
    describe = time.perf_counter() - start
    start = time.perf_counter()
    bicycle = WhippleBenchmark()
    build = time.perf_counter() - start
    repeats = []
    for _ in range(5):
        start = time.perf_counter()
        closure = bicycle.reduction.verify_classification()
        repeats.append(time.perf_counter() - start)
    start = time.perf_counter()
    for speed in TABLE_2:
        bicycle.eigenvalues(speed)
    eigenvalues = time.perf_counter() - start
    start = time.perf_counter()
    _ = bicycle.weave_speed, bicycle.capsize_speed
    speeds = time.perf_counter() - start
    baseline, finished = symbolic_closure_seconds(args.baseline_limit)
    numeric = statistics.median(repeats)
    result = {
        "describe_s": describe,
        "build_description_and_reduction_s": build,
        "numeric_classification_median_s": numeric,
        "numeric_classification_repeats_s": repeats,
        "closure_dimensions": list(closure.dimensions),
        "closure_margin": closure.margin,
        "table_2_eigenvalues_s": eigenvalues,
        "weave_and_capsize_speeds_s": speeds,
        "symbolic_closure_s": baseline,
        "symbolic_closure_finished": finished,
        "ratio_symbolic_over_numeric": baseline / numeric,
        "ratio_is_lower_bound": not finished,
        "load_average": os.getloadavg(),
    }
    out = ROOT / "benchmarks" / "results_whipple.json"
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
