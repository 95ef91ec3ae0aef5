"""The Dask cluster of a sweep: an embedded local cluster or an existing one.

:func:`dask_client` yields a ``distributed.Client`` of an existing cluster (given by its
scheduler address) or of an embedded :class:`~distributed.LocalCluster` of worker processes
with one thread each, started with :data:`LOCAL_CLUSTER_CONFIG` and at most
:data:`MAX_WORKERS_PER_CORE` workers per usable core (:func:`check_workers`). The local
workers ignore SIGINT: Ctrl-C in a terminal reaches the whole process group, and only the
process that runs the sweep handles it (it stores what it received and shuts the cluster
down, quietly). They are forked from multiprocessing's fork server, which is started with
SIGINT ignored (a few milliseconds, :func:`_start_fork_server`) and passes that on to every
worker; this process keeps its own Ctrl-C handling all the time, also while the workers
start.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import Any

import pfaffian.checks as checks
from pfaffian.errors import PfaffianError, ValidationError

#: How long to wait for the scheduler, and for the workers of an existing cluster, s.
CONNECT_TIMEOUT_S = 10.0
WORKER_WAIT_S = 60.0
#: Most local worker processes per usable core (more only thrash the machine).
MAX_WORKERS_PER_CORE = 4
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
    "distributed.worker.multiprocessing-method": "forkserver",
}
#: Most messages each batched stream keeps for debugging (Dask's default is 1000): the
#: scheduler keeps, per worker, the last messages it sent, and each ``compute-task`` message
#: holds its batch's task (the base scenario and every case, about 120 KB for 63 cases of the
#: paper scenario); the client keeps its last ``update-graph`` messages. With Dask's default
#: the process that runs a sweep on the embedded cluster grew by the size of every batch
#: sent until 1000 per worker were held (about 2 KB per case; 240 MB at 2 workers).
LOW_LEVEL_LOG_LENGTH = 10
#: Dask settings in force while :func:`dask_client`'s client (and an embedded cluster) runs:
#: they are read as each connection opens, also of a worker that restarts later.
CLIENT_CONFIG: dict[str, Any] = {"distributed.admin.low-level-log-length": LOW_LEVEL_LOG_LENGTH}
#: Loggers silenced while a cluster is shut down after an interruption.
_DASK_LOGGERS = ("distributed", "tornado", "asyncio")


class SweepError(PfaffianError):
    """A sweep could not run: no workers, or the workers cannot prepare the model."""


def usable_cores() -> int:
    """The cores this process may run on (its CPU affinity), at least 1.

    Returns
    -------
    int
        The number of usable cores.
    """
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def check_workers(value: Any, local: bool, field: str = "workers") -> int | None:
    """Check a worker count: an integer ≥ 1, for a local cluster at most 4 per core.

    Parameters
    ----------
    value : Any
        The count (``None``: the default).
    local : bool
        Whether the workers are started on this machine (else they are the workers to wait
        for on an existing cluster, which has no bound here).
    field : str, optional
        The name in an error (``"--workers"`` on the command line).

    Returns
    -------
    int or None
        The count.

    Raises
    ------
    ValidationError
        Naming ``field`` and the allowed range.
    """
    if value is None:
        return None
    most = MAX_WORKERS_PER_CORE * usable_cores() if local else None
    allowed = f"an integer from 1 to {most} ({MAX_WORKERS_PER_CORE} × {usable_cores()} cores)"
    return checks.whole(
        value,
        field,
        allowed if local else "an integer ≥ 1",
        lambda v: v >= 1 and (most is None or v <= most),
    )


def connected_workers(client: Any) -> list[str]:
    """The addresses of the workers connected to the client's scheduler.

    Parameters
    ----------
    client : distributed.Client
        The client.

    Returns
    -------
    list of str
        Worker addresses.
    """
    return list(client.scheduler_info(n_workers=-1)["workers"])


@contextmanager
def _sigint_ignored() -> Iterator[None]:
    """Ignore SIGINT while a process is spawned (it inherits that; see the module)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def _start_fork_server() -> None:
    """Start multiprocessing's fork server afresh, with SIGINT ignored.

    Workers forked from it inherit its SIGINT disposition (the fork server restores the
    handlers it started with in each child), so they ignore Ctrl-C while this process does
    not. They also inherit its environment, so it is started anew for every local cluster
    (a running one is stopped; workers forked from it keep running), with the environment
    Dask gives its workers before they spawn (``distributed.nanny.pre-spawn-environ``;
    variables already set here win, Dask's rule). It preloads the packages Dask preloads
    (:func:`distributed.utils.get_mp_context`). Called with :data:`LOCAL_CLUSTER_CONFIG` in
    force.
    """
    import dask
    from distributed.utils import get_mp_context

    get_mp_context()  # sets the fork server's preload (Dask's list)
    from multiprocessing import forkserver

    environ = dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {}
    for name, value in environ.items():
        if value is not None and name not in os.environ:
            os.environ[name] = str(value)
    stop = getattr(forkserver._forkserver, "_stop", None)  # private: best effort
    if stop is not None:
        with suppress(Exception):
            stop()
    with _sigint_ignored():
        forkserver.ensure_running()


