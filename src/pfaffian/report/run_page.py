"""The page of a ``simulate`` or ``compare`` folder.

Top: the animated top view (:mod:`~pfaffian.report.vehicle_view`) with a time slider and
play/pause. Then linked time plots (one shared, zoomable time axis, a cursor at the slider's
time): position error, output errors, torques per group, sliding variables with the boundary
layer, and the monitors of Assumptions 9 and 11 against ε₁ and ε₂. Below: the metrics
table (with the paper's values for the paper's experiment), the controller's gains and
bounds, the scenario as read, the decimation, and links to the result files.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pfaffian.experiments.comparison import PAPER_VALUES
from pfaffian.plotting.style import controller_style, input_axis_label
from pfaffian.plotting.tables import format_value, metrics_table
from pfaffian.report import html
from pfaffian.report.folders import RunFolder
from pfaffian.report.series import desired_columns, display_stride, run_columns
from pfaffian.report.vehicle_view import top_views

_TOOLS = "xpan,xwheel_zoom,box_zoom,reset,save"
_SECOND_INPUT_DASH = ("solid", "dotted", "dashdot", "dashed")


def run_page(run: RunFolder) -> str:
    """The HTML page of a run or comparison folder.

    Parameters
    ----------
    run : RunFolder
        From :func:`~pfaffian.report.folders.load_run_folder`.

    Returns
    -------
    str
        The document.
    """
    from bokeh.layouts import column, gridplot, row
    from bokeh.models import ColumnDataSource, Div, Select, Slider, Toggle

    scenario = run.scenario
    vehicle, outline = run.vehicle_and_outline()
    heading = outline.heading if outline else "theta"
    angles = tuple(dict.fromkeys([heading, *vehicle.steering]))
    first = next(iter(run.results.values()))
    stride = display_stride(len(first.time))
    sources = {
        label: ColumnDataSource(run_columns(result, vehicle.position, angles, stride))
        for label, result in run.results.items()
    }
    desired = ColumnDataSource(desired_columns(first, vehicle.position, heading, stride))
    t = sources[next(iter(sources))].data["t"]
    step = float(t[1] - t[0]) if len(t) > 1 else 1.0
    slider = Slider(
        start=float(t[0]),
        end=float(t[-1]),
        value=float(t[0]),
        step=step,
        title="time (s)",
        name="time_slider",
        sizing_mode="stretch_width",
        format="0[.]00",
    )
    readout = Div(
        text=f"<b>t = {float(t[0]):.2f} s</b> &nbsp; move the slider or press play",
        name="readout",
        styles={"font-size": "13px"},
    )
    plots, spans = _time_plots(run, sources, vehicle.torque_groups, scenario)
    whole, close = top_views(sources, desired, outline, slider, readout, spans)
    play = Toggle(label="▶ play", width=90, name="play")
    speed = Select(value="×5", options=["×1", "×5", "×20"], width=80)
    play.js_on_change(
        "active",
        _play_callback(slider, play, speed),
    )
    controls = row(play, speed, slider, sizing_mode="stretch_width")
    grid = gridplot(
        plots,
        ncols=2,
        sizing_mode="stretch_width",
        merge_tools=False,
        toolbar_options={"logo": None},
    )
    layout = column(
        controls,
        readout,
        row(whole, close, sizing_mode="stretch_width"),
        grid,
        sizing_mode="stretch_width",
    )
    return html.page(
        f"pfaffian report: {scenario['name']}",
        f"{scenario.get('description', '')} — {', '.join(run.results)} on the {vehicle.name} "
        f"({run.kind} folder {run.folder.name})",
        _sections(run, stride, step),
        layout,
    )


def _play_callback(slider: Any, play: Any, speed: Any) -> Any:
    """Play/pause: advance the slider in real time × the chosen speed, looping at the end."""
    from bokeh.models import CustomJS

    return CustomJS(
        args={"slider": slider, "play": play, "speed": speed},
        code="""
