"""A sweep on a real cluster survives a worker killed at any moment.

Each test starts ``dask scheduler`` and two ``dask worker`` processes on 127.0.0.1 (each in
its own session), runs a 12-case sweep against them from a thread, and kills one worker's
whole process group (nanny and worker) with SIGKILL at one phase: while the workers are being
prepared, mid-execution, during the last batch. The stored table must equal a clean run's
(the same code in this process). To make the phases last long enough to be hit, the
preparation and every batch first sleep (:mod:`slow_sweep`, wrappers of the real functions).
Every wait is bounded.
"""

from __future__ import annotations

import copy
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd
import pytest
from slow_sweep import slow_batch, slow_warm

from pfaffian.experiments import sweep as sweep_module
from pfaffian.experiments.sweep import run_sweep
from pfaffian.experiments.sweep_runner import run_in_process
from pfaffian.experiments.sweep_spec import parse_sweep_spec
from pfaffian.experiments.sweep_store import load_cases, rows_frame

pytestmark = pytest.mark.slow

HERE = Path(__file__).resolve().parent
SCENARIOS = HERE.parents[1] / "scenarios"
TIMES = ["wall_s", "case_wall_s", "case_cpu_s"]
#: 1 OPID + 2 ORS points × 4 samples of 1 s each: 12 cases.
SPEC = {
    "name": "faults",
    "scenario": "paper.toml",
    "samples": 4,
    "seed": 11,
    "duration_s": 1.0,
    "overrides": {"metrics": {"steady_state_start_s": 0.5}},
    "grid": {"controller": ["opid", "ors"], "kappa": [0.3, 0.55]},
    "distributions": {"m_l": {"kind": "uniform", "low": 200.0, "high": 300.0}},
}
START_TIMEOUT_S = 90.0
RUN_TIMEOUT_S = 240.0


@pytest.fixture(scope="module")
def spec():
    return parse_sweep_spec(copy.deepcopy(SPEC), SCENARIOS)


@pytest.fixture(scope="module")
def reference(spec):
    """The clean run's table, in this process (also fills the kernel cache for the workers)."""
    return comparable(rows_frame(run_in_process(spec)))


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=TIMES).reset_index(drop=True)


def _free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


@dataclass
class Cluster:
    address: str
    observer: object
    groups: dict[str, subprocess.Popen] = field(default_factory=dict)

    def kill(self, name: str) -> None:
        """SIGKILL a worker's whole process group (its nanny and worker process)."""
        os.killpg(self.groups[name].pid, signal.SIGKILL)
        self.groups[name].wait(timeout=30)

    def busy(self, part: str) -> list[tuple[str, str]]:
        """(worker name, key) of the tasks being processed whose key contains ``part``."""
        names = {
            address: info["name"]
            for address, info in self.observer.scheduler_info(n_workers=-1)["workers"].items()
        }
        return [
            (names[address], key)
            for address, keys in self.observer.processing().items()
            if address in names and self.groups[names[address]].poll() is None  # not yet removed
            for key in keys
            if part in str(key)
        ]


@pytest.fixture
def cluster(reference, tmp_path):
    from distributed import Client

    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    module = "distributed.cli.dask_"
    commands = {
        "scheduler": [sys.executable, "-m", module + "scheduler", "--host", "127.0.0.1",
                      "--port", str(port), "--no-dashboard"],
        **{
            name: [sys.executable, "-m", module + "worker", address, "--nthreads", "1",
                   "--nworkers", "1", "--name", name, "--host", "127.0.0.1", "--no-dashboard"]
            for name in ("w0", "w1")
        },
    }  # fmt: skip
    path = os.pathsep.join(filter(None, [str(HERE), os.environ.get("PYTHONPATH")]))
    environment = {**os.environ, "PYTHONPATH": path}  # slow_sweep, for the task graph
    groups = {}
    observer = None
    try:
        for name, command in commands.items():
            log = (tmp_path / f"{name}.log").open("w")
            groups[name] = subprocess.Popen(
                command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                env=environment,
            )  # fmt: skip
        observer = Client(address, timeout=f"{START_TIMEOUT_S}s", set_as_default=False)
        observer.wait_for_workers(2, timeout=START_TIMEOUT_S)
        yield Cluster(address, observer, groups)
    finally:
        if observer is not None:
            observer.close()
        for process in groups.values():
            if process.poll() is None:
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=30)


