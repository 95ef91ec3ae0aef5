"""The paper's figures of Sec. V-A: reference (Fig. 3), errors (Fig. 4), torques (Fig. 5).

Each function builds and returns a detached :class:`~matplotlib.figure.Figure`; nothing is
shown or saved here (see :func:`pfaffian.plotting.files.save_figure`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from pfaffian.plotting.style import (
    INPUT_SIDES,
    PORT_COLOR,
    STARBOARD_COLOR,
    controller_style,
    equal_aspect_fits,
    first_result,
    forward_speed,
    input_axis_label,
    input_colors,
    input_label,
    new_figure,
    style_context,
    symbol,
)
from pfaffian.sim.result import SimulationResult

TIME_LABEL = "time $t$ (s)"


def reference_figure(
    result: SimulationResult,
    steering: tuple[str, ...] = ("delta_p", "delta_s"),
    position: tuple[str, str] = ("x_b", "y_b"),
) -> Figure:
    """Paper Fig. 3: the desired trajectory.

    (a) desired path of the frame origin (x_b,d, y_b,d), colored by time with the earliest
    pass on top (a circle driven nine times shows when it was first driven, and the title
    says how long later laps retrace it), at equal aspect unless the path is elongated (a
    lane change: :func:`~pfaffian.plotting.style.equal_aspect_fits`), start and end marked;
    (b) desired forward speed of the origin, from central differences of the desired
    positions projected on the desired heading θ_d; (c) desired steering angles, degrees
    (port δ_p black, starboard δ_s blue), or the desired heading θ_d for a vehicle without
    steering angles.

    Parameters
    ----------
    result : SimulationResult
        Any run on the reference (only the desired signals are read).
    steering : tuple of str
        Full coordinates of the port and starboard steering angles; empty: plot θ_d.
    position : tuple of str
        Full coordinates of the frame origin.

    Returns
    -------
    matplotlib.figure.Figure
        Three panels ``a``, ``b``, ``c``.
    """
    t = result.time
    x_d = result.component("q_full_desired", position[0])
    y_d = result.component("q_full_desired", position[1])
    speed = forward_speed(result, desired=True, position=position)
    with style_context():
        fig = new_figure(7.5, 4.6)
        axes = fig.subplot_mosaic([["a", "b"], ["a", "c"]], width_ratios=[1.0, 1.15])
        ax = axes["a"]
        colors = _time_colored_path(ax, x_d, y_d, t)
        bar = fig.colorbar(colors, cax=ax.inset_axes((1.03, 0.1, 0.03, 0.8)))
        bar.set_label(TIME_LABEL)
        _direction_arrows(ax, x_d, y_d)
        ax.plot(x_d[0], y_d[0], "o", color="black", markersize=6, label=f"start, t = {t[0]:g} s")
        ax.plot(
            x_d[-1],
            y_d[-1],
            "s",
            markerfacecolor="white",
            color="black",
            markersize=6,
            label=f"end, t = {t[-1]:g} s",
        )
        equal = equal_aspect_fits(x_d, y_d)
        if equal:
            ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel(f"desired {symbol(position[0])} (m)")
        ax.set_ylabel(f"desired {symbol(position[1])} (m)")
        retraced = _retraced_time(x_d, y_d, t)
        title = "(a) desired path of the frame origin, colored by time"
        if retraced > 0.05 * (t[-1] - t[0]):
            title += f"\n(later laps retrace it: {retraced:.0f} of {t[-1] - t[0]:.0f} s)"
        if not equal:
            title += "\n(axes not to scale)"
        ax.set_title(title)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.13), ncols=3, borderaxespad=0.0)

        ax = axes["b"]
        ax.plot(t, speed, color="black")
        ax.set_ylabel(r"$v_d$ (m/s)")
        ax.set_title("(b) desired forward speed of the origin")
        ax.tick_params(labelbottom=False)
        ax.sharex(axes["c"])

        ax = axes["c"]
        angles = steering or ("theta",)
        sides = ("port", "starboard") if len(angles) == 2 else ("",) * len(angles)
        for name, side, color in zip(angles, sides, (PORT_COLOR, STARBOARD_COLOR), strict=False):
            ax.plot(
                t,
                np.degrees(result.component("q_full_desired", name)),
                color=color,
                label=f"{side} {symbol(name)}".strip(),
            )
        ax.axhline(0.0, color="0.5", linewidth=0.6)
        ax.set_xlabel(TIME_LABEL)
        ax.set_ylabel("steering angle (deg)" if steering else "heading (deg)")
        ax.set_title("(c) desired steering angles" if steering else "(c) desired heading")
        ax.legend(loc="best")
        ax.set_xlim(t[0], t[-1])
        fig.suptitle("Desired trajectory")
    return fig


def _time_colored_path(ax, x: np.ndarray, y: np.ndarray, t: np.ndarray):
    """The path as segments colored by time, the earliest drawn on top: where later laps
    retrace it, the color shows the first pass. Returns the collection (for a color bar)."""
    from matplotlib.collections import LineCollection

    points = np.column_stack([x, y])
    segments = np.stack([points[:-1], points[1:]], axis=1)[::-1]
    times = (0.5 * (t[:-1] + t[1:]))[::-1]
    lines = LineCollection(list(segments), array=times, cmap="viridis", linewidths=1.6)
    ax.add_collection(lines)
    ax.plot([], [], color=mpl.colormaps["viridis"](0.5), label="desired path")
    ax.update_datalim(points)
    ax.autoscale_view()
    return lines


def _retraced_time(x: np.ndarray, y: np.ndarray, t: np.ndarray, samples: int = 1500) -> float:
    """Seconds of the path that lie on an earlier part of it (within 1 % of its size), more
    than 5 s earlier: the repeated laps of a circle."""
    pick = np.unique(np.linspace(0, len(t) - 1, min(samples, len(t))).round().astype(int))
    px, py, pt = x[pick], y[pick], t[pick]
    tolerance = 0.01 * max(float(np.ptp(x)), float(np.ptp(y)), 1e-9)
    distance = np.hypot(px[:, None] - px[None, :], py[:, None] - py[None, :])
    earlier = pt[None, :] < pt[:, None] - 5.0
    on_earlier = np.any((distance < tolerance) & earlier, axis=1)
    step = float(pt[1] - pt[0]) if len(pt) > 1 else 0.0
    return float(on_earlier.sum()) * step


def _direction_arrows(ax, x: np.ndarray, y: np.ndarray, count: int = 8) -> None:
    """Small arrows along the first half (in time) of a path; later laps often retrace it."""
    arc = np.concatenate([[0.0], np.cumsum(np.hypot(np.diff(x), np.diff(y)))])
    half = len(x) // 2
    if arc[half] <= 0:
        return
    for target in np.linspace(0, arc[half], count + 2)[1:-1]:
        i = int(np.searchsorted(arc, target))
        j = min(i + 1, len(x) - 1)
        if i >= j:
            continue
        ax.annotate(
            "",
            xy=(x[j], y[j]),
            xytext=(x[i], y[i]),
            arrowprops={"arrowstyle": "-|>", "color": "black", "mutation_scale": 11, "lw": 0},
        )


def _errors(result: SimulationResult, spec: tuple[str, str, str, float]) -> np.ndarray:
    """One error signal: ``(kind, name, unit, scale)`` with kind ``q_full`` or ``e``."""
    kind, name, _, scale = spec
    if kind == "e":
        return result.component("e", name) * scale
    actual = result.component("q_full", name)
    desired = result.component("q_full_desired", name)
    return (actual - desired) * scale


def error_figure(
    results: Mapping[str, SimulationResult],
    tf_s: float = 10.0,
    steady_state_start_s: float = 15.0,
    position: tuple[str, str] = ("x_b", "y_b"),
    outputs: tuple[str, str] = ("y_1", "y_2"),
    angles: tuple[str, ...] = ("delta_p", "delta_s"),
    zoom_label: str | None = "ORS",
) -> Figure:
    """Paper Fig. 4: tracking errors of the controllers, overlaid.

    Rows (a)–(f) for the rover: errors (actual − desired) of x_b, y_b, the outputs y_1, y_2
    (e = y − y_d) and the steering angles δ_p, δ_s (degrees); one row per entry of
    ``angles`` in general. Linear axes throughout; the columns split
    the run so that each scale is readable: (i) the transient t < ``steady_state_start_s``
    with a dashed line at the design horizon t_f; (ii) the steady state, all controllers on
    one scale, with each one's peak |error| in the panel title; (iii) the steady state of the
    controller ``zoom_label`` alone on its own scale (its centimeter errors would be a flat
    line next to decimeter ones).

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Label (``"OPID"``, ``"ORS"``, ...) → run; all on the same reference.
    tf_s : float
        Design horizon t_f of the optimal sliding manifold, s (dashed line).
    steady_state_start_s : float
        End of the transient and start of the steady-state window, s.
    position : tuple of str
        Full coordinates of the frame origin.
    outputs : tuple of str
        Output components.
    angles : tuple of str
        Full coordinates of the angles in the last rows (plotted in degrees).
    zoom_label : str or None
        Controller shown alone in column (iii); None, or a label not in ``results``, omits
        the column.

    Returns
    -------
    matplotlib.figure.Figure
        4 + len(angles) rows × two or three columns of axes.
    """
    first_result(results)
    rows = [
        ("q_full", position[0], "m", 1.0),
        ("q_full", position[1], "m", 1.0),
        ("e", outputs[0], "m", 1.0),
        ("e", outputs[1], "m", 1.0),
        *[("q_full", name, "deg", 180.0 / np.pi) for name in angles],
    ]
    zoomed = zoom_label if zoom_label in results else None
    t_start = min(float(res.time[0]) for res in results.values())
    t_end = max(float(res.time[-1]) for res in results.values())
    split = steady_state_start_s
    n_cols = 3 if zoomed else 2
    letters = "abcdefghij"
    with style_context():
        fig = new_figure(9.0 if zoomed else 7.5, 1.75 * len(rows))
        grid = fig.add_gridspec(len(rows), n_cols, width_ratios=[0.75, 1.2, 1.2][:n_cols])
        columns: list[list] = [[] for _ in range(n_cols)]
        for r, row in enumerate(rows):
            _, name, unit, _ = row
            axes = []
            for c in range(n_cols):
                share = columns[c][0] if columns[c] else None
                ax = fig.add_subplot(grid[r, c], sharex=share)
                columns[c].append(ax)
                axes.append(ax)
                ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
            peaks = []
            for i, (label, result) in enumerate(results.items()):
                style = controller_style(label, i)
                error = _errors(result, row)
                t = result.time
                early, steady = t <= split, t >= split
                axes[0].plot(t[early], error[early], label=label, **style)
                axes[1].plot(t[steady], error[steady], **style)
                if steady.any():
                    peaks.append(f"{label} {np.max(np.abs(error[steady])):.3g}")
                if label == zoomed:
                    axes[2].plot(t[steady], error[steady], **style)
                    zoom_peak = np.max(np.abs(error[steady])) if steady.any() else np.nan
            axes[0].axvline(tf_s, color="0.35", linestyle="--", linewidth=0.9)
            axes[0].set_ylabel(f"({letters[r]}) {symbol(name)} error ({unit})")
            axes[1].set_title("peak: " + ", ".join(peaks) + f" {unit}", loc="left", fontsize=8)
            axes[1].set_ylabel(f"error ({unit})")
            if zoomed:
                axes[2].set_title(f"peak: {zoomed} {zoom_peak:.3g} {unit}", loc="left", fontsize=8)
                axes[2].set_ylabel(f"error ({unit})")
            last = r == len(rows) - 1
            for ax in axes:
                if last:
                    ax.set_xlabel(TIME_LABEL)
                else:
                    ax.tick_params(labelbottom=False)
        columns[0][0].set_xlim(t_start, min(split, t_end))
        columns[1][0].set_xlim(max(split, t_start), t_end)
        headers = [
            f"(i) transient, t ≤ {split:g} s",
            f"(ii) steady state, t ≥ {split:g} s",
            f"(iii) steady state, {zoomed} alone",
        ]
        for c in range(n_cols):
            columns[c][0].annotate(
                headers[c],
                xy=(0.5, 1.0),
                xycoords="axes fraction",
                xytext=(0, 16),
                textcoords="offset points",
                ha="center",
                va="bottom",
                fontweight="bold",
            )
        if zoomed:
            columns[2][0].set_xlim(max(split, t_start), t_end)
        handles = [
            Line2D([], [], label=label, **controller_style(label, i))
            for i, label in enumerate(results)
        ]
        handles.append(
            Line2D([], [], color="0.35", linestyle="--", linewidth=0.9, label=f"$t_f$ = {tf_s:g} s")
        )
        fig.legend(handles=handles, loc="outside lower center", ncols=len(handles))
        fig.suptitle("Tracking errors (actual − desired)")
    return fig


def torque_figure(
    results: Mapping[str, SimulationResult],
    groups: Mapping[str, Sequence[str]],
) -> Figure:
    """Paper Fig. 5: control torques per group (rows) and controller (columns).

    Each row's axis is labeled in the unit of its inputs (N·m for torques, N for forces).

    Rows follow ``groups`` (for the rover: front, center, rear wheels, steering); columns are
    the controllers in the order of ``results`` (OPID left, ORS right); each row shares its
    y-axis so the columns compare directly, and each input of a group is its own line (port
    black, starboard blue).

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Label → run.
    groups : mapping of str to sequence of str
        Row name → input names (e.g. ``{"front": ("tau_psi_s", "tau_psi_p"), ...}``).

    Returns
    -------
    matplotlib.figure.Figure
        ``len(groups) × len(results)`` axes.

    Raises
    ------
    ValueError
        If ``groups`` is empty or names an unknown input.
    """
    first_result(results)
    if not groups:
        raise ValueError("groups is empty: give at least one named group of inputs")
    labels = list(results)
    with style_context():
        fig = new_figure(3.6 * len(labels) + 1.6, 2.1 * len(groups) + 0.8)
        axes = fig.subplots(len(groups), len(labels), sharex=True, sharey="row", squeeze=False)
        for r, (group, group_members) in enumerate(groups.items()):
            # port first, so the starboard line is drawn on top and listed second everywhere
            members = sorted(group_members, key=lambda m: INPUT_SIDES.get(m) != "port")
            colors = input_colors(members)
            for c, label in enumerate(labels):
                result = results[label]
                inputs = result.names["input"]
                unknown = [m for m in members if m not in inputs]
                if unknown:
                    raise ValueError(f"group {group!r}: unknown inputs {unknown}; have {inputs}")
                ax = axes[r, c]
                for member, color in zip(members, colors, strict=True):
                    ax.plot(
                        result.time,
                        result.component("tau", member),
                        color=color,
                        linewidth=0.7,
                        alpha=0.85,
                        label=input_label(member),
                    )
                ax.axhline(0.0, color="0.5", linewidth=0.6, zorder=0)
                if r == 0:
                    style = controller_style(label, c)
                    ax.set_title(label, color=style["color"], fontweight="bold")
                if c == 0:
                    units = [result.input_unit(m) for m in members]
                    ax.set_ylabel(f"{group}\n{input_axis_label(units)}")
                if r == len(groups) - 1:
                    ax.set_xlabel(TIME_LABEL)
                ax.set_xlim(result.time[0], result.time[-1])
            axes[r, -1].legend(
                loc="upper left",
                bbox_to_anchor=(1.02, 1.0),
                borderaxespad=0.0,
            )
        fig.suptitle("Control torques")
    return fig
