"""A scenario on the MuJoCo plant: the same case, MuJoCo as the true dynamics.

:func:`scenario_vehicle` builds the engine's vehicle from a scenario (the vehicle's
``multibody`` description with the ``[vehicle]`` and ``[uncertainty]`` values, the
``[contact]`` ground, the ``[simulation]`` step); :func:`run_mujoco_case` runs a case's
tracker, reference and initial state on it and computes the usual metrics;
:func:`compare_on_mujoco` runs OPID and ORS like
:func:`~pfaffian.experiments.comparison.compare_controllers`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping

from pfaffian.errors import ValidationError
from pfaffian.experiments.case import CONTROLLERS, Case, build_case
from pfaffian.experiments.comparison import Comparison
from pfaffian.experiments.scenario import Scenario
from pfaffian.models.multibody import MultibodyDescription
from pfaffian.plants.mujoco.coordinates import CoordinateMap
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.plants.mujoco.loop import LoopTiming, run_closed_loop
from pfaffian.plants.mujoco.mjcf import ContactSettings, mjcf
from pfaffian.sim.metrics import Metrics, compute_metrics
from pfaffian.sim.result import SimulationResult

#: Plants a scenario can run on.
PLANTS = ("pfaffian", "mujoco")


def scenario_description(
    scenario: Scenario, uncertainty: Mapping[str, float] | None = None
) -> MultibodyDescription:
    """The scenario's vehicle as rigid bodies.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    uncertainty : Mapping[str, float], optional
        Overrides of the ``[uncertainty]`` values (e.g. ``{"m_l": 0}`` for no payload).

    Returns
    -------
    MultibodyDescription
        From ``Vehicle.multibody``.

    Raises
    ------
    ValidationError
        If the vehicle has no multibody description (field ``model``).
    """
    vehicle = scenario.vehicle
    if vehicle.multibody is None:
        raise ValidationError(
            "model", f"{scenario.model!r} has no multibody description", "rover or car"
        )
    values = scenario.section("uncertainty")
    values.pop("variant")
    values.update(uncertainty or {})
    return vehicle.multibody(scenario.values["vehicle"], values)


def contact_settings(scenario: Scenario) -> ContactSettings:
    """The ``[contact]`` ground and the ``[simulation]`` step of a scenario.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.

    Returns
    -------
    ContactSettings
        μ, gravity, time step.
    """
    contact = scenario.section("contact")
    return ContactSettings(
        contact["friction_coefficient"],
        contact["gravity_mps2"],
        scenario.values["simulation"]["dt_s"],
    )


def scenario_vehicle(
    scenario: Scenario, full_coordinates: list[str], uncertainty: Mapping[str, float] | None = None
) -> MujocoVehicle:
    """The scenario's vehicle in MuJoCo.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    full_coordinates : list of str
        The compiled model's q̂ names.
    uncertainty : Mapping[str, float], optional
        Overrides of the ``[uncertainty]`` values.

    Returns
    -------
    MujocoVehicle
        Ready to run.
    """
    description = scenario_description(scenario, uncertainty)
    return MujocoVehicle(description, contact_settings(scenario), full_coordinates, scenario.model)


def run_mujoco_case(case: Case) -> tuple[SimulationResult, Metrics, LoopTiming]:
    """Run a case's tracker on MuJoCo (same reference, initial state, metrics).

    Parameters
    ----------
    case : Case
        From :func:`~pfaffian.experiments.case.build_case`.

    Returns
    -------
    result : SimulationResult
        Logged every ``log_every`` steps; attributes ``plant``, ``real_time_factor``.
    metrics : Metrics
        From every step (monitors on the logged steps).
    timing : LoopTiming
        Wall time, time inside MuJoCo, simulated time.
    """
    model = case.model
    vehicle = scenario_vehicle(case.scenario, model.full_coordinate_names)
    mapping = CoordinateMap(model, [w.spin for w in vehicle.description.wheels])
    settings = case.settings
    full, timing = run_closed_loop(
        vehicle, mapping, case.tracker, case.reference, case.q0, case.eta0, settings
    )
    every = settings.log_every
    metrics = compute_metrics(full, case.spec, timing.wall_s, settings.steps, every)
    updates, saturated = full.attributes.pop("control_updates"), full.attributes.pop("saturated")
    if settings.actuators is not None:
        metrics = dataclasses.replace(metrics, saturated_fraction=saturated / updates)
    attributes = {
        **full.attributes,
        "log_every": every,
        "scenario": case.scenario.name,
        "real_time_factor": timing.real_time_factor,
        "adapter_share": timing.adapter_share,
        "friction_coefficient": vehicle.contact.friction_coefficient,
        "gravity_mps2": vehicle.contact.gravity_mps2,
    }
    result = SimulationResult(
        full.time[::every], {k: v[::every] for k, v in full.series.items()}, full.names, attributes
    )
    return result, metrics, timing


def compare_on_mujoco(
    scenario: Scenario, report: Callable[[str], None] | None = None
) -> tuple[Comparison, dict[str, LoopTiming]]:
    """OPID and ORS of a scenario on MuJoCo.

    Parameters
    ----------
    scenario : Scenario
        A validated rover or car scenario.
    report : callable, optional
        Receives one line per run.

    Returns
    -------
    comparison : Comparison
        Both runs, as :func:`~pfaffian.experiments.comparison.compare_controllers` gives.
    timings : dict of str to LoopTiming
        Per controller label.
    """
    results, metrics, timings = {}, {}, {}
    for controller in CONTROLLERS:
        case = build_case(scenario, controller)
        label = controller.upper()
        if report is not None:
            report(f"{scenario.name}: {label} on MuJoCo ({case.settings.steps} steps)")
        results[label], metrics[label], timings[label] = run_mujoco_case(case)
        if report is not None:
            timing = timings[label]
            report(
                f"  loop {timing.wall_s:.2f} s, real-time factor {timing.real_time_factor:.2f}, "
                f"adapter {100 * timing.adapter_share:.0f} % of the loop"
            )
    return Comparison(scenario, results, metrics, case.spec), timings


def scenario_mjcf(scenario: Scenario) -> str:
    """The MJCF text of a scenario's vehicle, ground and step (``pfaffian export-mjcf``).

    Parameters
    ----------
    scenario : Scenario
        A validated rover or car scenario.

    Returns
    -------
    str
        The XML document.
    """
    return mjcf(scenario_description(scenario), contact_settings(scenario), scenario.model)
