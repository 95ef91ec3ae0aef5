"""The animated top view: desired path, actual paths, and each controller's vehicle.

The vehicle is drawn from its :class:`~pfaffian.models.outline.Outline` (body polygon,
wheels turned by their steering angles, the payload where the run logged it) at the pose of
the time slider; a script in the page (:data:`PLACE_JS`) places it, so the page carries
the poses once and not one drawing per frame. Two panels: the whole run, and a close-up
that follows the desired position, where centimeter errors and the payload's motion show.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pfaffian.models.outline import Outline, wheel_rectangle
from pfaffian.plotting.animation import close_up_half_width, payload_square
from pfaffian.plotting.style import controller_style, equal_aspect_fits

#: Places every vehicle at the slider's time, moves the close-up and the cursors.
PLACE_JS = """
const t = slider.value;
function index(d) {
  const tt = d.t, n = tt.length;
  const dt = n > 1 ? (tt[n - 1] - tt[0]) / (n - 1) : 1;
  return Math.max(0, Math.min(n - 1, Math.round((t - tt[0]) / dt)));
}
function rotate(x, y, c, s) { return [c * x - s * y, s * x + c * y]; }
const lines = [];
for (const v of vehicles) {
  const d = v.run.data, i = index(d);
  const X = d.x[i], Y = d.y[i];
  const h = outline && d[outline.heading] ? d[outline.heading][i] : 0;
  const c = Math.cos(h), s = Math.sin(h);
  const xs = [], ys = [];
  function shape(px, py, cx, cy, angle) {
    const ca = Math.cos(angle), sa = Math.sin(angle), ox = [], oy = [];
    for (let k = 0; k < px.length; k++) {
      const [bx, by] = rotate(px[k], py[k], ca, sa);
      const [wx, wy] = rotate(cx + bx, cy + by, c, s);
      ox.push(X + wx); oy.push(Y + wy);
    }
    xs.push(ox); ys.push(oy);
  }
  if (outline) {
    shape(outline.body_x, outline.body_y, 0, 0, 0);
    for (const w of outline.wheels) {
      shape(w.x, w.y, w.cx, w.cy, w.steer && d[w.steer] ? d[w.steer][i] : 0);
    }
  }
  v.shapes.data = {xs: xs, ys: ys};
  const load = {xs: [], ys: []};
  if (outline && d.px) {
    const sq = outline.payload / 2, n0 = xs.length;
    shape([sq, -sq, -sq, sq], [sq, sq, -sq, -sq], d.px[i], d.py[i], 0);
    load.xs = xs.splice(n0); load.ys = ys.splice(n0);
  }
  v.payload.data = load;
  v.point.data = {x: [X], y: [Y], ox: [d.ox[i]], oy: [d.oy[i]]};
  lines.push(`<b style="color:${v.color}">${v.label}</b> position error ` +
             `${(100 * d.err[i]).toFixed(1)} cm`);
}
const dd = desired.data, j = index(dd);
target.data = {x: [dd.x[j]], y: [dd.y[j]], ox: [dd.ox[j]], oy: [dd.oy[j]]};
const wide = close.inner_width > 0 ? close.inner_width / close.inner_height : 1;
close.x_range.setv({start: dd.x[j] - half * wide, end: dd.x[j] + half * wide});
close.y_range.setv({start: dd.y[j] - half, end: dd.y[j] + half});
for (const span of spans) { span.location = t; }
readout.text = `<b>t = ${t.toFixed(2)} s</b> &nbsp; ` + lines.join(" &nbsp;·&nbsp; ");
"""


def outline_data(outline: Outline | None) -> dict[str, Any] | None:
    """The outline as the page's script reads it.

    Parameters
    ----------
    outline : Outline or None
        The vehicle's top view.

    Returns
    -------
    dict or None
        ``body_x``, ``body_y``, ``wheels`` (``cx``, ``cy``, ``x``, ``y``, ``steer``),
        ``payload`` (size, m) and ``heading`` (column name).
    """
    if outline is None:
        return None
    body = np.asarray(outline.body, dtype=float)
    wheels = []
    for wheel in outline.wheels:
        corners = wheel_rectangle(wheel)
        wheels.append(
            {
                "cx": wheel.x_m,
                "cy": wheel.y_m,
                "x": corners[:, 0].tolist(),
                "y": corners[:, 1].tolist(),
                "steer": wheel.steering,
            }
        )
    return {
        "body_x": body[:, 0].tolist(),
        "body_y": body[:, 1].tolist(),
        "wheels": wheels,
        "payload": outline.payload_size_m,
        "heading": outline.heading,
    }


def top_views(
    runs: dict[str, Any],
    desired: Any,
    outline: Outline | None,
    slider: Any,
    readout: Any,
    spans: list[Any],
) -> tuple[Any, Any]:
    """The two top-view figures, with the slider's callback attached.

    Parameters
    ----------
    runs : dict of str to bokeh ColumnDataSource
        Label → the run's columns (:func:`~pfaffian.report.series.run_columns`).
    desired : bokeh ColumnDataSource
        The desired trajectory's columns.
    outline : Outline or None
        The vehicle's top view.
    slider : bokeh Slider
        The time slider.
    readout : bokeh Div
        Shows the time and each controller's error there.
    spans : list of bokeh Span
        Time cursors of the other plots.

    Returns
    -------
    tuple
        (whole-run figure, close-up figure); the vehicles stand at the first sample until
        the slider moves.
    """
    from bokeh.models import ColumnDataSource, CustomJS, Range1d
    from bokeh.plotting import figure

    d = desired.data
    span = float(max(np.ptp(d["x"]), np.ptp(d["y"]), 1e-3))
    half = close_up_half_width(outline, span)
    x0, y0 = float(d["x"][0]), float(d["y"][0])
    tools = "pan,wheel_zoom,box_zoom,reset,save"
    equal = equal_aspect_fits(d["x"], d["y"])
    title = "Top view, whole run" + ("" if equal else " (axes not to scale: see the close-up)")
    whole = figure(
        title=title,
        tools=tools,
        match_aspect=equal,
        height=470,
        sizing_mode="stretch_width",
        x_axis_label="x (m)",
        y_axis_label="y (m)",
        active_scroll=None,
    )
    close = figure(
        title="Close-up following the desired position",
        tools=tools,
        width=470,
        height=470,
        x_range=Range1d(x0 - half, x0 + half),
        y_range=Range1d(y0 - half, y0 + half),
        x_axis_label="x (m)",
        y_axis_label="y (m)",
    )
    target = ColumnDataSource(
        {"x": [x0], "y": [y0], "ox": [float(d["ox"][0])], "oy": [float(d["oy"][0])]}
    )
    vehicles = []
    for fig in (whole, close):
        fig.line(
            "x",
            "y",
            source=desired,
            color="black",
            line_dash="dotted",
            line_width=1.4,
            legend_label="desired path",
        )
    for i, (label, source) in enumerate(runs.items()):
        style = controller_style(label, i)
        color = style["color"]
        dash = "dashed" if style["linestyle"] == "--" else "solid"
        shapes, payload, point = (
            ColumnDataSource(data, name=f"{part}_{label}")
            for part, data in zip(
                ("vehicle", "payload", "position"), _first_pose(source.data, outline), strict=True
            )
        )
        for fig in (whole, close):
            fig.line(
                "x",
                "y",
                source=source,
                color=color,
                line_dash=dash,
                line_width=1.3,
                legend_label=label,
            )
            fig.scatter("ox", "oy", source=point, marker="x", size=9, color=color, line_width=2)
            if fig is whole and not equal:
                continue  # not to scale: a drawn vehicle would be distorted
            fig.patches(
                "xs",
                "ys",
                source=shapes,
                fill_color=color,
                fill_alpha=0.28,
                line_color=color,
                line_width=1.2,
                legend_label=label,
            )
            fig.patches(
                "xs",
                "ys",
                source=payload,
                fill_color="#E69F00",
                fill_alpha=0.9,
                line_color="#7a4f00",
                legend_label="payload",
            )
        whole.scatter("x", "y", source=point, size=9, color=color, line_color="white")
        vehicles.append(
            {
                "run": source,
                "shapes": shapes,
                "payload": payload,
                "point": point,
                "label": label,
                "color": color,
            }
        )
    for fig in (whole, close):
        fig.scatter(
            "ox",
            "oy",
            source=target,
            marker="circle_x",
            size=11,
            fill_color="white",
            line_color="black",
            legend_label="desired output point",
        )
        fig.legend.click_policy = "hide"
        fig.legend.label_text_font_size = "11px"
        fig.legend.border_line_alpha = 0
        fig.toolbar.logo = None
        fig.toolbar.autohide = True
    whole.add_layout(whole.legend[0], "right")
    close.legend.visible = False
    callback = CustomJS(
        args={
            "slider": slider,
            "vehicles": vehicles,
            "outline": outline_data(outline),
            "desired": desired,
            "target": target,
            "close": close,
            "spans": spans,
            "readout": readout,
            "half": half,
        },
        code=PLACE_JS,
    )
    slider.js_on_change("value", callback)
    return whole, close


def _first_pose(run: dict[str, Any], outline: Outline | None) -> tuple[dict, dict, dict]:
    """Shapes, payload and point data at the first sample (what :data:`PLACE_JS` computes
    for a later time)."""
    x, y = float(run["x"][0]), float(run["y"][0])
    point = {"x": [x], "y": [y], "ox": [float(run["ox"][0])], "oy": [float(run["oy"][0])]}
    if outline is None:
        return {"xs": [], "ys": []}, {"xs": [], "ys": []}, point
    heading = float(run[outline.heading][0]) if outline.heading in run else 0.0
    steering = {w.steering: float(run[w.steering][0]) for w in outline.wheels if w.steering in run}
    shapes = outline.placed(x, y, heading, steering)
    load: dict[str, list] = {"xs": [], "ys": []}
    if "px" in run:
        load_shape = payload_square(outline, float(run["px"][0]), float(run["py"][0]))
        turn = np.array([[np.cos(heading), -np.sin(heading)], [np.sin(heading), np.cos(heading)]])
        placed = load_shape @ turn.T + np.array([x, y])
        load = {"xs": [placed[:, 0].tolist()], "ys": [placed[:, 1].tolist()]}
    return (
        {"xs": [s[:, 0].tolist() for s in shapes], "ys": [s[:, 1].tolist() for s in shapes]},
        load,
        point,
    )
