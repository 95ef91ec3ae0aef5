"""Monte-Carlo and parameter sweeps on Dask: the orchestration.

:func:`run_sweep` expands a :class:`~pfaffian.experiments.sweep_spec.SweepSpec` into cases,
skips those already stored in the output folder, and runs the rest on ``dask.distributed``
(:mod:`~pfaffian.experiments.cluster`: an embedded local cluster or an existing one). This process
only orchestrates: it knows the sweep as a :class:`~pfaffian.experiments.sweep_plan.SweepPlan`
(size, fingerprints, the pickled specification; a specification file is validated in a child
process), submits batches of case *indices* as a stream
(:mod:`~pfaffian.experiments.sweep_batches`; a worker builds each case from its index and runs
it, :func:`~pfaffian.experiments.sweep_tasks.run_batch`), with at most
:data:`IN_FLIGHT_PER_WORKER` batches per worker submitted and not yet received, and stores the
rows with pyarrow. It imports neither sympy, scipy, pandas nor matplotlib while the sweep
runs, and its memory does not grow with the number of cases.

No step waits on one particular worker. The workers are prepared (model loaded, reference
computed) by one task per worker that may run on any worker; when a worker is lost, at any
moment, the scheduler runs its batches again on the others (Dask's own rescheduling; a batch
whose workers died more than ``distributed.scheduler.allowed-failures`` times is reported as
not run and runs again on the next call). Waits poll the cluster: without a connected worker
for :data:`~pfaffian.experiments.cluster.WORKER_WAIT_S` the call gives up the rest (reported,
stored cases kept).

Finished batches are stored as they arrive, as Parquet part files
(:mod:`~pfaffian.experiments.sweep_store`; at most every :data:`FLUSH_INTERVAL_S`, and at
once when the run ends or is interrupted), so an interrupted sweep resumes where it stopped;
Ctrl-C raises :class:`SweepInterrupted` (a ``KeyboardInterrupt`` that says how many cases
are stored) after the cluster is shut down without Dask's noise. At the end the parts are
consolidated into ``cases.parquet`` (one row per case, sorted by case index; its columns are
listed in :mod:`~pfaffian.experiments.sweep_runner`) and the summary is written
(:mod:`~pfaffian.experiments.sweep_report`). The table does not depend on the number of
workers, on lost workers or on the order in which batches finish (only the wall-time
columns do).
"""

from __future__ import annotations

import dataclasses
import os
import time
import uuid
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pfaffian.errors import ValidationError
from pfaffian.experiments.cluster import (
    WORKER_WAIT_S,
    SweepError,
    check_workers,
    connected_workers,
    dask_client,
)
from pfaffian.experiments.sweep_batches import (
    Batch,
    batch_sizes,
    check_batch_size,
    choose_batch_size,
    stream_batches,
)
from pfaffian.experiments.sweep_plan import SweepPlan, plan_file, plan_of
from pfaffian.experiments.sweep_progress import Progress, Report
from pfaffian.experiments.sweep_store import (
    consolidate,
    load_cases,
    prepare_folder,
    read_sweep_file,
    stored_cases,
    write_part,
    write_sweep_file,
)
from pfaffian.experiments.sweep_tasks import STATUSES, run_batch, warm_worker

if TYPE_CHECKING:
    from pfaffian.experiments.sweep_spec import SweepSpec

__all__ = ["SweepError", "SweepInterrupted", "SweepSummary", "run_sweep"]

