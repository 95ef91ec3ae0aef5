"""Whole-process costs against the horizon (issue 16), with the baseline measured alongside.

Each measurement runs ``pfaffian simulate scenarios/paper.toml --controller ors`` as a fresh
process, started from a small launcher so that its peak RSS is its own (see ``run.py``):

* peak memory and wall time against the horizon (``--duration T --out DIR``: the streamed
  netCDF and CSV files are written), T = 120 s, 1 h and (``PFAFFIAN_BENCH_LONG=1``) 10 h;
* the first (and only) loop of a process against the steady per-step cost of a warm one;
* warm process time (median of 5, ``--json``, no files), its CPU time and, from one
  ``python -X importtime`` run each, the import time of the heavy packages and whether the
  run imported sympy (a warm run must not: it has its compiled model);
* the cold first run with an empty cache, split into derivation + code generation, numba's
  JIT and the rest, and the time to the first line on stderr.

The baseline is the same commands on the code before issue 16 (``git archive`` of
``PFAFFIAN_BENCH_BASELINE``, default the commit this work started from) with its own cache,
measured in the same run, interleaved with the current code, so that the machine's load
(it is shared) affects both alike. Run ``python benchmarks/bench_horizon.py`` alone or
through ``make bench``.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
#: The code before issue 16.
BASELINE_REF = os.environ.get("PFAFFIAN_BENCH_BASELINE", "f150f61")
HORIZONS_S = (120, 3600, 36000) if os.environ.get("PFAFFIAN_BENCH_LONG") else (120, 600, 3600)

#: Launches a command, reports its wall time, peak RSS and when its first stderr line came.
_MEASURE = """
import resource, subprocess, sys, time
start = time.perf_counter()
child = subprocess.Popen(sys.argv[1:], stderr=subprocess.PIPE, text=True)
first = None
lines = []
for line in child.stderr:
    if first is None:
        first = time.perf_counter() - start
    lines.append(line)
code = child.wait()
elapsed = time.perf_counter() - start
sys.stderr.write("".join(lines))
usage = resource.getrusage(resource.RUSAGE_CHILDREN)
print(json.dumps({"wall_s": elapsed, "first_line_s": first, "code": code,
      "cpu_s": usage.ru_utime + usage.ru_stime, "rss_MB": usage.ru_maxrss / 1024}),
      file=sys.stderr)
""".replace("import resource", "import json, resource")


class Code:
    """One version of pfaffian: its source folder (on PYTHONPATH) and its kernel cache."""

    def __init__(self, name: str, src: Path, cache: Path) -> None:
        self.name, self.src, self.cache = name, src, cache

    def run(self, *arguments: str, cache: Path | None = None, python: tuple = ()) -> dict:
        """Run ``pfaffian ARGUMENTS`` in a fresh process; its measurements and stdout
        (``python``: options of the interpreter, e.g. ``("-X", "importtime")``)."""
        command = [sys.executable, *python, "-m", "pfaffian.cli", *arguments]
        env = {
            **os.environ,
            "PYTHONPATH": str(self.src),
            "PFAFFIAN_CACHE_DIR": str(cache or self.cache),
        }
        done = subprocess.run(
            [sys.executable, "-c", _MEASURE, *command],
            cwd=ROOT, env=env, capture_output=True, text=True,
        )  # fmt: skip
        *lines, record = done.stderr.strip().splitlines()
        measured = json.loads(record)
        if measured["code"] != 0:
            raise RuntimeError(
                f"{self.name}: pfaffian {' '.join(arguments)} failed:\n" + "\n".join(lines)
            )
        measured["stdout"], measured["stderr"] = done.stdout, "\n".join(lines)
        return measured


def baseline_code(work: Path) -> Code:
    """The baseline's source, exported from git."""
    src = work / "baseline"
    src.mkdir()
    archive = subprocess.run(
        ["git", "archive", BASELINE_REF, "src"], cwd=ROOT, capture_output=True, check=True
    ).stdout
    subprocess.run(["tar", "-x", "-C", str(src)], input=archive, check=True)
    return Code(f"baseline ({BASELINE_REF})", src / "src", work / "baseline-cache")


SCENARIO = ("simulate", "scenarios/paper.toml", "--controller", "ors")


def horizon(codes: list[Code], work: Path) -> dict:
    """Peak memory, wall and CPU time (user + sys: less sensitive to the machine's load) of a
    run that writes its files, against the horizon."""
    table: dict = {}
    for duration in HORIZONS_S:
        for code in codes:
            out = work / "out"
            shutil.rmtree(out, ignore_errors=True)
            measured = code.run(*SCENARIO, "--duration", str(duration), "--out", str(out))
            sizes = {p.name: p.stat().st_size for p in out.iterdir() if p.suffix in (".nc", ".csv")}
            table.setdefault(f"{duration}s", {})[code.name] = {
                "wall_s": measured["wall_s"],
                "cpu_s": measured["cpu_s"],
                "peak_rss_MB": measured["rss_MB"],
                "file_bytes": sizes,
            }
            print(f"horizon {duration} s, {code.name}: {measured['wall_s']:.1f} s "
                  f"(CPU {measured['cpu_s']:.1f} s), {measured['rss_MB']:.0f} MB",
                  flush=True)  # fmt: skip
    return table