def _close_quietly(closable: Any) -> None:
    """Close a client or cluster after an interruption, without Dask's log noise."""
    loggers = [logging.getLogger(name) for name in _DASK_LOGGERS]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL + 1)
    try:
        with suppress(Exception):
            closable.close()
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)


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
        there (Dask's rule). The client (and the embedded scheduler) keep only the last
        :data:`LOW_LEVEL_LOG_LENGTH` messages per connection (:data:`CLIENT_CONFIG`).
    workers : int or None
        Local workers (default: the usable cores; at most :data:`MAX_WORKERS_PER_CORE` per
        core); with a scheduler, wait until this many workers are connected (default: one).

    Yields
    ------
    distributed.Client
        The client (closed, and the local cluster shut down, on exit).

    Raises
    ------
    ValidationError
        Naming ``scheduler`` if it cannot be reached, ``workers`` if out of range.
    SweepError
        If no worker connects in :data:`WORKER_WAIT_S`.
    """
    import dask
    import distributed  # noqa: F401 - its configuration defaults, before the settings below

    # (a setting made before them would be undone with the whole "distributed" section)
    check_workers(workers, local=not scheduler)
    with dask.config.set(CLIENT_CONFIG), _connect(scheduler, workers) as client:
        yield client


@contextmanager
def _connect(scheduler: str | None, workers: int | None) -> Iterator[Any]:
    """The client of :func:`dask_client` (its parameters, exceptions; config already set)."""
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
        with _closing(client):
            try:
                client.wait_for_workers(workers or 1, timeout=WORKER_WAIT_S)
            except TimeoutError:
                raise SweepError(
                    f"fewer than {workers or 1} workers connected to {scheduler} in "
                    f"{WORKER_WAIT_S:.0f} s (start them with `dask worker {scheduler}`)"
                ) from None
            yield client
        return
    count = workers or usable_cores()
    with dask.config.set(LOCAL_CLUSTER_CONFIG):  # read as the servers start
        _start_fork_server()
        cluster = LocalCluster(
            n_workers=0,  # the workers start below, with Ctrl-C able to stop them
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.CRITICAL,  # lost batches are reported by the sweep itself
        )
        with _closing(cluster), _closing(Client(cluster)) as client:
            cluster.scale(count)
            try:
                client.wait_for_workers(count, timeout=WORKER_WAIT_S)
            except TimeoutError:
                raise SweepError(
                    f"fewer than {count} local workers started in {WORKER_WAIT_S:.0f} s"
                ) from None
            yield client


@contextmanager
def _closing(closable: Any) -> Iterator[Any]:
    """Close on exit; quietly when leaving on Ctrl-C."""
    try:
        yield closable
    except KeyboardInterrupt:
        _close_quietly(closable)
        raise
    except BaseException:
        closable.close()
        raise
    else:
        closable.close()
