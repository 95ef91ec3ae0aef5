"""Sweeps on Dask: a tiny sweep on local clusters, determinism, resume, failures, files.

Cases are 2 s of simulated time (2000 steps of the compiled loop, a few ms each), so the
cost is the clusters' start-up; one 2-worker cluster is shared by the module.
"""

from __future__ import annotations

import copy
import logging
import os
import shutil
from pathlib import Path

import pandas as pd
import pytest

from pfaffian.errors import ValidationError
from pfaffian.experiments import cluster as cluster_module
from pfaffian.experiments import sweep as sweep_module
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.cluster import (
    LOCAL_CLUSTER_CONFIG,
    LOW_LEVEL_LOG_LENGTH,
    SweepError,
    dask_client,
)
from pfaffian.experiments.sweep import run_sweep
from pfaffian.experiments.sweep_batches import choose_batch_size, split_batches
from pfaffian.experiments.sweep_runner import derive_case, run_in_process, worker_template
from pfaffian.experiments.sweep_spec import load_sweep_spec, parse_sweep_spec
from pfaffian.experiments.sweep_store import (
    CASES_FILE,
    load_cases,
    part_files,
    rows_frame,
    write_parquet,
    write_part,
)

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
TIMES = ["wall_s", "case_wall_s", "case_cpu_s"]

#: 2 OPID points (tf) + 4 ORS points (kappa x tf), 2 samples: 12 cases. t_f = 0.05 s makes
#: the gains so large that ORS diverges under Euler at dt = 1 ms (a physical failure).
TINY = {
    "name": "tiny",
    "scenario": "paper.toml",
    "samples": 2,
    "seed": 5,
    "duration_s": 2.0,
    "overrides": {"metrics": {"steady_state_start_s": 0.5}},
    "grid": {"controller": ["opid", "ors"], "kappa": [0.2, 0.55], "tf_s": [0.05, 10.0]},
    "distributions": {
        "m_l": {
            "kind": "truncated_normal",
            "mean": 250.0,
            "std": 30.0,
            "low": 200.0,
            "high": 300.0,
        },
        "friction": {"kind": "uniform", "low": 100.0, "high": 180.0},
    },
}


def tiny(**changes):
    raw = copy.deepcopy(TINY)
    raw.update(changes)
    return parse_sweep_spec(raw, SCENARIOS)


def comparable(table: pd.DataFrame) -> pd.DataFrame:
    return table.drop(columns=TIMES).reset_index(drop=True)


@pytest.fixture(scope="module")
def spec():
    return tiny()


@pytest.fixture(scope="module")
def warm(spec):
    """Compile (cold cache) or load the model in this process before any worker starts, so
    that workers load it from the disk cache instead of compiling it concurrently."""
    return worker_template(spec.base, spec.base_fingerprint)


@pytest.fixture(scope="module")
def cluster(warm):
    from distributed import LocalCluster

    with LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",
        silence_logs=logging.ERROR,
    ) as local:
        yield local.scheduler_address


@pytest.fixture(scope="module")
def two_worker_run(spec, cluster, tmp_path_factory):
    out = tmp_path_factory.mktemp("sweep") / "two"
    summary = run_sweep(spec, out, scheduler=cluster, workers=2, progress=False, batch_size=1)
    return out, summary


# --------------------------------------------------------------------------- running
def test_tiny_sweep_on_two_workers(two_worker_run, spec):
    out, summary = two_worker_run
    assert summary.workers == 2
    assert summary.run == len(spec.cases) == 12
    assert summary.skipped == 0 and summary.not_run == 0 and summary.complete
    table = load_cases(out)
    assert list(table["case"]) == list(range(12))
    assert list(table["key"]) == [c.key for c in spec.cases]
    assert {"kappa", "tf_s", "m_l", "friction", "status", "error", "max_position_error_m"} <= set(
        table.columns
    )
    for name in ("cases.parquet", "summary.parquet", "summary.md", "sweep.json"):
        assert (out / name).exists()
    assert part_files(out) == []
    # CPU time of the whole case: positive, not above its wall time (but for the clocks)
    assert (table["case_cpu_s"] > 0).all()
    assert (table["case_cpu_s"] <= 1.05 * table["case_wall_s"] + 1e-3).all()
    assert summary.simulation_cpu_s == pytest.approx(table["case_cpu_s"].sum())
    assert summary.to_dict()["complete"] is True
    assert "12 run" in summary.describe()


