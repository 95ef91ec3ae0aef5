"""Each figure function returns a detached Figure with the expected, labeled axes."""

import matplotlib as mpl
import matplotlib.pyplot as plt
import numpy as np
import pytest
from matplotlib.figure import Figure

from pfaffian.plotting import (
    STEMS,
    comparison_figures,
    error_figure,
    monitor_figure,
    path_figure,
    reference_figure,
    sliding_figure,
    torque_figure,
)


def data_axes(fig):
    """Axes of a figure (excluding colorbars and the like: all are data axes here)."""
    return fig.axes


def vertical_lines_at(ax, x):
    return [
        line
        for line in ax.get_lines()
        if len(line.get_xdata()) == 2 and np.allclose(np.asarray(line.get_xdata(), float), x)
    ]


def test_reference_figure(results):
    fig = reference_figure(results["ORS"])
    assert isinstance(fig, Figure)
    path, speed, steering = data_axes(fig)
    assert path.get_aspect() == 1.0
    assert "desired $x_{b}$" in path.get_xlabel() and "(m)" in path.get_xlabel()
    assert "(m/s)" in speed.get_ylabel()
    assert "(deg)" in steering.get_ylabel() and "(s)" in steering.get_xlabel()
    labels = [line.get_label() for line in steering.get_lines()]
    assert any("port" in lab for lab in labels) and any("starboard" in lab for lab in labels)
    port = next(line for line in steering.get_lines() if "port" in line.get_label())
    assert port.get_color() == "black"
    # the speed is the desired forward speed, 2 m/s on the synthetic circle
    assert np.allclose(speed.get_lines()[0].get_ydata()[5:-5], 2.0, rtol=1e-3)


@pytest.mark.parametrize("labels, columns", [(("OPID", "ORS"), 3), (("OPID",), 2)])
def test_error_figure(results, labels, columns):
    subset = {k: results[k] for k in labels}
    fig = error_figure(subset, tf_s=10.0)
    axes = data_axes(fig)
    assert len(axes) == 6 * columns
    grid = np.array(axes).reshape(6, columns)
    for r in range(6):
        for ax in grid[r]:
            assert ax.get_ylabel().endswith(("(m)", "(deg)"))
    for ax in grid[-1]:
        assert "(s)" in ax.get_xlabel()
    assert all(vertical_lines_at(ax, 10.0) for ax in grid[:, 0])
    # both controllers overlaid, with distinct colors and line styles
    lines = [line for line in grid[0, 1].get_lines() if len(line.get_xdata()) > 2]
    assert len(lines) == len(labels)
    if len(labels) == 2:
        assert lines[0].get_color() != lines[1].get_color()
        assert lines[0].get_linestyle() != lines[1].get_linestyle()
        zoom = [line for line in grid[0, 2].get_lines() if len(line.get_xdata()) > 2]
        assert len(zoom) == 1
        # the zoom column is scaled to the ORS error (0.02), not the OPID one (0.2)
        assert grid[0, 2].get_ylim()[1] < 0.05
    # steady-state columns start at 15 s
    assert grid[0, 1].get_xlim()[0] == pytest.approx(15.0)
    legend_texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend_texts[: len(labels)] == list(labels)


def test_error_figure_angles_in_degrees(results):
    fig = error_figure({"ORS": results["ORS"]})
    grid = np.array(fig.axes).reshape(6, 3)
    steady = next(line for line in grid[4, 1].get_lines() if len(line.get_xdata()) > 2)
    assert np.max(np.abs(steady.get_ydata())) == pytest.approx(np.degrees(0.02), rel=0.05)


def test_torque_figure(results, groups):
    fig = torque_figure(results, groups)
    axes = np.array(fig.axes).reshape(4, 2)
    for r, (group, members) in enumerate(groups.items()):
        assert group in axes[r, 0].get_ylabel() and "N·m" in axes[r, 0].get_ylabel()
        assert axes[r, 0].get_shared_y_axes().joined(axes[r, 0], axes[r, 1])
        for c in range(2):
            assert len(axes[r, c].get_lines()) == len(members) + 1  # + zero line
        legend = axes[r, 1].get_legend()
        assert [t.get_text().startswith("port") for t in legend.get_texts()] == [True, False]
    assert axes[0, 0].get_title() == "OPID" and axes[0, 1].get_title() == "ORS"
    assert not axes[0, 0].get_shared_y_axes().joined(axes[0, 0], axes[3, 0])
    assert all("(s)" in ax.get_xlabel() for ax in axes[-1])


def test_torque_figure_rejects_bad_groups(results):
    with pytest.raises(ValueError, match="unknown inputs"):
        torque_figure(results, {"front": ("tau_nope",)})
    with pytest.raises(ValueError, match="empty"):
        torque_figure(results, {})


