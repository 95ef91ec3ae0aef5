"""The size and ETA lines of a large sweep, and the progress callback."""

from __future__ import annotations

from pfaffian.experiments import sweep_progress
from pfaffian.experiments.sweep_progress import LARGE_SWEEP, Progress, duration_text


def test_large_sweep_reports_its_size_then_an_eta(monkeypatch):
    clock = iter([0.0, 100.0, 110.0, 120.0, 200.0, 500.0])
    monkeypatch.setattr(sweep_progress.time, "perf_counter", lambda: next(clock))
    lines, calls = [], []
    shown = Progress(lambda done, total: calls.append(done), lines.append, 3000, 1000, "big")
    shown.start(batches=40, size=63, workers=2)  # t = 100 s
    assert lines == ["sweep 'big': 2000 cases to run (1000 of 3000 stored), 40 batches of up to "
                     "63 on 2 workers"]  # fmt: skip
    shown.update(1100, 0, batches=3)  # t = 110 s, fewer than 2 batches per worker: no ETA
    assert len(lines) == 1
    shown.update(1200, 1, batches=4)  # t = 120 s: 200 cases in 20 s
    assert lines[1] == "10.0 cases/s: about 3.0 min left (1200 of 3000 done)"
    shown.update(1500, 1, batches=9)  # t = 200 s: the next ETA only after ETA_INTERVAL_S
    shown.update(2900, 1, batches=30)  # t = 500 s
    assert lines[2:] == ["4.8 cases/s: about 21 s left (2900 of 3000 done)"]  # 1900 in 400 s
    assert calls == [1000, 1100, 1200, 1500, 2900]
    shown.close()


def test_small_sweep_says_nothing():
    lines = []
    shown = Progress(False, lines.append, LARGE_SWEEP - 1, 0, "small")
    shown.start(batches=10, size=1, workers=2)
    shown.update(LARGE_SWEEP - 2, 0, batches=9)
    assert lines == []


def test_duration_text():
    assert [duration_text(s) for s in (42, 450, 4 * 3600)] == ["42 s", "7.5 min", "4.0 h"]
