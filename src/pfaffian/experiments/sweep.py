"""Monte-Carlo and parameter sweeps on Dask.

:func:`run_sweep` expands a :class:`~pfaffian.experiments.sweep_spec.SweepSpec` into cases,
skips those already stored in the output folder, and runs the rest on ``dask.distributed``:
an embedded :class:`~distributed.LocalCluster` (worker processes with one thread each) or an
existing cluster given by its scheduler address. Cases travel in batches (one task runs K
cases; :func:`split_batches`), so that scheduling costs little against the simulations and
the workers finish together; in each worker process the compiled model is loaded once
(:func:`~pfaffian.experiments.case.vehicle_model` is cached per process and on disk) and the
reference trajectory, which no sweep axis changes, is computed once per sweep and reused.

Finished batches are stored as they arrive, as Parquet part files
(:mod:`~pfaffian.experiments.sweep_store`; at most every :data:`FLUSH_INTERVAL_S`, and at
once when the run ends or is interrupted), so an interrupted sweep resumes where it stopped;
a case that diverges or raises is recorded with its status and error and does not stop the
others. At the end the parts are consolidated into ``cases.parquet`` (one row per case,
sorted by case index) and the summary is written
(:mod:`~pfaffian.experiments.sweep_report`). The table does not depend on the number of
workers or the order in which batches finish (only the wall-time columns do).

Columns of the table: ``case``, ``point``, ``sample``, ``controller``, ``key``; the settings
``kappa``, ``eps1``, ``eps2``, ``beta0``, ``tf_s``, ``Kv_1``, ``Kv_2``, ``Ke_1``, ``Ke_2``,
``uncertainty_scale`` (κ and β₀ are NaN for OPID); every uncertainty parameter (``m_l``,
``friction``, …); ``status`` (:data:`STATUSES`), ``error``, ``warning``; the metrics of
:class:`~pfaffian.sim.metrics.Metrics` flattened (``max_angle_error_rad_theta``,
``peak_torque_Nm_front``, …; NaN where undefined or the case failed); ``wall_s`` (the
integration loop) and ``case_wall_s`` (the whole case), wall times, s; ``case_cpu_s``, the
CPU time of the whole case, s (below ``case_wall_s`` when the case waited for a core).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import logging
import math
import os
import sys
import time
import uuid
import warnings
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from pfaffian.control import OptimalSlidingManifold
from pfaffian.errors import PfaffianError, SingularityError, ValidationError
from pfaffian.experiments.case import (
    Case,
    build_case,
    controlled_parts,
    run_case,
)
from pfaffian.experiments.scenario import Scenario
from pfaffian.experiments.sweep_report import write_summary
from pfaffian.experiments.sweep_spec import (
    CONTROLLER_AXES,
    CaseSpec,
    SweepSpec,
    load_sweep_spec,
    physical_check,
)
from pfaffian.experiments.sweep_store import (
    consolidate,
    prepare_folder,
    read_sweep_file,
    stored_rows,
    write_part,
    write_sweep_file,
)
from pfaffian.sim.metrics import Metrics
from pfaffian.sim.simulate import SimulationDivergedError

#: Case outcomes: ``ok``; ``diverged`` (non-finite state); ``singular`` (F or the mass
#: matrix); ``invalid`` (the case's values are out of range, e.g. a drawn negative mass);
#: ``error`` (any other exception, recorded with its type).
STATUSES = ("ok", "diverged", "singular", "invalid", "error")
#: Rough cost of one integration step and of one case's setup on this kind of machine, s
#: (only used to choose the batch size).
STEP_COST_S = 1.3e-6
CASE_COST_S = 2e-3
#: Target duration of one task, s, and the least number of tasks per worker.
TASK_TARGET_S = 1.0
TASKS_PER_WORKER = 8
#: Finished batches are stored at most this often (one part file per flush), s.
FLUSH_INTERVAL_S = 2.0
#: How long to wait for the scheduler, and for the workers of an existing cluster, s.
CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 60.0
#: Dask settings in force while :func:`dask_client` starts a local cluster. Its worker
#: processes start without Dask's default ``MALLOC_TRIM_THRESHOLD_`` (any explicit value
#: turns off glibc's adaptive mmap threshold, so every array above 128 KiB, e.g. each logged
#: series of a full-length case, is a fresh mmap: about 1600 page faults and 1 % more CPU per
#: case) and with single-threaded numeric libraries (one thread per worker, one worker per
#: core). Dask's periodic bookkeeping runs less often: the task profiler (it cannot see into
#: the compiled loop, which holds the GIL), the event-loop tick, the memory and system
#: monitors. By default they take about 4 % of a core while the cases run (scheduler, nanny
#: and client, and the worker's own threads), which the cases lose when the machine has no
#: idle core; with these settings, under 1 %.
LOCAL_CLUSTER_CONFIG: dict[str, Any] = {
    "distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None,
    "distributed.nanny.pre-spawn-environ.OMP_NUM_THREADS": 1,
    "distributed.nanny.pre-spawn-environ.MKL_NUM_THREADS": 1,
    "distributed.nanny.pre-spawn-environ.OPENBLAS_NUM_THREADS": 1,
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.worker.memory.monitor-interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
}
_TEXT_LIMIT = 1000


class SweepError(PfaffianError):
    """A sweep could not run: no workers, or the workers cannot prepare the model.

    Parameters
    ----------
    message : str
        What happened.
    """

    def __init__(self, message: str) -> None:
        super().__init__(message)


# --------------------------------------------------------------------------- one case
def flatten_metrics(metrics: Metrics) -> dict[str, Any]:
    """The metrics as flat columns (``max_angle_error_rad_theta``, ``peak_torque_Nm_front``).

    Parameters
    ----------
    metrics : Metrics
        A run's metrics.

    Returns
    -------
    dict
        Column → value (``None`` where undefined).
    """
    record = metrics.to_dict()
    record.pop("units", None)
    flat: dict[str, Any] = {}
    for name, value in record.items():
        if isinstance(value, dict):
            for part, item in value.items():
                flat[f"{name}_{part}"] = item
        else:
            flat[name] = value
    return flat


def case_identity(case: CaseSpec) -> dict[str, Any]:
    """The identifying and input columns of a case's row.

    Parameters
    ----------
    case : CaseSpec
        The case.

    Returns
    -------
    dict
        ``case``, ``point``, ``sample``, ``controller``, ``key``, the settings (pairs split
        into ``_1``/``_2``), ``uncertainty_scale`` and every uncertainty parameter.
    """
    row: dict[str, Any] = {
        "case": case.index,
        "point": case.point,
        "sample": case.sample,
        "controller": case.controller,
        "key": case.key,
    }
    for axis in CONTROLLER_AXES:
        value = case.settings[axis]
        if axis in ("Kv", "Ke"):
            row[f"{axis}_1"], row[f"{axis}_2"] = (float(v) for v in value)
        else:
            row[axis] = math.nan if value is None else float(value)
    row["uncertainty_scale"] = float(case.settings["uncertainty_scale"])
    row.update({name: float(value) for name, value in case.uncertainty.items()})
    return row


@lru_cache(maxsize=64)
def _manifold(Kv: tuple[float, ...], Ke: tuple[float, ...], tf_s: float) -> tuple[Any, tuple]:
    """The sliding manifold of some weights, and the warnings its design raised."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        manifold = OptimalSlidingManifold(np.diag(Kv), np.diag(Ke), tf_s)
        _ = manifold.K_I, manifold.K_p, manifold.K_d
    return manifold, tuple(str(w.message) for w in caught)


