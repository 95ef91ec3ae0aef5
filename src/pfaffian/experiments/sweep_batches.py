"""Cutting a sweep's cases into batches (one Dask task runs one batch).

A batch holds about :data:`TASK_TARGET_S` of work (:func:`choose_batch_size`), so that
scheduling costs little against the simulations, and batches shrink towards the end of the
sweep (guided scheduling, :func:`batch_sizes`), so that the workers finish together. The
cases arrive as a stream (:func:`stream_batches`): a sweep of any size is cut without being
held in memory.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from typing import Any, NamedTuple, TypeVar

from pfaffian.errors import ValidationError

T = TypeVar("T")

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
    """The cases of one task, as index ranges.

    Parameters
    ----------
    name : str
        ``batch-<first index>-<last index>``: unique per batch of a run.
    ranges : tuple of (int, int)
        Half-open ranges of case indices, in order.
    size : int
        The number of cases.
    """

    name: str
    ranges: tuple[tuple[int, int], ...]
    size: int

    @property
    def first(self) -> int:
        """The first case index."""
        return self.ranges[0][0]

    @property
    def last(self) -> int:
        """The last case index."""
        return self.ranges[-1][1] - 1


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


def index_ranges(indices: Sequence[int]) -> tuple[tuple[int, int], ...]:
    """Sorted indices as half-open ranges of consecutive ones.

    Parameters
    ----------
    indices : sequence of int
        Increasing indices.

    Returns
    -------
    tuple of (int, int)
        ``(start, stop)`` pairs covering exactly the indices.
    """
    ranges: list[tuple[int, int]] = []
    for index in indices:
        if ranges and ranges[-1][1] == index:
            ranges[-1] = (ranges[-1][0], index + 1)
        else:
            ranges.append((int(index), int(index) + 1))
    return tuple(ranges)


def stream_chunks(items: Iterable[T], pending: int, size: int, workers: int) -> Iterator[list[T]]:
    """Cut a stream into chunks of :func:`batch_sizes`.

    Parameters
    ----------
    items : iterable
        The items, in order (``pending`` of them; a shorter stream ends early).
    pending : int
        Their number.
    size : int
        Largest chunk.
    workers : int
        Workers that share them.

    Yields
    ------
    list
        The chunks, in order.
    """
    stream = iter(items)
    for count in batch_sizes(pending, size, workers):
        chunk = list(itertools.islice(stream, count))
        if not chunk:
            return
        yield chunk


def stream_batches(
    indices: Iterable[int], pending: int, size: int, workers: int
) -> Iterator[Batch]:
    """Cut a stream of case indices into the batches of :func:`batch_sizes`.

    Parameters
    ----------
    indices : iterable of int
        The indices of the cases to run, increasing (``pending`` of them).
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
    for chunk in stream_chunks(indices, pending, size, workers):
        ranges = index_ranges(chunk)
        yield Batch(f"batch-{ranges[0][0]:07d}-{ranges[-1][1] - 1:07d}", ranges, len(chunk))


def split_batches(items: Sequence[T], size: int, workers: int) -> list[list[T]]:
    """The batches of a list (:func:`stream_chunks` of a list).

    Parameters
    ----------
    items : sequence
        The items (cases), in order.
    size : int
        Largest batch.
    workers : int
        Workers that share them.

    Returns
    -------
    list of list
        The batches, in order.
    """
    return list(stream_chunks(items, len(items), size, workers))