def test_diverging_case_is_recorded_and_the_others_complete(two_worker_run):
    out, summary = two_worker_run
    table = load_cases(out)
    bad = table[(table["controller"] == "ors") & (table["tf_s"] == 0.05)]
    good = table.drop(bad.index)
    assert len(bad) == 4
    assert (bad["status"] == "diverged").all()
    assert bad["error"].str.contains("diverged").all()
    assert bad["max_position_error_m"].isna().all()
    assert (good["status"] == "ok").all()
    assert good["max_position_error_m"].notna().all()
    assert summary.status_counts == {"ok": 8, "diverged": 4}
    assert summary.failed == 4
    assert "diverged" in (out / "summary.md").read_text()


def test_same_table_with_one_worker_and_in_process(two_worker_run, spec, tmp_path):
    out, _ = two_worker_run
    one = run_sweep(spec, tmp_path / "one", workers=1, progress=False)
    assert one.workers == 1 and one.run == 12
    reference = comparable(load_cases(out))
    pd.testing.assert_frame_equal(comparable(load_cases(tmp_path / "one")), reference)
    in_process = rows_frame(run_in_process(spec))
    pd.testing.assert_frame_equal(comparable(in_process), reference)


def test_rerun_skips_every_stored_case(two_worker_run, spec, tmp_path):
    out, _ = two_worker_run
    copy_dir = tmp_path / "again"
    shutil.copytree(out, copy_dir)
    before = comparable(load_cases(copy_dir))
    summary = run_sweep(spec, copy_dir, scheduler="tcp://127.0.0.1:1", progress=False)
    # nothing to run: no cluster is contacted (the address above is unreachable)
    assert summary.run == 0 and summary.skipped == 12 and summary.workers == 0
    pd.testing.assert_frame_equal(comparable(load_cases(copy_dir)), before)


def test_resume_runs_only_missing_cases(two_worker_run, spec, cluster, tmp_path):
    out, _ = two_worker_run
    full = load_cases(out)
    folder = tmp_path / "resume"
    shutil.copytree(out, folder)
    # an interrupted run: some cases consolidated, some in a part file, the rest missing
    write_parquet(full.iloc[:4], folder / CASES_FILE)
    write_part(folder, full.iloc[6:9].to_dict("records"), "part-0000006-interrupted")
    progress = []
    summary = run_sweep(
        spec, folder, scheduler=cluster, progress=lambda done, total: progress.append(done)
    )
    assert summary.skipped == 7 and summary.run == 5
    assert progress[0] == 7 and progress[-1] == 12
    pd.testing.assert_frame_equal(comparable(load_cases(folder)), comparable(full))
    assert part_files(folder) == []


def test_lost_batch_is_reported_not_stored(spec, warm, tmp_path, monkeypatch):
    from distributed import LocalCluster

    real = sweep_module.run_batch

    def flaky(payload, fingerprint, ranges):
        if any(start <= i < stop for start, stop in ranges for i in (0, 5)):
            raise RuntimeError("worker lost")
        return real(payload, fingerprint, ranges)

    monkeypatch.setattr(sweep_module, "run_batch", flaky)
    with LocalCluster(
        n_workers=1, processes=False, dashboard_address=":0", silence_logs=logging.ERROR
    ) as local:
        summary = run_sweep(
            spec,
            tmp_path / "lost",
            scheduler=local.scheduler_address,
            progress=False,
            batch_size=3,
        )
        assert summary.not_run == 6 and summary.run == 6 and not summary.complete
        assert any("worker lost" in text for text in summary.errors)
        assert len(load_cases(tmp_path / "lost")) == 6
        monkeypatch.setattr(sweep_module, "run_batch", real)
        again = run_sweep(
            spec, tmp_path / "lost", scheduler=local.scheduler_address, progress=False
        )
    assert again.run == 6 and again.complete


def test_demo_spec_runs(cluster, tmp_path):
    summary = run_sweep(SCENARIOS / "sweep-demo.toml", tmp_path / "demo", scheduler=cluster,
                        progress=False)  # fmt: skip
    assert summary.complete and summary.status_counts == {"ok": summary.cases}
    table = load_cases(tmp_path / "demo")
    ors = table[table["controller"] == "ors"].groupby("kappa")
    error = ors["max_position_error_m"].median()
    chattering = ors["chattering_rms"].median()
    # Sec. V: a smaller kappa gives a smaller error and more chattering
    assert error.is_monotonic_increasing and chattering.is_monotonic_decreasing
    opid = table.loc[table["controller"] == "opid", "max_position_error_m"].median()
    assert opid > 5 * error.max()