def _template_key(scenario: Scenario) -> str:
    values = {k: v for k, v in scenario.values.items() if k not in ("uncertainty", "controller")}
    values["variant"] = scenario.values["uncertainty"]["variant"]
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()


def derive_case(template: Case, scenario: Scenario, controller: str) -> tuple[Case, tuple]:
    """A case from a template that shares its model, reference, initial state and settings.

    Equal to :func:`~pfaffian.experiments.case.build_case` ``(scenario, controller)`` when the
    scenario differs from the template's only in ``[uncertainty]`` parameters and
    ``[controller]`` settings (what a sweep varies), without recomputing the reference
    trajectory (as costly as the run itself for the paper's scenario). Otherwise it falls
    back to :func:`~pfaffian.experiments.case.build_case`.

    Parameters
    ----------
    template : Case
        A case of the same rover, variant, reference, simulation and metric settings.
    scenario : Scenario
        The case's scenario.
    controller : str
        ``"opid"`` or ``"ors"``.

    Returns
    -------
    case : Case
        The case.
    warnings : tuple of str
        Warnings of the manifold design (cached designs replay them, so every case reports
        its own).

    Raises
    ------
    ValidationError
        For an unknown controller.
    """
    if _template_key(scenario) != _template_key(template.scenario):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            case = build_case(scenario, controller)
        return case, tuple(str(w.message) for w in caught)
    ctl = scenario.section("controller")
    manifold, notes = _manifold(tuple(ctl["Kv"]), tuple(ctl["Ke"]), float(ctl["tf_s"]))
    plant, tracker, spec = controlled_parts(
        scenario, controller, template.model, manifold, template.spec
    )
    case = dataclasses.replace(
        template,
        scenario=scenario,
        controller=controller,
        plant=plant,
        tracker=tracker,
        spec=spec,
    )
    return case, notes