if (play.active) {
  play.label = "❚❚ pause";
  let last = performance.now(), clock = slider.value;  // clock: unrounded time, s
  window._pfaffianTimer = setInterval(() => {
    const now = performance.now();
    if (Math.abs(slider.value - clock) > slider.step) { clock = slider.value; }  // dragged
    clock += parseFloat(speed.value.slice(1)) * (now - last) / 1000;
    last = now;
    if (clock > slider.end) { clock = slider.start; }
    slider.value = slider.start + Math.round((clock - slider.start) / slider.step) * slider.step;
  }, 40);
} else {
  play.label = "▶ play";
  clearInterval(window._pfaffianTimer);
}
""",
    )


def _figure(title: str, y_label: str, x_range: Any | None, **options: Any) -> Any:
    from bokeh.plotting import figure

    fig = figure(
        title=title,
        height=230,
        sizing_mode="stretch_width",
        tools=_TOOLS,
        x_axis_label="time t (s)",
        y_axis_label=y_label,
        **options,
    )
    if x_range is not None:
        fig.x_range = x_range
    return fig


def _time_plots(
    run: RunFolder,
    sources: dict[str, Any],
    torque_groups: Any,
    scenario: dict[str, Any],
) -> tuple[list[Any], list[Any]]:
    """The linked time plots and their cursors."""
    from bokeh.models import BoxAnnotation, Range1d, Span

    t = next(iter(sources.values())).data["t"]
    shared = Range1d(float(t[0]), float(t[-1]), bounds=(float(t[0]), float(t[-1])))
    plots = []
    ctl = scenario.get("controller", {})
    err = _figure(
        "Position error ‖(x, y) − (x_d, y_d)‖", "error (m, log scale)", shared, y_axis_type="log"
    )
    out = _figure("Output errors e = y − y_d", "error (m)", shared)
    sliding = _figure("Sliding variables s", "s (m/s)", shared)
    kappa = ctl.get("kappa")
    if kappa:
        sliding.add_layout(
            BoxAnnotation(bottom=-kappa, top=kappa, fill_color="#7F7F7F", fill_alpha=0.12)
        )
        sliding.title.text += f" (band: boundary layer ±κ = ±{kappa:g} m/s)"
    ratio = _figure("Assumption 9: ‖F M_r⁻¹ ΔM_r F⁻¹‖_F against ε₁", "ratio (–)", shared)
    sigma = _figure("Assumption 11: ‖σ_e‖ against ε₂", "‖σ_e‖ (m/s²)", shared)
    groups = dict(torque_groups) or {
        "inputs": tuple(next(iter(run.results.values())).names["input"])
    }
    result = next(iter(run.results.values()))
    torques = {
        g: _figure(f"Inputs, {g}", input_axis_label(result.input_unit(m) for m in members), shared)
        for g, members in groups.items()
    }
    for i, (label, source) in enumerate(sources.items()):
        color = controller_style(label, i)["color"]
        err.line("t", "err", source=source, color=color, legend_label=label)
        _components(out, source, "e_", label, color)
        if label != "OPID":  # OPID has no switching: its s is not used
            _components(sliding, source, "s_", label, color)
        ratio.line("t", "ratio", source=source, color=color, legend_label=label)
        sigma.line("t", "sigma", source=source, color=color, legend_label=label)
        for group, members in groups.items():
            for k, member in enumerate(members):
                torques[group].line(
                    "t",
                    member,
                    source=source,
                    color=color,
                    line_width=1,
                    line_dash=_SECOND_INPUT_DASH[k % 4],
                    legend_label=f"{label} {member}",
                )
    for fig, key in ((ratio, "eps1"), (sigma, "eps2")):
        if key in ctl:  # a glyph, not an annotation: the axis range includes the bound
            ends = [float(t[0]), float(t[-1])]
            fig.line(
                ends,
                [ctl[key]] * 2,
                line_color="#D62728",
                line_dash="dashed",
                line_width=1.5,
                legend_label=f"bound {ctl[key]:g}",
            )
            fig.title.text += f" = {ctl[key]:g} (red dashed)"
    plots = [err, out, *torques.values(), sliding, ratio, sigma]
    spans = []
    for fig in plots:
        span = Span(
            location=float(t[0]),
            dimension="height",
            line_color="#444444",
            line_width=1.2,
            line_alpha=0.7,
        )
        fig.add_layout(span)
        spans.append(span)
        legend = fig.legend[0]
        legend.click_policy = "hide"
        legend.label_text_font_size = "10px"
        legend.orientation = "horizontal"
        legend.spacing = 10
        legend.padding = 2
        legend.margin = 0
        legend.border_line_alpha = 0
        fig.add_layout(legend, "above")
        fig.toolbar.logo = None
        fig.toolbar.autohide = True
    return plots, spans


def _components(fig: Any, source: Any, prefix: str, label: str, color: str) -> None:
    """One line per component (``e_1``, ``e_2``, …) of a run, dashed by component."""
    keys = sorted(c for c in source.data if c.startswith(prefix))
    for k, key in enumerate(keys):
        fig.line(
            "t",
            key,
            source=source,
            color=color,
            line_dash=_SECOND_INPUT_DASH[k % 4],
            legend_label=f"{label} {key}",
        )


def _sections(run: RunFolder, stride: int, step: float) -> list[str]:
    scenario = run.scenario
    paper = PAPER_VALUES if scenario["reference"].get("kind") == "steering-commands" else None
    metrics = html.markdown_table(metrics_table(run.metrics, paper))
    note = "Steady-state values from every integration step."
    if paper:
        note += " Italic columns: the values the paper reports (Sec. V-A)."
    first = next(iter(run.results.values()))
    logged = float(first.time[1] - first.time[0]) if len(first.time) > 1 else 0.0
    shown = len(first.time[::stride])
    decimation = (
        f"Plots show every {stride}. logged sample ({shown} of {len(first.time)} per signal, "
        f"one every {step:g} s; logged every {logged:g} s, integrated every "
        f"{first.attributes.get('dt_s', '?')} s). Zoom in with the box tool; peaks in the "
        "table come from every step, so a short spike may be thinner than a shown sample."
    )
    files = [str(p.relative_to(run.folder)) for p in run.files]
    return [
        html.section("Metrics", metrics, note),
        html.section("Controller", _controller_table(scenario)),
        html.section("Scenario as read", _scenario_tables(scenario)),
        html.section("Display decimation", f"<p>{decimation}</p>"),
        html.section("Result files", html.file_list(files)),
    ]


def _controller_table(scenario: dict[str, Any]) -> str:
    """Gains of the optimal sliding manifold (eqs 47–58) and the bounds of Theorem 1."""
    from pfaffian.control import OptimalSlidingManifold

    ctl = scenario["controller"]
    manifold = OptimalSlidingManifold(np.diag(ctl["Kv"]), np.diag(ctl["Ke"]), ctl["tf_s"])
    rows = [
        ["K_I (eq. 58)", _diagonal(manifold.K_I)],
        ["K_p", _diagonal(manifold.K_p)],
        ["K_d", _diagonal(manifold.K_d)],
        ["K_v, K_e (weights)", f"{_list(ctl['Kv'])}, {_list(ctl['Ke'])}"],
        ["t_f (horizon)", f"{ctl['tf_s']:g} s"],
        ["κ (boundary layer, ORS)", f"{ctl['kappa']:g} m/s"],
        ["ε₁ (Assumption 9)", f"{ctl['eps1']:g}"],
        ["ε₂ (Assumption 11)", f"{ctl['eps2']:g} m/s²"],
        ["β₀", f"{ctl['beta0']:g} m/s²"],
    ]
    return html.table(["quantity", "value"], rows, left=2)


def _diagonal(matrix: np.ndarray) -> str:
    values = np.asarray(matrix)
    if np.allclose(values, np.diag(np.diag(values))):
        return "diag(" + ", ".join(format_value(v) for v in np.diag(values)) + ")"
    return str(np.round(values, 4).tolist())


def _list(values: Any) -> str:
    return "[" + ", ".join(f"{v:g}" for v in values) + "]"


def _scenario_tables(scenario: dict[str, Any]) -> str:
    head = html.table(
        ["key", "value"],
        [
            ["model", scenario["model"]],
            ["name", scenario["name"]],
            ["description", scenario.get("description", "")],
        ],
        left=2,
    )
    parts = [f"<div>{head}</div>"]
    for name, values in scenario.items():
        if isinstance(values, dict):
            rows = [[key, _value(v)] for key, v in values.items()]
            parts.append(
                f"<div><h3 style='font-size:13px;margin:0 0 4px'>[{name}]</h3>"
                + html.table(["key", "value"], rows, left=2)
                + "</div>"
            )
    return '<div class="grid">' + "".join(parts) + "</div>"


def _value(value: Any) -> str:
    if isinstance(value, list):
        return _list(value) if all(isinstance(v, int | float) for v in value) else str(value)
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)
