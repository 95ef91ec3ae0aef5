"""Benchmark suite of the closed loop (issue 6); run with ``make bench``.

Side by side, in one run on this machine, for the paper's scenario (uncertain plant, ORS,
explicit Euler at 1 ms):

(a) the straightforward numpy baseline (``benchmarks/baseline_numpy.py``),
(b) the library's plain-Python reference path (``pfaffian.sim.simulate``),
(c) the compiled loop (``pfaffian.sim.compiled``),

with µs per step (median of repeats), the full 120 s run's wall time, the ratios, the cold
compile time and the warm-start time of a whole ``pfaffian simulate`` process, its peak
memory, and the throughput of the batch API. Results go to ``benchmarks/results.json``.
Timings are medians: the machine is shared and noisy.
"""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "benchmarks"))

import bench_horizon  # noqa: E402
import bench_slip_loop  # noqa: E402
from baseline_numpy import NumpyRoverLoop  # noqa: E402
from pfaffian.experiments.case import build_case, run_case  # noqa: E402
from pfaffian.experiments.scenario import load_scenario  # noqa: E402
from pfaffian.sim.compiled import CompiledCase, run_batch  # noqa: E402
from pfaffian.sim.plant import UncertainPlant  # noqa: E402
from pfaffian.sim.simulate import Settings, simulate  # noqa: E402

SHORT_STEPS = 3000  # steps for the slow paths (a) and (b)


def median_time(function, repeats: int) -> float:
    """Median wall time of ``function()`` (which returns its own loop time), s."""
    return statistics.median(function() for _ in range(repeats))


#: Runs a command and reports its wall time and peak memory on stderr. A child's ru_maxrss
#: starts at its parent's resident size (Linux carries the forked image's high-water mark
#: over exec), so the command is started from this small process, not from the benchmark.
_MEASURE = """
import resource, subprocess, sys, time
start = time.perf_counter()
code = subprocess.call(sys.argv[1:])
elapsed = time.perf_counter() - start
print(elapsed, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr)
sys.exit(code)
"""


def cli_process(cache: str) -> tuple[float, dict, int]:
    """Run ``pfaffian simulate`` as a fresh process; (elapsed s, metrics JSON, max RSS KB)."""
    command = [sys.executable, "-m", "pfaffian.cli", "simulate", "scenarios/paper.toml",
               "--controller", "ors", "--json"]  # fmt: skip
    env = {**os.environ, "PFAFFIAN_CACHE_DIR": cache}
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, *command],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        check=True,
    )
    elapsed, rss = done.stderr.split()[-2:]
    return float(elapsed), json.loads(done.stdout), int(rss)


def main() -> None:
    scenario = load_scenario(ROOT / "scenarios" / "paper.toml")
    case = build_case(scenario, "ors")
    steps = case.settings.steps
    results: dict = {
        "machine": {
            "python": platform.python_version(),
            "cpus": os.cpu_count(),
            "node": platform.node(),
        },
        "scenario": "scenarios/paper.toml, ORS, uncertain plant (paper variant), Euler, dt = 1 ms",
    }

    # (c) compiled, full run (a run takes well under a second: many repeats)
    run_case(case)  # load machine code
    walls = [run_case(case)[1].wall_s for _ in range(21)]
    compiled_wall = statistics.median(walls)
    results["compiled"] = {
        "full_run_s": compiled_wall,
        "us_per_step": compiled_wall / steps * 1e6,
        "us_per_step_best": min(walls) / steps * 1e6,
        "repeats": len(walls),
    }

    # (b) reference path, shortened
    short = Settings(case.settings.dt_s, SHORT_STEPS, "euler", 1)

    def reference() -> float:
        run = simulate(case.plant, case.tracker, case.reference, case.q0, case.eta0, short)
        return float(run.result.attributes["wall_s"])

    ref_wall = median_time(reference, 3)
    results["reference_path"] = {
        "steps_timed": SHORT_STEPS,
        "us_per_step": ref_wall / SHORT_STEPS * 1e6,
        "full_run_s_extrapolated": ref_wall / SHORT_STEPS * steps,
    }

    # (a) numpy baseline, shortened; check it computes the same trajectory
    baseline = NumpyRoverLoop(case)
    final, _ = baseline.run(SHORT_STEPS)
    lib, _ = simulate(case.plant, case.tracker, case.reference, case.q0, case.eta0, short)
    gap = float(np.max(np.abs(final[:9] - np.concatenate([lib["q"][-1], lib["eta"][-1]]))))
    base_wall = median_time(lambda: baseline.run(SHORT_STEPS)[1], 3)
    results["numpy_baseline"] = {
        "steps_timed": SHORT_STEPS,
        "us_per_step": base_wall / SHORT_STEPS * 1e6,
        "full_run_s_extrapolated": base_wall / SHORT_STEPS * steps,
        "max_state_gap_vs_library": gap,
    }
    c = results["compiled"]["us_per_step"]
    results["ratios"] = {
        "baseline_over_compiled": results["numpy_baseline"]["us_per_step"] / c,
        "reference_over_compiled": results["reference_path"]["us_per_step"] / c,
        "real_time_factor": 120.0 / compiled_wall,
    }

    # batch API: 20 uncertainty draws of the full scenario in one call
    rng = np.random.default_rng(0)
    names = case.model.metadata["uncertainty_parameters"]
    batch = []
    for _ in range(20):
        theta = case.plant.theta.copy()
        theta[names.index("m_l")] = rng.uniform(0, 300)
        theta[names.index("friction")] = rng.uniform(0, 200)
        plant = UncertainPlant(case.model, theta)
        batch.append(
            CompiledCase(
                plant, case.tracker, case.reference, case.q0, case.eta0, case.settings, case.spec
            )
        )
    start = time.perf_counter()
    outcomes = run_batch(batch)
    batch_wall = time.perf_counter() - start
    results["batch"] = {
        "cases": len(batch),
        "wall_s": batch_wall,
        "cases_per_s": len(batch) / batch_wall,
        "failed": sum(isinstance(o, Exception) for o in outcomes),
    }

    # whole processes: cold compile (derivation, code generation, JIT and the full run), then
    # warm starts
    with tempfile.TemporaryDirectory() as cache:
        cold, _, cold_rss = cli_process(cache)
        warm = [cli_process(cache) for _ in range(3)]
    results["process"] = {
        "cold_compile_s": cold,
        "cold_peak_rss_MB": cold_rss / 1024,
        "warm_start_s_median": statistics.median(w[0] for w in warm),
        "warm_loop_wall_s": statistics.median(w[1]["wall_s"] for w in warm),
        "warm_steps": warm[0][1]["steps"],
        "warm_peak_rss_MB": max(w[2] for w in warm) / 1024,
    }
    # issue 16: memory and time against the horizon, first run, warm and cold processes,
    # each beside the code before it (benchmarks/bench_horizon.py)
    results["horizon"] = bench_horizon.main()
    # issue 13: the compiled slip loop per step against the ideal loop (bench_slip_loop.py)
    results["slip_loop"] = bench_slip_loop.main()
    out = ROOT / "benchmarks" / "results.json"
    out.write_text(json.dumps(results, indent=2) + "\n")
    print(json.dumps(results, indent=2))


if __name__ == "__main__":
    main()
