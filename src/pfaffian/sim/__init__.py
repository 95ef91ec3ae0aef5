"""Simulate the closed loop: plants, references, the two engines, results and metrics.

* :class:`NominalPlant`, :class:`UncertainPlant` – the true dynamics (eqs 8, 35);
* :class:`ReferenceTable` from :func:`reference_table` (commanded quasi-velocities, e.g.
  :class:`FigureEightCommand`) or :func:`output_path_table` (an output path of
  :data:`PATHS`);
* the engines, same arguments and result (:class:`SimulationRun`): :func:`simulate`, the
  plain-Python reference path and oracle, and :func:`run_compiled` (with
  :func:`compile_plant_model` and :func:`run_batch`), the compiled loop;
  :func:`simulate_adaptive` integrates the same loop with an adaptive solver;
* :class:`SimulationResult` (xarray, netCDF, CSV, python-control) and :class:`Metrics`
  defined by a :class:`MetricSpec`.
"""

from pfaffian.sim.adaptive import simulate_adaptive
from pfaffian.sim.compiled import CompiledCase, compile_plant_model, run_batch, run_compiled
from pfaffian.sim.metrics import Metrics, MetricSpec, compute_metrics
from pfaffian.sim.paths import PATHS, FigureEightPath, LaneChangePath, output_path_table
from pfaffian.sim.plant import NominalPlant, UncertainPlant
from pfaffian.sim.reference import FigureEightCommand, ReferenceTable, reference_table
from pfaffian.sim.result import SimulationResult
from pfaffian.sim.simulate import Settings, SimulationDivergedError, SimulationRun, simulate

__all__ = [
    "PATHS",
    "CompiledCase",
    "FigureEightCommand",
    "FigureEightPath",
    "LaneChangePath",
    "MetricSpec",
    "Metrics",
    "NominalPlant",
    "ReferenceTable",
    "Settings",
    "SimulationDivergedError",
    "SimulationResult",
    "SimulationRun",
    "UncertainPlant",
    "compile_plant_model",
    "compute_metrics",
    "output_path_table",
    "reference_table",
    "run_batch",
    "run_compiled",
    "simulate",
    "simulate_adaptive",
]
