"""The compiled loop's per-step cost and its JIT time, against other code in the same run.

Issue 16, items 2, 4 and 6: what one step of the compiled closed loop costs in a process's
first loop and in a warm one, and what numba's JIT compiles on a first run. Each
measurement runs in a fresh process whose ``PYTHONPATH`` is one version's ``src`` folder,
so several versions (this tree, ``main``, the code before the controller was factored out,
f150f61) are measured alternately in the same minutes, under the same load:

``python benchmarks/bench_loop.py steps [--rounds 7] TREE ...``
    Per round and tree, a process with a warm kernel cache runs the paper scenario (ORS,
    120 s, Euler) once (its first loop) and then ``--repeats`` times (the steady cost);
    medians over the rounds, and the paper metrics of each tree (they must agree).
    ``--clock cpu`` times the loop by its thread's CPU time instead of the wall clock (on a
    shared machine the wall clock mostly measures the other processes).
``python benchmarks/bench_loop.py jit [--rounds 1] TREE ...``
    A cold first run per tree (empty ``PFAFFIAN_CACHE_DIR`` and ``NUMBA_CACHE_DIR``):
    wall time of the scenario build and of the first ``run_case``, numba's compile events
    (``numba.core.event``, inclusive and exclusive time per compiled function and
    signature) and the time spent deriving and generating code (the case build minus JIT);
    ``--clock cpu`` takes every time stamp from the thread's CPU time.

A TREE is a folder with ``src/pfaffian`` (``git worktree add /tmp/f150 f150f61``, or
``git archive REF src | tar -x -C DIR``); ``.`` is this checkout. Results are printed as
JSON (``--out FILE`` writes them).
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: Runs in the measured process: the paper case, its first loop, then the steady loop.
_STEPS = """
import json, statistics, sys, time
if sys.argv[3] == "cpu":  # the loop's wall clock becomes its thread's CPU time (a loaded machine)
    time.perf_counter = time.thread_time
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario

repeats = int(sys.argv[1])
case = build_case(load_scenario(sys.argv[2]), "ors")
steps = case.settings.steps
result, metrics = run_case(case)
first = metrics.wall_s
walls = [run_case(case)[1].wall_s for _ in range(repeats)]
values = {k: v for k, v in vars(metrics).items() if isinstance(v, float) and k != "wall_s"}
print(json.dumps({"first_us": first / steps * 1e6,
                  "steady_us": statistics.median(walls) / steps * 1e6,
                  "best_us": min(walls) / steps * 1e6, "metrics": values}))
"""

#: Runs in a cold process: the compile events of the first run.
_JIT = """
import json, sys, time
if sys.argv[2] == "cpu":  # every time stamp (numba's events too) is the thread's CPU time
    time.perf_counter = time.time = time.thread_time
start = time.perf_counter()
from numba.core import event
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario

imported = time.perf_counter()
marks = {}
with event.install_recorder("numba:compile") as recorder:
    case = build_case(load_scenario(sys.argv[1]), "ors")
    marks["build"] = time.perf_counter()
    run_case(case)
    marks["run"] = time.perf_counter()
stack, rows = [], []
for ts, ev in recorder.buffer:
    if ev.is_start:
        stack.append([ts, ev.data, 0.0, marks["build"] > ts, len(rows)])
    else:
        begin, data, nested, in_build, _ = stack.pop()
        took = ts - begin
        if stack:
            stack[-1][2] += took
        func = data["dispatcher"].py_func
        rows.append({"function": func.__name__, "module": func.__module__,
                     "args": str(data["args"]), "depth": len(stack),
                     "inclusive_s": took, "exclusive_s": took - nested, "in_build": in_build,
                     "parent": stack[-1][1]["dispatcher"].py_func.__name__ if stack else None})
