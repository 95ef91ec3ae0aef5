"""All figures of a controller comparison at once, keyed by file stem."""

from __future__ import annotations

from collections.abc import Mapping

from matplotlib.figure import Figure

from pfaffian.plotting.diagnostics import monitor_figure, path_figure, sliding_figure
from pfaffian.plotting.paper import error_figure, reference_figure, torque_figure
from pfaffian.plotting.style import first_result
from pfaffian.sim.metrics import MetricSpec
from pfaffian.sim.result import SimulationResult

#: Stems of :func:`comparison_figures`, in order.
STEMS = ("fig3_reference", "fig4_errors", "fig5_torques", "path", "sliding_ors", "monitors")


def comparison_figures(
    results: Mapping[str, SimulationResult],
    spec: MetricSpec,
    tf_s: float = 10.0,
    steering: tuple[str, ...] = ("delta_p", "delta_s"),
) -> dict[str, Figure]:
    """Every figure of a comparison, keyed by file stem (see :data:`STEMS`).

    ``fig3_reference`` (paper Fig. 3), ``fig4_errors`` (Fig. 4), ``fig5_torques`` (Fig. 5),
    ``path``, ``sliding_ors`` (only when an ``"ORS"`` result is present) and ``monitors``.

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Label → run, in column order (e.g. ``{"OPID": ..., "ORS": ...}``).
    spec : MetricSpec
        Position coordinates, angles, torque groups, steady-state window, κ (of the ORS
        case), ε₁ and ε₂. Without torque groups, Fig. 5 has one row with every input.
    tf_s : float
        Design horizon t_f, s.
    steering : tuple of str
        Full coordinates of the steering angles (Figs 3c, 4e–f); empty for a vehicle
        without steering, whose figures show ``spec.angles`` instead.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        The figures.
    """
    reference = first_result(results)
    groups = spec.torque_groups or {"inputs": tuple(reference.names["input"])}
    figures = {
        "fig3_reference": reference_figure(reference, steering, spec.position),
        "fig4_errors": error_figure(
            results,
            tf_s=tf_s,
            steady_state_start_s=spec.steady_state_start_s,
            position=spec.position,
            angles=steering or spec.angles,
        ),
        "fig5_torques": torque_figure(results, groups),
        "path": path_figure(
            results, steady_state_start_s=spec.steady_state_start_s, position=spec.position
        ),
    }
    if "ORS" in results:
        figures["sliding_ors"] = sliding_figure(results["ORS"], spec.kappa)
    figures["monitors"] = monitor_figure(results, spec.eps1, spec.eps2)
    return figures
