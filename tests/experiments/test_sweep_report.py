"""Sweep summaries and figures from a synthetic table (no simulation)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from pfaffian.errors import ValidationError
from pfaffian.experiments.sweep_report import (
    assumption_table,
    kappa_tradeoff,
    summarize,
    summary_markdown,
    with_outcomes,
)
from pfaffian.experiments.sweep_spec import ReportOptions, parse_sweep_spec
from pfaffian.experiments.sweep_store import CASES_FILE, write_parquet, write_sweep_file
from pfaffian.plotting.sweep import (
    SWEEP_STEMS,
    assumption_figure,
    error_distribution_figure,
    kappa_tradeoff_figure,
    sweep_figures,
    sweep_report,
)

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
KAPPAS = (0.1, 0.55, 1.0)
SCALES = (0.5, 1.0, 2.0)
SAMPLES = 5
OPTIONS = ReportOptions(tracking_tolerance_m=0.05)


def synthetic_spec():
    return parse_sweep_spec(
        {
            "scenario": "paper.toml",
            "samples": SAMPLES,
            "duration_s": 20.0,
            "grid": {"kappa": list(KAPPAS), "uncertainty_scale": list(SCALES)},
            "distributions": {"m_l": {"kind": "uniform", "low": 200.0, "high": 300.0}},
            "report": {"tracking_tolerance_m": 0.05},
        },
        SCENARIOS,
    )


def synthetic_cases() -> pd.DataFrame:
    """Rows in the order of synthetic_spec: error grows with kappa and scale, chattering
    falls with kappa; the assumptions hold up to scale 1; one ORS case diverged."""
    spec = synthetic_spec()
    rng = np.random.default_rng(0)
    rows = []
    for case in spec.cases:
        kappa = case.settings["kappa"]
        scale = case.settings["uncertainty_scale"]
        ors = case.controller == "ors"
        noise = 1 + 0.1 * rng.standard_normal()
        row = {
            "case": case.index,
            "point": case.point,
            "sample": case.sample,
            "controller": case.controller,
            "key": case.key,
            "kappa": kappa if ors else math.nan,
            "uncertainty_scale": scale,
            "Kv_1": 1.0, "Kv_2": 1.0, "Ke_1": 1.0, "Ke_2": 1.0,
            "eps1": 0.31, "eps2": 1.0, "beta0": 1e-4 if ors else math.nan, "tf_s": 10.0,
            "m_l": case.uncertainty["m_l"],
            "status": "ok",
            "error": None,
            "max_position_error_m": (0.03 * kappa if ors else 0.3) * scale * noise,
            "rms_position_error_m": (0.01 * kappa if ors else 0.1) * scale * noise,
            "chattering_rms": (0.3 / kappa if ors else 0.07) * noise,
            "assumption9_fraction": 1.0 if scale <= 1 else 0.8,
            "assumption11_fraction": 1.0 if scale < 1 else 0.9,
            "wall_s": 0.1,
            "case_wall_s": 0.11,
        }  # fmt: skip
        rows.append(row)
    table = pd.DataFrame(rows)
    failed = table.index[(table["controller"] == "ors") & (table["kappa"] == 0.1)][0]
    metrics = ["max_position_error_m", "rms_position_error_m", "chattering_rms"]
    metrics += ["assumption9_fraction", "assumption11_fraction"]
    table.loc[failed, metrics] = math.nan
    table.loc[failed, ["status", "error"]] = ["diverged", "simulation diverged at t = 1 s"]
    return table


@pytest.fixture(scope="module")
def cases():
    return synthetic_cases()


def test_outcomes(cases):
    table = with_outcomes(cases, OPTIONS)
    failed = table[~table["ok"]]
    assert len(failed) == 1
    assert not failed["assumption9_held"].any() and not failed["tracked"].any()
    ok = table[table["ok"]]
    assert (ok["assumption9_held"] == (ok["uncertainty_scale"] <= 1)).all()
    assert (ok["tracked"] == (ok["max_position_error_m"] <= 0.05)).all()


def test_summary_per_point(cases):
    summary = summarize(cases, OPTIONS)
    spec = synthetic_spec()
    assert len(summary) == len(spec.points) == 3 + 9
    assert (summary["cases"] == SAMPLES).all()
    assert summary["failed"].sum() == 1
    row = summary[(summary["controller"] == "ors") & (summary["kappa"] == 0.55)]
    row = row[row["uncertainty_scale"] == 1.0].iloc[0]
    values = cases[(cases["point"] == row["point"])]["max_position_error_m"]
    assert row["max_position_error_m_q50"] == pytest.approx(values.median())
    assert row["max_position_error_m_q05"] <= row["max_position_error_m_q50"]
    assert row["max_position_error_m_q50"] <= row["max_position_error_m_q95"]
    assert row["assumption9_held"] == 1.0 and row["tracked"] == 1.0
    assert summarize(cases.iloc[:0], OPTIONS).empty


def test_kappa_tradeoff_quantifies_the_claim(cases):
    trade = kappa_tradeoff(cases, OPTIONS)
    ors = trade[trade["controller"] == "ors"]
    assert list(ors["kappa"]) == list(KAPPAS)
    assert ors["error_q50"].is_monotonic_increasing
    assert ors["chattering_q50"].is_monotonic_decreasing
    assert (trade["controller"] == "opid").sum() == 1
    # nominal scale only: 5 samples per kappa, one failed at kappa = 0.1 and scale 0.5 only
    assert list(ors["cases"]) == [SAMPLES] * 3


def test_assumption_table(cases):
    table = assumption_table(cases, OPTIONS)
    assert len(table) == len(SCALES) * 2
    low = table[table["uncertainty_scale"] == 0.5]
    high = table[table["uncertainty_scale"] == 2.0]
    assert (low["assumption9_held"] > 0.7).all() and (high["assumption9_held"] == 0).all()
    assert table["failed"].sum() == 1


def test_markdown(cases):
    spec = synthetic_spec()
    meta = spec.to_dict()
    text = summary_markdown(meta, cases, summarize(cases, OPTIONS))
    for heading in ("## Per grid point", "## κ trade-off", "## Assumptions against", "## Failed"):
        assert heading in text
    assert "diverged" in text
    assert f"{len(cases)} of {len(spec.cases)} cases" in text


def test_figures(cases):
    figures = sweep_figures(cases, OPTIONS)
    assert tuple(figures) == SWEEP_STEMS
    assert all(isinstance(f, Figure) for f in figures.values())
    assert len(error_distribution_figure(cases, OPTIONS).axes) == 2
    assert len(kappa_tradeoff_figure(cases, OPTIONS).axes) == 3
    assumptions = assumption_figure(cases, OPTIONS)
    assert len(assumptions.axes) == 2
    labels = [t.get_text() for t in assumptions.axes[1].get_legend().get_texts()]
    assert labels == ["OPID", *(f"ORS κ = {k:g}" for k in KAPPAS)]


def test_figures_without_ors_or_grid(cases):
    opid = cases[(cases["controller"] == "opid") & (cases["uncertainty_scale"] == 1.0)]
    figures = sweep_figures(opid, OPTIONS)
    assert "sweep_kappa_tradeoff" not in figures
    one_kappa = cases[cases["kappa"].isin([0.55]) | (cases["controller"] == "opid")]
    assert len(sweep_figures(one_kappa, OPTIONS)) == 3


def test_sweep_report_redraws_from_the_folder(cases, tmp_path):
    with pytest.raises(ValidationError) as info:
        sweep_report(tmp_path)
    assert info.value.field == "out"
    write_sweep_file(tmp_path, synthetic_spec().to_dict())
    with pytest.raises(ValidationError):
        sweep_report(tmp_path)
    write_parquet(cases, tmp_path / CASES_FILE)
    paths = sweep_report(tmp_path)
    names = {p.name for p in paths}
    assert {"summary.parquet", "summary.md"} <= names
    for stem in SWEEP_STEMS:
        assert {f"{stem}.png", f"{stem}.svg"} <= names
    assert all(p.exists() and p.stat().st_size > 0 for p in paths)
    assert pd.read_parquet(tmp_path / "summary.parquet")["cases"].sum() == len(cases)


def test_log_axes_label_a_range_within_one_decade():
    from pfaffian.plotting.style import new_figure
    from pfaffian.plotting.sweep import _set_log

    fig = new_figure(4, 3)
    ax = fig.subplots()
    ax.plot([0, 1], [0.0015, 0.0035])
    _set_log(ax, "y")
    fig.canvas.draw()
    low, high = ax.get_ylim()
    labelled = [t for t in ax.get_yticks() if low <= t <= high]
    assert len(labelled) >= 2  # 0.002 and 0.003 (1, 2, 5 per decade gives 0.002)


def test_assumption_figure_at_one_scale_draws_bars_per_group(cases):
    one_scale = cases[cases["uncertainty_scale"] == 1.0]
    fig = assumption_figure(one_scale, OPTIONS)
    (ax,) = fig.axes
    assert len(ax.patches) == 3 * (1 + len(KAPPAS))  # three fractions per group
    assert "one uncertainty scale" in ax.get_title(loc="left")
    heights = [p.get_height() for p in ax.patches]
    assert all(0.0 <= h <= 1.0 for h in heights)


def _chattering_labels(figures):
    """The axis labels that name a chattering metric, of every figure."""
    texts = [
        text
        for figure in figures.values()
        for ax in figure.axes
        for text in (ax.get_xlabel(), ax.get_ylabel())
    ]
    return {text for text in texts if text.startswith("chattering")}


def test_sweep_json_stores_the_input_units_and_the_labels_use_them(cases):
    from pfaffian.experiments.sweep_report import input_unit_from
    from pfaffian.plotting.sweep import metric_labels

    meta = synthetic_spec().to_dict()
    assert set(meta["input_units"].values()) == {"N·m"}  # the rover: torques only
    assert input_unit_from(meta) == "N·m"
    sleigh = {**meta, "input_units": {"F_thrust": "N", "M_yaw": "N·m"}}
    assert input_unit_from(sleigh) == "N or N·m"
    assert input_unit_from({**meta, "input_units": {"F_thrust": "N"}}) == "N"
    figures = sweep_figures(cases, OPTIONS, input_unit_from({"input_units": {"F": "N"}}))
    assert _chattering_labels(figures) == {"chattering, RMS (N)"}
    assert metric_labels("N")["chattering_peak"] == "chattering, peak (N)"
    text = summary_markdown(sleigh, cases, summarize(cases, OPTIONS))
    assert "chattering (N or N·m)" in text and "(N·m)" not in text


def test_a_sweep_json_without_units_reads_as_newton_metres(cases, tmp_path):
    from pfaffian.experiments.sweep_report import input_unit_from

    meta = synthetic_spec().to_dict()
    del meta["input_units"]  # as an earlier version wrote it
    assert input_unit_from(meta) == "N·m"
    assert input_unit_from({**meta, "input_units": None}) == "N·m"
    assert _chattering_labels(sweep_figures(cases, OPTIONS, input_unit_from(meta))) == {
        "chattering, RMS (N·m)"
    }
    assert "chattering (N·m)" in summary_markdown(meta, cases, summarize(cases, OPTIONS))
    write_sweep_file(tmp_path, meta)
    write_parquet(cases, tmp_path / CASES_FILE)
    names = {p.name for p in sweep_report(tmp_path)}
    assert {"sweep_errors.png", "summary.md"} <= names