_TEMPLATES: dict[str, tuple[Case, tuple[str, ...]]] = {}


def worker_template(base: Scenario, fingerprint: str) -> tuple[Case, tuple[str, ...]]:
    """The template case of a sweep in this process, and the metric columns (cached).

    The first call loads (or compiles) the model, computes the reference trajectory, and runs
    a two-step case so that the compiled loop is loaded before the first timed case.

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario.
    fingerprint : str
        Its fingerprint (the cache key).

    Returns
    -------
    template : Case
        OPID case of the base scenario.
    columns : tuple of str
        The flattened metric columns.
    """
    entry = _TEMPLATES.get(fingerprint)
    if entry is None:
        template = build_case(base, "opid")
        dt = base.values["simulation"]["dt_s"]
        tiny = base.with_changes(
            {
                "simulation": {"duration_s": 2 * dt, "log_every": 1},
                "metrics": {"steady_state_start_s": 0.0},
            }
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            _, metrics = run_case(build_case(tiny, "ors"))
        entry = (template, tuple(flatten_metrics(metrics)))
        if len(_TEMPLATES) >= 2:
            _TEMPLATES.clear()
        _TEMPLATES[fingerprint] = entry
    return entry


def _status(error: Exception) -> str:
    if isinstance(error, SimulationDivergedError):
        return "diverged"
    if isinstance(error, SingularityError):
        return "singular"
    if isinstance(error, ValidationError):
        return "invalid"
    return "error"


def run_one(
    template: Case, columns: Sequence[str], base: Scenario, case: CaseSpec
) -> dict[str, Any]:
    """Run one case and return its row; failures are recorded, never raised.

    Parameters
    ----------
    template : Case
        The sweep's template case (:func:`worker_template`).
    columns : sequence of str
        The metric columns (NaN when the case fails).
    base : Scenario
        The sweep's base scenario.
    case : CaseSpec
        The case.

    Returns
    -------
    dict
        The row (see the module docstring).
    """
    row = case_identity(case)
    row.update(status="ok", error=None, warning=None)
    row.update(dict.fromkeys(columns))
    start, cpu_start = time.perf_counter(), time.thread_time()
    notes: tuple[str, ...] = ()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ranges = base.vehicle.uncertainty_ranges
            for name in case.drawn:
                physical_check(name, case.uncertainty[name], ranges)
            scenario = base.with_changes(case.changes)
            built, notes = derive_case(template, scenario, case.controller)
            _, metrics = run_case(built)
            row.update(flatten_metrics(metrics))
        except Exception as error:  # a failing case must not stop the sweep
            row["status"] = _status(error)
            text = str(error) if row["status"] != "error" else f"{type(error).__name__}: {error}"
            row["error"] = text[:_TEXT_LIMIT]
    row["case_wall_s"] = time.perf_counter() - start
    row["case_cpu_s"] = time.thread_time() - cpu_start
    messages = list(dict.fromkeys([*notes, *(str(w.message) for w in caught)]))
    row["warning"] = "; ".join(messages)[:_TEXT_LIMIT] if messages else None
    return row


def run_batch(base: Scenario, fingerprint: str, cases: Sequence[CaseSpec]) -> list[dict[str, Any]]:
    """Run a batch of cases (the body of one Dask task).

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario.
    fingerprint : str
        Its fingerprint.
    cases : sequence of CaseSpec
        The cases.

    Returns
    -------
    list of dict
        One row per case, in the given order.
    """
    template, columns = worker_template(base, fingerprint)
    return [run_one(template, columns, base, case) for case in cases]


def warm_worker(base: Scenario, fingerprint: str) -> dict[str, Any]:
    """Prepare a worker process (model, reference, compiled loop) and report on it.

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario.
    fingerprint : str
        Its fingerprint.

    Returns
    -------
    dict
        ``pid`` and ``seconds`` spent.
    """
    start = time.perf_counter()
    worker_template(base, fingerprint)
    return {"pid": os.getpid(), "seconds": time.perf_counter() - start}


def run_in_process(spec: SweepSpec, cases: Sequence[CaseSpec] | None = None) -> list[dict]:
    """Run cases in this process with the same code as the workers (no Dask).

    The baseline of the benchmarks, and a way to debug one case.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    cases : sequence of CaseSpec, optional
        The cases (default: all of them).

    Returns
    -------
    list of dict
        The rows.
    """
    return run_batch(spec.base, spec.base_fingerprint, spec.cases if cases is None else cases)


# --------------------------------------------------------------------------- the sweep
@dataclass
class SweepSummary:
    """What a call of :func:`run_sweep` did.

    Parameters
    ----------
    out_dir : pathlib.Path
        The sweep folder.
    name : str
        The sweep's name.
    cases : int
        Cases of the sweep.
    skipped : int
        Cases already stored (not run again).
    run : int
        Cases simulated by this call.
    not_run : int
        Cases whose batch was lost (a worker died, the cluster failed); a re-run retries them.
    status_counts : dict of str to int
        Cases of the table per status.
    workers : int
        Workers used (0 when nothing had to run).
    batch_size : int or None
        Cases per task.
    wall_s : float
        Wall time of the call, s.
    startup_s : float
        Cluster start and worker preparation, s.
    execution_s : float
        From the first submitted batch to the last result, s.
    simulation_s : float
        Sum of the cases' own wall times (``case_wall_s``) of the cases run, s.
    simulation_cpu_s : float
        Sum of their CPU times (``case_cpu_s``), s.
    files : list of pathlib.Path
        Files written (table and summary).
    errors : list of str
        Batch-level failures.
    """

    out_dir: Path
    name: str
    cases: int
    skipped: int
    run: int
    not_run: int
    status_counts: dict[str, int]
    workers: int
    batch_size: int | None
    wall_s: float
    startup_s: float
    execution_s: float
    simulation_s: float
    simulation_cpu_s: float
    files: list[Path] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)

    @property
    def complete(self) -> bool:
        """Every case of the sweep has a stored row."""
        return self.not_run == 0 and sum(self.status_counts.values()) == self.cases

    @property
    def failed(self) -> int:
        """Cases of the table that did not succeed."""
        return sum(n for status, n in self.status_counts.items() if status != "ok")

    @property
    def efficiency(self) -> float | None:
        """Simulation time over worker time during the execution (1: no overhead)."""
        if not self.run or not self.workers or self.execution_s <= 0:
            return None
        return self.simulation_s / (self.execution_s * self.workers)

    def to_dict(self) -> dict[str, Any]:
        """JSON-compatible form (for ``--json``).

        Returns
        -------
        dict
            Every field, ``complete``, ``failed`` and ``efficiency``.
        """
        record = dataclasses.asdict(self)
        record["out_dir"] = str(self.out_dir)
        record["files"] = [str(p) for p in self.files]
        record.update(complete=self.complete, failed=self.failed, efficiency=self.efficiency)
        return record

    def describe(self) -> str:
        """A few lines for a person.

        Returns
        -------
        str
            Cases run, skipped and failed, statuses, timings and the folder.
        """
        statuses = ", ".join(f"{k} {v}" for k, v in self.status_counts.items()) or "none"
        lines = [
            f"sweep {self.name!r}: {self.cases} cases, {self.run} run, {self.skipped} already "
            f"stored, {self.not_run} not run",
            f"  statuses: {statuses}",
        ]
        if self.run:
            eff = self.efficiency
            lines.append(
                f"  {self.workers} worker{'s' if self.workers != 1 else ''}, batches of up to "
                f"{self.batch_size}: start-up "
                f"{self.startup_s:.1f} s, execution {self.execution_s:.1f} s "
                f"(simulation {self.simulation_s:.1f} s, CPU {self.simulation_cpu_s:.1f} s"
                + (f", efficiency {eff:.0%})" if eff is not None else ")")
            )
        lines.append(f"  wall time {self.wall_s:.1f} s; results in {self.out_dir}")
        lines.extend(f"  batch failed: {text}" for text in self.errors[:5])
        return "\n".join(lines)


