"""Cutting a sweep's cases into batches (one Dask task runs one batch).

A batch holds about :data:`TASK_TARGET_S` of work (:func:`choose_batch_size`), so that
scheduling costs little against the simulations, and batches shrink towards the end of the
sweep (guided scheduling, :func:`batch_sizes`), so that the workers finish together. The
cases arrive as a stream (:func:`stream_batches`): a sweep of any size is cut without being
held in memory.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any, NamedTuple

from pfaffian.errors import ValidationError
from pfaffian.experiments.sweep_spec import CaseSpec

#: Rough cost of one integration step and of one case's setup on this kind of machine, s
#: (only used to choose the batch size).
STEP_COST_S = 1.3e-6
CASE_COST_S = 2e-3
#: Target duration of one task, s, and the least number of tasks per worker.
TASK_TARGET_S = 1.0
TASKS_PER_WORKER = 8
#: Largest batch a user may ask for (as in a specification's ``batch_size``).
MAX_BATCH_SIZE = 100_000


class Batch(NamedTuple):
    """The cases of one task.

    Parameters
    ----------
    name : str
        ``part-<first index>-<hash of the keys>``: unique per batch, the same on every run.
    cases : tuple of CaseSpec
        The cases, in index order.
    """

    name: str
    cases: tuple[CaseSpec, ...]


def check_batch_size(value: Any, field: str = "batch_size") -> int | None:
    """Check a batch size: ``None`` (chosen) or an integer from 1 to :data:`MAX_BATCH_SIZE`.

    Parameters
    ----------
    value : Any
        The batch size.
    field : str, optional
        The name in an error (``"--batch-size"`` on the command line).

    Returns
    -------
    int or None
        The batch size.

    Raises
    ------
    ValidationError
        Naming ``field`` and the allowed range.
    """
    if value is not None and (
        isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_BATCH_SIZE
    ):
        raise ValidationError(field, f"is {value!r}", f"an integer from 1 to {MAX_BATCH_SIZE}")
    return value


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


def batch_sizes(pending: int, size: int, workers: int) -> Iterator[int]:
    """The sizes of the batches of ``pending`` cases (guided scheduling).

    A batch holds ``min(size, ⌈remaining / (2·workers)⌉)`` cases, so the last tasks are
    single cases and the workers finish together; Dask runs tasks roughly in submission
    order.

    Parameters
    ----------
    pending : int
        Cases to cut.
    size : int
        Largest batch.
    workers : int
        Workers that share them.

    Yields
    ------
    int
        Batch sizes, in order (they sum to ``pending``).
    """
    remaining = pending
    while remaining > 0:
        count = max(1, min(size, math.ceil(remaining / (2 * max(workers, 1)))))
        yield count
        remaining -= count


def stream_batches(
    cases: Iterable[CaseSpec], pending: int, size: int, workers: int
) -> Iterator[Batch]:
    """Cut a stream of cases into batches of :func:`batch_sizes`.

    Parameters
    ----------
    cases : iterable of CaseSpec
        The cases to run, in order (``pending`` of them; a shorter stream ends early).
    pending : int
        Their number.
    size : int
        Largest batch.
    workers : int
        Workers that share them.

    Yields
    ------
    Batch
        The batches, in order.
    """
    stream = iter(cases)
    for count in batch_sizes(pending, size, workers):
        chunk = tuple(itertools.islice(stream, count))
        if not chunk:
            return
        digest = hashlib.sha256("".join(c.key for c in chunk).encode()).hexdigest()[:12]
        yield Batch(f"part-{chunk[0].index:07d}-{digest}", chunk)


def split_batches(cases: Sequence[CaseSpec], size: int, workers: int) -> list[list[CaseSpec]]:
    """The batches of a list of cases (:func:`stream_batches` of a list).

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
    return [list(b.cases) for b in stream_batches(cases, len(cases), size, workers)]
