"""The pages of the three folder kinds, the display decimation and the film."""

import re

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from pfaffian.cli import main
from pfaffian.errors import ValidationError
from pfaffian.report import REPORT_NAME, write_report
from pfaffian.report.animation import write_animation
from pfaffian.report.folders import load_run_folder
from pfaffian.report.html import markdown_table
from pfaffian.report.series import display_stride, run_columns

#: The page must stay small (issue 18: < 5 MB for the 120 s paper run).
MAX_BYTES = 5_000_000


def offline(page: str) -> bool:
    """No script, style sheet, image or frame is loaded from anywhere (the markup outside
    the inline scripts has no ``src`` or ``href`` but the links to result files)."""
    markup = re.sub(r"(<script[^>]*>).*?</script>", r"\1", page, flags=re.DOTALL)
    return not re.search(r"<(script|link|img|iframe)[^>]+(src|href)\s*=", markup)


@pytest.mark.parametrize("kind", ["compare_folder", "simulate_folder", "sweep_folder"])
def test_each_folder_kind_gets_a_self_contained_page(kind, request):
    folder = request.getfixturevalue(kind)
    path = write_report(folder)
    assert path == folder / REPORT_NAME
    page = path.read_text()
    assert page.startswith("<!DOCTYPE html>") and page.rstrip().endswith("</html>")
    assert offline(page)
    assert "Bokeh" in page and len(page.encode()) < MAX_BYTES
    assert not list(folder.glob(f".{REPORT_NAME}.*"))  # no temporary file left


def test_run_page_shows_metrics_scenario_gains_and_decimation(compare_folder):
    page = write_report(compare_folder).read_text()
    for text in (
        "Metrics",
        "max position error (steady state)",
        "Scenario as read",
        "K_I",
        "Display decimation",
        "time_slider",
        "ors.nc",
    ):
        assert text in page, text
    # the paper's experiment: its reported values stand next to the run's
    assert "OPID (paper)" in page and "ORS (paper)" in page


def test_sweep_page_lists_the_worst_cases(sweep_folder):
    page = write_report(sweep_folder).read_text()
    assert "Worst 10 cases" in page and "friction" in page
    assert "trade-off: error" in page


def test_the_page_is_replaced_not_appended(simulate_folder):
    first = write_report(simulate_folder).read_text()
    second = write_report(simulate_folder).read_text()
    assert first.count("<!DOCTYPE html>") == second.count("<!DOCTYPE html>") == 1


@given(st.integers(1, 10**6), st.integers(10, 5000))
def test_display_stride_bounds_the_shown_samples(samples, most):
    stride = display_stride(samples, most)
    shown = len(range(0, samples, stride))
    assert shown <= most
    assert stride == 1 or len(range(0, samples, stride - 1)) > most


def test_shown_columns_are_every_kth_sample(compare_folder):
    result = load_run_folder(compare_folder).results["ORS"]
    columns = run_columns(result, ("x_b", "y_b"), ("theta", "delta_p"), 7)
    np.testing.assert_allclose(columns["t"], result.time[::7], rtol=1e-6)
    error = np.hypot(
        *(
            result.component("q_full", n) - result.component("q_full_desired", n)
            for n in ("x_b", "y_b")
        )
    )
    np.testing.assert_allclose(columns["err"], error[::7], rtol=1e-5, atol=1e-7)
    assert columns["px"].dtype == np.float32 and "delta_p" in columns


def test_markdown_table_marks_the_paper_columns():
    text = (
        "| metric | unit | ORS | ORS (paper) |\n| :--- | :--- | ---: | ---: |\n| e | m | 1 | 2 |\n"
    )
    table = markdown_table(text)
    assert "<td class=paper>2</td>" in table and "<td class=left>e</td>" in table


def test_report_command(simulate_folder, tmp_path, capsys):
    assert main(["report", str(simulate_folder)]) == 0
    assert "report.html" in capsys.readouterr().err
    assert main(["report", str(tmp_path)]) == 2
    assert "directory" in capsys.readouterr().err


def test_report_flag_needs_an_output_folder(capsys):
    code = main(["simulate", "scenarios/paper.toml", "--controller", "ors", "--report"])
    assert code == 2
    assert "--report" in capsys.readouterr().err


def test_animation_gif_has_the_frames_asked_for(simulate_folder):
    from PIL import Image

    path = write_animation(simulate_folder, "gif", frames=3)
    assert path.name == "animation.gif"
    with Image.open(path) as film:
        assert film.n_frames == 3
    assert not list(simulate_folder.glob(".animation*"))


def test_animation_errors_name_the_field(simulate_folder, sweep_folder, monkeypatch):
    with pytest.raises(ValidationError) as info:
        write_animation(simulate_folder, "avi")
    assert info.value.field == "animation"
    with pytest.raises(ValidationError) as info:
        write_animation(simulate_folder, "gif", frames=1)
    assert info.value.field == "frames"
    monkeypatch.setattr("shutil.which", lambda _name: None)
    with pytest.raises(ValidationError, match="ffmpeg"):
        write_animation(simulate_folder, "mp4")
    with pytest.raises(ValidationError, match="sweep"):
        write_animation(sweep_folder, "gif")


def test_log_ticks_label_narrow_and_wide_ranges():
    from pfaffian.report.sweep_page import _log_ticks

    assert _log_ticks([np.array([0.0015, 0.0035])]) == [0.001, 0.002, 0.005]
    wide = _log_ticks([np.array([0.007, 0.3]), np.array([np.nan, -1.0])])
    assert wide[0] == 0.005 and wide[-1] == 0.2 and 0.01 in wide and 0.05 in wide
    assert _log_ticks([np.array([np.nan])]) == []


def test_animation_leaves_a_users_hidden_files_alone(simulate_folder):
    """Rendering stages in a private folder: a file of any name beside the result survives."""
    from pfaffian.report.animation import write_animation

    hidden = simulate_folder / ".animation.partial.gif"
    hidden.write_text("a user's file")
    try:
        write_animation(simulate_folder, "gif", frames=2)
        assert hidden.read_text() == "a user's file"
        assert not [p for p in simulate_folder.iterdir() if p.name.startswith(".pfaffian-film.")]
    finally:
        hidden.unlink()