def choose_batch_size(pending: int, workers: int, steps: int) -> int:
    """Cases per task: about :data:`TASK_TARGET_S` of work, at least 8 tasks per worker.

    Parameters
    ----------
    pending : int
        Cases to run.
    workers : int
        Workers available.
    steps : int
        Integration steps per case.

    Returns
    -------
    int
        The batch size (≥ 1).
    """
    estimate = steps * STEP_COST_S + CASE_COST_S
    by_time = math.ceil(TASK_TARGET_S / estimate)
    by_balance = math.ceil(pending / (TASKS_PER_WORKER * max(workers, 1)))
    return max(1, min(by_time, by_balance))


def split_batches(cases: Sequence[CaseSpec], size: int, workers: int) -> list[list[CaseSpec]]:
    """Cut the cases into batches of ``size``, smaller towards the end (guided scheduling).

    A batch holds ``min(size, ⌈remaining / (2·workers)⌉)`` cases, so the last tasks are
    single cases and the workers finish together; Dask runs tasks roughly in submission
    order.

    Parameters
    ----------
    cases : sequence of CaseSpec
        The cases, in order.
    size : int
        Largest batch.
    workers : int
        Workers that share them.

    Returns
    -------
    list of list of CaseSpec
        The batches, in order.
    """
    batches: list[list[CaseSpec]] = []
    start = 0
    while start < len(cases):
        remaining = len(cases) - start
        count = max(1, min(size, math.ceil(remaining / (2 * max(workers, 1)))))
        batches.append(list(cases[start : start + count]))
        start += count
    return batches