def warm(codes: list[Code], repeats: int = 5) -> dict:
    """Warm whole-process time (``--json``, no files) and the loop's per-step cost in it."""
    record: dict = {}
    for code in codes:
        code.run(*SCENARIO, "--json")  # fills the cache
    runs: dict[str, list[dict]] = {code.name: [] for code in codes}
    for _ in range(repeats):
        for code in codes:
            runs[code.name].append(code.run(*SCENARIO, "--json"))
    for name, measured in runs.items():
        metrics = [json.loads(m["stdout"]) for m in measured]
        record[name] = {
            "process_s_median": statistics.median(m["wall_s"] for m in measured),
            "process_s_all": [m["wall_s"] for m in measured],
            "loop_us_per_step_median": statistics.median(
                m["wall_s"] / m["steps"] * 1e6 for m in metrics
            ),
            "peak_rss_MB": max(m["rss_MB"] for m in measured),
            "cpu_s_median": statistics.median(m["cpu_s"] for m in measured),
        }
    for code in codes:
        record[code.name]["imports"] = import_profile(code)
    return record


#: The packages whose import time a warm run reports (cumulative, s).
HEAVY_IMPORTS = ("sympy", "numba", "scipy.linalg", "numpy", "pfaffian.experiments.case")


def import_profile(code: Code) -> dict:
    """``python -X importtime`` of one warm run: total and heavy packages' import time, s.

    A package imported inside another's import counts in both (cumulative times); ``total_s``
    sums the top-level imports only. ``sympy_imported`` says whether the run imported sympy.
    """
    measured = code.run(*SCENARIO, "--json", python=("-X", "importtime"))
    cumulative: dict[str, float] = {}
    total = 0.0
    for line in measured["stderr"].splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, value, name = line.split("|")
        seconds = int(value) / 1e6
        cumulative.setdefault(name.strip(), seconds)
        if len(name) - len(name.lstrip()) == 1:  # a top-level import
            total += seconds
    return {
        "total_s": total,
        **{f"{name}_s": cumulative.get(name, 0.0) for name in HEAVY_IMPORTS},
        "sympy_imported": "sympy" in cumulative,
    }


def steady_per_step(repeats: int = 11) -> float:
    """The compiled loop's steady cost, µs per step (median of repeats in a warm process)."""
    from pfaffian.experiments.case import build_case, stream_case
    from pfaffian.experiments.scenario import load_scenario

    case = build_case(load_scenario(ROOT / "scenarios" / "paper.toml"), "ors")
    stream_case(case, None)
    walls = [stream_case(case, None)[0].wall_s for _ in range(repeats)]
    return statistics.median(walls) / case.settings.steps * 1e6


def cold(codes: list[Code], work: Path) -> dict:
    """A first run with an empty cache, split by what it did.

    cold (derivation + code generation + JIT + run) − a run whose cache holds the
    generated source but no machine code (JIT + run) = derivation + code generation;
    that run − a warm run = JIT.
    """
    record: dict = {}
    for code in codes:
        cache = work / f"cold-{len(record)}"
        first = code.run(*SCENARIO, "--json", cache=cache)
        for machine_code in cache.rglob("*.nb[ic]"):
            machine_code.unlink()
        jit = code.run(*SCENARIO, "--json", cache=cache)
        warm_run = code.run(*SCENARIO, "--json", cache=cache)
        record[code.name] = {
            "cold_s": first["wall_s"],
            "first_stderr_line_s": first["first_line_s"],
            "derivation_and_codegen_s": first["wall_s"] - jit["wall_s"],
            "jit_s": jit["wall_s"] - warm_run["wall_s"],
            "warm_s": warm_run["wall_s"],
            "cold_peak_rss_MB": first["rss_MB"],
        }
        print(f"cold, {code.name}: {first['wall_s']:.1f} s", flush=True)
    return record


def main() -> dict:
    """Measure everything; the record (also printed as JSON)."""
    with tempfile.TemporaryDirectory(prefix="pfaffian-bench-") as folder:
        work = Path(folder)
        current = Code("current", ROOT / "src", work / "current-cache")
        codes = [baseline_code(work), current]
        started = time.perf_counter()
        results = {
            "baseline_ref": BASELINE_REF,
            "warm": warm(codes),
            "horizon": horizon(codes, work),
            "cold": cold(codes, work),
        }
        os.environ["PFAFFIAN_CACHE_DIR"] = str(current.cache)
        steady = steady_per_step()
        results["first_run"] = {
            "steady_us_per_step": steady,
            "first_loop_us_per_step": results["warm"]["current"]["loop_us_per_step_median"],
            "ratio": results["warm"]["current"]["loop_us_per_step_median"] / steady,
        }
        results["ratios_current_over_baseline"] = ratios(results, codes[0].name)
        results["bench_s"] = time.perf_counter() - started
    return results


def ratios(results: dict, baseline: str) -> dict:
    """current / baseline for every measurement taken of both."""
    out: dict = {}
    for duration, runs in results["horizon"].items():
        now, then = runs["current"], runs[baseline]
        out[f"horizon_{duration}"] = {
            "wall": now["wall_s"] / then["wall_s"],
            "cpu": now["cpu_s"] / then["cpu_s"],
            "peak_rss": now["peak_rss_MB"] / then["peak_rss_MB"],
        }
    warm_now, warm_then = results["warm"]["current"], results["warm"][baseline]
    out["warm_process"] = warm_now["process_s_median"] / warm_then["process_s_median"]
    out["warm_process_cpu"] = warm_now["cpu_s_median"] / warm_then["cpu_s_median"]
    out["warm_imports"] = warm_now["imports"]["total_s"] / warm_then["imports"]["total_s"]
    out["warm_loop_per_step"] = (
        warm_now["loop_us_per_step_median"] / warm_then["loop_us_per_step_median"]
    )
    out["cold"] = results["cold"]["current"]["cold_s"] / results["cold"][baseline]["cold_s"]
    return out


if __name__ == "__main__":
    print(json.dumps(main(), indent=2))
