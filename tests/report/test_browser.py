"""The pages in a real browser: headless Chromium (Debian's package) driven by Playwright.

Checked: no console errors and no request leaving the file, the page is not blank (pixel
variance of a screenshot), and dragging the time slider moves the drawn vehicle — to where
:meth:`Outline.placed` puts it. Skipped, saying so, only when no Chromium is installed.
"""

import io
import shutil
import tempfile
from pathlib import Path

import numpy as np
import pytest

from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.report import write_report
from pfaffian.report.browser import BUILT_JS, CHROMIUM_FLAGS
from pfaffian.report.folders import load_run_folder
from pfaffian.report.series import display_stride

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


@pytest.fixture(scope="module")
def browser():
    if not Path(CHROMIUM).exists():
        pytest.skip("no browser: Debian's chromium is not installed (apt-get install chromium)")
    sync_api = pytest.importorskip("playwright.sync_api", reason="playwright is not installed")
    with sync_api.sync_playwright() as playwright, tempfile.TemporaryDirectory() as profile:
        context = playwright.chromium.launch_persistent_context(
            profile,
            executable_path=CHROMIUM,
            args=list(CHROMIUM_FLAGS),
            headless=True,
            viewport={"width": 1400, "height": 1000},
        )
        yield context
        context.close()


def open_page(browser, path):
    """The loaded page, with the console errors and outside requests it produced."""
    page = browser.new_page()
    errors, outside = [], []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on(
        "request",
        lambda r: None if r.url.startswith(("file:", "data:", "blob:")) else outside.append(r.url),
    )
    page.bring_to_front()  # timers of a page in the background are throttled
    page.goto(path.as_uri())
    page.wait_for_function(BUILT_JS, timeout=30_000)
    page.wait_for_timeout(800)  # let the canvases paint
    return page, errors, outside


def pixels(page):
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(page.screenshot())).convert("L"), dtype=float)


def vehicle_body(page, label):
    return np.array(
        page.evaluate(
            f"() => {{ const d = Bokeh.documents[0].get_model_by_name('vehicle_{label}').data;"
            " return [Array.from(d.xs[0]), Array.from(d.ys[0])]; }"
        )
    ).T


def test_run_page_loads_draws_and_animates(browser, compare_folder):
    path = write_report(compare_folder)
    page, errors, outside = open_page(browser, path)
    assert errors == []
    assert outside == []
    before = pixels(page)
    assert before.std() > 20, "the page looks blank"
    body_before = vehicle_body(page, "ORS")

    handle = page.locator(".noUi-handle").first
    box = handle.bounding_box()
    track = page.locator(".noUi-target").first.bounding_box()
    page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    page.mouse.down()
    page.mouse.move(track["x"] + 0.7 * track["width"], box["y"] + box["height"] / 2, steps=8)
    page.mouse.up()
    page.wait_for_timeout(500)
    t = page.evaluate("() => Bokeh.documents[0].get_model_by_name('time_slider').value")
    assert t > 0.5 * float(load_run_folder(compare_folder).results["ORS"].time[-1])

    body_after = vehicle_body(page, "ORS")
    assert np.linalg.norm(body_after.mean(axis=0) - body_before.mean(axis=0)) > 0.1
    after = pixels(page)
    assert np.mean(np.abs(after - before) > 30) > 1e-4, "the drawing did not change"
    assert errors == []

    # the script places the vehicle where the Python outline puts it at that sample
    run = load_run_folder(compare_folder)
    result = run.results["ORS"]
    stride = display_stride(len(result.time))
    shown = result.time[::stride]
    k = int(np.argmin(np.abs(shown - t))) * stride
    outline = vehicle_by_name("rover").outline(run.scenario["vehicle"])
    value = lambda name: float(result.component("q_full", name)[k])  # noqa: E731
    expected = outline.placed(
        value("x_b"),
        value("y_b"),
        value("theta"),
        {"delta_p": value("delta_p"), "delta_s": value("delta_s")},
    )[0]
    np.testing.assert_allclose(body_after, expected, atol=2e-3)
    page.close()


def test_sweep_page_loads_and_draws(browser, sweep_folder):
    path = write_report(sweep_folder)
    page = browser.new_page()
    errors = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(path.as_uri())
    page.wait_for_function("() => window.Bokeh && Bokeh.documents.length > 0", timeout=30_000)
    page.wait_for_timeout(800)
    assert errors == []
    assert pixels(page).std() > 20
    page.close()


def test_play_advances_the_slider_and_pause_stops_it(browser, simulate_folder):
    path = write_report(simulate_folder)
    page, errors, _ = open_page(browser, path)
    value = "() => Bokeh.documents[0].get_model_by_name('time_slider').value"
    start = page.evaluate(value)
    page.get_by_role("button", name="▶ play").click()
    # a loaded machine may render slowly: wait (bounded) for the first frames
    slider = "Bokeh.documents[0].get_model_by_name('time_slider').value"
    page.wait_for_function(f"() => {slider} > {start}", timeout=20_000)
    page.get_by_role("button", name="❚❚ pause").click()
    paused = page.evaluate(value)
    page.wait_for_timeout(600)
    assert page.evaluate(value) == paused
    assert errors == []
    page.close()
