"""The bicycle's start-up with and without the disk cache, and sympy's Kane-form bicycle.

One run, on this machine:

* ``pfaffian validate whipple --json`` in a fresh process with an empty cache (cold), then
  again with the cache the first run left (warm): wall time and the child's CPU time;
* the numeric classification of the restored bicycle (median of 3);
* sympy's own bicycle (test_kane3.py) through :func:`pfaffian.interop.kane_mechanics.from_kane`:
  the time to reduce it (and of a second call, restored from the cache), its largest
  eigenvalue error against Table 2, its weave and capsize speeds against the published
  ones, and its numeric classification.

Run::

    PYTHONPATH=src python benchmarks/bench_whipple_cache.py  # -> results_whipple_cache.json
"""

from __future__ import annotations

import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent


def validate_run(cache: str) -> dict[str, float]:
    """Wall and CPU seconds of one ``pfaffian validate whipple --json`` process."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "PFAFFIAN_CACHE_DIR": cache}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-m", "pfaffian.cli", "validate", "whipple", "--json"],
        env=env, capture_output=True, text=True, check=True,
    )  # fmt: skip
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    record = json.loads(done.stdout)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall_s": wall, "cpu_s": cpu, "max_error": max(record["errors"].values())}


def main() -> None:
    from pfaffian.analysis.linearization import linearize
    from pfaffian.benchmarks.sympy_bicycle import REAR_RADIUS, kane_bicycle
    from pfaffian.benchmarks.whipple import (
        CAPSIZE_SPEED,
        TABLE_2,
        WEAVE_SPEED,
        benchmark_bicycle,
        capsize_speed,
        match_eigenvalues,
        weave_speed,
    )  # fmt: skip
    from pfaffian.interop.kane_mechanics import from_kane

    with tempfile.TemporaryDirectory(prefix="pfaffian-bench-") as cache:
        cold = validate_run(cache)
        warm = validate_run(cache)
        os.environ["PFAFFIAN_CACHE_DIR"] = cache
        bicycle = benchmark_bicycle()
        repeats, cpu = [], []
        for _ in range(3):
            start, clock = time.perf_counter(), time.process_time()
            closure = bicycle.reduction.verify_classification()
            repeats.append(time.perf_counter() - start)
            cpu.append(time.process_time() - clock)

        start, clock = time.perf_counter(), time.process_time()
        kane = from_kane(**kane_bicycle())
        kane_build = time.perf_counter() - start
        kane_build_cpu = time.process_time() - clock
        arguments = kane_bicycle()  # new sympy objects, the same model: the cache's key
        start, clock = time.perf_counter(), time.process_time()
        kane = from_kane(**arguments)
        kane_warm, kane_warm_cpu = time.perf_counter() - start, time.process_time() - clock

        def eigenvalues(speed: float) -> np.ndarray:
            x0 = np.zeros(len(kane.state))
            x0[kane.n + 1] = speed / REAR_RADIUS
            return linearize(kane, x0, keep=["q2", "q5", "u2", "u5"]).eigenvalues()

        errors = {v: match_eigenvalues(eigenvalues(v), np.array(TABLE_2[v])) for v in TABLE_2}
        start = time.perf_counter()
        kane_closure = kane.verify_classification()
        kane_classification = time.perf_counter() - start
        result = {
            "validate_whipple_cold": cold,
            "validate_whipple_warm": warm,
            "numeric_classification_median_s": statistics.median(repeats),
            "numeric_classification_median_cpu_s": statistics.median(cpu),
            "closure_dimensions": list(closure.dimensions),
            "kane_bicycle_from_kane_s": kane_build,
            "kane_bicycle_from_kane_cpu_s": kane_build_cpu,
            "kane_bicycle_from_kane_warm_s": kane_warm,
            "kane_bicycle_from_kane_warm_cpu_s": kane_warm_cpu,
            "kane_bicycle_table_2_max_error": max(errors.values()),
            "kane_bicycle_table_2_errors": {f"{v:g}": e for v, e in errors.items()},
            "kane_bicycle_weave_error": abs(weave_speed(eigenvalues) - WEAVE_SPEED),
            "kane_bicycle_capsize_error": abs(capsize_speed(eigenvalues) - CAPSIZE_SPEED),
            "kane_bicycle_classification_s": kane_classification,
            "kane_bicycle_closure_dimensions": list(kane_closure.dimensions),
            "load_average": os.getloadavg(),
        }
    out = ROOT / "benchmarks" / "results_whipple_cache.json"
    out.write_text(json.dumps(result, indent=2) + "\n")
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
