"""The page of a sweep folder, from its stored table (``cases.parquet``, ``sweep.json``).

Interactive versions of the sweep's figures — the error and chattering distributions of
OPID and ORS per κ (every case a dot, hover for its parameters), the κ trade-off, the
fractions of cases in which Assumptions 9 and 11 held and that tracked — and a table of the
worst cases with their parameters.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pfaffian.experiments.sweep_report import (
    assumption_table,
    input_unit_from,
    kappa_tradeoff,
    nominal,
    options_from,
    with_outcomes,
)
from pfaffian.experiments.sweep_store import load_cases, read_sweep_file
from pfaffian.plotting.style import controller_style
from pfaffian.plotting.sweep import controller_groups, metric_labels, wide_range
from pfaffian.plotting.tables import format_value
from pfaffian.report import html

#: Rows of the worst-cases table.
WORST_CASES = 10
_TOOLS = "pan,wheel_zoom,box_zoom,reset,save,hover"


def sweep_page(folder: Path) -> str:
    """The HTML page of a sweep folder.

    Parameters
    ----------
    folder : pathlib.Path
        A folder written by ``pfaffian sweep``.

    Returns
    -------
    str
        The document.
    """
    from bokeh.layouts import gridplot

    meta = read_sweep_file(folder)
    options = options_from(meta)
    labels = metric_labels(input_unit_from(meta))
    cases = load_cases(folder)
    table = with_outcomes(cases, options)
    drawn = list(meta.get("distributions", {}))
    plots = [
        _distribution(table, options.error_metric, "Steady-state error per case", drawn, labels),
        _distribution(table, options.chattering_metric, "Chattering per case", drawn, labels),
        *_tradeoff(cases, options, labels),
        _assumptions(cases, options),
    ]
    grid = gridplot(
        [p for p in plots if p is not None],
        ncols=2,
        sizing_mode="stretch_width",
        toolbar_options={"logo": None},
    )
    ok = int(table["ok"].sum())
    counts = (
        f"{len(table)} cases ({ok} ok), "
        f"{table['sample'].nunique()} uncertainty draws per grid point"
    )
    description = meta.get("description", "")
    subtitle = f"{description} — {counts}" if description else counts
    files = sorted(
        str(p.relative_to(folder))
        for p in folder.rglob("*")
        if p.is_file() and p.name != "report.html" and "parts" not in p.parts
    )
    sections = [
        html.section(
            f"Worst {WORST_CASES} cases by {options.error_metric}",
            _worst_cases(table, options, drawn, labels),
            "Failed cases come first; the drawn parameters are this case's draw.",
        ),
        html.section(
            "Sweep",
            html.table(
                ["key", "value"],
                [
                    [k, str(meta[k])]
                    for k in (
                        "name",
                        "scenario",
                        "samples",
                        "seed",
                        "duration_s",
                        "varying_axes",
                        "report",
                    )
                    if meta.get(k) is not None
                ],
                left=2,
            ),
        ),
        html.section("Result files", html.file_list(files)),
    ]
    return html.page(
        f"pfaffian report: sweep {meta.get('name', folder.name)}", subtitle, sections, grid
    )


def _figure(title: str, **options: Any) -> Any:
    from bokeh.plotting import figure

    fig = figure(title=title, height=330, sizing_mode="stretch_width", tools=_TOOLS, **options)
    fig.toolbar.logo = None
    fig.toolbar.autohide = True
    return fig


def _distribution(
    table: pd.DataFrame, metric: str, title: str, drawn: list[str], labels: dict[str, str]
) -> Any | None:
    """Every successful case at the nominal scale as a dot, per group; bars 5–95 %, median."""
    from bokeh.models import ColumnDataSource, FactorRange

    groups = [
        (label.replace("\n", " ").replace(" = ", "="), color, g[g["ok"]])
        for label, color, g in controller_groups(nominal(table))
    ]
    groups = [(label, color, g) for label, color, g in groups if g[metric].notna().any()]
    if not groups:
        return None
    log = wide_range([g[metric].to_numpy() for _, _, g in groups])
    fig = _figure(
        f"{title} ({labels.get(metric, metric)})",
        x_range=FactorRange(*[label for label, _, _ in groups]),
        y_axis_type="log" if log else "linear",
        y_axis_label=labels.get(metric, metric),
    )
    rng = np.random.default_rng(0)
    for label, color, group in groups:
        values = group[metric].to_numpy(dtype=float)
        q05, q50, q95 = np.quantile(values, [0.05, 0.5, 0.95])
        fig.segment([label], [q05], [label], [q95], line_color=color, line_width=8, alpha=0.25)
        fig.scatter([label], [q50], marker="dash", size=26, color="black", line_width=2)
        data = {
            "x": [(label, float(j)) for j in rng.uniform(-0.25, 0.25, len(values))],
            "value": values,
            "case": group["case"].to_numpy(),
        }
        for name in drawn:
            data[name] = group[name].to_numpy()
        fig.scatter(
            "x",
            "value",
            source=ColumnDataSource(data),
            size=7,
            color=color,
            alpha=0.75,
            line_color="white",
        )
    if log:
        _readable_log_axes(fig, y=[g[metric].to_numpy() for _, _, g in groups])
    fig.hover.tooltips = [
        ("case", "@case"),
        ("value", "@value{0.0000}"),
        *[(n, f"@{{{n}}}{{0.000}}") for n in drawn],
    ]
    fig.xaxis.major_label_orientation = 0.5 if len(groups) > 5 else 0.0
    return fig


def _log_ticks(values: list[Any]) -> list[float]:
    """Ticks at 1, 2 and 5 per decade over the positive finite values (so that a range
    within a decade or two is labelled throughout, not at one or two powers of ten)."""
    data = np.concatenate([np.asarray(v, dtype=float).ravel() for v in values])
    data = data[np.isfinite(data) & (data > 0)]
    if not data.size:
        return []
    low, high = np.floor(np.log10(data.min())), np.ceil(np.log10(data.max()))
    ticks = [float(m * 10.0**e) for e in np.arange(low, high + 1) for m in (1, 2, 5)]
    return [t for t in ticks if data.min() / 1.5 <= t <= data.max() * 1.5]


def _readable_log_axes(fig: Any, x: list[Any] | None = None, y: list[Any] | None = None) -> None:
    """1-2-5 ticks (:func:`_log_ticks`) on the log axes whose values are given."""
    from bokeh.models import FixedTicker

    for values, axis in ((x, fig.xaxis), (y, fig.yaxis)):
        if values is not None:
            axis.ticker = FixedTicker(ticks=_log_ticks(values))


def _tradeoff(cases: pd.DataFrame, options: Any, labels: dict[str, str]) -> list[Any]:
    """Error and chattering medians (bands 5–95 %) against κ; OPID as a dashed reference."""
    trade = kappa_tradeoff(cases, options)
    if trade.empty or not (trade["controller"] == "ors").any():
        return []
    ors = trade[trade["controller"] == "ors"]
    opid = trade[trade["controller"] == "opid"]
    k = ors["kappa"].to_numpy()
    wide = len(k) > 1 and k.max() / k.min() > 5
    figures = []
    ors_color = controller_style("ORS")["color"]
    opid_color = controller_style("OPID")["color"]
    for label, metric in (
        ("error", options.error_metric),
        ("chattering", options.chattering_metric),
    ):
        columns = [f"{label}_q05", f"{label}_q50", f"{label}_q95"]
        log = wide_range([trade[c].to_numpy() for c in columns])
        fig = _figure(
            f"κ trade-off: {label} (median, band 5–95 %)",
            x_axis_type="log" if wide else "linear",
            y_axis_type="log" if log else "linear",
            x_axis_label="boundary layer κ (m/s)",
            y_axis_label=labels.get(metric, metric),
        )
        fig.varea(k, ors[f"{label}_q05"], ors[f"{label}_q95"], color=ors_color, alpha=0.2)
        fig.line(k, ors[f"{label}_q50"], color=ors_color, line_width=2, legend_label="ORS")
        fig.scatter(k, ors[f"{label}_q50"], color=ors_color, size=8)
        if len(opid):  # drawn as glyphs (not annotations) so the axis range includes it
            row = opid.iloc[0]
            ends = [float(k.min()), float(k.max())]
            fig.varea(
                ends,
                [row[f"{label}_q05"]] * 2,
                [row[f"{label}_q95"]] * 2,
                color=opid_color,
                alpha=0.1,
            )
            fig.line(
                ends,
                [row[f"{label}_q50"]] * 2,
                color=opid_color,
                line_dash="dashed",
                line_width=2,
                legend_label="OPID median (no κ)",
            )
        _readable_log_axes(
            fig,
            x=[k] if wide else None,
            y=[trade[c].to_numpy() for c in columns] if log else None,
        )
        legend = fig.legend[0]
        legend.orientation = "horizontal"
        legend.border_line_alpha = 0
        fig.add_layout(legend, "below")
        figures.append(fig)
    return figures


def _assumptions(cases: pd.DataFrame, options: Any) -> Any | None:
    """Fractions of cases in which Assumptions 9 and 11 held, and that tracked, per
    controller: bars at one uncertainty scale, lines against the scale when it varies."""
    from bokeh.models import ColumnDataSource, FactorRange

    table = assumption_table(cases, options)
    if table.empty:
        return None
    measures = (
        ("assumption9_held", "Assumption 9 held", "solid", 0.9),
        ("assumption11_held", "Assumption 11 held", "dashed", 0.6),
        ("tracked", "tracked", "dotted", 0.35),
    )
    title = f"Fraction of cases (tracked: error ≤ {options.tracking_tolerance_m:g} m)"
    scales = sorted(table["uncertainty_scale"].unique())
    if len(scales) > 1:
        fig = _figure(
            title,
            y_range=(-0.03, 1.05),
            y_axis_label="fraction of cases",
            x_axis_label="uncertainty scale (× the scenario's magnitudes)",
        )
        for controller, rows in table.groupby("controller", sort=False):
            color = controller_style(controller.upper())["color"]
            for key, text, dash, _ in measures:
                fig.line(
                    rows["uncertainty_scale"],
                    rows[key],
                    color=color,
                    line_dash=dash,
                    line_width=2,
                    legend_label=f"{controller.upper()}: {text}",
                )
                fig.scatter(rows["uncertainty_scale"], rows[key], color=color, size=6)
        legend = fig.legend[0]
        legend.click_policy = "hide"
        legend.label_text_font_size = "10px"
        fig.add_layout(legend, "right")
        return fig
    rows = [
        {
            "x": (row["controller"].upper(), text),
            "value": row[key],
            "cases": row["cases"],
            "color": controller_style(row["controller"].upper())["color"],
            "alpha": alpha,
        }
        for _, row in table.iterrows()
        for key, text, _, alpha in measures
    ]
    source = ColumnDataSource({k: [r[k] for r in rows] for k in rows[0]})
    fig = _figure(
        title,
        x_range=FactorRange(*[r["x"] for r in rows]),
        y_range=(0, 1.05),
        y_axis_label="fraction of cases",
    )
    fig.vbar("x", top="value", width=0.8, source=source, color="color", alpha="alpha")
    fig.hover.tooltips = [("", "@x"), ("fraction", "@value{0.00}"), ("cases", "@cases")]
    fig.xaxis.major_label_orientation = 0.9
    return fig


def _worst_cases(
    table: pd.DataFrame, options: Any, drawn: list[str], labels: dict[str, str]
) -> str:
    metric, chatter = options.error_metric, options.chattering_metric
    ordered = table.assign(_failed=~table["ok"]).sort_values(
        ["_failed", metric], ascending=[False, False], na_position="first"
    )
    head = [
        "case",
        "controller",
        "κ (m/s)",
        "uncertainty ×",
        *drawn,
        "status",
        labels.get(metric, metric),
        labels.get(chatter, chatter),
    ]
    rows = []
    for _, row in ordered.head(WORST_CASES).iterrows():
        kappa = "—" if row["controller"] == "opid" else format_value(row["kappa"])
        rows.append(
            [
                int(row["case"]),
                row["controller"].upper(),
                kappa,
                format_value(row["uncertainty_scale"]),
                *[format_value(row[name]) for name in drawn],
                row["status"],
                format_value(row[metric]),
                format_value(row[chatter]),
            ]
        )
    return html.table(head, rows, left=2)
