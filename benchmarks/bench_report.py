"""Size and load time of the report page of the paper run (issue 18: < 5 MB, < 2 s).

Usage::

    python benchmarks/bench_report.py [RESULT_FOLDER]

Without a folder it first runs ``pfaffian compare scenarios/paper.toml`` (full 120 s) into
a temporary folder. It writes ``report.html``, then loads it ``LOADS`` times in headless
Chromium (Debian's, fresh profile each time) and reports, as medians: the time to first
contentful paint (the browser's ``paint`` timing) and the time until the plots exist
(Bokeh's document with the slider is built), both from navigation start, and the page's
size; and the same for a baseline page with one empty plot and the slider (Bokeh's own
start-up on this machine, measured in the same run). Results go to
``benchmarks/results_report.json``.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from pfaffian.report.browser import BUILT_JS, CHROMIUM_FLAGS

ROOT = Path(__file__).resolve().parent.parent
LOADS = 5


def load_times(page_path: Path) -> list[tuple[float, float]]:
    """(first contentful paint, plots built) in ms from navigation start, per load."""
    from playwright.sync_api import sync_playwright

    times = []
    with sync_playwright() as playwright:
        for _ in range(LOADS):
            with tempfile.TemporaryDirectory() as profile:
                context = playwright.chromium.launch_persistent_context(
                    profile,
                    executable_path="/usr/bin/chromium",
                    args=list(CHROMIUM_FLAGS),
                    headless=True,
                    viewport={"width": 1400, "height": 1000},
                )
                page = context.new_page()
                page.goto(page_path.as_uri())
                page.wait_for_function(BUILT_JS, timeout=60_000)
                built = page.evaluate("() => performance.now()")
                paint = page.evaluate(
                    "() => performance.getEntriesByName('first-contentful-paint')[0].startTime"
                )
                times.append((float(paint), float(built)))
                context.close()
    return times


def _baseline_page(folder: Path) -> Path:
    """The same page machinery with one empty plot and the slider: Bokeh's own start-up."""
    from bokeh.layouts import column
    from bokeh.models import Slider
    from bokeh.plotting import figure

    from pfaffian.report.html import page

    plots = column(Slider(start=0, end=1, value=0, step=0.1, name="time_slider"), figure())
    path = folder / "baseline.html"
    path.write_text(page("baseline", "one empty plot", [], plots))
    return path


def main() -> int:
    from pfaffian.report import write_report

    with tempfile.TemporaryDirectory() as scratch:
        if len(sys.argv) > 1:
            folder = Path(sys.argv[1])
        else:
            folder = Path(scratch) / "paper"
            subprocess.run(
                [sys.executable, "-m", "pfaffian.cli", "compare", "scenarios/paper.toml",
                 "--out", str(folder)],
                check=True, cwd=ROOT,
            )  # fmt: skip
        started = time.perf_counter()
        page = write_report(folder)
        build_s = time.perf_counter() - started
        size = page.stat().st_size
        times = load_times(page)
        baseline = load_times(_baseline_page(Path(scratch)))
    record = {
        "page_bytes": size,
        "build_s": build_s,
        "loads": LOADS,
        "first_contentful_paint_ms_median": statistics.median(p for p, _ in times),
        "plots_built_ms_median": statistics.median(b for _, b in times),
        "baseline_first_contentful_paint_ms_median": statistics.median(p for p, _ in baseline),
        "baseline_plots_built_ms_median": statistics.median(b for _, b in baseline),
        "raw_ms": times,
        "baseline_raw_ms": baseline,
    }
    record["plots_built_ratio_to_baseline"] = (
        record["plots_built_ms_median"] / record["baseline_plots_built_ms_median"]
    )
    (ROOT / "benchmarks" / "results_report.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
