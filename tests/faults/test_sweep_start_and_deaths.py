"""A sweep interrupted while its workers start, a batch that kills its worker three times,
and a sweep folder written before result folders had a manifest.

* Ctrl-C while the embedded cluster's workers are starting (the command's status line is
  out, no batch has run): exit 130, the status line and one line, no traceback, no worker
  left behind.
* A batch whose worker process dies every time it runs it: Dask gives it up after
  ``distributed.scheduler.allowed-failures`` (3) deaths (``KilledWorker``); the command ends
  with exit 1 and one error line naming the cases, every other case is stored, and a rerun
  runs only the lost batch, to the table of a clean run.
* A folder that holds exactly a sweep's files but no manifest (pfaffian before manifests, or
  :func:`~pfaffian.experiments.sweep.run_sweep` from Python) is adopted and resumed; with one
  file of a user's in it, it is refused with one line naming ``--out``.
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from slow_sweep import DOOMED_CASE, dying_batch

from pfaffian import cli
from pfaffian.experiments import sweep as sweep_module
from pfaffian.experiments.sweep_plan import plan_of
from pfaffian.experiments.sweep_runner import run_in_process
from pfaffian.experiments.sweep_spec import parse_sweep_spec
from pfaffian.experiments.sweep_store import (
    CASES_FILE,
    load_cases,
    rows_frame,
    write_parquet,
    write_sweep_file,
)
from pfaffian.folders import MANIFEST, read_manifest

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parents[1] / "scenarios"
TIMES = ["wall_s", "case_wall_s", "case_cpu_s"]
#: 1 OPID + 2 ORS points × 4 samples of 0.5 s: 12 cases.
SPEC = (
    'name = "deaths"\nscenario = "{scenario}"\nsamples = 4\nseed = 2\nduration_s = 0.5\n'
    "batch_size = 2\n[overrides.metrics]\nsteady_state_start_s = 0.25\n"
    '[grid]\ncontroller = ["opid", "ors"]\nkappa = [0.3, 0.55]\n'
    '[distributions]\nm_l = {{ kind = "uniform", low = 200.0, high = 300.0 }}\n'
)
PREPARING = re.compile(r"^sweep 'deaths': 12 cases to run; starting 2 local workers; ")
INTERRUPTED = "pfaffian: interrupted; 0 cases stored; rerun to resume"


@pytest.fixture(scope="module")
def spec_path(tmp_path_factory):
    path = tmp_path_factory.mktemp("spec") / "deaths.toml"
    path.write_text(SPEC.format(scenario=SCENARIOS / "paper.toml"))
    return path


@pytest.fixture(scope="module")
def spec(spec_path):
    import tomllib

    return parse_sweep_spec(tomllib.loads(spec_path.read_text()), spec_path.parent)


@pytest.fixture(scope="module")
def reference(spec):
    """The clean table, in this process (also fills the kernel cache for the workers)."""
    return comparable(rows_frame(run_in_process(spec)))


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=TIMES).reset_index(drop=True)


def _default_sigint() -> None:
    signal.signal(signal.SIGINT, signal.SIG_DFL)  # even if the tests run with it ignored


@pytest.mark.slow
def test_ctrl_c_while_the_workers_start(spec_path, reference, tmp_path):
    out = tmp_path / "out"
    command = [sys.executable, "-m", "pfaffian.cli", "sweep", str(spec_path), "--out", str(out),
               "--workers", "2"]  # fmt: skip
    process = subprocess.Popen(
        command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        start_new_session=True, preexec_fn=_default_sigint,
    )  # fmt: skip
    try:
        first = process.stderr.readline().rstrip("\n")  # printed just before the cluster starts
        time.sleep(0.3)
        os.killpg(process.pid, signal.SIGINT)  # the terminal's Ctrl-C: the whole group
        stdout, rest = process.communicate(timeout=60)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)
    assert PREPARING.match(first), first
    assert process.returncode == 130, rest
    assert rest.splitlines() == [INTERRUPTED]  # one line, no traceback
    assert stdout == ""
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:  # no worker (or fork server) left behind in its group
        try:
            os.killpg(process.pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.2)
    else:
        raise AssertionError("processes of the interrupted sweep are still running")


@pytest.mark.slow
def test_a_batch_that_kills_its_worker_three_times(spec_path, spec, reference, tmp_path,
                                                   monkeypatch, capsys):  # fmt: skip
    out = tmp_path / "out"
    monkeypatch.setattr(sweep_module, "run_batch", dying_batch)
    arguments = ["sweep", str(spec_path), "--out", str(out), "--workers", "2"]
    assert cli.main(arguments) == 1
    lines = capsys.readouterr().err.splitlines()
    doomed = (DOOMED_CASE - DOOMED_CASE % 2, DOOMED_CASE - DOOMED_CASE % 2 + 1)
    last = re.compile(
        rf"^pfaffian: error: 2 cases not run \(cases {doomed[0]}…{doomed[1]}: KilledWorker: .*\);"
        r" 10 cases stored; rerun to resume$"
    )
    assert last.match(lines[-1]), lines
    assert not any("Traceback" in line for line in lines)
    stored = load_cases(out)
    assert sorted(stored["case"]) == [i for i in range(12) if i not in doomed]
    expected = reference[~reference["case"].isin(doomed)].reset_index(drop=True)
    pd.testing.assert_frame_equal(comparable(stored), expected)

    monkeypatch.undo()
    assert cli.main(arguments) == 0  # resumes: only the lost batch runs
    assert "2 run, 10 already stored" in capsys.readouterr().err
    pd.testing.assert_frame_equal(comparable(load_cases(out)), reference)


def _earlier_sweep_folder(spec, folder: Path) -> None:
    """A sweep folder as pfaffian wrote it before manifests (or run_sweep does)."""
    folder.mkdir()
    write_sweep_file(folder, {**plan_of(spec).meta, "last_run": None})
    write_parquet(rows_frame(run_in_process(spec)), folder / CASES_FILE)


def test_an_earlier_sweep_folder_is_adopted_and_resumed(spec_path, spec, tmp_path, capsys):
    out = tmp_path / "earlier"
    _earlier_sweep_folder(spec, out)
    assert cli.main(["sweep", str(spec_path), "--out", str(out)]) == 0
    err = capsys.readouterr().err
    assert f"pfaffian: {out} is a sweep folder of an earlier pfaffian (no manifest): adopted" in err
    assert "0 run, 12 already stored" in err
    manifest = read_manifest(out)
    assert manifest["command"] == "sweep" and CASES_FILE in manifest["files"]


def test_an_earlier_sweep_folder_with_a_users_file_is_refused(spec_path, spec, tmp_path, capsys):
    out = tmp_path / "earlier"
    _earlier_sweep_folder(spec, out)
    (out / "notes.txt").write_text("mine")
    before = sorted(p.name for p in out.iterdir())
    assert cli.main(["sweep", str(spec_path), "--out", str(out)]) == 2
    lines = capsys.readouterr().err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("pfaffian: error: --out: "), lines
    assert f"holds no {MANIFEST}" in lines[0]
    assert sorted(p.name for p in out.iterdir()) == before
