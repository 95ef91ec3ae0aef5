"""What a running sweep tells its user: a progress bar, its size and an ETA.

:class:`Progress` forwards the count of finished cases to a progress bar on stderr (tqdm), to
a callback, or nowhere, and sends a few lines to a ``report`` callback (the command line
prints them on stderr): for a large sweep (at least :data:`LARGE_SWEEP` cases to run) its size
when it starts, and the throughput and estimated time left once the first batches are back
(:data:`ETA_AFTER_BATCHES` per worker), then every :data:`ETA_INTERVAL_S`.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from typing import Any

#: A sweep with at least this many cases to run reports its size and an ETA.
LARGE_SWEEP = 1000
#: Finished batches per worker before the first ETA, and the interval of later ones, s.
ETA_AFTER_BATCHES = 2
ETA_INTERVAL_S = 300.0

Report = Callable[[str], None]


def duration_text(seconds: float) -> str:
    """A duration for a person: ``"42 s"``, ``"7.5 min"``, ``"3.2 h"``.

    Parameters
    ----------
    seconds : float
        The duration, s.

    Returns
    -------
    str
        The text.
    """
    if seconds < 90:
        return f"{seconds:.0f} s"
    if seconds < 5400:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.1f} h"


class Progress:
    """The progress of one call of :func:`~pfaffian.experiments.sweep.run_sweep`.

    Parameters
    ----------
    progress : bool or callable
        ``True``: a progress bar on stderr; a callable: ``progress(done, total)`` on every
        update; ``False``: none.
    report : callable or None
        Receives the size and ETA lines (``None``: they are dropped).
    total : int
        Cases of the sweep.
    done : int
        Cases already stored when the call starts.
    name : str
        The sweep's name (the bar's label).
    """

    def __init__(
        self,
        progress: bool | Callable[[int, int], None],
        report: Report | None,
        total: int,
        done: int,
        name: str,
    ) -> None:
        self.total, self.initial, self.name = total, done, name
        self._callback = progress if callable(progress) else None
        self._report = report
        self._bar: Any = None
        self._large = total - done >= LARGE_SWEEP
        self._started = time.perf_counter()
        self._batches = self._workers = 0
        self._next_eta: float | None = None
        if progress is True:
            from tqdm import tqdm

            self._bar = tqdm(
                total=total, initial=done, unit="case", desc=name, file=sys.stderr,
                dynamic_ncols=True,
            )  # fmt: skip
        if self._callback is not None:
            self._callback(done, total)

    def preparing(self, workers: int | None, scheduler: str | None) -> None:
        """Report, before the cluster starts, that the workers load (or build) the model.

        Parameters
        ----------
        workers : int or None
            Workers asked for (``None``: the default).
        scheduler : str or None
            The existing cluster's scheduler (``None``: a local cluster is started).
        """
        where = (
            f"connecting to {scheduler}"
            if scheduler
            else f"starting {workers or 'one per core'} local worker"
            + ("s" if workers != 1 else "")
        )
        self.note(
            f"sweep {self.name!r}: {self.total - self.initial} cases to run; {where}; each "
            "worker loads the compiled model (a first run derives and compiles it: "
            "20 s to a minute)"
        )

    def start(self, batches: int, size: int, workers: int) -> None:
        """Report the size of a large sweep as its batches start.

        Parameters
        ----------
        batches : int
            Batches to run.
        size : int
            Largest batch.
        workers : int
            Workers.
        """
        self._started = time.perf_counter()
        self._workers = workers
        if self._large:
            self.note(
                f"sweep {self.name!r}: {self.total - self.initial} cases to run "
                f"({self.initial} of {self.total} stored), {batches} batches of up to {size} "
                f"on {workers} worker{'s' if workers != 1 else ''}"
            )

    def update(self, done: int, failed: int, batches: int = 0) -> None:
        """Cases stored (or given up) so far, of which ``failed`` did not succeed.

        Parameters
        ----------
        done : int
            Cases done, including those stored before the call.
        failed : int
            Cases run by this call that did not succeed.
        batches : int, optional
            Batches finished in this call (for the ETA).
        """
        if self._bar is not None:
            self._bar.update(done - self._bar.n)
            self._bar.set_postfix(failed=failed, refresh=False)
        if self._callback is not None:
            self._callback(done, self.total)
        self._batches = batches
        now = time.perf_counter()
        due = self._next_eta is None or now >= self._next_eta
        enough = batches >= ETA_AFTER_BATCHES * max(self._workers, 1)
        if self._large and done < self.total and enough and due:
            elapsed = now - self._started
            rate = (done - self.initial) / elapsed if elapsed > 0 else 0.0
            if rate > 0:
                self.note(
                    f"{rate:.1f} cases/s: about {duration_text((self.total - done) / rate)} "
                    f"left ({done} of {self.total} done)"
                )
            self._next_eta = now + ETA_INTERVAL_S

    def note(self, text: str) -> None:
        """Send one line to ``report`` (around the progress bar, if there is one).

        Parameters
        ----------
        text : str
            The line.
        """
        if self._report is None:
            return
        if self._bar is not None:
            self._bar.clear()
        self._report(text)
        if self._bar is not None:
            self._bar.refresh()

    def close(self) -> None:
        """Close the progress bar."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