def run_with_kill(cluster, spec, out, phase_reached, part):
    """Run the sweep in a thread; kill the worker processing a task named ``*part*`` once
    ``phase_reached(done)`` holds. Returns the summary and the (worker, key) killed."""
    done = [0]
    outcome: dict = {}

    def target():
        try:
            outcome["summary"] = run_sweep(
                spec, out, scheduler=cluster.address, workers=2, batch_size=1,
                progress=lambda n, total: done.__setitem__(0, n),
            )  # fmt: skip
        except BaseException as error:  # reported by the test
            outcome["error"] = error

    thread = threading.Thread(target=target, daemon=True)
    thread.start()
    killed = None
    deadline = time.monotonic() + RUN_TIMEOUT_S
    while killed is None and thread.is_alive() and time.monotonic() < deadline:
        busy = cluster.busy(part) if phase_reached(done[0]) else []
        if busy:
            killed = busy[0]
            cluster.kill(killed[0])
        time.sleep(0.02)
    thread.join(timeout=max(1.0, deadline - time.monotonic()))
    assert not thread.is_alive(), "the sweep did not finish after a worker was killed"
    assert "error" not in outcome, repr(outcome.get("error"))
    assert killed is not None, "the phase was not reached while a worker was busy"
    return outcome["summary"], killed


def check_complete(summary, spec, out, reference):
    assert summary.complete and summary.not_run == 0 and summary.run == len(spec.cases)
    pd.testing.assert_frame_equal(comparable(load_cases(out)), reference)


def test_worker_lost_while_workers_are_prepared(cluster, spec, reference, tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_module, "warm_worker", slow_warm)
    summary, _ = run_with_kill(cluster, spec, tmp_path / "out", lambda done: True, "pfaffian-warm")
    assert summary.workers == 2
    check_complete(summary, spec, tmp_path / "out", reference)


def test_worker_lost_mid_execution(cluster, spec, reference, tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_module, "run_batch", slow_batch)
    total = len(spec.cases)
    summary, _ = run_with_kill(
        cluster, spec, tmp_path / "out", lambda done: total // 3 <= done < total - 2,
        "pfaffian-sweep",
    )  # fmt: skip
    check_complete(summary, spec, tmp_path / "out", reference)


def test_worker_lost_during_the_last_batch(cluster, spec, reference, tmp_path, monkeypatch):
    monkeypatch.setattr(sweep_module, "run_batch", slow_batch)
    index = len(spec.cases) - 1
    last = f"-batch-{index:07d}-{index:07d}"  # the key of the last batch (one case)
    summary, _ = run_with_kill(cluster, spec, tmp_path / "out", lambda done: True, last)
    check_complete(summary, spec, tmp_path / "out", reference)


def test_every_worker_lost_gives_up_in_bounded_time(
    cluster, spec, reference, tmp_path, monkeypatch
):
    monkeypatch.setattr(sweep_module, "run_batch", slow_batch)
    monkeypatch.setattr(sweep_module, "WORKER_WAIT_S", 2.0)
    total = len(spec.cases)

    def both_killed(done):
        if total // 3 <= done and cluster.groups["w1"].poll() is None:
            cluster.kill("w1")
        return total // 3 <= done

    summary, _ = run_with_kill(cluster, spec, tmp_path / "out", both_killed, "pfaffian-sweep")
    assert not summary.complete and summary.run + summary.not_run == total
    assert any("no worker connected for 2 s" in text for text in summary.errors)
    stored = comparable(load_cases(tmp_path / "out"))
    assert len(stored) == summary.run
    expected = reference.set_index("case").loc[stored["case"]].reset_index()
    pd.testing.assert_frame_equal(stored, expected[stored.columns])
