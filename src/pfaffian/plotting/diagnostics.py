"""Diagnostic figures: the path, the sliding variables, the monitors of Theorem 1's assumptions.

Each function builds and returns a detached :class:`~matplotlib.figure.Figure`.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.figure import Figure

from pfaffian.plotting.paper import TIME_LABEL
from pfaffian.plotting.style import (
    BOUND_COLOR,
    DESIRED_STYLE,
    controller_style,
    equal_aspect_fits,
    first_result,
    new_figure,
    style_context,
    symbol,
)
from pfaffian.sim.result import SimulationResult

VIOLATION_COLOR = "#D62728"


def path_figure(
    results: Mapping[str, SimulationResult],
    show_output: bool = True,
    zoom_window_s: tuple[float, float] = (0.0, 6.0),
    steady_state_start_s: float = 15.0,
    close_up_s: float = 0.3,
    position: tuple[str, str] = ("x_b", "y_b"),
    close_up_search_s: tuple[float, float] | None = None,
) -> Figure:
    """Actual and desired paths of the frame origin (and of the output point).

    (a) the whole run; (b) a zoom on the start (``zoom_window_s``), where the initial offset
    is removed; (c) a close-up around the desired position at the instant of the largest
    position error of any controller in the steady state (or in ``close_up_search_s``, e.g.
    a lane change's maneuver), where decimeter and centimeter errors become visible (at the
    scale of (a) they are thinner than the line). (a) and (b) are at equal aspect unless the
    path is elongated (:func:`~pfaffian.plotting.style.equal_aspect_fits`: a 3.5 m lane
    change over 250 m), (c) always.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Label → run; all on the same reference.
    show_output : bool
        Also draw the desired and actual paths of the output point y (thin lines).
    zoom_window_s : tuple of float
        Time window of the start zoom, s.
    steady_state_start_s : float
        Start of the window searched for the largest position error, s.
    close_up_s : float
        Half-width of the time window drawn in the close-up, s (one pass, not every lap);
        dots mark the positions at its centre.
    close_up_search_s : tuple of float, optional
        Time window searched for the close-up's instant, s (default: from
        ``steady_state_start_s`` to the end).
    position : tuple of str
        Full coordinates of the frame origin.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes: the whole path, the start and the close-up.
    """
    reference = first_result(results)
    x_d = reference.component("q_full_desired", position[0])
    y_d = reference.component("q_full_desired", position[1])
    search = close_up_search_s or (steady_state_start_s, np.inf)
    worst_t, worst_err = _worst_position_error(results, search, position)
    with style_context():
        fig = new_figure(7.5, 6.0)
        axes = fig.subplot_mosaic([["a", "b"], ["a", "c"]], width_ratios=[1.25, 1.0])
        t0, t1 = zoom_window_s
        close_up = None if worst_t is None else (worst_t - close_up_s, worst_t + close_up_s)
        for key, window in (("a", None), ("b", (t0, t1)), ("c", close_up)):
            ax = axes[key]
            mask = _window(reference.time, window)
            ax.plot(x_d[mask], y_d[mask], label="desired origin", zorder=3, **DESIRED_STYLE)
            if show_output and key != "c":
                out_d = reference["y_desired"][mask]
                ax.plot(
                    out_d[:, 0],
                    out_d[:, 1],
                    color="0.45",
                    linestyle=(0, (1, 2)),
                    linewidth=0.8,
                    label="desired output point",
                )
            for i, (label, result) in enumerate(results.items()):
                style = controller_style(label, i)
                m = _window(result.time, window)
                x, y = (result.component("q_full", name) for name in position)
                ax.plot(x[m], y[m], label=f"{label} origin", **style)
                if show_output and key != "c":
                    ax.plot(
                        result["y"][m, 0],
                        result["y"][m, 1],
                        color=style["color"],
                        linestyle=style["linestyle"],
                        linewidth=0.6,
                        alpha=0.6,
                        label=f"{label} output point",
                    )
                if key == "c" and worst_t is not None:
                    k = int(np.argmin(np.abs(result.time - worst_t)))
                    ax.plot(x[k], y[k], "o", color=style["color"], markersize=5, zorder=5)
                elif key != "c":
                    ax.plot(x[0], y[0], "o", color=style["color"], markersize=5, zorder=5)
            if key == "c" and worst_t is not None:
                k = int(np.argmin(np.abs(reference.time - worst_t)))
                ax.plot(x_d[k], y_d[k], "o", color="black", markerfacecolor="white", zorder=6)
                half = max(1.6 * worst_err, 0.05)
                ax.set_xlim(x_d[k] - half, x_d[k] + half)
                ax.set_ylim(y_d[k] - half, y_d[k] + half)
                ax.set_aspect("equal", adjustable="box")
            else:
                ax.plot(
                    x_d[mask][0],
                    y_d[mask][0],
                    "o",
                    color="black",
                    markerfacecolor="white",
                    markersize=5,
                    label="desired start",
                    zorder=6,
                )
                if equal_aspect_fits(x_d[mask], y_d[mask]):
                    ax.set_aspect("equal", adjustable="datalim")
                else:
                    ax.set_title(" (axes not to scale)", loc="right", fontsize=8)
            ax.set_xlabel(f"{symbol(position[0])} (m)")
            ax.set_ylabel(f"{symbol(position[1])} (m)")
        axes["a"].set_title(f"(a) whole run, 0–{reference.time[-1]:g} s", loc="left")
        axes["b"].set_title(f"(b) start, {t0:g}–{t1:g} s", loc="left")
        where = "steady state" if close_up_search_s is None else f"{search[0]:g}–{search[1]:g} s"
        if worst_t is None:
            axes["c"].set_title(f"(c) no samples in the {where}", loc="left")
        else:
            axes["c"].set_title(
                f"(c) close-up at t = {worst_t:.4g} s\nlargest error {worst_err:.3g} m ({where})",
                loc="left",
            )
        handles, labels = axes["a"].get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncols=min(len(labels), 4))
        fig.suptitle("Path of the frame origin" + (" and the output point" if show_output else ""))
    return fig


def _worst_position_error(
    results: Mapping[str, SimulationResult],
    window_s: tuple[float, float],
    position: tuple[str, str],
) -> tuple[float | None, float]:
    """Time and size of the largest position error in a window over all controllers."""
    worst_t, worst = None, 0.0
    for result in results.values():
        error = np.hypot(
            *(
                result.component("q_full", n) - result.component("q_full_desired", n)
                for n in position
            )
        )
        steady = (result.time >= window_s[0]) & (result.time <= window_s[1])
        if steady.any():
            k = int(np.argmax(np.where(steady, error, -np.inf)))
            if worst_t is None or error[k] > worst:
                worst_t, worst = float(result.time[k]), float(error[k])
    return worst_t, worst


def _window(t: np.ndarray, window: tuple[float, float] | None) -> np.ndarray:
    if window is None:
        return np.ones(t.shape, dtype=bool)
    return (t >= window[0]) & (t <= window[1])


def sliding_figure(result: SimulationResult, kappa: float | None) -> Figure:
    """Sliding variables s_1, s_2 inside the boundary layer ±κ, and the switching gain β.

    (a) s_i(t) with the boundary layer |s_i| ≤ κ shaded (the switching law is linear, −β s/κ,
    inside it); the title gives max |s_i| against κ. (b) β(t) of eq. (102).

    Parameters
    ----------
    result : SimulationResult
        A run with switching (ORS); for OPID β is zero.
    kappa : float or None
        Boundary-layer half-width κ, m/s (None: no band).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: s and β.
    """
    t, s = result.time, result["s"]
    outputs = result.names.get("output", [f"s_{i + 1}" for i in range(s.shape[1])])
    colors = ["black", "#CC79A7", "#E69F00", "#56B4E9"]
    label = str(result.attributes.get("controller", ""))
    with style_context():
        fig = new_figure(7.5, 4.8)
        ax_s, ax_b = fig.subplots(2, 1, sharex=True, height_ratios=[1.4, 1.0])
        peak = float(np.max(np.abs(s))) if s.size else 0.0
        if kappa is not None:
            ax_s.axhspan(
                -kappa,
                kappa,
                color=BOUND_COLOR,
                alpha=0.15,
                linewidth=0,
                label=f"boundary layer ±κ = ±{kappa:g} m/s",
            )
            for sign in (-1, 1):
                ax_s.axhline(sign * kappa, color=BOUND_COLOR, linestyle="--", linewidth=0.8)
            ax_s.set_ylim(-1.15 * max(kappa, peak), 1.15 * max(kappa, peak))
        for i, name in enumerate(outputs):
            sub = name.split("_", 1)[1] if "_" in name else str(i + 1)
            ax_s.plot(t, s[:, i], color=colors[i % len(colors)], label=f"$s_{{{sub}}}$")
        ax_s.set_ylabel("sliding variable $s$ (m/s)")
        owner = f" of {label}" if label else ""
        title = f"(a) sliding variables{owner}: max $|s_i|$ = {peak:.3g} m/s"
        if kappa:
            title += f" = {100 * peak / kappa:.3g} % of κ"
            if peak < kappa:
                title += " (never saturated)"
        ax_s.set_title(title, loc="left")
        ax_s.legend(loc="upper right", ncols=3)
        beta = result["beta"]
        ax_b.plot(t, beta, color="black")
        ax_b.set_ylabel(r"$\beta$ (m/s$^2$)")
        ax_b.set_xlabel(TIME_LABEL)
        ax_b.set_ylim(bottom=min(0.0, float(np.min(beta))))
        b_title = r"(b) switching gain $\beta$, eq. (102)"
        if kappa:
            b_title += (
                r"; inside the layer $v_s = -\beta s/\kappa$, a linear gain $\beta/\kappa$ of "
                f"{np.min(beta) / kappa:.3g}–{np.max(beta) / kappa:.3g} 1/s"
            )
        ax_b.set_title(b_title, loc="left")
        ax_b.set_xlim(t[0], t[-1])
        fig.suptitle("Sliding mode: boundary layer and switching gain")
    return fig


def monitor_figure(
    results: Mapping[str, SimulationResult],
    eps1: float,
    eps2: float,
    envelope_s: float = 1.0,
) -> Figure:
    """Monitors of Theorem 1's assumptions over time, against their bounds.

    (a) Assumption 9: ‖F M_r⁻¹ ΔM_r F⁻¹‖_F (logged as ``uncertainty_ratio``) against ε₁;
    (b) Assumption 11: ‖σ_e‖ against ε₂. Each monitor is drawn as a thin raw trace and its
    running maximum over ``envelope_s`` (what a bound must cover); the region above a bound
    (assumption violated) is shaded red. Titles give, per controller, the fraction of
    samples where the assumption held and the worst margin.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Label → run.
    eps1 : float
        Bound ε₁ of Assumption 9 (dimensionless).
    eps2 : float
        Bound ε₂ of Assumption 11, m/s².
    envelope_s : float
        Window of the running maximum, s (0: raw traces only).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes.
    """
    first_result(results)
    panels = [
        (
            "uncertainty_ratio",
            eps1,
            r"$\|F M_r^{-1} \Delta M_r F^{-1}\|_F$ (–)",
            r"$\varepsilon_1$",
            "(a) Assumption 9",
            "",
        ),
        (
            "sigma_e_norm",
            eps2,
            r"$\|\sigma_e\|$ (m/s$^2$)",
            r"$\varepsilon_2$",
            "(b) Assumption 11",
            " m/s²",
        ),
    ]
    with style_context():
        fig = new_figure(7.5, 5.6)
        axes = fig.subplots(2, 1, sharex=True)
        for ax, (key, bound, ylabel, bound_label, title, unit) in zip(axes, panels, strict=True):
            top = bound
            notes = []
            traces = []
            for i, (label, result) in enumerate(results.items()):
                style = controller_style(label, i)
                values = result[key]
                envelope = _running_max(result.time, values, envelope_s)
                if envelope is not None:
                    ax.plot(result.time, values, color=style["color"], linewidth=0.4, alpha=0.3)
                    ax.plot(result.time, envelope, label=label, **style)
                else:
                    ax.plot(result.time, values, label=label, **style)
                traces.append(values)
                top = max(top, float(np.max(values)))
                held = 100.0 * float(np.mean(values < bound))
                margin = bound - float(np.max(values))
                notes.append(f"{label}: held {held:.3g} %, worst margin {margin:.3g}{unit}")
            if len(traces) > 1 and all(tr.shape == traces[0].shape for tr in traces):
                spread = max(float(np.max(np.abs(tr - traces[0]))) for tr in traces)
                if spread < 0.02 * bound:
                    notes.append("the curves coincide")
            top *= 1.12
            ax.axhline(bound, color="black", linestyle="--", linewidth=1.0, label=bound_label)
            ax.axhspan(bound, top, color=VIOLATION_COLOR, alpha=0.08, linewidth=0)
            ax.text(
                0.995,
                0.985,
                "violated",
                transform=ax.transAxes,
                ha="right",
                va="top",
                color=VIOLATION_COLOR,
                fontsize=8,
            )
            ax.set_ylim(0.0, top)
            ax.set_ylabel(ylabel)
            ax.set_title(
                f"{title}: bound {bound_label} = {bound:g}{unit}\n" + "; ".join(notes),
                loc="left",
            )
        axes[-1].set_xlabel(TIME_LABEL)
        t = first_result(results).time
        axes[-1].set_xlim(t[0], t[-1])
        handles, labels = axes[0].get_legend_handles_labels()
        labels[-1] = "bound " + r"($\varepsilon_1$, $\varepsilon_2$)"
        suffix = f" (lines: running max over {envelope_s:g} s)" if envelope_s > 0 else ""
        fig.legend(handles, labels, loc="outside lower center", ncols=len(labels))
        fig.suptitle("Assumptions of Theorem 1 along the run" + suffix)
    return fig


def _running_max(t: np.ndarray, values: np.ndarray, window_s: float) -> np.ndarray | None:
    """Trailing running maximum over ``window_s`` (None if the window is under 2 samples)."""
    if window_s <= 0 or t.size < 2:
        return None
    width = round(window_s / float(t[1] - t[0]))
    if width < 2:
        return None
    from scipy.ndimage import maximum_filter1d

    return maximum_filter1d(values, size=width, origin=(width - 1) // 2, mode="nearest")
