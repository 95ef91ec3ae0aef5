"""OPID against ORS on one scenario: the paper's comparison, for any vehicle.

:func:`compare_controllers` runs both controllers of a scenario (same plant, reference and
uncertainty) and returns their results and metrics; :func:`compare_scenarios` does so for
several scenario files; :func:`shortened` cuts a scenario to a shorter run for smoke tests
and examples. Writing the files and figures belongs to the
presentation layer (:func:`pfaffian.plotting.comparison.write_comparison`,
:func:`~pfaffian.plotting.comparison.write_comparisons`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import pfaffian.checks as checks
from pfaffian.experiments.case import CONTROLLERS, build_case, run_case
from pfaffian.experiments.scenario import Scenario, load_scenario
from pfaffian.sim.metrics import Metrics, MetricSpec
from pfaffian.sim.result import SimulationResult

#: The paper's reported numbers (Sec. V-A), shown next to a run of its experiment.
PAPER_VALUES = {
    "OPID": {"max_position_error_m": 0.2, "circling_speed_mps": 17.5, "convergence_time_s": 10.0},
    "ORS": {
        "max_position_error_m": 0.02,
        "chattering_peak": 5.0,
        "circling_speed_mps": 17.5,
        "convergence_time_s": 10.0,
    },
}


@dataclass
class Comparison:
    """Both controllers on one scenario.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    results : dict of str to SimulationResult
        ``"OPID"`` and ``"ORS"`` → logged run.
    metrics : dict of str to Metrics
        ``"OPID"`` and ``"ORS"`` → metrics from every step.
    spec : MetricSpec
        The metric definitions (of the ORS case: with κ).
    """

    scenario: Scenario
    results: dict[str, SimulationResult]
    metrics: dict[str, Metrics]
    spec: MetricSpec

    @property
    def paper_values(self) -> dict[str, dict[str, float]] | None:
        """The paper's numbers when the scenario is its experiment (steering commands)."""
        is_paper = self.scenario.values["reference"]["kind"] == "steering-commands"
        return PAPER_VALUES if is_paper else None


def compare_controllers(
    scenario: Scenario,
    engine: str = "compiled",
    progress: Callable[[str, int], Callable[[int, int], None] | None] | None = None,
    report: Callable[[str], None] | None = None,
) -> Comparison:
    """Run OPID and ORS on a scenario.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    engine : {"compiled", "reference"}
        See :func:`pfaffian.experiments.case.run_case`.
    progress : callable, optional
        ``progress(label, steps)`` → a per-step callback for the reference engine, or None.
    report : callable, optional
        Receives one line per run (what runs, then the loop's wall time).

    Returns
    -------
    Comparison
        Both runs.
    """
    results, metrics = {}, {}
    for controller in CONTROLLERS:
        case = build_case(scenario, controller)
        label = controller.upper()
        if report is not None:
            report(f"{scenario.name}: {label} ({case.settings.steps} steps, {engine})")
        callback = None if progress is None else progress(label, case.settings.steps)
        results[label], metrics[label] = run_case(case, engine, callback)
        if report is not None:
            report(f"  loop {metrics[label].wall_s:.3f} s")
    return Comparison(scenario, results, metrics, case.spec)


def compare_scenarios(
    paths: Sequence[str | Path], duration_s: float | None = None
) -> dict[str, Comparison]:
    """OPID against ORS on each of several scenario files.

    Parameters
    ----------
    paths : sequence of str or pathlib.Path
        Scenario files.
    duration_s : float, optional
        Shorten every run (:func:`shortened`).

    Returns
    -------
    dict of str to Comparison
        File stem → both runs.
    """
    comparisons = {}
    for path in paths:
        scenario = load_scenario(path)
        if duration_s is not None:
            scenario = shortened(scenario, duration_s)
        comparisons[Path(path).stem] = compare_controllers(scenario)
    return comparisons


def shortened(scenario: Scenario, duration_s: float) -> Scenario:
    """The scenario cut to ``duration_s``, its metric windows moved inside the run.

    A window (steady state, speed) that would start at or after the new end starts at half
    the new duration instead.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    duration_s : float
        New duration, s.

    Returns
    -------
    Scenario
        The shortened scenario (validated).

    Raises
    ------
    ValidationError
        For a duration that is not a positive number.
    """
    checks.number(duration_s, "duration_s", "> 0 s", lambda v: v > 0)
    metrics = scenario.section("metrics")
    moved = {
        key: duration_s / 2
        for key in ("steady_state_start_s", "speed_window_start_s")
        if metrics[key] >= duration_s
    }
    return scenario.with_changes({"simulation": {"duration_s": duration_s}, "metrics": moved})