top = [r for r in rows if r["depth"] == 0]
jit_build = sum(r["inclusive_s"] for r in top if r["in_build"])
print(json.dumps({
    "imports_s": imported - start,
    "build_case_s": marks["build"] - imported,
    "first_run_case_s": marks["run"] - marks["build"],
    "jit_s": sum(r["inclusive_s"] for r in top),
    "jit_in_build_s": jit_build,
    "derivation_codegen_s": marks["build"] - imported - jit_build,
    "compiled": sorted(rows, key=lambda r: -r["exclusive_s"]),
}))
"""


def _env(tree: Path, cache: Path, numba_cache: Path | None = None) -> dict[str, str]:
    env = {**os.environ, "PYTHONPATH": str(tree / "src"), "PFAFFIAN_CACHE_DIR": str(cache)}
    if numba_cache is not None:
        env["NUMBA_CACHE_DIR"] = str(numba_cache)
    return env


def _scenario(tree: Path) -> str:
    return str(tree / "scenarios" / "paper.toml")


def _child(code: str, env: dict[str, str], *args: str) -> dict:
    done = subprocess.run(
        [sys.executable, "-c", code, *args], cwd=ROOT, env=env, capture_output=True, text=True
    )
    if done.returncode:
        raise RuntimeError(done.stderr[-3000:])
    return json.loads(done.stdout.strip().splitlines()[-1])


def steps(trees: list[Path], rounds: int, repeats: int, work: Path, clock: str) -> dict:
    """Median first-loop and steady µs/step per tree, the trees alternating per round."""
    caches = {tree: work / f"cache{i}" for i, tree in enumerate(trees)}
    for tree in trees:  # fill each tree's cache (compile outside the timed rounds)
        _child(_STEPS, _env(tree, caches[tree]), "1", _scenario(tree), clock)
    runs: dict[Path, list[dict]] = {tree: [] for tree in trees}
    for number in range(rounds):
        order = trees if number % 2 == 0 else trees[::-1]
        for tree in order:
            runs[tree].append(
                _child(_STEPS, _env(tree, caches[tree]), str(repeats), _scenario(tree), clock)
            )
    table = {}
    for tree, measured in runs.items():
        table[str(tree)] = {
            key: statistics.median(m[key] for m in measured)
            for key in ("first_us", "steady_us", "best_us")
        } | {"first_us_all": [m["first_us"] for m in measured], "metrics": measured[0]["metrics"]}
    return table


def jit(trees: list[Path], rounds: int, work: Path, clock: str) -> dict:
    """Cold first runs (fresh kernel and numba caches), the trees alternating per round."""
    runs: dict[Path, list[dict]] = {tree: [] for tree in trees}
    for number in range(rounds):
        for i, tree in enumerate(trees if number % 2 == 0 else trees[::-1]):
            cache = work / f"cold{number}_{i}"
            runs[tree].append(
                _child(_JIT, _env(tree, cache, cache / "numba"), _scenario(tree), clock)
            )
    table = {}
    for tree, measured in runs.items():
        keys = ("imports_s", "build_case_s", "first_run_case_s", "jit_s", "derivation_codegen_s")
        table[str(tree)] = {key: statistics.median(m[key] for m in measured) for key in keys}
        table[str(tree)]["compiled"] = measured[-1]["compiled"]
    return table


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("what", choices=("steps", "jit"))
    parser.add_argument("trees", nargs="+", type=Path)
    parser.add_argument("--rounds", type=int, default=None)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", type=Path)
    parser.add_argument(
        "--clock",
        choices=("wall", "cpu"),
        default="wall",
        help="time by the wall clock or by the measured thread's CPU time",
    )
    options = parser.parse_args(argv)
    trees = [tree.resolve() for tree in options.trees]
    with tempfile.TemporaryDirectory() as folder:
        if options.what == "steps":
            result = steps(trees, options.rounds or 7, options.repeats, Path(folder), options.clock)
        else:
            result = jit(trees, options.rounds or 1, Path(folder), options.clock)
    text = json.dumps(result, indent=1)
    if options.out:
        options.out.write_text(text + "\n")
    print(text)
    return result


if __name__ == "__main__":
    main()