def _default_workers() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


@contextmanager
def dask_client(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """A ``distributed.Client``: of an existing cluster, or of an embedded local cluster.

    Parameters
    ----------
    scheduler : str or None
        Scheduler address (``tcp://host:8786``); ``None`` starts a
        :class:`~distributed.LocalCluster` of ``workers`` processes with one thread each
        (dashboard on a free port), configured with :data:`LOCAL_CLUSTER_CONFIG`. Variables
        already in this process's environment take precedence over the workers' environment
        there (Dask's rule).
    workers : int or None
        Local workers (default: the usable cores); with a scheduler, wait until this many
        workers are connected (default: one).

    Yields
    ------
    distributed.Client
        The client (closed, and the local cluster shut down, on exit).

    Raises
    ------
    ValidationError
        Naming ``scheduler`` if it cannot be reached.
    SweepError
        If no worker connects in :data:`WORKER_WAIT_S`.
    """
    import dask
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s")
        except (OSError, TimeoutError, ValueError) as error:
            raise ValidationError(
                "scheduler",
                f"cannot connect to {scheduler} ({error})",
                "the address of a running `dask scheduler`, e.g. tcp://host:8786",
            ) from None
        try:
            try:
                client.wait_for_workers(workers or 1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                raise SweepError(
                    f"fewer than {workers or 1} workers connected to {scheduler} in "
                    f"{WORKER_WAIT_S:.0f} s (start them with `dask worker {scheduler}`)"
                ) from None
            yield client
        finally:
            client.close()
        return
    with dask.config.set(LOCAL_CLUSTER_CONFIG):  # read by the servers as they start
        cluster = LocalCluster(
            n_workers=workers or _default_workers(),
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        )
    try:
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
    finally:
        cluster.close()


def _warm(client: Any, spec: SweepSpec) -> int:
    """Prepare every connected worker; return their number."""
    addresses = list(client.scheduler_info(n_workers=-1)["workers"])
    tag = uuid.uuid4().hex[:8]
    futures = [
        client.submit(
            warm_worker,
            spec.base,
            spec.base_fingerprint,
            workers=[address],
            allow_other_workers=False,
            pure=False,
            key=f"pfaffian-warm-{tag}-{i}",
        )
        for i, address in enumerate(addresses)
    ]
    for address, future in zip(addresses, futures, strict=True):
        try:
            future.result()
        except ValidationError:
            raise
        except Exception as error:
            raise SweepError(
                f"worker {address} cannot prepare the model: {type(error).__name__}: {error}"
            ) from None
    return len(addresses)


def _progress(progress: bool | Callable[[int, int], None], total: int, done: int, name: str):
    if callable(progress):
        progress(done, total)
        return lambda n, failed: progress(n, total)
    if not progress:
        return lambda n, failed: None
    from tqdm import tqdm

    bar = tqdm(
        total=total, initial=done, unit="case", desc=name, file=sys.stderr, dynamic_ncols=True
    )

    def update(n: int, failed: int) -> None:
        bar.update(n - bar.n)
        bar.set_postfix(failed=failed, refresh=False)
        if n >= total:
            bar.close()

    update.close = bar.close  # type: ignore[attr-defined]
    return update


def run_sweep(
    spec: SweepSpec | str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool | Callable[[int, int], None] = True,
    batch_size: int | None = None,
) -> SweepSummary:
    """Run a sweep (or resume it) and write its table and summary.

    Parameters
    ----------
    spec : SweepSpec or path-like
        The specification, or its TOML file.
    out_dir : path-like
        The sweep folder (created; an existing one must hold the same sweep, whose stored
        cases are skipped).
    scheduler : str, optional
        Address of a running Dask scheduler (``tcp://host:8786``); default: an embedded
        local cluster.
    workers : int, optional
        Local worker processes (default: the usable cores); with ``scheduler``, the workers
        to wait for (default: one).
    progress : bool or callable, optional
        ``True``: a progress bar on stderr; a callable: ``progress(done, total)`` after each
        batch; ``False``: silent.
    batch_size : int, optional
        Cases per task (default: the specification's ``batch_size``, else
        :func:`choose_batch_size`).

    Returns
    -------
    SweepSummary
        Cases run, skipped and failed, timings and the files written.

    Raises
    ------
    ValidationError
        For a bad specification, folder, scheduler address, worker count or batch size.
    SweepError
        If the cluster has no workers or they cannot prepare the model.
    """
    started = time.perf_counter()
    if not isinstance(spec, SweepSpec):
        spec = load_sweep_spec(Path(spec))
    for name, value in (("workers", workers), ("batch_size", batch_size)):
        if value is not None and (
            isinstance(value, bool) or not isinstance(value, int) or value < 1
        ):
            raise ValidationError(name, f"is {value!r}", "an integer ≥ 1")
    folder = prepare_folder(out_dir, spec.fingerprint)
    meta = spec.to_dict()
    previous = read_sweep_file(folder).get("last_run") if (folder / "sweep.json").exists() else None
    write_sweep_file(folder, {**meta, "last_run": previous})
    cases = spec.cases
    stored = stored_rows(folder)
    done = set(stored["key"]) if not stored.empty else set()
    pending = [case for case in cases if case.key not in done]
    skipped = len(cases) - len(pending)
    run = not_run = n_workers = 0
    size: int | None = None
    startup = execution = simulation = simulation_cpu = 0.0
    errors: list[str] = []
    if pending:
        t0 = time.perf_counter()
        update: Callable[[int, int], None] | None = None
        try:
            with dask_client(scheduler, workers) as client:
                n_workers = _warm(client, spec)
                startup = time.perf_counter() - t0
                simulation_settings = spec.base.values["simulation"]
                steps = round(simulation_settings["duration_s"] / simulation_settings["dt_s"])
                size = (
                    batch_size
                    or spec.batch_size
                    or choose_batch_size(len(pending), n_workers, steps)
                )
                update = _progress(progress, len(cases), skipped, spec.name)
                run, not_run, simulation, simulation_cpu, errors, execution = _execute(
                    client, spec, folder, pending, size, skipped, update
                )
        finally:
            getattr(update, "close", lambda: None)()
    table = consolidate(folder, [case.key for case in cases])
    counts = {s: int(n) for s, n in table["status"].value_counts().items()} if len(table) else {}
    counts = {s: counts[s] for s in STATUSES if s in counts}
    wall = time.perf_counter() - started
    last_run = (
        {
            "workers": n_workers,
            "scheduler": scheduler,
            "batch_size": size,
            "run": run,
            "skipped": skipped,
            "wall_s": wall,
            "startup_s": startup,
            "execution_s": execution,
            "simulation_s": simulation,
            "simulation_cpu_s": simulation_cpu,
        }
        if run
        else previous
    )
    meta["last_run"] = last_run
    write_sweep_file(folder, meta)
    files = [folder / "cases.parquet", *write_summary(folder, table, meta)]
    return SweepSummary(
        out_dir=folder,
        name=spec.name,
        cases=len(cases),
        skipped=skipped,
        run=run,
        not_run=not_run,
        status_counts=counts,
        workers=n_workers,
        batch_size=size,
        wall_s=time.perf_counter() - started,
        startup_s=startup,
        execution_s=execution,
        simulation_s=simulation,
        simulation_cpu_s=simulation_cpu,
        files=files,
        errors=errors,
    )


def _execute(
    client: Any,
    spec: SweepSpec,
    folder: Path,
    pending: list[CaseSpec],
    size: int,
    skipped: int,
    update: Callable[[int, int], None],
) -> tuple[int, int, float, float, list[str], float]:
    from distributed import as_completed

    batches = split_batches(pending, size, len(client.scheduler_info(n_workers=-1)["workers"]))
    tag = uuid.uuid4().hex[:8]
    start = time.perf_counter()
    futures = {}
    for batch in batches:
        digest = hashlib.sha256("".join(c.key for c in batch).encode()).hexdigest()[:12]
        name = f"part-{batch[0].index:07d}-{digest}"
        future = client.submit(
            run_batch,
            spec.base,
            spec.base_fingerprint,
            batch,
            pure=False,
            key=f"pfaffian-sweep-{tag}-{name}",
        )
        futures[future] = (name, batch)
    run = not_run = failed = 0
    simulation = simulation_cpu = 0.0
    errors: list[str] = []
    buffer: list[dict[str, Any]] = []
    flushed = time.perf_counter()

    def flush() -> None:
        nonlocal flushed
        if buffer:
            write_part(folder, buffer, f"part-{buffer[0]['case']:07d}-{uuid.uuid4().hex[:12]}")
            buffer.clear()
        flushed = time.perf_counter()

    try:
        for future in as_completed(futures):
            _, batch = futures.pop(future)
            try:
                rows = future.result()
            except Exception as error:  # a lost batch is reported and retried later
                not_run += len(batch)
                errors.append(
                    f"cases {batch[0].index}…{batch[-1].index}: {type(error).__name__}: {error}"
                )
                continue
            finally:
                future.release()
            buffer.extend(rows)
            if time.perf_counter() - flushed >= FLUSH_INTERVAL_S:
                flush()
            run += len(rows)
            failed += sum(row["status"] != "ok" for row in rows)
            simulation += sum(row["case_wall_s"] for row in rows)
            simulation_cpu += sum(row["case_cpu_s"] for row in rows)
            update(skipped + run + not_run, failed)
    finally:
        flush()  # also on Ctrl-C: every received row is kept
    return run, not_run, simulation, simulation_cpu, errors, time.perf_counter() - start
