"""Figures of a sweep (from its stored table), and the report command's function.

* :func:`error_distribution_figure` – steady-state error and chattering of OPID and ORS (one
  box per ORS κ), over the sampled uncertainties;
* :func:`kappa_tradeoff_figure` – the κ trade-off of the boundary layer: error and chattering
  against κ, and error against chattering (Sec. V: a smaller κ gives smaller errors but more
  chattering);
* :func:`assumption_figure` – the fraction of cases in which Assumptions 9 and 11 held, and
  the fraction that tracked within the tolerance, against the uncertainty scale.

:func:`sweep_report` redraws them (and rewrites the summary) from a sweep folder.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import ticker
from matplotlib.figure import Figure

from pfaffian.experiments.sweep_report import (
    assumption_table,
    input_unit_from,
    kappa_tradeoff,
    nominal,
    options_from,
    with_outcomes,
    write_summary,
)
from pfaffian.experiments.sweep_spec import ReportOptions
from pfaffian.experiments.sweep_store import load_cases, read_sweep_file
from pfaffian.plotting.files import save_figure
from pfaffian.plotting.style import BOUND_COLOR, controller_style, new_figure, style_context

#: Stems of :func:`sweep_figures`, in order.
SWEEP_STEMS = ("sweep_errors", "sweep_kappa_tradeoff", "sweep_assumptions")
#: Axis labels of the metrics the report can use; ``{input}``: the unit of the inputs.
METRIC_LABELS = {
    "max_position_error_m": "max position error (m)",
    "rms_position_error_m": "RMS position error (m)",
    "max_output_error_m": "max output error (m)",
    "rms_output_error_m": "RMS output error (m)",
    "chattering_rms": "chattering, RMS ({input})",
    "chattering_peak": "chattering, peak ({input})",
}
_OPID = controller_style("OPID")["color"]
_ORS = controller_style("ORS")["color"]


def metric_labels(input_unit: str = "N·m") -> dict[str, str]:
    """Axis labels of the metrics, the chattering in the unit of the vehicle's inputs.

    Parameters
    ----------
    input_unit : str, optional
        The unit of the inputs (:func:`~pfaffian.experiments.sweep_report.input_unit_from`:
        ``"N·m"``, ``"N"``, ``"N or N·m"``).

    Returns
    -------
    dict
        Metric name → label (:data:`METRIC_LABELS`).

    Examples
    --------
    >>> metric_labels("N")["chattering_rms"]
    'chattering, RMS (N)'
    """
    return {metric: label.format(input=input_unit) for metric, label in METRIC_LABELS.items()}


def controller_groups(cases: pd.DataFrame) -> list[tuple[str, str, pd.DataFrame]]:
    """The cases of OPID and of ORS per κ.

    Parameters
    ----------
    cases : pandas.DataFrame
        A sweep's table (or part of it).

    Returns
    -------
    list of (str, str, pandas.DataFrame)
        (label, color, cases) per group; labels name κ when there are several.
    """
    groups = []
    opid = cases[cases["controller"] == "opid"]
    if len(opid):
        groups.append(("OPID", _OPID, opid))
    ors = cases[cases["controller"] == "ors"]
    kappas = sorted(ors["kappa"].dropna().unique())
    for kappa in kappas:
        label = f"ORS\nκ = {kappa:g}" if len(kappas) > 1 else "ORS"
        groups.append((label, _ORS, ors[ors["kappa"] == kappa]))
    return groups


def wide_range(values: list[np.ndarray]) -> bool:
    """Whether the positive finite values span more than a factor of 20 (log axis).

    Parameters
    ----------
    values : list of numpy.ndarray
        The values of every trace on the axis.

    Returns
    -------
    bool
        True for a logarithmic axis.
    """
    arrays = [np.asarray(v, dtype=float) for v in values]
    finite = np.concatenate([v[np.isfinite(v) & (v > 0)] for v in arrays] or [np.array([])])
    return finite.size > 1 and finite.max() / finite.min() > 20


def _set_log(ax, axis: str) -> None:
    """Logarithmic axis with plain numbers (0.002, not 2×10⁻³) at 1, 2 and 5 per decade, so
    that a range within one decade still has labelled ticks (not a single "0.01")."""
    (ax.set_yscale if axis == "y" else ax.set_xscale)("log")
    target = ax.yaxis if axis == "y" else ax.xaxis
    target.set_major_locator(ticker.LogLocator(base=10.0, subs=(1.0, 2.0, 5.0)))
    target.set_major_formatter(ticker.FuncFormatter(lambda v, _: f"{v:g}"))
    minor = tuple(float(k) for k in range(2, 10))
    target.set_minor_locator(ticker.LogLocator(base=10.0, subs=minor))
    target.set_minor_formatter(ticker.NullFormatter())


def error_distribution_figure(
    cases: pd.DataFrame, options: ReportOptions, input_unit: str = "N·m"
) -> Figure:
    """Distributions of the steady-state error and the chattering, OPID against ORS.

    One box per group (OPID; ORS per κ), whiskers at the 5 and 95 % quantiles, every case as
    a dot; only the successful cases at the nominal uncertainty scale; other axes pooled.
    Below each box: the number of cases and of failures. Logarithmic axes when the values
    span more than a factor of 20.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Error and chattering metrics.
    input_unit : str, optional
        The unit of the vehicle's inputs (the chattering's axis label).

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: (a) error, (b) chattering.
    """
    table = with_outcomes(nominal(cases), options)
    groups = controller_groups(table)
    names = metric_labels(input_unit)
    metrics = [
        (options.error_metric, "(a) steady-state tracking error"),
        (options.chattering_metric, "(b) chattering: high-passed input, worst channel"),
    ]
    rng = np.random.default_rng(0)
    with style_context():
        fig = new_figure(max(5.5, 1.6 + 0.85 * len(groups)), 5.6)
        axes = fig.subplots(2, 1, sharex=True)
        for ax, (metric, title) in zip(axes, metrics, strict=True):
            data = [g.loc[g["ok"], metric].dropna().to_numpy() for _, _, g in groups]
            positions = np.arange(1, len(groups) + 1)
            shown = [
                (p, d, c) for p, d, (_, c, _) in zip(positions, data, groups, strict=True) if d.size
            ]
            if shown:
                boxes = ax.boxplot(
                    [d for _, d, _ in shown],
                    positions=[p for p, _, _ in shown],
                    widths=0.55,
                    whis=(5, 95),
                    showfliers=False,
                    patch_artist=True,
                    medianprops={"color": "black", "linewidth": 1.2},
                )
                for patch, (_, _, color) in zip(boxes["boxes"], shown, strict=True):
                    patch.set_facecolor(color)
                    patch.set_alpha(0.35)
                    patch.set_edgecolor(color)
                for position, values, color in shown:
                    jitter = rng.uniform(-0.15, 0.15, values.size)
                    ax.scatter(
                        position + jitter,
                        values,
                        s=8,
                        color=color,
                        alpha=0.7,
                        linewidths=0,
                        zorder=3,
                    )
            labels = []
            for label, _, group in groups:
                failed = int((~group["ok"]).sum())
                note = f"n = {len(group)}" + (f", {failed} failed" if failed else "")
                labels.append(f"{label}\n{note}")
            ax.set_xticks(positions, labels)
            ax.tick_params(axis="x", labelbottom=ax is axes[-1])
            ax.set_xlim(0.4, len(groups) + 0.6)
            if wide_range(data):
                _set_log(ax, "y")
            ax.set_ylabel(names.get(metric, metric))
            ax.set_title(title, loc="left")
        fig.suptitle(
            f"OPID vs ORS over {_count_text(table)} (uncertainty scale {_scale_text(table)};\n"
            "boxes: quartiles, whiskers: 5–95 %, dots: cases)",
            fontsize=9,
        )
    return fig


def _count_text(table: pd.DataFrame) -> str:
    samples = table["sample"].nunique() if "sample" in table else len(table)
    return f"{samples} uncertainty samples" if samples > 1 else "the nominal uncertainty"


def _scale_text(table: pd.DataFrame) -> str:
    scales = sorted(table["uncertainty_scale"].unique()) if "uncertainty_scale" in table else []
    return ", ".join(f"{s:g}" for s in scales) or "1"


def kappa_tradeoff_figure(
    cases: pd.DataFrame, options: ReportOptions, input_unit: str = "N·m"
) -> Figure:
    """The boundary-layer trade-off: error and chattering against κ, and against each other.

    Medians over the successful cases at the nominal uncertainty scale, bands and bars from
    the 5 to the 95 % quantile; OPID (no boundary layer) as a dashed reference.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Error and chattering metrics.
    input_unit : str, optional
        The unit of the vehicle's inputs (the chattering's axis label).

    Returns
    -------
    matplotlib.figure.Figure
        Three axes: (a) error against κ, (b) chattering against κ, (c) error against
        chattering.
    """
    trade = kappa_tradeoff(cases, options)
    names = metric_labels(input_unit)
    ors = trade[trade["controller"] == "ors"] if len(trade) else trade
    opid = trade[trade["controller"] == "opid"] if len(trade) else trade
    panels = [
        ("error", options.error_metric, "(a) error against κ"),
        ("chattering", options.chattering_metric, "(b) chattering against κ"),
    ]
    with style_context():
        fig = new_figure(10.0, 3.5)
        axes = fig.subplots(1, 3)
        for ax, (label, metric, title) in zip(axes[:2], panels, strict=True):
            if len(ors):
                k = ors["kappa"].to_numpy()
                ax.fill_between(
                    k,
                    ors[f"{label}_q05"],
                    ors[f"{label}_q95"],
                    color=_ORS,
                    alpha=0.2,
                    linewidth=0,
                    label="ORS 5–95 %",
                )
                ax.plot(k, ors[f"{label}_q50"], marker="o", color=_ORS, label="ORS median")
                if len(k) > 1 and k.max() / k.min() > 5:
                    _set_log(ax, "x")
            if len(opid):
                row = opid.iloc[0]
                ax.axhline(row[f"{label}_q50"], color=_OPID, linestyle="--", label="OPID median")
                ax.axhspan(
                    row[f"{label}_q05"], row[f"{label}_q95"], color=_OPID, alpha=0.1, linewidth=0
                )
            columns = [f"{label}_q05", f"{label}_q50", f"{label}_q95"]
            if len(trade) and wide_range([trade[c].to_numpy() for c in columns]):
                _set_log(ax, "y")
            ax.set_xlabel("boundary layer κ (m/s)")
            ax.set_ylabel(names.get(metric, metric))
            ax.set_title(title, loc="left")
        axes[0].legend(loc="best")
        ax = axes[2]
        for frame, color, name in ((ors, _ORS, "ORS"), (opid, _OPID, "OPID")):
            if not len(frame):
                continue
            x, y = frame["chattering_q50"].to_numpy(), frame["error_q50"].to_numpy()
            ax.errorbar(
                x,
                y,
                xerr=[x - frame["chattering_q05"], frame["chattering_q95"] - x],
                yerr=[y - frame["error_q05"], frame["error_q95"] - y],
                color=color,
                marker="o" if name == "ORS" else "s",
                linestyle="-" if name == "ORS" else "none",
                capsize=2,
                elinewidth=0.7,
                label=name,
            )
            if name == "ORS":
                for kappa, xi, yi in zip(frame["kappa"], x, y, strict=True):
                    ax.annotate(
                        f"κ={kappa:g}",
                        (xi, yi),
                        textcoords="offset points",
                        xytext=(4, 4),
                        fontsize=7,
                        color=color,
                    )
        if len(trade):
            if wide_range([trade["error_q50"].to_numpy()]):
                _set_log(ax, "y")
            if wide_range([trade["chattering_q50"].to_numpy()]):
                _set_log(ax, "x")
        ax.set_xlabel(names.get(options.chattering_metric, options.chattering_metric))
        ax.set_ylabel(names.get(options.error_metric, options.error_metric))
        ax.set_title("(c) error against chattering", loc="left")
        ax.legend(loc="best")
        table = nominal(cases)
        fig.suptitle(
            f"Boundary-layer trade-off over {_count_text(table)} (medians; bands and bars 5–95 %)",
            fontsize=9,
        )
    return fig


def _wilson(held: float, n: int, z: float = 1.96) -> tuple[float, float]:
    """95 % Wilson interval of a fraction."""
    if n == 0:
        return math.nan, math.nan
    center = (held + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(held * (1 - held) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    # rounding near 0 and 1 must not leave the estimate outside its interval or [0, 1]
    return max(0.0, min(center - half, held)), min(1.0, max(center + half, held))


def assumption_figure(cases: pd.DataFrame, options: ReportOptions) -> Figure:
    """Fractions of cases in which Assumptions 9 and 11 held, and that tracked, against the
    uncertainty scale.

    A case held an assumption if its monitor held at every monitored step; it tracked if it
    succeeded with a steady-state error within the tolerance. Failed cases count as neither.
    (a) the assumptions per controller, with 95 % Wilson intervals; (b) tracking, OPID and
    ORS per κ (the boundary layer sets the precision, Remark 7).

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Tolerance and error metric.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes: (a) assumptions, (b) tracking; for a sweep at one uncertainty scale (where
        lines against the scale would be single points on one vertical line) one axes of
        bars instead: the three fractions per controller group (OPID; ORS per κ).
    """
    table = assumption_table(cases, options)
    outcomes = with_outcomes(cases, options)
    scales = np.sort(outcomes["uncertainty_scale"].unique()) if len(outcomes) else np.array([1.0])
    if len(scales) == 1:
        return _assumption_bars(outcomes, options, float(scales[0]))
    span = float(scales[-1] - scales[0]) or 1.0
    with style_context():
        fig = new_figure(9.0, 3.6)
        axes = fig.subplots(1, 2, sharey=True)
        controllers = list(dict.fromkeys(table["controller"])) if len(table) else []
        drawn = [
            (controller, column, label, linestyle, marker)
            for column, label, linestyle, marker in (
                ("assumption9_held", "Assumption 9", "-", "o"),
                ("assumption11_held", "Assumption 11", ":", "s"),
            )
            for controller in controllers
        ]
        for number, (controller, column, label, linestyle, marker) in enumerate(drawn):
            rows = table[table["controller"] == controller]
            shift = (number - (len(drawn) - 1) / 2) * 0.008 * span
            x = rows["uncertainty_scale"].to_numpy() + shift
            y = rows[column].to_numpy()
            bounds = np.array([_wilson(f, n) for f, n in zip(y, rows["cases"], strict=True)])
            color = controller_style(controller.upper())["color"]
            axes[0].errorbar(
                x,
                y,
                yerr=[y - bounds[:, 0], bounds[:, 1] - y],
                color=color,
                linestyle=linestyle,
                marker=marker,
                markersize=4,
                capsize=2,
                elinewidth=0.6,
                label=f"{controller.upper()}: {label}",
            )
        lines = []
        opid = outcomes[outcomes["controller"] == "opid"]
        if len(opid):
            lines.append(("OPID", _OPID, "--", "s", opid))
        ors = outcomes[outcomes["controller"] == "ors"]
        kappas = sorted(ors["kappa"].dropna().unique())
        shades = _greens(len(kappas))
        for kappa, shade in zip(kappas, shades, strict=True):
            label = f"ORS κ = {kappa:g}" if len(kappas) > 1 else "ORS"
            lines.append((label, shade, "-", "o", ors[ors["kappa"] == kappa]))
        for label, color, linestyle, marker, group in lines:
            fractions = group.groupby("uncertainty_scale")["tracked"].mean()
            axes[1].plot(
                fractions.index,
                fractions.to_numpy(),
                color=color,
                linestyle=linestyle,
                marker=marker,
                markersize=4,
                label=label,
            )
        titles = (
            "(a) assumptions held over the whole run (95 % intervals)",
            f"(b) tracked: error ≤ {options.tracking_tolerance_m:g} m",
        )
        for ax, title in zip(axes, titles, strict=True):
            ax.axvline(1.0, color=BOUND_COLOR, linestyle="--", linewidth=0.8)
            ax.set_xlim(scales[0] - 0.08 * span, scales[-1] + 0.08 * span)
            ax.set_xlabel("uncertainty scale (× Table I magnitudes)")
            ax.set_title(title, loc="left")
            ax.set_ylim(-0.04, 1.04)
        axes[0].legend(loc="lower left", fontsize=7)
        axes[1].legend(loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=7)
        axes[0].set_ylabel("fraction of cases")
        samples = cases["sample"].nunique() if len(cases) else 0
        fig.suptitle(
            "Assumptions 9 and 11 and tracking against the uncertainty magnitude "
            f"({samples} samples per point)",
            fontsize=9,
        )
    return fig


def _assumption_bars(outcomes: pd.DataFrame, options: ReportOptions, scale: float) -> Figure:
    """The fractions of :func:`assumption_figure` as bars per group, at one scale."""
    measures = (
        ("assumption9_held", "Assumption 9 held", 0.9, ""),
        ("assumption11_held", "Assumption 11 held", 0.55, ""),
        ("tracked", f"tracked (error ≤ {options.tracking_tolerance_m:g} m)", 0.3, "//"),
    )
    groups = controller_groups(outcomes)
    width = 0.26
    with style_context():
        fig = new_figure(max(5.5, 1.8 + 1.1 * len(groups)), 3.8)
        ax = fig.subplots()
        for m, (column, label, alpha, hatch) in enumerate(measures):
            for g, (_, color, group) in enumerate(groups):
                held = float(group[column].mean()) if len(group) else math.nan
                low, high = _wilson(held, len(group))
                x = g + (m - 1) * width
                ax.bar(
                    x,
                    held,
                    width=width * 0.92,
                    color=color,
                    alpha=alpha,
                    hatch=hatch,
                    edgecolor=color,
                    label=label if g == 0 else None,
                )
                ax.errorbar(
                    x,
                    held,
                    yerr=[[held - low], [high - held]],
                    color="black",
                    capsize=2,
                    elinewidth=0.7,
                )
        ax.set_xticks(range(len(groups)), [f"{label}\nn = {len(g)}" for label, _, g in groups])
        ax.set_ylim(0.0, 1.1)
        ax.set_ylabel("fraction of cases")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.22), ncols=3, fontsize=7)
        ax.set_title(
            f"one uncertainty scale ({scale:g}): fractions per controller (95 % intervals)",
            loc="left",
        )
        fig.suptitle("Assumptions 9 and 11 held over the whole run, and tracking", fontsize=9)
    return fig


def _greens(count: int) -> list[str]:
    """``count`` shades from light to dark ending at the ORS color (small κ darkest)."""
    if count <= 1:
        return [_ORS] * count
    from matplotlib.colors import to_hex, to_rgb

    dark, light = np.array(to_rgb("#00452F")), np.array(to_rgb("#7FD8B9"))
    return [to_hex(dark + (light - dark) * i / (count - 1)) for i in range(count)]


def sweep_figures(
    cases: pd.DataFrame, options: ReportOptions, input_unit: str = "N·m"
) -> dict[str, Figure]:
    """The figures of a sweep, keyed by file stem (:data:`SWEEP_STEMS`).

    ``sweep_kappa_tradeoff`` is drawn only when the table has ORS cases.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        How to read it.
    input_unit : str, optional
        The unit of the vehicle's inputs (the chattering's axis labels).

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        The figures.
    """
    figures = {"sweep_errors": error_distribution_figure(cases, options, input_unit)}
    if (cases["controller"] == "ors").any():
        figures["sweep_kappa_tradeoff"] = kappa_tradeoff_figure(cases, options, input_unit)
    figures["sweep_assumptions"] = assumption_figure(cases, options)
    return figures


def sweep_report(out_dir: str | os.PathLike[str]) -> list[Path]:
    """Rewrite the summary and redraw the figures of a sweep folder from its stored table.

    Parameters
    ----------
    out_dir : path-like
        A folder written by :func:`~pfaffian.experiments.sweep.run_sweep`.

    Returns
    -------
    list of pathlib.Path
        ``summary.parquet``, ``summary.md`` and the PNG and SVG of every figure (in
        ``figures/``).

    Raises
    ------
    ValidationError
        Naming ``out`` if the folder holds no sweep or no table.
    """
    folder = Path(out_dir)
    meta = read_sweep_file(folder)
    cases = load_cases(folder)
    paths = write_summary(folder, cases, meta)
    if cases.empty:
        return paths
    figures = sweep_figures(cases, options_from(meta), input_unit_from(meta))
    for stem, figure in figures.items():
        paths.extend(save_figure(figure, folder / "figures", stem))
    return paths
