"""All figures of a controller comparison at once, and the files of a comparison."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from matplotlib.figure import Figure

from pfaffian.experiments.comparison import Comparison
from pfaffian.files import dumps_json
from pfaffian.folders import atomic_directory
from pfaffian.plotting.diagnostics import monitor_figure, path_figure, sliding_figure
from pfaffian.plotting.files import save_figure
from pfaffian.plotting.paper import error_figure, reference_figure, torque_figure
from pfaffian.plotting.style import first_result
from pfaffian.plotting.tables import metrics_table
from pfaffian.sim.metrics import Metrics, MetricSpec
from pfaffian.sim.result import SimulationResult, run_files

#: Stems of :func:`comparison_figures`, in order.
STEMS = ("fig3_reference", "fig4_errors", "fig5_torques", "path", "sliding_ors", "monitors")


def comparison_figures(
    results: Mapping[str, SimulationResult],
    spec: MetricSpec,
    tf_s: float = 10.0,
    steering: tuple[str, ...] = ("delta_p", "delta_s"),
    close_up_search_s: tuple[float, float] | None = None,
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
    close_up_search_s : tuple of float, optional
        Window of the path figure's close-up (:func:`close_up_window`); default: the steady
        state.

    Returns
    -------
    dict of str to matplotlib.figure.Figure
        The figures.
    """
    reference = first_result(results)
    position = (spec.position[0], spec.position[1])
    groups = spec.torque_groups or {"inputs": tuple(reference.names["input"])}
    figures = {
        "fig3_reference": reference_figure(reference, steering, position),
        "fig4_errors": error_figure(
            results,
            tf_s=tf_s,
            steady_state_start_s=spec.steady_state_start_s,
            position=position,
            angles=steering or spec.angles,
        ),
        "fig5_torques": torque_figure(results, groups),
        "path": path_figure(
            results,
            steady_state_start_s=spec.steady_state_start_s,
            position=position,
            close_up_search_s=close_up_search_s,
        ),
    }
    if "ORS" in results:
        figures["sliding_ors"] = sliding_figure(results["ORS"], spec.kappa)
    figures["monitors"] = monitor_figure(results, spec.eps1, spec.eps2)
    return figures


def close_up_window(reference: Mapping[str, Any]) -> tuple[float, float] | None:
    """Where the path figure's close-up looks, per reference kind.

    A lane change: the maneuver and as long again after it, where its error peaks (the
    largest steady-state error can be a controller's start-up transient at the window's
    edge instead). Other kinds: None, the whole steady state.

    Parameters
    ----------
    reference : mapping
        The scenario's ``[reference]`` section.

    Returns
    -------
    tuple of float or None
        (start, end), s.
    """
    if reference.get("kind") == "lane-change":
        start, duration = float(reference["start_s"]), float(reference["duration_s"])
        return (start, start + 2.0 * duration)
    return None


def write_run(directory: Path, label: str, result: SimulationResult, metrics: Metrics) -> None:
    """One run's files: ``label.nc``, ``label.csv`` and ``label_metrics.json``.

    Parameters
    ----------
    directory : pathlib.Path
        Existing folder.
    label : str
        File stem.
    result : SimulationResult
        The run.
    metrics : Metrics
        Its metrics.
    """
    netcdf, csv, metrics_file = run_files(directory, label)
    result.to_netcdf(netcdf)
    result.to_csv(csv)
    metrics_file.write_text(metrics.to_json() + "\n")


def write_comparison(
    comparison: Comparison,
    out: str | Path,
    overwrite: bool = False,
    arguments: list[str] | None = None,
    extra: Callable[[Path], None] | None = None,
) -> str:
    """Write a comparison to a fresh folder atomically; returns the metrics table.

    The folder holds each run's files (:func:`write_run`), ``metrics.md`` (the table, with the
    paper's values for the paper's experiment), ``metrics.json`` (non-finite values as
    ``null``; each run's ``assumption_warnings``), ``figures/`` (:func:`comparison_figures`,
    PNG and SVG) and the manifest of :mod:`pfaffian.folders`.

    Parameters
    ----------
    comparison : Comparison
        Both runs.
    out : str or pathlib.Path
        Output folder (replaced as a whole only when everything was written; only a new or
        empty folder or an earlier ``compare`` result, see
        :func:`~pfaffian.folders.check_output_folder`).
    overwrite : bool, optional
        Also replace a result of another command.
    arguments : list of str, optional
        The command line, recorded in the manifest.
    extra : callable, optional
        ``extra(folder)`` writes more files into the folder before it is complete.

    Returns
    -------
    str
        The markdown metrics table.

    Raises
    ------
    ValidationError
        Naming ``out`` if the folder may not be written.
    """
    with atomic_directory(out, "compare", overwrite=overwrite, arguments=arguments) as work:
        scenario = comparison.scenario
        table = metrics_table(comparison.metrics, comparison.paper_values)
        records = {label: m.report() for label, m in comparison.metrics.items()}
        for label, result in comparison.results.items():
            write_run(work, label.lower(), result, comparison.metrics[label])
        (work / "metrics.md").write_text(table + "\n")
        (work / "metrics.json").write_text(dumps_json(records, indent=2) + "\n")
        figures = comparison_figures(
            comparison.results,
            comparison.spec,
            tf_s=scenario.values["controller"]["tf_s"],
            steering=scenario.vehicle.steering,
            close_up_search_s=close_up_window(scenario.values["reference"]),
        )
        for stem, figure in figures.items():
            save_figure(figure, work / "figures", stem)
        if extra is not None:
            extra(work)
    return table


def write_comparisons(comparisons: Mapping[str, Comparison], out_dir: str | Path) -> dict[str, str]:
    """Write several comparisons, each to its own folder ``out_dir/<name>``.

    Parameters
    ----------
    comparisons : mapping of str to Comparison
        Folder name → comparison (e.g. from
        :func:`~pfaffian.experiments.comparison.compare_scenarios`).
    out_dir : str or pathlib.Path
        Parent folder (:func:`write_comparison` for each).

    Returns
    -------
    dict of str to str
        Folder name → metrics table.
    """
    return {
        name: write_comparison(comparison, Path(out_dir) / name)
        for name, comparison in comparisons.items()
    }
