"""Streamed runs of the compiled loop: memory that does not grow with the horizon.

:func:`run_chunks` runs the generated ``closed_loop`` over the horizon in chunks of
:data:`CHUNK_STEPS` steps. Between the calls the loop's state stays in its
:class:`~pfaffian.sim.loop_layout.Workspace` (z, the low-pass state) and the metric vector
(every accumulator), so a chunked run performs the same operations on the same numbers as
one call over the whole horizon: the same trajectory at the logged steps and the same
metrics, bit for bit. Each chunk reads one window of the reference (a
:class:`~pfaffian.sim.reference.ReferenceSource` produces it on demand; the RK4 midpoints
only when RK4 runs; the next chunk's window is produced in a thread while the loop runs,
which overlaps them where the kernels release the GIL) and hands its logged rows to a
callback that streams them on (to files,
:class:`pfaffian.sim.result.ResultWriter`) or keeps them (:class:`SeriesCollector`). The
buffers are allocated once and reused, so the loop never touches fresh memory after the
first chunk.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from typing import Any, NamedTuple, Protocol

import numpy as np

from pfaffian.sim.loop_layout import (
    FloatArray,
    LoopInputs,
    LoopLogs,
    LoopSizes,
    ReferenceTables,
    Status,
    Workspace,
    make_logs,
)
from pfaffian.sim.reference import ReferenceSource, ReferenceTable

#: Steps per call of the loop: a window of the reference is ~2·CHUNK_STEPS rows (RK4),
#: ~8 MB for the rover, and the logs of a chunk CHUNK_STEPS / log_every rows.
CHUNK_STEPS = 1 << 15


class LogSink(Protocol):
    """Where the logged rows of a streamed run go, chunk by chunk, in time order.

    Parameters
    ----------
    *args, **kwargs
        None: a protocol, not instantiated.
    """

    def append(self, time: FloatArray, series: dict[str, FloatArray]) -> None:
        """Take the rows of one chunk (arrays that the caller reuses: copy to keep them).

        Parameters
        ----------
        time : numpy.ndarray
            Log times of the chunk, s.
        series : dict of str to numpy.ndarray
            The chunk's rows per series.
        """
        ...


class SeriesCollector:
    """A :class:`LogSink` that keeps every row in memory (the result of a run as today)."""

    def __init__(self) -> None:
        self.times: list[FloatArray] = []
        self.parts: list[dict[str, FloatArray]] = []

    def append(self, time: FloatArray, series: dict[str, FloatArray]) -> None:
        """Keep a copy of one chunk's rows.

        Parameters
        ----------
        time : numpy.ndarray
            Log times of the chunk, s.
        series : dict of str to numpy.ndarray
            The chunk's rows per series.
        """
        self.times.append(time.copy())
        self.parts.append({key: value.copy() for key, value in series.items()})

    def concatenated(self) -> tuple[FloatArray, dict[str, FloatArray]]:
        """All rows: the times and each series, concatenated along time.

        Returns
        -------
        tuple
            (times, series).
        """
        keys = self.parts[0].keys()
        return np.concatenate(self.times), {
            key: np.concatenate([part[key] for part in self.parts]) for key in keys
        }


class Chunk(NamedTuple):
    """One call of the loop.

    Parameters
    ----------
    first : int
        First step evaluated.
    stop : int
        The call returns after integrating to this step (``steps + 1`` for the last).
    last : int
        Last step evaluated (``stop − 1``, or ``steps`` for the last chunk).
    """

    first: int
    stop: int
    last: int


def chunks(steps: int, chunk_steps: int) -> list[Chunk]:
    """The calls that cover steps 0 … steps.

    Parameters
    ----------
    steps : int
        Steps of the run.
    chunk_steps : int
        Steps per call (≥ 1).

    Returns
    -------
    list of Chunk
        In order; the last evaluates step ``steps`` without integrating past it.

    Examples
    --------
    >>> chunks(5, 2)
    [Chunk(first=0, stop=2, last=1), Chunk(first=2, stop=4, last=3), Chunk(first=4, stop=6, last=5)]
    """
    out = []
    for first in range(0, steps + 1, max(1, chunk_steps)):
        stop = first + chunk_steps
        last = stop <= steps
        out.append(Chunk(first, stop, stop - 1) if last else Chunk(first, steps + 1, steps))
    return out


def logged_steps(chunk: Chunk, log_every: int) -> np.ndarray:
    """The steps of a chunk that the loop logs (multiples of ``log_every``).

    Parameters
    ----------
    chunk : Chunk
        The call.
    log_every : int
        Log decimation.

    Returns
    -------
    numpy.ndarray
        Step indices, in order.
    """
    start = -(-chunk.first // log_every) * log_every
    return np.arange(start, chunk.last + 1, log_every)


#: ``on_chunk(chunk, logs, rows, window, ref_step)``: the logs hold ``rows`` rows of this
#: chunk; ``window`` is its reference from its first step on, ``ref_step`` samples a step.
ChunkCallback = Callable[[Chunk, LoopLogs, int, ReferenceTable, int], None]


def run_chunks(
    closed_loop: Callable[..., Any],
    inputs: LoopInputs,
    sizes: LoopSizes,
    ws: Workspace,
    reference: ReferenceSource,
    metrics: FloatArray,
    on_chunk: ChunkCallback | None = None,
    chunk_steps: int = CHUNK_STEPS,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[Status, float]:
    """Run the compiled loop over the horizon in chunks.

    Parameters
    ----------
    closed_loop : callable
        The generated loop (``model.module.closed_loop``).
    inputs : LoopInputs
        Everything but the reference windows and the chunk's steps (filled in here).
    sizes : LoopSizes
        The model's sizes (for the logs).
    ws : Workspace
        The work arrays; the state carries over between the chunks.
    reference : ReferenceSource
        The reference at spacing dt/2: a :class:`ReferenceTable` (read as views, every
        sample) or a source producing windows (every step only, unless RK4).
    metrics : numpy.ndarray
        The metric vector (initialized by the caller), accumulated over all chunks.
    on_chunk : callable, optional
        Called after each chunk with its logs (:data:`ChunkCallback`).
    chunk_steps : int, optional
        Steps per call (rounded up to a multiple of ``inputs.log_every``).
    progress : callable, optional
        ``progress(step, steps)`` after each chunk.

    Returns
    -------
    tuple
        The loop's status (:class:`~pfaffian.sim.loop_layout.Status`; the run stops at the
        first chunk that does not finish) and its wall time, s (the loop calls only).
    """
    steps, every = inputs.steps, inputs.log_every
    chunk_steps = -(-max(1, chunk_steps) // every) * every
    ref_step = 2 if inputs.rk4 or isinstance(reference, ReferenceTable) else 1
    plan = chunks(steps, chunk_steps)
    logs = make_logs(sizes, max(logged_steps(c, every).size for c in plan))
    wall = 0.0
    status = Status.FINISHED

    def produce(chunk: Chunk) -> ReferenceTable:
        return reference.window(2 * chunk.first, 2 * min(chunk.stop, steps), 2 // ref_step)

    # the next chunk's window is produced in a thread while the loop runs this one: in
    # order and by one thread, so the same windows as produced one after the other
    with ThreadPoolExecutor(max_workers=1, thread_name_prefix="reference") as pool:
        pending = pool.submit(produce, plan[0])
        for number, chunk in enumerate(plan):
            window = pending.result()  # a window's error (a path's singular F) is raised here
            if number + 1 < len(plan):
                pending = pool.submit(produce, plan[number + 1])
            call = inputs._replace(
                reference=ReferenceTables(window.y, window.y_dot, window.y_ddot),
                ref_q=window.q, first_step=chunk.first, stop_step=chunk.stop,
                ref_step=ref_step,
            )  # fmt: skip
            if number == 0:  # compile or load the machine code outside the timed run
                closed_loop(call._replace(steps=0), ws, logs, metrics.copy())
            start = time.perf_counter()
            status = Status(closed_loop(call, ws, logs, metrics))
            wall += time.perf_counter() - start
            if status != Status.FINISHED:
                pending.cancel()
                break
            if on_chunk is not None:
                on_chunk(chunk, logs, logged_steps(chunk, every).size, window, ref_step)
            if progress is not None:
                progress(chunk.last, steps)
    return status, wall
