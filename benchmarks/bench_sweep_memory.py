"""The memory of the process that runs a large sweep (issue 12: < 300 MB for 300 000 cases).

Runs ``pfaffian sweep`` on a 300 000-case specification (the paper scenario shortened to
10 s, OPID and ORS at two κ, ``samples = 100000``) on an embedded cluster of two workers,
samples the resident memory (VmRSS) of the ``pfaffian`` process every 5 s – it holds the
client and, for the embedded cluster, the scheduler; the workers are other processes – and
interrupts it with SIGINT to its process group (as Ctrl-C does) after ``--seconds``.
Reported: the samples, the lines the command printed, its exit status and the cases stored.

Run::

    PYTHONPATH=src python benchmarks/bench_sweep_memory.py --seconds 150
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pfaffian.experiments.sweep_store import stored_cases

SCENARIO = Path(__file__).resolve().parents[1] / "scenarios" / "paper.toml"
SPEC = f"""name = "big"
scenario = "{SCENARIO}"
samples = 100000
seed = 1
duration_s = 10.0
[overrides.metrics]
steady_state_start_s = 5.0
[grid]
controller = ["opid", "ors"]
kappa = [0.3, 0.55]
[distributions]
m_l = {{ kind = "truncated_normal", mean = 250.0, std = 25.0, low = 200.0, high = 300.0 }}
friction = {{ kind = "uniform", low = 120.0, high = 160.0 }}
"""


def rss_mb(pid: int) -> float | None:
    """The resident memory of a process, MB (None once it has ended)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    except FileNotFoundError:
        return None
    return None


def measure(seconds: float, every: float = 5.0) -> dict:
    with tempfile.TemporaryDirectory(prefix="bench-sweep-memory-") as folder:
        spec = Path(folder) / "big.toml"
        spec.write_text(SPEC)
        out = Path(folder) / "out"
        command = [sys.executable, "-m", "pfaffian.cli", "sweep", str(spec), "--out", str(out),
                   "--workers", "2"]  # fmt: skip
        with (Path(folder) / "stderr").open("w+") as err:
            process = subprocess.Popen(
                command,
                stdout=subprocess.DEVNULL,
                stderr=err,
                start_new_session=True,
                preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
            )  # SIGINT handled even if this script runs with it ignored
            start, samples = time.monotonic(), []
            while time.monotonic() - start < seconds and process.poll() is None:
                samples.append((round(time.monotonic() - start), rss_mb(process.pid)))
                time.sleep(every)
            os.killpg(process.pid, signal.SIGINT)
            process.wait(timeout=120)
            err.seek(0)
            lines = err.read().splitlines()
        stored = len(stored_cases(out))
    peak = max(mb for _, mb in samples if mb is not None)
    return {
        "seconds": seconds,
        "rss_mb": samples,
        "peak_rss_mb": peak,
        "exit_status": process.returncode,
        "stderr": lines,
        "stored": stored,
        "load_average": os.getloadavg(),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=150.0, help="run time before Ctrl-C")
    args = parser.parse_args()
    print(json.dumps(measure(args.seconds), indent=2))


if __name__ == "__main__":
    main()
