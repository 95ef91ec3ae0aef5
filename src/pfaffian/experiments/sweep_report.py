"""Summaries of a sweep's table: quantiles per grid point, the κ trade-off, the assumptions.

From ``cases.parquet`` (:mod:`~pfaffian.experiments.sweep`) this module derives, per case,
whether it succeeded (``ok``), whether Assumption 9 and Assumption 11 held over the whole run
(``assumption9_held``: the monitor's ``assumption9_fraction == 1``, resp. 11; a failed case
counts as not held), and whether it tracked (succeeded with a steady-state error at most the
tolerance); then, per grid point, the number of cases and failures and the 5, 50 and 95 %
quantiles and mean of the main metrics (:data:`SUMMARY_METRICS`; over the successful cases).
:func:`write_summary` writes them to ``summary.parquet`` and ``summary.md``.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import pandas as pd

from pfaffian.experiments.sweep_spec import GRID_AXES, SCENARIO_AXES, ReportOptions
from pfaffian.experiments.sweep_store import write_parquet, write_text

#: Metrics summarized per grid point.
SUMMARY_METRICS = (
    "max_position_error_m",
    "rms_position_error_m",
    "max_output_error_m",
    "rms_output_error_m",
    "chattering_rms",
    "chattering_peak",
    "peak_wheel_input",
    "settling_time_s",
    "min_eps1_margin",
    "min_eps2_margin",
    "case_wall_s",
)
QUANTILES = (0.05, 0.5, 0.95)
#: Readable names and units of the grid axes (table headers).
AXIS_LABELS = {
    "controller": "controller",
    "kappa": "κ (m/s)",
    "eps1": "ε₁",
    "eps2": "ε₂ (m/s²)",
    "beta0": "β₀ (m/s²)",
    "tf_s": "t_f (s)",
    "Kv": "K_v",
    "Ke": "K_e",
    "uncertainty_scale": "uncertainty ×",
    **{axis: axis for axis in SCENARIO_AXES},  # section.key names the scenario key
}
#: Table columns of each axis (pairs are two columns).
AXIS_COLUMNS = {
    **{axis: (axis,) for axis in GRID_AXES},
    "Kv": ("Kv_1", "Kv_2"),
    "Ke": ("Ke_1", "Ke_2"),
}


def options_from(meta: dict[str, Any]) -> ReportOptions:
    """The report options stored in ``sweep.json``.

    Parameters
    ----------
    meta : dict
        Content of ``sweep.json``.

    Returns
    -------
    ReportOptions
        The options (defaults where missing).
    """
    return ReportOptions(**meta.get("report", {}))


def input_unit_from(meta: dict[str, Any]) -> str:
    """The unit of the chattering metrics of a sweep, from its ``sweep.json``.

    Parameters
    ----------
    meta : dict
        Content of ``sweep.json`` (its ``input_units``,
        :func:`~pfaffian.experiments.sweep_spec.input_units`).

    Returns
    -------
    str
        ``"N·m"``, ``"N"``, or ``"N or N·m"`` for a vehicle with both (the worst channel's
        unit, as :meth:`~pfaffian.sim.metrics.MetricSpec.metric_units`); ``"N·m"`` for a
        ``sweep.json`` of an earlier version, which stored no units.
    """
    units = meta.get("input_units")
    found = sorted(set(units.values())) if isinstance(units, dict) else []
    return " or ".join(found) or "N·m"


def with_outcomes(cases: pd.DataFrame, options: ReportOptions) -> pd.DataFrame:
    """The table with the boolean columns ``ok``, ``assumption9_held``, ``assumption11_held``
    and ``tracked``.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Tolerance and error metric.

    Returns
    -------
    pandas.DataFrame
        A copy with the four columns.
    """
    table = cases.copy()
    ok = (table["status"] == "ok").fillna(False).astype(bool)
    table["ok"] = ok
    for number in (9, 11):
        fraction = table.get(f"assumption{number}_fraction", pd.Series(math.nan, table.index))
        table[f"assumption{number}_held"] = ok & (fraction == 1.0)
    error = table.get(options.error_metric, pd.Series(math.nan, table.index))
    table["tracked"] = ok & (error <= options.tracking_tolerance_m)
    return table


def axis_columns(axes: list[str] | tuple[str, ...]) -> list[str]:
    """The table columns of some grid axes (``Kv`` → ``Kv_1``, ``Kv_2``).

    Parameters
    ----------
    axes : sequence of str
        Grid axes.

    Returns
    -------
    list of str
        Columns.
    """
    return [column for axis in axes for column in AXIS_COLUMNS[axis]]


def summarize(cases: pd.DataFrame, options: ReportOptions) -> pd.DataFrame:
    """Quantiles per grid point.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Tolerance and error metric.

    Returns
    -------
    pandas.DataFrame
        One row per grid point: ``point``, the controller and settings, ``cases``, ``failed``,
        the fractions ``assumption9_held``, ``assumption11_held``, ``tracked``, and
        ``<metric>_q05``, ``_q50``, ``_q95``, ``_mean`` for :data:`SUMMARY_METRICS`.
    """
    if cases.empty:
        return pd.DataFrame()
    table = with_outcomes(cases, options)
    settings = axis_columns(GRID_AXES)
    rows = []
    for point, group in table.groupby("point", sort=True):
        first = group.iloc[0]
        row: dict[str, Any] = {"point": int(point)}
        row.update({column: first[column] for column in settings if column in group})
        row["cases"] = len(group)
        row["failed"] = int((~group["ok"]).sum())
        for column in ("assumption9_held", "assumption11_held", "tracked"):
            row[column] = float(group[column].mean())
        good = group[group["ok"]]
        for metric in SUMMARY_METRICS:
            values = good[metric].dropna() if metric in good else pd.Series(dtype=float)
            for q in QUANTILES:
                row[f"{metric}_q{round(q * 100):02d}"] = (
                    float(values.quantile(q)) if len(values) else math.nan
                )
            row[f"{metric}_mean"] = float(values.mean()) if len(values) else math.nan
        rows.append(row)
    return pd.DataFrame(rows)


def kappa_tradeoff(cases: pd.DataFrame, options: ReportOptions) -> pd.DataFrame:
    """Steady-state error and chattering against κ (ORS), with OPID as a reference row.

    Only cases at the nominal uncertainty scale (1, if the sweep has it) enter; other axes
    are pooled.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Error and chattering metrics.

    Returns
    -------
    pandas.DataFrame
        Rows ``controller``, ``kappa`` (NaN for OPID), ``cases``, ``error_q05``,
        ``error_q50``, ``error_q95``, ``chattering_q05``, ``chattering_q50``,
        ``chattering_q95``.
    """
    table = nominal(with_outcomes(cases, options))
    table = table[table["ok"]]
    rows = []
    groups = [("opid", math.nan, table[table["controller"] == "opid"])]
    ors = table[table["controller"] == "ors"]
    groups += [("ors", float(k), g) for k, g in ors.groupby("kappa", sort=True)]
    for controller, kappa, group in groups:
        if group.empty:
            continue
        row: dict[str, Any] = {"controller": controller, "kappa": kappa, "cases": len(group)}
        for label, metric in (
            ("error", options.error_metric),
            ("chattering", options.chattering_metric),
        ):
            for q in QUANTILES:
                row[f"{label}_q{round(q * 100):02d}"] = float(group[metric].quantile(q))
        rows.append(row)
    return pd.DataFrame(rows)


def nominal(cases: pd.DataFrame) -> pd.DataFrame:
    """The cases at uncertainty scale 1 if there are any, else all.

    Parameters
    ----------
    cases : pandas.DataFrame
        A table.

    Returns
    -------
    pandas.DataFrame
        The selection.
    """
    if "uncertainty_scale" not in cases:
        return cases
    at_one = cases[cases["uncertainty_scale"] == 1.0]
    return at_one if len(at_one) else cases


def assumption_table(cases: pd.DataFrame, options: ReportOptions) -> pd.DataFrame:
    """Fractions of cases where the assumptions held and that tracked, per scale and controller.

    Parameters
    ----------
    cases : pandas.DataFrame
        The sweep's table.
    options : ReportOptions
        Tolerance and error metric.

    Returns
    -------
    pandas.DataFrame
        Rows ``uncertainty_scale``, ``controller``, ``cases``, ``assumption9_held``,
        ``assumption11_held``, ``tracked`` (fractions), ``failed`` (count).
    """
    table = with_outcomes(cases, options)
    rows = []
    for (scale, controller), group in table.groupby(["uncertainty_scale", "controller"], sort=True):
        rows.append(
            {
                "uncertainty_scale": float(scale),
                "controller": str(controller),
                "cases": len(group),
                "assumption9_held": float(group["assumption9_held"].mean()),
                "assumption11_held": float(group["assumption11_held"].mean()),
                "tracked": float(group["tracked"].mean()),
                "failed": int((~group["ok"]).sum()),
            }
        )
    return pd.DataFrame(rows)


def _g(value: Any, digits: int = 3) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "–"
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_g(v, digits) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def _range(row: pd.Series, metric: str) -> str:
    q50, q05, q95 = (row.get(f"{metric}_q{q}") for q in ("50", "05", "95"))
    if q50 is None or math.isnan(q50):
        return "–"
    return f"{q50:.3g} [{q05:.3g}, {q95:.3g}]"


def _table(headers: list[str], rows: list[list[str]]) -> list[str]:
    lines = ["| " + " | ".join(headers) + " |", "|" + "|".join(" --- " for _ in headers) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return lines


def _axis_value(row: pd.Series, axis: str) -> str:
    if axis == "controller":
        return str(row["controller"]).upper()
    if axis in ("Kv", "Ke"):
        return f"[{_g(row[f'{axis}_1'])}, {_g(row[f'{axis}_2'])}]"
    return _g(row[axis])


def summary_markdown(meta: dict[str, Any], cases: pd.DataFrame, summary: pd.DataFrame) -> str:
    """The summary as markdown: the sweep, a table per grid point, the κ trade-off and the
    assumptions against the uncertainty scale.

    Parameters
    ----------
    meta : dict
        Content of ``sweep.json``.
    cases : pandas.DataFrame
        The sweep's table.
    summary : pandas.DataFrame
        :func:`summarize` of it.

    Returns
    -------
    str
        Markdown text.
    """
    options, unit = options_from(meta), input_unit_from(meta)
    base = meta.get("base_scenario", {})
    sim = base.get("simulation", {})
    lines = [f"# Sweep `{meta.get('name', '')}`", ""]
    if meta.get("description"):
        lines += [meta["description"], ""]
    statuses = cases["status"].value_counts().to_dict() if len(cases) else {}
    status_text = ", ".join(f"{k} {v}" for k, v in statuses.items()) or "none"
    lines.append(
        f"{len(cases)} of {meta.get('cases')} cases stored ({meta.get('points')} grid points × "
        f"{meta.get('samples')} samples, seed {meta.get('seed')}) of `{meta.get('scenario')}`: "
        f"{_g(sim.get('duration_s'))} s at dt = {_g(sim.get('dt_s'))} s, uncertainty variant "
        f"`{meta.get('variant')}`. Statuses: {status_text}."
    )
    run = meta.get("last_run") or {}
    if run:
        lines.append(
            f"Last run: {run.get('run')} cases on {run.get('workers')} workers in "
            f"{run.get('wall_s', 0):.1f} s (start-up {run.get('startup_s', 0):.1f} s, "
            f"simulation {run.get('simulation_s', 0):.1f} s)."
        )
    if meta.get("distributions"):
        drawn = "; ".join(
            f"{name} ~ {d['kind']}("
            + ", ".join(f"{k}={v:g}" for k, v in d.items() if k != "kind")
            + ")"
            for name, d in meta["distributions"].items()
        )
        lines.append(f"Drawn: {drawn}.")
    varying = [a for a in meta.get("varying_axes", []) if a != "controller"]
    fixed = [a for a in GRID_AXES if a not in varying and a != "controller"]
    grid = meta.get("grid", {})
    lines.append(
        "Fixed: "
        + ", ".join(f"{AXIS_LABELS[a]} = {_g(grid[a][0]) if a in grid else '–'}" for a in fixed)
        + "."
    )
    err, chat = options.error_metric, options.chattering_metric
    lines += [
        "",
        f"Steady-state error: `{err}` (m); chattering: `{chat}` ({unit}); median [5 %, 95 %] "
        f"over the successful cases. A case *held* Assumption 9 (11) if its monitor held at "
        f"every monitored step; it *tracked* if it succeeded with error ≤ "
        f"{options.tracking_tolerance_m:g} m.",
        "",
        "## Per grid point",
        "",
    ]
    if not summary.empty:
        axes = ["controller", *varying]
        headers = [AXIS_LABELS[a] for a in axes] + [
            "cases",
            "failed",
            "error (m)",
            f"chattering ({unit})",
            "A9 held",
            "A11 held",
            "tracked",
        ]
        rows = [
            [_axis_value(row, a) for a in axes]
            + [
                str(int(row["cases"])),
                str(int(row["failed"])),
                _range(row, err),
                _range(row, chat),
                f"{row['assumption9_held']:.0%}",
                f"{row['assumption11_held']:.0%}",
                f"{row['tracked']:.0%}",
            ]
            for _, row in summary.iterrows()
        ]
        lines += _table(headers, rows)
    trade = kappa_tradeoff(cases, options) if len(cases) else pd.DataFrame()
    ors = trade[trade["controller"] == "ors"] if len(trade) else trade
    if len(ors) > 1:
        reference = ors.iloc[(ors["kappa"] - 0.55).abs().argmin()]
        lines += [
            "",
            "## κ trade-off (ORS, nominal uncertainty)",
            "",
            f"Relative to κ = {reference['kappa']:g}. Smaller κ should give a smaller error and "
            "more chattering (Sec. V).",
            "",
        ]
        rows = []
        for _, row in trade.iterrows():
            label = "OPID" if row["controller"] == "opid" else f"{row['kappa']:g}"
            rows.append(
                [
                    label,
                    str(int(row["cases"])),
                    f"{row['error_q50']:.3g}",
                    f"{row['error_q50'] / reference['error_q50']:.2f}",
                    f"{row['chattering_q50']:.3g}",
                    f"{row['chattering_q50'] / reference['chattering_q50']:.2f}",
                ]
            )
        lines += _table(
            ["κ (m/s)", "cases", "error q50 (m)", "× ref", f"chattering q50 ({unit})", "× ref"],
            rows,
        )
    scales = assumption_table(cases, options) if len(cases) else pd.DataFrame()
    if len(scales) and scales["uncertainty_scale"].nunique() > 1:
        lines += ["", "## Assumptions against the uncertainty scale", ""]
        rows = [
            [
                _g(row["uncertainty_scale"]),
                str(row["controller"]).upper(),
                str(int(row["cases"])),
                f"{row['assumption9_held']:.0%}",
                f"{row['assumption11_held']:.0%}",
                f"{row['tracked']:.0%}",
                str(int(row["failed"])),
            ]
            for _, row in scales.iterrows()
        ]
        lines += _table(
            ["uncertainty ×", "controller", "cases", "A9 held", "A11 held", "tracked", "failed"],
            rows,
        )
    failures = cases[cases["status"] != "ok"] if len(cases) else cases
    if len(failures):
        lines += ["", "## Failed cases", ""]
        rows = [
            [
                str(int(r["case"])),
                str(r["controller"]).upper(),
                str(r["status"]),
                str(r["error"]).replace("|", "/")[:120],
            ]
            for _, r in failures.head(20).iterrows()
        ]
        lines += _table(["case", "controller", "status", "error"], rows)
        if len(failures) > 20:
            lines.append(f"\n… and {len(failures) - 20} more (see cases.parquet).")
    return "\n".join(lines) + "\n"


def write_summary(
    out_dir: str | os.PathLike[str], cases: pd.DataFrame, meta: dict[str, Any]
) -> list[Path]:
    """Write ``summary.parquet`` and ``summary.md`` atomically.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.
    cases : pandas.DataFrame
        The sweep's table.
    meta : dict
        Content of ``sweep.json``.

    Returns
    -------
    list of pathlib.Path
        The two files.
    """
    folder = Path(out_dir)
    summary = summarize(cases, options_from(meta))
    return [
        write_parquet(summary, folder / "summary.parquet"),
        write_text(summary_markdown(meta, cases, summary), folder / "summary.md"),
    ]
