"""Experiments: scenario files, cases, the OPID/ORS comparison, the paper run, sweeps.

* :func:`load_scenario` reads a TOML :class:`Scenario`; :func:`build_case` assembles a
  :class:`Case` (compiled model, plant, tracker, reference, settings, metric spec) and
  :func:`run_case` runs it on either engine;
* :func:`compare_controllers` / :func:`compare_scenarios` run OPID against ORS
  (:class:`Comparison`), :func:`shortened` cuts a scenario for smoke tests;
* :func:`load_sweep_spec` and :func:`run_sweep` run Monte-Carlo and grid sweeps on Dask
  (their figures: :func:`pfaffian.plotting.sweep.sweep_report`).

The names are imported on first use, so ``import pfaffian.experiments`` loads neither Dask
nor pandas.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pfaffian._lazy import lazy_exports

if TYPE_CHECKING:
    from pfaffian.experiments.case import Case, build_case, run_case
    from pfaffian.experiments.comparison import (
        Comparison,
        compare_controllers,
        compare_scenarios,
        shortened,
    )
    from pfaffian.experiments.scenario import Scenario, load_scenario
    from pfaffian.experiments.sweep import run_sweep
    from pfaffian.experiments.sweep_spec import SweepSpec, load_sweep_spec

_EXPORTS = {
    "Scenario": "pfaffian.experiments.scenario",
    "load_scenario": "pfaffian.experiments.scenario",
    "Case": "pfaffian.experiments.case",
    "build_case": "pfaffian.experiments.case",
    "run_case": "pfaffian.experiments.case",
    "Comparison": "pfaffian.experiments.comparison",
    "compare_controllers": "pfaffian.experiments.comparison",
    "compare_scenarios": "pfaffian.experiments.comparison",
    "shortened": "pfaffian.experiments.comparison",
    "SweepSpec": "pfaffian.experiments.sweep_spec",
    "load_sweep_spec": "pfaffian.experiments.sweep_spec",
    "run_sweep": "pfaffian.experiments.sweep",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "Case",
    "Comparison",
    "Scenario",
    "SweepSpec",
    "build_case",
    "compare_controllers",
    "compare_scenarios",
    "load_scenario",
    "load_sweep_spec",
    "run_case",
    "run_sweep",
    "shortened",
]
