"""The control analysis of a model as an aligned text table (``pfaffian analyze`` output)."""

from __future__ import annotations

from typing import Any


def _rows(report: dict[str, Any]) -> list[tuple[str, str]]:
    """(property, value) rows of a report of :func:`pfaffian.analysis.analysis_report`."""
    state = report["state"]
    reach = report["reachability"]
    linear = report["full_state_linearizability"]
    rows = [
        ("state x = [q, η]", f"{', '.join(state)} (dimension {len(state)})"),
        (
            "constraints",
            f"{report['holonomic']} holonomic, {report['nonholonomic']} nonholonomic",
        ),
        ("involutive closure of D", f"dimension {report['closure_dimension']}"),
        (
            "reachability rank (Prop. 1)",
            f"{report['reachability_rank']} of {len(state)}: "
            + ("reachable" if reach["reachable"] else "not reachable"),
        ),
        (
            "full-state linearizable (Prop. 2)",
            "yes" if linear["linearizable"] else f"no ({linear['failed']})",
        ),
    ]
    if report["has_output"]:
        residual = report["output_acceleration_residual"]
        rows += [
            ("relative degree", ", ".join(str(r) for r in report["relative_degree"])),
            ("det F (eq. 26)", str(report["det_F"])),
            ("ÿ = w + Fμ residual (relative)", "—" if residual is None else f"{residual:.3g}"),
            (
                "observability rank, moving / rest",
                f"{report['observability_rank_moving']} / {report['observability_rank_rest']} "
                "(drift only), "
                f"{report['observability_rank_moving_invariant_under_G']} / "
                f"{report['observability_rank_rest_invariant_under_G']} (with inputs)",
            ),
        ]
        unobservable = report["unobservable"]
        if unobservable is not None:
            rows.append(("unobservable (drift only)", ", ".join(unobservable) or "none"))
    zero = report["zero_dynamics"]
    if zero is not None:
        rows += [
            ("internal coordinates", ", ".join(zero["internal"])),
            (
                f"zero dynamics at {zero['speed']:g} m/s (eq. 33)",
                f"forward {zero['forward']}, backward {zero['backward']}",
            ),
        ]
    return rows


def analysis_table(report: dict[str, Any]) -> str:
    """A report of :func:`pfaffian.analysis.analysis_report` as aligned text.

    Parameters
    ----------
    report : dict
        The report.

    Returns
    -------
    str
        A title line, one aligned row per property and, where something could not be
        analysed, a ``not available`` section with the reasons.
    """
    rows = _rows(report)
    width = max(len(name) for name, _ in rows)
    lines = [
        f"{report['model']}: control analysis at {report['samples']} sample states "
        f"(seed {report['seed']})",
        "",
        *(f"  {name:<{width}}  {value}" for name, value in rows),
    ]
    reasons = report["null_reasons"]
    if reasons:
        key_width = max(len(key) for key in reasons)
        lines += ["", "not available:"]
        lines += [f"  {key:<{key_width}}  {reason}" for key, reason in reasons.items()]
    return "\n".join(lines)
