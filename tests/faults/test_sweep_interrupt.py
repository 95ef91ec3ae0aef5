"""Ctrl-C during ``pfaffian sweep``: one line, exit 130, stored cases intact and resumable.

The command runs in its own session on an embedded 2-worker cluster; SIGINT goes to its
whole process group, as a terminal's Ctrl-C does (the worker processes receive it too). It
is sent once the first ETA line shows that batches are coming back.
"""

from __future__ import annotations

import os
import re
import selectors
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest

from pfaffian.experiments.sweep import run_sweep
from pfaffian.experiments.sweep_progress import LARGE_SWEEP
from pfaffian.experiments.sweep_runner import run_in_process
from pfaffian.experiments.sweep_spec import load_sweep_spec
from pfaffian.experiments.sweep_store import load_cases, rows_frame, stored_cases

pytestmark = pytest.mark.slow

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
TIMES = ["wall_s", "case_wall_s", "case_cpu_s"]
SAMPLES = LARGE_SWEEP // 3 + 100  # 3 points: a "large" sweep, which reports an ETA
START_TIMEOUT_S = 180.0
PREPARING_LINE = re.compile(r"^sweep 'ctrl-c': \d+ cases to run; starting 2 local workers; ")
SIZE_LINE = re.compile(r"^sweep 'ctrl-c': \d+ cases to run \(0 of \d+ stored\), \d+ batches")
ETA_LINE = re.compile(r"^[\d.]+ cases/s: about .+ left \(\d+ of \d+ done\)$")
LAST_LINE = re.compile(r"^pfaffian: interrupted; (\d+) cases stored; rerun to resume$")


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=TIMES).reset_index(drop=True)


def _spec_file(folder: Path) -> Path:
    path = folder / "ctrl-c.toml"
    path.write_text(
        f'name = "ctrl-c"\nscenario = "{SCENARIOS / "paper.toml"}"\nsamples = {SAMPLES}\n'
        "seed = 3\nduration_s = 1.0\n[overrides.metrics]\nsteady_state_start_s = 0.5\n"
        '[grid]\ncontroller = ["opid", "ors"]\nkappa = [0.3, 0.55]\n'
        '[distributions]\nfriction = { kind = "uniform", low = 120.0, high = 160.0 }\n'
    )
    return path


def _default_sigint() -> None:
    """In the child: Ctrl-C handled even if this test runs with SIGINT ignored (nohup, a
    background job), whose disposition a child would inherit."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _lines_until(process: subprocess.Popen, pattern: re.Pattern, timeout: float) -> list[str]:
    """stderr lines up to the first one matching ``pattern`` (bounded by ``timeout``)."""
    lines: list[str] = []
    deadline = time.monotonic() + timeout
    with selectors.DefaultSelector() as selector:
        selector.register(process.stderr, selectors.EVENT_READ)
        while time.monotonic() < deadline:
            if not selector.select(timeout=max(0.0, deadline - time.monotonic())):
                break
            line = process.stderr.readline()
            if not line:
                break
            lines.append(line.rstrip("\n"))
            if pattern.match(lines[-1]):
                return lines
    raise AssertionError(f"no line like {pattern.pattern!r} in {timeout} s: {lines}")


def test_ctrl_c_stores_what_arrived_and_a_rerun_resumes(tmp_path):
    spec_path = _spec_file(tmp_path)
    spec = load_sweep_spec(spec_path)
    # every 7th row, of both runs, against the same code in this process (which also compiles
    # the model, once, for the workers to load)
    reference = comparable(rows_frame(run_in_process(spec, spec.cases[::7])))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "pfaffian.cli", "sweep", str(spec_path), "--out", str(out),
               "--workers", "2"]  # fmt: skip
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=_default_sigint,
    )  # fmt: skip
    try:
        before = _lines_until(process, ETA_LINE, START_TIMEOUT_S)
        os.killpg(process.pid, signal.SIGINT)  # the terminal's Ctrl-C: the whole group
        stdout, rest = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)
    lines = before + rest.splitlines()
    assert process.returncode == 130, lines
    assert stdout == ""
    assert PREPARING_LINE.match(lines[0]) and SIZE_LINE.match(lines[1]), lines
    assert all(ETA_LINE.match(line) for line in lines[2:-1]), lines
    stored = int(LAST_LINE.match(lines[-1]).group(1))  # one line, no Dask traceback
    assert 0 < stored < SAMPLES * 3
    assert len(stored_cases(out)) == stored

    summary = run_sweep(spec_path, out, workers=2, progress=False)
    assert summary.skipped == stored and summary.run == len(spec.cases) - stored
    assert summary.complete
    table = comparable(load_cases(out))
    assert table["key"].tolist() == [case.key for case in spec.cases]
    pd.testing.assert_frame_equal(table.iloc[::7].reset_index(drop=True), reference)
