"""A markdown table comparing the controllers' metrics, optionally next to the paper's values."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from pfaffian.sim.metrics import Metrics

#: Display names of the angles and torque groups in the metrics' nested entries.
_ANGLE_NAMES = {"theta": "θ", "delta_p": "δ_p", "delta_s": "δ_s"}

#: Scalar rows: key, description, display unit, factor from the metric's unit.
_SCALAR_ROWS: tuple[tuple[str, str, str | None, float], ...] = (
    ("max_position_error_m", "max position error (steady state)", "m", 1.0),
    ("rms_position_error_m", "RMS position error (steady state)", "m", 1.0),
    ("max_output_error_m", "max output error ‖e‖ (steady state)", "m", 1.0),
    ("rms_output_error_m", "RMS output error ‖e‖ (steady state)", "m", 1.0),
)
#: Rows after the peak inputs; a unit ``None`` is the metrics' own (that of the inputs).
_AFTER_INPUTS: tuple[tuple[str, str, str | None, float], ...] = (
    ("chattering_rms", "chattering RMS (high-pass, worst channel)", None, 1.0),
    ("chattering_peak", "chattering peak (high-pass, worst channel)", None, 1.0),
    ("convergence_time_s", "convergence time (‖e‖ within tolerance)", "s", 1.0),
    ("settling_time_s", "settling time (stays within tolerance)", "s", 1.0),
    ("circling_speed_mps", "mean speed in the speed window (circling)", "m/s", 1.0),
    ("boundary_layer_fraction", "inside boundary layer (steady state)", "%", 100.0),
    ("assumption9_fraction", "Assumption 9 held", "%", 100.0),
    ("assumption11_fraction", "Assumption 11 held", "%", 100.0),
    ("min_eps1_margin", "worst margin ε₁ − ‖F M_r⁻¹ΔM_r F⁻¹‖_F", "–", 1.0),
    ("min_eps2_margin", "worst margin ε₂ − ‖σ_e‖", "m/s²", 1.0),
    ("wall_s", "wall time of the integration loop", "s", 1.0),
    ("steps", "integration steps", "–", 1.0),
)


def format_value(value: Any, factor: float = 1.0) -> str:
    """A number to 3 significant digits for a table cell (``—`` for missing values).

    Parameters
    ----------
    value : float, int or None
        The value; ``None`` and NaN print as ``—``.
    factor : float
        Multiplier applied before formatting (e.g. rad → deg).

    Returns
    -------
    str
        The formatted cell, e.g. ``0.0209``, ``7.25e-4``, ``120000``.
    """
    if value is None:
        return "—"
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, int) and factor == 1.0:
        return str(value)
    number = float(value) * factor
    if math.isnan(number):
        return "—"
    if math.isinf(number):
        return "∞" if number > 0 else "−∞"
    if number == 0:
        return "0"
    number = float(f"{number:.3g}")
    magnitude = abs(number)
    if 1e-3 <= magnitude < 1e5:
        digits = 2 - math.floor(math.log10(magnitude))
        return f"{number:.{max(digits, 0)}f}"
    mantissa, exponent = f"{number:.2e}".split("e")
    return f"{mantissa}e{int(exponent)}"


def _unit(metrics: list[Metrics], path: tuple[str, ...]) -> str:
    """The unit of a metric (or of one group of ``peak_input``) in the records' ``units``."""
    found: list[str] = []
    for m in metrics:
        unit = m.units.get(path[0], "N·m")
        if isinstance(unit, Mapping):
            unit = unit.get(path[1], "N·m") if len(path) > 1 else " or ".join(unit.values())
        found += [str(unit)] if str(unit) not in found else []
    return " or ".join(found) or "N·m"


def _rows(metrics: list[Metrics]) -> list[tuple[str, str, str, float, tuple[str, ...]]]:
    """Rows: (dotted key, description, unit, factor, key path), angles and groups included."""
    rows: list[tuple[str, str, str, float, tuple[str, ...]]] = []
    for key, text, unit, factor in _SCALAR_ROWS:
        rows.append((key, text, unit or _unit(metrics, (key,)), factor, (key,)))
    angles: list[str] = []
    groups: list[str] = []
    for m in metrics:
        angles += [a for a in m.max_angle_error_rad if a not in angles]
        groups += [g for g in m.peak_input if g not in groups]
    for angle in angles:
        name = _ANGLE_NAMES.get(angle, angle)
        rows.append(
            (
                f"max_angle_error_rad.{angle}",
                f"max {name} error (steady state)",
                "deg",
                180.0 / math.pi,
                ("max_angle_error_rad", angle),
            )
        )
    for group in groups:
        rows.append(
            (
                f"peak_input.{group}",
                f"peak input, {group} (steady state)",
                _unit(metrics, ("peak_input", group)),
                1.0,
                ("peak_input", group),
            )
        )
    for key, text, unit, factor in _AFTER_INPUTS:
        rows.append((key, text, unit or _unit(metrics, (key,)), factor, (key,)))
    return rows


def _lookup(source: Any, path: tuple[str, ...], dotted: str) -> Any:
    """Value at ``path`` in a Metrics record or a (possibly nested or dotted) mapping."""
    if isinstance(source, Metrics):
        value: Any = getattr(source, path[0])
        return value.get(path[1]) if len(path) > 1 else value
    if dotted in source:
        return source[dotted]
    value = source.get(path[0])
    if len(path) > 1:
        return value.get(path[1]) if isinstance(value, Mapping) else None
    return value


def metrics_table(
    metrics_by_label: Mapping[str, Metrics],
    paper: Mapping[str, Mapping[str, Any]] | None = None,
) -> str:
    """Markdown table comparing controllers' metrics, with the paper's values where given.

    Rows: steady-state max and RMS position and output errors, max angle errors (degrees),
    peak inputs per group, chattering RMS and peak (in the units of the inputs, from the
    records' ``units``), convergence and settling times, circling
    speed, boundary-layer and assumption fractions (%), worst assumption margins, wall time
    and steps. Numbers have 3 significant digits; missing values (``None``) print as ``—``.

    Parameters
    ----------
    metrics_by_label : mapping of str to Metrics
        Controller label → its metrics, in column order.
    paper : mapping of str to mapping, optional
        Controller label → the paper's values, keyed like :class:`Metrics` fields in their
        units (radians for angles, fractions for fractions): e.g.
        ``{"OPID": {"max_position_error_m": 0.2}, "ORS": {"max_position_error_m": 0.02}}``.
        Nested entries may be given nested (``{"peak_input": {"front": 30}}``) or dotted
        (``{"peak_input.front": 30}``). A controller with paper values gets a
        "label (paper)" column next to its own.

    Returns
    -------
    str
        The table, one row per metric, ending with a newline.

    Raises
    ------
    ValueError
        If ``metrics_by_label`` is empty.
    """
    if not metrics_by_label:
        raise ValueError("metrics_by_label is empty")
    paper = paper or {}
    columns: list[tuple[str, Any]] = []
    for label, m in metrics_by_label.items():
        columns.append((label, m))
        if label in paper:
            columns.append((f"{label} (paper)", paper[label]))
    header = ["metric", "unit", *(name for name, _ in columns)]
    lines = [
        "| " + " | ".join(header) + " |",
        "| " + " | ".join([":---", ":---", *("---:" for _ in columns)]) + " |",
    ]
    for dotted, text, unit, factor, path in _rows(list(metrics_by_label.values())):
        cells = [format_value(_lookup(source, path, dotted), factor) for _, source in columns]
        lines.append("| " + " | ".join([text, unit, *cells]) + " |")
    return "\n".join(lines) + "\n"
