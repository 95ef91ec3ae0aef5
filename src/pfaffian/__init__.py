"""pfaffian: robust optimal output-tracking control of constrained mechanical systems.

The pipeline runs in one direction (see ``docs/architecture.md``)::

    describe -> reduce -> compile -> (plant, controller, reference) -> simulate -> result

``pfaffian.mechanics`` describes and reduces a system with Pfaffian constraints,
``pfaffian.analysis`` studies its control properties, ``pfaffian.control`` holds the
optimal sliding-mode tracker, ``pfaffian.sim`` simulates it, ``pfaffian.models`` holds
concrete vehicles and ``pfaffian.experiments`` the paper reproduction and sweeps;
``pfaffian.interop`` reads models written with ``sympy.physics.mechanics`` and exports the
tracker's error dynamics and closed loop to python-control.

The main names are available at the top level, imported on first use so that
``import pfaffian`` stays cheap::

    >>> import pfaffian as pf
    >>> pf.OutputTracker.__module__
    'pfaffian.control.tracker'
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pfaffian._lazy import lazy_exports
from pfaffian.errors import PfaffianError, SingularityError, ValidationError

if TYPE_CHECKING:
    from pfaffian.control.allocation import (
        PseudoInverseAllocator,
        WeightedPseudoInverseAllocator,
    )
    from pfaffian.control.sliding_manifold import OptimalSlidingManifold
    from pfaffian.control.switching import SwitchingLaw
    from pfaffian.control.tracker import OutputTracker
    from pfaffian.experiments.case import Case, build_case, run_case
    from pfaffian.experiments.comparison import compare_controllers
    from pfaffian.experiments.scenario import Scenario, load_scenario
    from pfaffian.mechanics.numeric import NumericModel, compile_reduced_system
    from pfaffian.mechanics.reduction import ReducedSystem, reduce_system
    from pfaffian.mechanics.system import ConstrainedSystem
    from pfaffian.mechanics.uncertainty import Uncertainty
    from pfaffian.models.vehicle import Vehicle, vehicle_by_name
    from pfaffian.sim.compiled import compile_plant_model, run_compiled
    from pfaffian.sim.metrics import Metrics, MetricSpec
    from pfaffian.sim.plant import NominalPlant, UncertainPlant
    from pfaffian.sim.reference import ReferenceTable
    from pfaffian.sim.result import SimulationResult
    from pfaffian.sim.simulate import (
        Settings,
        SimulationDivergedError,
        SimulationRun,
        simulate,
    )

#: Public name → defining module (imported when the name is first read).
_EXPORTS = {
    "ConstrainedSystem": "pfaffian.mechanics.system",
    "ReducedSystem": "pfaffian.mechanics.reduction",
    "reduce_system": "pfaffian.mechanics.reduction",
    "Uncertainty": "pfaffian.mechanics.uncertainty",
    "NumericModel": "pfaffian.mechanics.numeric",
    "compile_reduced_system": "pfaffian.mechanics.numeric",
    "OptimalSlidingManifold": "pfaffian.control.sliding_manifold",
    "SwitchingLaw": "pfaffian.control.switching",
    "OutputTracker": "pfaffian.control.tracker",
    "PseudoInverseAllocator": "pfaffian.control.allocation",
    "WeightedPseudoInverseAllocator": "pfaffian.control.allocation",
    "NominalPlant": "pfaffian.sim.plant",
    "UncertainPlant": "pfaffian.sim.plant",
    "ReferenceTable": "pfaffian.sim.reference",
    "Settings": "pfaffian.sim.simulate",
    "simulate": "pfaffian.sim.simulate",
    "SimulationRun": "pfaffian.sim.simulate",
    "SimulationDivergedError": "pfaffian.sim.simulate",
    "compile_plant_model": "pfaffian.sim.compiled",
    "run_compiled": "pfaffian.sim.compiled",
    "SimulationResult": "pfaffian.sim.result",
    "Metrics": "pfaffian.sim.metrics",
    "MetricSpec": "pfaffian.sim.metrics",
    "Vehicle": "pfaffian.models.vehicle",
    "vehicle_by_name": "pfaffian.models.vehicle",
    "Scenario": "pfaffian.experiments.scenario",
    "load_scenario": "pfaffian.experiments.scenario",
    "Case": "pfaffian.experiments.case",
    "build_case": "pfaffian.experiments.case",
    "run_case": "pfaffian.experiments.case",
    "compare_controllers": "pfaffian.experiments.comparison",
}

__getattr__, _lazy_names = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "Case",
    "ConstrainedSystem",
    "MetricSpec",
    "Metrics",
    "NominalPlant",
    "NumericModel",
    "OptimalSlidingManifold",
    "OutputTracker",
    "PfaffianError",
    "PseudoInverseAllocator",
    "ReducedSystem",
    "ReferenceTable",
    "Scenario",
    "Settings",
    "SimulationDivergedError",
    "SimulationResult",
    "SimulationRun",
    "SingularityError",
    "SwitchingLaw",
    "UncertainPlant",
    "Uncertainty",
    "ValidationError",
    "Vehicle",
    "WeightedPseudoInverseAllocator",
    "__version__",
    "build_case",
    "compare_controllers",
    "compile_plant_model",
    "compile_reduced_system",
    "load_scenario",
    "reduce_system",
    "run_case",
    "run_compiled",
    "simulate",
    "vehicle_by_name",
]
__version__ = "0.1.0"


def __dir__() -> list[str]:
    return list(__all__)