#: Finished batches are stored at most this often (one part file per flush), s.
FLUSH_INTERVAL_S = 2.0
#: Columns of the table that the summary does not read (not loaded for it).
SUMMARY_UNUSED = ("key", "warning")
#: Batches submitted and not yet received, per worker (at least 4 in all).
IN_FLIGHT_PER_WORKER = 3
#: How often a wait looks for finished tasks, and how often it checks the workers, s.
POLL_S = 0.05
WATCH_S = 1.0
#: How long to wait for a finished batch's rows to arrive before waiting for it again, s.
GATHER_TIMEOUT_S = 30.0


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl-C during a sweep, after its received rows were stored.

    Parameters
    ----------
    stored : int
        Cases of the sweep stored in its folder (a rerun resumes after them).
    """

    def __init__(self, stored: int) -> None:
        self.stored = stored
        super().__init__(f"interrupted; {stored} cases stored; rerun to resume")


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


@dataclass
class Execution:
    """What the batches of one call did.

    Parameters
    ----------
    run : int
        Cases whose rows were received.
    failed : int
        Of those, cases that did not succeed.
    batches : int
        Batches received or given up.
    simulation_s, simulation_cpu_s : float
        Sums of the cases' ``case_wall_s`` and ``case_cpu_s``, s.
    execution_s : float
        From the first submitted batch to the last result, s.
    errors : list of str
        Batch-level failures (batches given up; a rerun runs them).
    """

    run: int = 0
    failed: int = 0
    batches: int = 0
    simulation_s: float = 0.0
    simulation_cpu_s: float = 0.0
    execution_s: float = 0.0
    errors: list[str] = field(default_factory=list)

    def add(self, rows: list[dict[str, Any]]) -> None:
        """Count the rows of one received batch.

        Parameters
        ----------
        rows : list of dict
            The rows.
        """
        self.batches += 1
        self.run += len(rows)
        self.failed += sum(row["status"] != "ok" for row in rows)
        self.simulation_s += sum(row["case_wall_s"] for row in rows)
        self.simulation_cpu_s += sum(row["case_cpu_s"] for row in rows)


class _PartWriter:
    """Received rows, stored as one part file per flush (:data:`FLUSH_INTERVAL_S`)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder
        self.rows: list[dict[str, Any]] = []
        self.stored = 0
        self._flushed = time.perf_counter()

    def add(self, rows: list[dict[str, Any]]) -> None:
        self.rows.extend(rows)
        self.flush_if_due()

    def flush_if_due(self) -> None:
        if time.perf_counter() - self._flushed >= FLUSH_INTERVAL_S:
            self.flush()

    def flush(self) -> None:
        if self.rows:
            name = f"part-{self.rows[0]['case']:07d}-{uuid.uuid4().hex[:12]}"
            write_part(self.folder, self.rows, name)
            self.stored += len(self.rows)
            self.rows = []
        self._flushed = time.perf_counter()


class _Watch:
    """Bounds every wait on the cluster: gives up without a worker for ``WORKER_WAIT_S``."""

    def __init__(self, client: Any, idle: Callable[[], None] = lambda: None) -> None:
        self.client, self.idle = client, idle
        self._checked = self._seen = time.perf_counter()

    def finished(self, pending: Any) -> list[Any]:
        """The futures of an ``as_completed`` that are done, waiting until there is one."""
        while True:
            ready = pending.next_batch(block=False)
            if ready:
                return ready
            self.idle()
            now = time.perf_counter()
            if now - self._checked >= WATCH_S:
                self._checked = now
                if connected_workers(self.client):
                    self._seen = now
                elif now - self._seen > WORKER_WAIT_S:
                    raise SweepError(f"no worker connected for {WORKER_WAIT_S:.0f} s")
            time.sleep(POLL_S)


def _prepare(client: Any, plan: SweepPlan) -> int:
    """Prepare the connected workers (one task each, which any worker may run).

    Returns
    -------
    int
        The number of workers connected when the preparation started.

    Raises
    ------
    ValidationError
        If the model cannot be built from the user's input.
    SweepError
        If a worker fails to prepare it, or no worker is left.
    """
    from distributed import as_completed

    addresses = connected_workers(client)
    tag = uuid.uuid4().hex[:8]
    futures = [
        client.submit(
            warm_worker,
            plan.payload,
            plan.fingerprint,
            workers=[address],
            allow_other_workers=True,  # a lost worker's preparation runs elsewhere (cached)
            pure=False,
            key=f"pfaffian-warm-{tag}-{i}",
        )
        for i, address in enumerate(addresses)
    ]
    pending, watch = as_completed(futures), _Watch(client)
    while not pending.is_empty():
        for future in watch.finished(pending):
            try:
                future.result()
            except ValidationError:
                raise
            except Exception as error:
                raise SweepError(
                    f"a worker cannot prepare the model: {type(error).__name__}: {error}"
                ) from None
            finally:
                future.release()
    return len(addresses)


def _execute(
    client: Any,
    plan: SweepPlan,
    batches: Iterator[Batch],
    limit: int,
    writer: _PartWriter,
    update: Callable[[Execution], None],
) -> Execution:
    """Submit the batches as a stream (at most ``limit`` in flight) and store their rows."""
    from distributed import as_completed

    tag = uuid.uuid4().hex[:8]
    done = Execution()
    in_flight: dict[Any, Batch] = {}
    pending = as_completed()
    watch = _Watch(client, idle=writer.flush_if_due)
    start = time.perf_counter()

    def submit() -> None:
        while len(in_flight) < limit and (batch := next(batches, None)) is not None:
            future = client.submit(
                run_batch,
                plan.payload,
                plan.fingerprint,
                batch.ranges,
                pure=False,
                key=f"pfaffian-sweep-{tag}-{batch.name}",
            )
            in_flight[future] = batch
            pending.add(future)

    try:
        submit()
        while in_flight:
            try:
                finished = watch.finished(pending)
            except SweepError as error:  # no worker left: the rest runs on the next call
                done.errors.append(f"{error}; the remaining cases were not run")
                break
            for future in finished:
                try:
                    rows = future.result(timeout=GATHER_TIMEOUT_S)
                except TimeoutError:  # its data was lost with a worker and is recomputed
                    pending.add(future)
                    continue
                except Exception as error:  # given up: reported, run again on the next call
                    batch = in_flight.pop(future)
                    future.release()
                    done.batches += 1
                    done.errors.append(
                        f"cases {batch.first}…{batch.last}: {type(error).__name__}: {error}"
                    )
                    continue
                in_flight.pop(future)
                future.release()
                writer.add(rows)
                done.add(rows)
                update(done)
            submit()
    finally:
        for future in in_flight:
            future.release()
        writer.flush()  # also on Ctrl-C: every received row is kept
        done.execution_s = time.perf_counter() - start
    return done