# --------------------------------------------------------------------------- cases
def _outcome(case):
    try:
        _, metrics = run_case(case)
    except Exception as error:
        return type(error), str(error)
    record = metrics.to_dict()
    record.pop("wall_s")
    return record


def test_derived_cases_equal_built_cases(spec, warm):
    template, _ = warm
    chosen = [spec.cases[i] for i in (0, 3, 6, 9, 11)]  # OPID, OPID, ORS diverging, ORS, ORS
    altered = spec.base.with_changes({"simulation": {"duration_s": 1.0}})
    for case in chosen:
        for base in (spec.base, altered):  # the second falls back to build_case
            scenario = base.with_changes(case.changes)
            derived, _ = derive_case(template, scenario, case.controller)
            built = build_case(scenario, case.controller)
            assert derived.settings == built.settings
            assert _outcome(derived) == _outcome(built)
    with pytest.raises(ValidationError) as info:
        derive_case(template, spec.base, "pid")
    assert info.value.field == "controller"


def test_invalid_draws_are_recorded(warm):
    spec = tiny(
        distributions={"m_l": {"kind": "normal", "mean": 0.0, "std": 100.0}},
        samples=6,
        grid={"controller": ["opid"]},
    )
    rows = pd.DataFrame(run_in_process(spec))
    negative = rows["m_l"] < 0
    assert negative.any() and (~negative).any()
    assert (rows.loc[negative, "status"] == "invalid").all()
    assert rows.loc[negative, "error"].str.startswith("distributions.m_l").all()
    assert (rows.loc[~negative, "status"] == "ok").all()
    crossed = tiny(
        distributions={"I_zl_amplitude": {"kind": "uniform", "low": 80.0, "high": 90.0}},
        grid={"controller": ["opid"]},
        samples=1,
    )
    row = run_in_process(crossed)[0]
    assert row["status"] == "invalid" and row["error"].startswith("uncertainty.I_zl_amplitude")


# --------------------------------------------------------------------------- inputs, files
def test_bad_arguments(spec, tmp_path, monkeypatch):
    monkeypatch.setattr(cluster_module, "CONNECT_TIMEOUT_S", 1.0)
    for kwargs, field in (
        ({"workers": 0}, "workers"),
        ({"workers": 1.5}, "workers"),
        ({"batch_size": 0}, "batch_size"),
    ):
        with pytest.raises(ValidationError) as info:
            run_sweep(spec, tmp_path / "x", progress=False, **kwargs)
        assert info.value.field == field
    file = tmp_path / "file"
    file.write_text("x")
    busy = tmp_path / "busy"
    busy.mkdir()
    (busy / "notes.txt").write_text("mine")
    for out in (file, busy):
        with pytest.raises(ValidationError) as info:
            run_sweep(spec, out, progress=False)
        assert info.value.field == "out"
    with pytest.raises(ValidationError) as info:
        run_sweep(spec, tmp_path / "x", scheduler="tcp://127.0.0.1:1", progress=False)
    assert info.value.field == "scheduler"


def test_folder_of_another_sweep_is_refused(two_worker_run, tmp_path):
    out, _ = two_worker_run
    folder = tmp_path / "other"
    shutil.copytree(out, folder)
    with pytest.raises(ValidationError) as info:
        run_sweep(tiny(seed=6), folder, progress=False)
    assert info.value.field == "out" and "different sweep" in str(info.value)


def test_failed_write_leaves_the_table_intact(tmp_path, monkeypatch):
    target = tmp_path / CASES_FILE
    write_parquet(pd.DataFrame({"case": [0, 1]}), target)

    def broken(self, path, **kwargs):
        Path(path).write_bytes(b"PAR1 half")
        raise OSError("disk full")

    monkeypatch.setattr(pd.DataFrame, "to_parquet", broken)
    with pytest.raises(OSError):
        write_parquet(pd.DataFrame({"case": [0, 1, 2]}), target)
    monkeypatch.undo()
    assert pd.read_parquet(target)["case"].tolist() == [0, 1]
    assert sorted(os.listdir(tmp_path)) == [CASES_FILE]