def test_path_figure(results):
    fig = path_figure(results)
    axes = data_axes(fig)
    assert len(axes) == 3
    for ax in axes:
        assert ax.get_aspect() == 1.0
        assert "(m)" in ax.get_xlabel() and "(m)" in ax.get_ylabel()
    assert "largest" in axes[2].get_title(loc="left")
    without = path_figure(results, show_output=False)
    assert len(without.axes[0].get_lines()) < len(axes[0].get_lines())


@pytest.mark.parametrize("kappa", [0.55, None])
def test_sliding_figure(results, kappa):
    fig = sliding_figure(results["ORS"], kappa)
    ax_s, ax_b = data_axes(fig)
    assert "(m/s)" in ax_s.get_ylabel()
    assert "m/s" in ax_b.get_ylabel() and "(s)" in ax_b.get_xlabel()
    assert len(ax_s.patches) == (1 if kappa else 0)
    if kappa:
        assert ax_s.get_ylim()[1] >= kappa
        assert "% of κ" in ax_s.get_title(loc="left")


def test_monitor_figure(results):
    fig = monitor_figure(results, eps1=0.31, eps2=1.0)
    ax9, ax11 = data_axes(fig)
    for ax, bound in ((ax9, 0.31), (ax11, 1.0)):
        assert any(np.allclose(line.get_ydata(), bound) for line in ax.get_lines())
        assert ax.get_ylim()[1] > bound
        assert "held 100 %" in ax.get_title(loc="left")
    assert "F" in ax9.get_ylabel() and "m/s" in ax11.get_ylabel()
    raw = monitor_figure(results, eps1=0.31, eps2=1.0, envelope_s=0.0)
    assert len(raw.axes[0].get_lines()) < len(ax9.get_lines())


def test_monitor_figure_flags_violation(make_result):
    bad = make_result("ORS", 0.02)
    fig = monitor_figure({"ORS": bad}, eps1=0.275, eps2=1.0)
    title = fig.axes[0].get_title(loc="left")
    assert "held 100 %" not in title and "worst margin -" in title


def test_comparison_figures_keys(results, spec):
    figures = comparison_figures(results, spec)
    assert list(figures) == list(STEMS)
    assert all(isinstance(f, Figure) for f in figures.values())
    only_opid = comparison_figures({"OPID": results["OPID"]}, spec)
    assert "sliding_ors" not in only_opid
    assert set(only_opid) == set(STEMS) - {"sliding_ors"}


def test_no_global_state(results, spec):
    before = dict(mpl.rcParams)
    comparison_figures(results, spec)
    assert plt.get_fignums() == []
    assert dict(mpl.rcParams) == before


def test_empty_results_rejected():
    with pytest.raises(ValueError, match="empty"):
        error_figure({})


def test_reference_path_is_colored_by_time_and_notes_the_retraced_laps(make_result):
    from matplotlib.collections import LineCollection

    laps = make_result("ORS", 0.02, duration_s=100.0)  # a 10 m circle at 2 m/s: 3.2 laps
    path = reference_figure(laps).axes[0]
    (colored,) = [c for c in path.collections if isinstance(c, LineCollection)]
    times = colored.get_array()
    assert times[0] > times[-1]  # drawn latest first: the first pass lies on top
    assert "retrace" in path.get_title()
    assert path.child_axes  # the color bar of time
    single = reference_figure(make_result("ORS", 0.02, duration_s=30.0)).axes[0]
    assert "retrace" not in single.get_title()


def straight_lane_change(result):
    """The synthetic run moved onto a 100 m straight with a 1 m side step (elongated)."""
    moved = {key: value.copy() for key, value in result.series.items()}
    for key in ("q_full", "q_full_desired"):
        moved[key][:, 0] = np.linspace(0, 100, len(result.time))
        moved[key][:, 1] = np.tanh(result.time - 15.0)
    return type(result)(result.time, moved, result.names, result.attributes)


def test_elongated_paths_are_not_squeezed_to_equal_aspect(results):
    lane = {label: straight_lane_change(result) for label, result in results.items()}
    path = reference_figure(lane["ORS"]).axes[0]
    assert path.get_aspect() == "auto" and "not to scale" in path.get_title()
    whole, _, close = path_figure(lane).axes[:3]
    assert whole.get_aspect() == "auto" and close.get_aspect() == 1.0


def test_close_up_searches_the_given_window(results):
    fig = path_figure(results, close_up_search_s=(20.0, 22.0))
    title = fig.axes[2].get_title(loc="left")
    t = float(title.split("t = ")[1].split(" s")[0])
    assert 20.0 <= t <= 22.0 and "(20–22 s)" in title


def test_close_up_window_per_reference_kind():
    from pfaffian.plotting.comparison import close_up_window

    lane = {"kind": "lane-change", "start_s": 12.0, "duration_s": 4.0}
    assert close_up_window(lane) == (12.0, 20.0)
    assert close_up_window({"kind": "figure-eight"}) is None
    assert close_up_window({"kind": "steering-commands"}) is None