def run_sweep(
    spec: SweepSpec | str | os.PathLike[str],
    out_dir: str | os.PathLike[str],
    scheduler: str | None = None,
    workers: int | None = None,
    progress: bool | Callable[[int, int], None] = True,
    batch_size: int | None = None,
    report: Report | None = None,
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
        Local worker processes (default: the usable cores; at most 4 per core); with
        ``scheduler``, the workers to wait for (default: one).
    progress : bool or callable, optional
        ``True``: a progress bar on stderr; a callable: ``progress(done, total)`` after each
        batch; ``False``: silent.
    batch_size : int, optional
        Cases per task (default: the specification's ``batch_size``, else
        :func:`~pfaffian.experiments.sweep_batches.choose_batch_size`).
    report : callable, optional
        Receives a few lines for a person: a large sweep's size and ETA
        (:mod:`~pfaffian.experiments.sweep_progress`).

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
    SweepInterrupted
        On Ctrl-C, after the received rows are stored and the cluster is shut down.
    """
    started = time.perf_counter()
    check_workers(workers, local=scheduler is None)
    check_batch_size(batch_size)
    plan = plan_file(spec) if isinstance(spec, (str, os.PathLike)) else plan_of(spec)
    folder = prepare_folder(out_dir, plan.fingerprint)
    meta = dict(plan.meta)
    previous = read_sweep_file(folder).get("last_run") if (folder / "sweep.json").exists() else None
    write_sweep_file(folder, {**meta, "last_run": previous})
    total = plan.cases
    done = np.zeros(total, dtype=bool)
    indices = stored_cases(folder)
    done[indices[(indices >= 0) & (indices < total)]] = True
    skipped = int(done.sum())
    pending = total - skipped
    n_workers = 0
    size: int | None = None
    startup = 0.0
    execution = Execution()
    if pending:
        t0 = time.perf_counter()
        writer = _PartWriter(folder)
        shown = Progress(progress, report, total, skipped, plan.name)
        shown.preparing(workers, scheduler)
        try:
            with dask_client(scheduler, workers) as client:
                n_workers = _prepare(client, plan)
                startup = time.perf_counter() - t0
                size = (
                    batch_size
                    or plan.batch_size
                    or choose_batch_size(pending, n_workers, plan.steps)
                )
                shown.start(sum(1 for _ in batch_sizes(pending, size, n_workers)), size, n_workers)
                todo = (int(i) for i in np.flatnonzero(~done))
                del indices
                execution = _execute(
                    client,
                    plan,
                    stream_batches(todo, pending, size, n_workers),
                    max(4, IN_FLIGHT_PER_WORKER * n_workers),
                    writer,
                    lambda e: shown.update(skipped + e.run, e.failed, e.batches),
                )
        except KeyboardInterrupt:
            raise SweepInterrupted(skipped + writer.stored) from None
        finally:
            shown.close()
    not_run = pending - execution.run
    counts = consolidate(folder, total)
    counts = {s: counts[s] for s in STATUSES if s in counts}
    wall = time.perf_counter() - started
    last_run = (
        {
            "workers": n_workers,
            "scheduler": scheduler,
            "batch_size": size,
            "run": execution.run,
            "skipped": skipped,
            "wall_s": wall,
            "startup_s": startup,
            "execution_s": execution.execution_s,
            "simulation_s": execution.simulation_s,
            "simulation_cpu_s": execution.simulation_cpu_s,
        }
        if execution.run
        else previous
    )
    meta["last_run"] = last_run
    write_sweep_file(folder, meta)
    from pfaffian.experiments.sweep_report import write_summary  # pandas: after the run

    table = load_cases(folder, exclude=SUMMARY_UNUSED)
    files = [folder / "cases.parquet", *write_summary(folder, table, meta)]
    del table
    return SweepSummary(
        out_dir=folder,
        name=plan.name,
        cases=total,
        skipped=skipped,
        run=execution.run,
        not_run=not_run,
        status_counts=counts,
        workers=n_workers,
        batch_size=size,
        wall_s=time.perf_counter() - started,
        startup_s=startup,
        execution_s=execution.execution_s,
        simulation_s=execution.simulation_s,
        simulation_cpu_s=execution.simulation_cpu_s,
        files=files,
        errors=execution.errors,
    )
