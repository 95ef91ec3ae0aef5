"""Assemble and run one case: a scenario with a controller choice.

:func:`build_case` turns a :class:`~pfaffian.experiments.scenario.Scenario` into the objects
of the pipeline — the vehicle's compiled model with its uncertainty, the uncertain plant, the
tracker (OPID or ORS), the reference table, the initial state and the settings — and
:func:`run_case` simulates it and computes the metrics.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
from collections.abc import Callable
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from pfaffian.control import OptimalSlidingManifold, SwitchingLaw
from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import ValidationError
from pfaffian.experiments.contact_section import reference_feasibility, slip_plant
from pfaffian.experiments.control_sections import actuator_limits, allocator_of, sampling_of
from pfaffian.experiments.scenario import Scenario
from pfaffian.experiments.shipped_kernels import Configuration, derived_model, shipped_model
from pfaffian.files import dumps_json
from pfaffian.mechanics.numeric import NumericModel, cached_model, store_alias
from pfaffian.models.vehicle import Vehicle, vehicle_by_name
from pfaffian.sim.compiled import CLOSED_LOOP, run_compiled, stream_compiled
from pfaffian.sim.feasibility import Feasibility
from pfaffian.sim.metrics import Metrics, MetricSpec
from pfaffian.sim.paths import PATHS, PathReference, start_configuration
from pfaffian.sim.plant import UncertainPlant
from pfaffian.sim.reference import (
    CommandReference,
    FigureEightCommand,
    ReferenceSource,
    ReferenceTable,
)
from pfaffian.sim.result import SimulationResult
from pfaffian.sim.simulate import Settings, component_names, simulate
from pfaffian.sim.slip_compiled import run_slip_compiled
from pfaffian.sim.slip_plant import SlipPlant
from pfaffian.sim.streaming import LogSink

CONTROLLERS = ("opid", "ors")


#: Says, at level INFO, when a first run starts deriving a vehicle (the command line shows
#: it; the library itself never prints).
LOG = logging.getLogger(__name__)


@lru_cache(maxsize=8)
def vehicle_model(
    model: str, parameters: tuple[tuple[str, float], ...], variant: str
) -> NumericModel:
    """A vehicle compiled with an uncertainty variant (cached per process and on disk).

    Parameters
    ----------
    model : str
        Vehicle name (:data:`pfaffian.models.vehicle.VEHICLE_NAMES`).
    parameters : tuple of (str, float)
        Every vehicle parameter (hashable form of the ``[vehicle]`` section).
    variant : str
        Uncertainty variant of the vehicle.

    Returns
    -------
    NumericModel
        Nominal and uncertain kernels; the uncertainty parameters are runtime values.
    """
    vehicle = vehicle_by_name(model)
    alias = _shipped_vehicle_key(vehicle, model, parameters, variant)
    if alias is not None:
        found = cached_model(alias)
        if found is not None:  # a warm start: no symbolic work at all
            return found
        # a first run of a shipped configuration: the package's generated source
        found = shipped_model(alias)
        if found is not None:
            return found
    # said before the symbolic reduction, the first slow step of a first run
    LOG.info("deriving the %s model's reduced equations — first run (cached afterwards)", model)
    numeric = derived_model(vehicle, Configuration(model, parameters, variant))
    if alias is not None:
        store_alias(alias, numeric)
    return numeric


def _code_hash(package: Path) -> str:
    digest = hashlib.sha256()
    for path in sorted(package.glob("*.py")):
        digest.update(path.read_bytes())
    return digest.hexdigest()


#: Hash of the shipped vehicles' code (pfaffian.models): part of their cache keys.
_MODELS_CODE = _code_hash(Path(vehicle_by_name.__code__.co_filename).parent)


def _shipped_vehicle_key(
    vehicle: Vehicle, name: str, parameters: tuple[tuple[str, float], ...], variant: str
) -> str | None:
    """A key that decides a shipped vehicle's compiled model without deriving it: its name,
    parameters, variant and the hash of the code that derives and compiles it (``None`` for
    a user's vehicle, whose code pfaffian does not know)."""
    functions = (vehicle.reduce, vehicle.uncertainty)
    if not all(getattr(f, "__module__", "").startswith("pfaffian.models.") for f in functions):
        return None
    return shipped_vehicle_alias(Configuration(name, parameters, variant))


def shipped_vehicle_alias(configuration: Configuration) -> str:
    """The cache key of a shipped vehicle's compiled model (see ``_shipped_vehicle_key``).

    Parameters
    ----------
    configuration : Configuration
        The vehicle, its parameters and variant.

    Returns
    -------
    str
        A SHA-256 of the name, parameters, variant, the models' code and the closed loop's.
    """
    parts = (*configuration, _MODELS_CODE, *CLOSED_LOOP.key)
    return hashlib.sha256(repr(parts).encode()).hexdigest()


def scenario_model(scenario: Scenario) -> NumericModel:
    """The compiled model of a scenario's vehicle and uncertainty variant.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.

    Returns
    -------
    NumericModel
        See :func:`vehicle_model`.
    """
    parameters = tuple(sorted(scenario.values["vehicle"].items()))
    return vehicle_model(scenario.model, parameters, scenario.values["uncertainty"]["variant"])


@dataclass
class Case:
    """Everything one simulation needs.

    Parameters
    ----------
    scenario : Scenario
        Where the values came from.
    controller : str
        ``"opid"`` or ``"ors"``.
    model : NumericModel
        Compiled model (nominal + uncertainty kernels).
    plant : UncertainPlant or SlipPlant
        The true dynamics (``[contact] model = "slip"``: the slip plant).
    tracker : OutputTracker
        The controller.
    reference_source : ReferenceSource
        Desired state and output, produced window by window (``reference``: the whole
        table, computed on first use).
    q0 : numpy.ndarray
        Initial restricted coordinates.
    eta0 : numpy.ndarray
        Initial quasi-velocities.
    settings : Settings
        Integration settings.
    spec : MetricSpec
        Metric definitions.
    feasibility : Feasibility or None
        The reference checked against the contact model (slip plant only;
        :mod:`pfaffian.sim.feasibility`).
    """

    scenario: Scenario
    controller: str
    model: NumericModel
    plant: UncertainPlant | SlipPlant
    tracker: OutputTracker
    reference_source: ReferenceSource
    q0: np.ndarray
    eta0: np.ndarray
    settings: Settings
    spec: MetricSpec
    feasibility: Feasibility | None = None

    @property
    def reference(self) -> ReferenceTable:
        """The whole reference table (computed once, shared by the cases of a sweep)."""
        return self.reference_source.table()


def uncertainty_vector(model: NumericModel, values: dict[str, float]) -> np.ndarray:
    """The runtime uncertainty parameters in the model's order.

    Parameters
    ----------
    model : NumericModel
        Compiled uncertain model.
    values : dict
        Parameter name → value (every runtime parameter of the model).

    Returns
    -------
    numpy.ndarray
        The vector ``theta``.
    """
    return np.array([values[name] for name in model.uncertainty_parameters])


def _command_reference(
    scenario: Scenario, model: NumericModel, settings: Settings
) -> tuple[ReferenceSource, tuple[tuple[float, float], ...], np.ndarray]:
    """The paper's reference (Sec. V-A): spin and steering commands of the rover.

    The chattering metric leaves out the torque responses to the steering maneuvers (ramp
    plus 1 s) and to the end of the acceleration (1 s): transients of the reference.
    """
    params = scenario.rover
    ref = scenario.section("reference")
    command = FigureEightCommand(
        params.R_w,
        ref["acceleration_mps2"],
        ref["acceleration_time_s"],
        ref["first_steer_time_s"],
        ref["first_steer_rad"],
        ref["second_steer_time_s"],
        ref["second_steer_rad"],
        ref["ramp_s"],
    )
    q_d0 = np.zeros(model.n)
    names = model.coordinate_names
    q_d0[names.index("x_b")] = -params.L - params.l
    q_d0[names.index("y_b")] = -params.c
    table = CommandReference(model, command, q_d0, settings.dt_s, settings.steps)
    settle = ref["ramp_s"] + 1.0
    transients = (
        (ref["first_steer_time_s"], ref["first_steer_time_s"] + settle),
        (ref["second_steer_time_s"], ref["second_steer_time_s"] + settle),
        (ref["acceleration_time_s"], ref["acceleration_time_s"] + 1.0),
    )
    return table, transients, q_d0


def _path_reference(
    scenario: Scenario, model: NumericModel, settings: Settings
) -> tuple[ReferenceSource, tuple[tuple[float, float], ...], np.ndarray]:
    """An output-path reference (:mod:`pfaffian.sim.paths`) for any vehicle.

    The vehicle starts at rest with its output at the path's start; the chattering metric
    leaves out 1 s after the end of the speed-up and after the path's maneuvers.
    """
    ref = scenario.section("reference")
    kind = ref.pop("kind")
    ref.pop("initial_lateral_offset_m")
    path = PATHS[kind](**ref)
    x, y = (model.coordinate_names.index(n) for n in scenario.vehicle.position)
    position = (x, y)
    q_d0 = start_configuration(model, position, path.output(np.zeros(1))[0][0])
    table = PathReference(model, path, q_d0, settings.dt_s, settings.steps)
    transients = tuple((start, end + 1.0) for start, end in path.transients())
    return table, transients, q_d0


def build_case(scenario: Scenario, controller: str) -> Case:
    """Assemble a case.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    controller : str
        ``"opid"`` (optimal PID, v = v_eq) or ``"ors"`` (optimal robust sliding mode).

    Returns
    -------
    Case
        The assembled case.

    Raises
    ------
    ValidationError
        For an unknown controller.
    """
    _check_controller(controller)
    vehicle = scenario.vehicle
    model = scenario_model(scenario)
    sim = scenario.section("simulation")
    steps = round(sim["duration_s"] / sim["dt_s"])
    settings = Settings(
        sim["dt_s"], steps, sim["integrator"], sim["log_every"],
        actuator_limits(scenario.section("actuators"), vehicle, model),
        sampling_of(scenario.section("sampling"), vehicle, model, sim["dt_s"]),
    )  # fmt: skip
    ref = scenario.section("reference")
    build = _command_reference if ref["kind"] == "steering-commands" else _path_reference
    table, transients, q_d0 = build(scenario, model, settings)
    q0 = q_d0.copy()
    q0[model.coordinate_names.index(vehicle.position[1])] += ref["initial_lateral_offset_m"]
    met = scenario.section("metrics")
    spec = MetricSpec(
        position=vehicle.position,
        angles=vehicle.angles,
        torque_groups=dict(vehicle.torque_groups),
        steady_state_start_s=met["steady_state_start_s"],
        convergence_tolerance_m=met["convergence_tolerance_m"],
        chattering_corner_hz=met["chattering_corner_hz"],
        chattering_exclusions=transients,
        speed_window_start_s=met["speed_window_start_s"],
        input_units={name: vehicle.input_unit(name) for name in model.input_names},
    )
    ctl = scenario.section("controller")
    manifold = OptimalSlidingManifold(np.diag(ctl["Kv"]), np.diag(ctl["Ke"]), ctl["tf_s"])
    plant, tracker, spec = controlled_parts(scenario, controller, model, manifold, spec)
    feasibility = None
    if isinstance(plant, SlipPlant):
        feasibility = reference_feasibility(plant, table.table(), vehicle.position, model)
    return Case(
        scenario, controller, model, plant, tracker, table, q0, np.zeros(model.n_eta), settings,
        spec, feasibility,
    )  # fmt: skip


def _check_controller(controller: str) -> None:
    if controller not in CONTROLLERS:
        raise ValidationError("controller", f"is {controller!r}", " or ".join(CONTROLLERS))


def controlled_parts(
    scenario: Scenario,
    controller: str,
    model: NumericModel,
    manifold: OptimalSlidingManifold,
    spec: MetricSpec,
) -> tuple[UncertainPlant | SlipPlant, OutputTracker, MetricSpec]:
    """The parts of a case that the ``[uncertainty]``, ``[controller]`` and ``[contact]`` decide.

    Shared by :func:`build_case` and the sweeps, which vary only those sections and reuse the
    model, the reference table and the manifold design of a template case.

    Parameters
    ----------
    scenario : Scenario
        The scenario.
    controller : str
        ``"opid"`` or ``"ors"``.
    model : NumericModel
        The compiled model of the scenario's vehicle and uncertainty variant.
    manifold : OptimalSlidingManifold
        The manifold of the scenario's K_v, K_e, t_f.
    spec : MetricSpec
        Metric definitions; κ, ε₁, ε₂ are filled in from the controller.

    Returns
    -------
    tuple
        (plant, tracker, spec).
    """
    _check_controller(controller)
    unc = scenario.section("uncertainty")
    unc.pop("variant")
    defaults = scenario.vehicle.uncertainty_defaults
    plant: UncertainPlant | SlipPlant = UncertainPlant(
        model, uncertainty_vector(model, {**defaults, **unc})
    )
    if scenario.values["contact"]["model"] == "slip":
        plant = slip_plant(scenario.vehicle, scenario.values, model, {**defaults, **unc})
    ctl = scenario.section("controller")
    ors = controller == "ors"
    switching = SwitchingLaw(ctl["eps1"], ctl["eps2"], ctl["beta0"], ctl["kappa"]) if ors else None
    allocator = allocator_of(scenario.vehicle, scenario.values, model, {**defaults, **unc})
    tracker = OutputTracker(
        model, manifold, switching, allocator, initial_integral=ctl["initial_integral"]
    )
    spec = dataclasses.replace(
        spec, kappa=ctl["kappa"] if ors else None, eps1=ctl["eps1"], eps2=ctl["eps2"]
    )
    return plant, tracker, spec


ENGINES = ("compiled", "reference")


def case_engine(case: Case) -> str:
    """The fastest engine that runs a case: a compiled loop (rolling or slip plant) for the
    pseudo-inverse allocation, the reference engine for the traction-aware ones (issue 13).

    Parameters
    ----------
    case : Case
        The assembled case.

    Returns
    -------
    str
        ``"compiled"`` or ``"reference"``.
    """
    compiled = case.scenario.values["allocation"]["method"] == "pseudo_inverse"
    return "compiled" if compiled else "reference"


def run_case(
    case: Case,
    engine: str = "compiled",
    progress: Callable[[int, int], None] | None = None,
) -> tuple[SimulationResult, Metrics]:
    """Simulate a case and compute its metrics.

    Parameters
    ----------
    case : Case
        The assembled case.
    engine : {"compiled", "reference"}
        The compiled loop (:mod:`pfaffian.sim.compiled`, metrics accumulated inside the
        loop; on the slip plant :mod:`pfaffian.sim.slip_compiled`) or the plain-Python
        reference path (:func:`pfaffian.sim.simulate.simulate`, which logs
        every step for the metrics and is decimated to ``log_every`` afterwards).
    progress : callable, optional
        ``progress(step, steps)`` (reference engine only; the compiled loop runs in one call).

    Returns
    -------
    result : SimulationResult
        Logged every ``settings.log_every`` steps.
    metrics : Metrics
        Computed from every step.
    """
    if engine not in ENGINES:
        raise ValidationError("engine", f"is {engine!r}", " or ".join(ENGINES))
    parts = (case.tracker, case.reference, case.q0, case.eta0, case.settings)
    if engine == "compiled":
        _check_compiled_allocation(case)
    if engine == "compiled" and isinstance(case.plant, SlipPlant):
        result, metrics = run_slip_compiled(case.plant, *parts, case.spec)
    elif engine == "compiled":
        result, metrics = run_compiled(_rolling_plant(case), *parts, case.spec)
    else:
        result, metrics = simulate(case.plant, *parts, case.spec, progress)
    assert metrics is not None  # a spec was given
    if case.feasibility is not None:
        metrics = dataclasses.replace(
            metrics,
            reference_feasible=case.feasibility.feasible,
            reference_peak_lateral_acceleration_mps2=case.feasibility.peak_lateral_mps2,
            reference_peak_longitudinal_acceleration_mps2=case.feasibility.peak_longitudinal_mps2,
        )
    return _described(result, case), metrics


def _rolling_plant(case: Case) -> UncertainPlant:
    """The case's plant for the streamed compiled loop, which runs the rolling plant only."""
    _check_compiled_allocation(case)
    if not isinstance(case.plant, UncertainPlant):
        raise ValidationError(
            "contact.model",
            "is 'slip': the streamed compiled loop runs the rolling plant only",
            "rolling, or run_case (the compiled slip loop, in memory)",
        )
    return case.plant


def _check_compiled_allocation(case: Case) -> None:
    """Refuse an allocation the compiled loops do not run (they run the pseudo-inverse)."""
    method = case.scenario.values["allocation"]["method"]
    if method != "pseudo_inverse":
        raise ValidationError(
            "allocation.method",
            f"is {method!r}: the compiled loop implements the pseudo-inverse allocation only",
            "pseudo_inverse, or the reference engine (--engine reference)",
        )


def stream_case(
    case: Case,
    sink: LogSink | None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[Metrics, dict[str, Any]]:
    """Simulate a case in the compiled loop, streaming its logs chunk by chunk to a sink.

    Memory does not grow with the horizon (:func:`pfaffian.sim.compiled.stream_compiled`):
    the reference is produced window by window and the rows go to ``sink`` with the series
    :func:`run_case` adds (the payload's position), so a
    :class:`~pfaffian.sim.result.ResultWriter` writes the files of the in-memory result.

    Parameters
    ----------
    case : Case
        The assembled case.
    sink : LogSink or None
        Receives the logged rows of each chunk (``None``: keep only the metrics).
    progress : callable, optional
        ``progress(step, steps)`` after each chunk.

    Returns
    -------
    metrics : Metrics
        Computed from every step.
    attributes : dict
        The result's attributes (run, scenario).
    """
    parts = (
        _rolling_plant(case), case.tracker, case.reference_source, case.q0, case.eta0,
        case.settings,
    )  # fmt: skip
    payload = _payload_function(case)
    described = sink if sink is None or payload is None else _WithPayload(sink, payload)
    metrics, attributes = stream_compiled(*parts, case.spec, described, progress=progress)
    return metrics, {**attributes, **_scenario_attributes(case)}


class _WithPayload:
    """A sink that adds the payload's position (series ``payload``) to each chunk."""

    def __init__(self, sink: LogSink, payload: Callable[[np.ndarray], np.ndarray]) -> None:
        self.sink, self.payload = sink, payload

    def append(self, time: np.ndarray, series: dict[str, np.ndarray]) -> None:
        self.sink.append(time, {**series, "payload": self.payload(time)})


def _payload_function(case: Case) -> Callable[[np.ndarray], np.ndarray] | None:
    """The payload's position in the body frame at given times, m (if the uncertainty has
    one)."""
    model = case.model
    if "payload_position" not in model.metadata["kernels"]:
        return None
    theta = case.plant.theta
    table = model.module.payload_position_table

    def positions(times: np.ndarray) -> np.ndarray:
        out = np.empty((times.size, 2))
        table(np.ascontiguousarray(times, dtype=float), theta, out)
        return out

    return positions


def _scenario_attributes(case: Case) -> dict[str, str]:
    """The scenario's name and its values as read (JSON)."""
    scenario = case.scenario
    values = dumps_json(
        {"model": scenario.model, "name": scenario.name, "description": scenario.description,
         **scenario.values}
    )  # fmt: skip
    return {"scenario": scenario.name, "scenario_values": values}


def result_layout(case: Case) -> tuple[dict[str, list[str]], list[str]]:
    """Component names of a case's result (with ``body_axis`` if it logs a payload) and the
    unit of each input: what a :class:`~pfaffian.sim.result.ResultWriter` needs.

    Parameters
    ----------
    case : Case
        The assembled case.

    Returns
    -------
    tuple
        (component names per component dimension, input units).
    """
    names = component_names(case.model)
    if _payload_function(case) is not None:
        names["body_axis"] = ["x", "y"]
    return names, [case.spec.input_unit(name) for name in case.model.input_names]


def _described(result: SimulationResult, case: Case) -> SimulationResult:
    """The result with what a reader needs besides the states: the scenario as read (JSON,
    attribute ``scenario_values``) and, if the uncertainty has one, the payload's position in
    the body frame at each log time (series ``payload``, m)."""
    result.attributes.update(_scenario_attributes(case))
    payload = _payload_function(case)
    if payload is not None:
        result.series["payload"] = payload(result.time)
        result.names["body_axis"] = ["x", "y"]
    return result
