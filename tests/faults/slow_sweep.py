"""Slowed copies of a sweep's task functions, so that a test can hit a phase of the run.

Importable by the test's ``dask scheduler`` and ``dask worker`` processes (their
``PYTHONPATH`` holds this folder): the scheduler unpickles the task graph.
"""

import time

from pfaffian.experiments.sweep_tasks import run_batch, warm_worker

PREPARE_DELAY_S = 3.0
BATCH_DELAY_S = 0.4


def slow_warm(payload, fingerprint):
    """:func:`warm_worker` after :data:`PREPARE_DELAY_S`."""
    time.sleep(PREPARE_DELAY_S)
    return warm_worker(payload, fingerprint)


def slow_batch(payload, fingerprint, ranges):
    """:func:`run_batch` after :data:`BATCH_DELAY_S`."""
    time.sleep(BATCH_DELAY_S)
    return run_batch(payload, fingerprint, ranges)


#: The case whose batch kills the worker process that runs it (:func:`dying_batch`).
DOOMED_CASE = 5


def dying_batch(payload, fingerprint, ranges):
    """:func:`run_batch`, except that a batch holding :data:`DOOMED_CASE` kills its worker."""
    import os

    if any(start <= DOOMED_CASE < stop for start, stop in ranges):
        os._exit(1)
    return run_batch(payload, fingerprint, ranges)