def test_split_batches(spec):
    cases = spec.cases * 10  # 120
    batches = split_batches(cases, 7, 2)
    assert [c for b in batches for c in b] == cases
    sizes = [len(b) for b in batches]
    assert max(sizes) == 7 and sizes[-3:] == [1, 1, 1]
    assert sizes == sorted(sizes, reverse=True)
    assert split_batches([], 7, 2) == []


def test_choose_batch_size():
    assert choose_batch_size(1000, 2, 120_000) == 7  # ~1 s of the paper's run per task
    assert choose_batch_size(12, 2, 2000) == 1  # at least 8 tasks per worker
    assert choose_batch_size(1000, 2, 2000) == 63
    assert choose_batch_size(1, 8, 120_000) == 1


WORKER_ENVIRONMENT = (
    "MALLOC_TRIM_THRESHOLD_",
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
)


def _worker_settings() -> dict:
    import dask

    return {
        **{name: os.environ.get(name) for name in WORKER_ENVIRONMENT},
        **{key: dask.config.get(key) for key in LOCAL_CLUSTER_CONFIG if "environ" not in key},
    }


def test_local_cluster_workers_get_the_sweep_settings(monkeypatch):
    import dask
    import distributed  # noqa: F401 (its configuration defaults)

    for name in WORKER_ENVIRONMENT:  # as in a fresh shell (other clusters set some of them)
        monkeypatch.setenv(name, "unset")
        monkeypatch.delenv(name)
    profile = dask.config.get("distributed.worker.profile.enabled")
    with dask_client(None, 1) as client:
        (settings,) = client.run(_worker_settings).values()
    assert settings == {
        "MALLOC_TRIM_THRESHOLD_": None,  # glibc's adaptive mmap threshold: no page faults
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "OPENBLAS_NUM_THREADS": "1",
        "distributed.worker.profile.enabled": False,
        "distributed.admin.tick.interval": "1s",
        "distributed.worker.memory.monitor-interval": "1s",
        "distributed.admin.system-monitor.interval": "5s",
        "distributed.worker.multiprocessing-method": "forkserver",  # SIGINT ignored, see cluster
    }
    assert dask.config.get("distributed.worker.profile.enabled") == profile  # restored


def test_message_logs_of_the_client_and_embedded_scheduler_do_not_grow_with_the_batches():
    """Each submitted batch is one message per connection; at most a few are kept (issue 12).

    With Dask's default (1000 per connection) every batch's task, scenario and cases stayed
    in the process that runs the sweep: its memory grew with the number of batches.
    """
    import dask
    import distributed  # noqa: F401 (its configuration defaults)

    default = dask.config.get("distributed.admin.low-level-log-length")
    batches = 3 * LOW_LEVEL_LOG_LENGTH
    with dask_client(None, 1) as client:
        for i in range(batches):  # one at a time, as a stream: one message each way per batch
            assert client.submit(abs, -i, pure=False).result() == i
        scheduler = client.cluster.scheduler
        streams = [client.scheduler_comm, *scheduler.stream_comms.values()]
        streams += scheduler.client_comms.values()
        logs = [len(stream.recent_message_log) for stream in streams]
        sent = sum(stream.byte_count > 0 for stream in streams)
    assert sent == len(streams) >= 3  # client → scheduler, scheduler → worker and → client
    assert max(logs) <= LOW_LEVEL_LOG_LENGTH < batches
    assert dask.config.get("distributed.admin.low-level-log-length") == default  # restored


def test_sweep_error_is_a_pfaffian_error():
    from pfaffian.errors import PfaffianError

    assert issubclass(SweepError, PfaffianError)


def test_load_sweep_spec_from_file_runs(cluster, tmp_path):
    path = tmp_path / "spec.toml"
    path.write_text(
        f'scenario = "{SCENARIOS / "paper.toml"}"\nduration_s = 1.0\n'
        "[overrides.metrics]\nsteady_state_start_s = 0.5\n"
        '[grid]\ncontroller = ["ors"]\n'
    )
    summary = run_sweep(path, tmp_path / "out", scheduler=cluster, progress=False)
    assert summary.cases == 1 and summary.status_counts == {"ok": 1}
    assert load_sweep_spec(path).fingerprint in (tmp_path / "out" / "sweep.json").read_text()
