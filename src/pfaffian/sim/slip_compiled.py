"""The compiled engine of the slip plant: the closed loop of :mod:`pfaffian.sim.slip_loop` in numba.

:func:`slip_loop_module` generates one module per pair (slip model, rolling model): a header
that binds the slip model's kernels (its standard, uncertain and contact kernels,
:func:`pfaffian.mechanics.contact.contact_extension`) and the rolling model's coordinate
kernels and compiled controller (``control_terms`` and ``control_update`` of
``closed_loop.py.tmpl``, the one controller of the compiled engine, its sampled
``measure`` and its ``closed_loop_monitors``) and the measurement map of
:func:`pfaffian.sim.rolling_map.rolling_map_module` on the rolling model (the reference
engine's, inlined) from the loaded kernel modules, followed by the
template ``slip_compiled.py.tmpl``. Its name is the digest of its source, which names the
kernel modules by theirs, so numba's disk cache of the loop is that of this exact pair.

:func:`run_slip_compiled` packs a slip case into the records of
:mod:`pfaffian.sim.slip_layout`, runs the loop over the whole horizon in one call (every
step logged, as the reference engine logs for its metrics, and the assumption monitors
evaluated inside the loop on every ``log_every``-th step, as
:func:`pfaffian.sim.slip_loop.slip_monitors` does) and computes the metrics and the decimated
result with :func:`pfaffian.sim.simulate.finish_run`: the same series, names and metrics as
the reference engine (``tests/sim/test_slip_compiled.py`` holds them to 1e-9).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path
from types import ModuleType

import numpy as np

from pfaffian.control.tracker import OutputTracker
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.mechanics.codegen import fingerprint, generate_source, load_module, read_template
from pfaffian.mechanics.numeric import NumericModel
from pfaffian.sim.compiled import (
    CompiledController,
    _actuator_parameters,
    _sampling_parameters,
)
from pfaffian.sim.loop_layout import ReferenceTables, Signal
from pfaffian.sim.metrics import MetricSpec
from pfaffian.sim.reference import ReferenceTable
from pfaffian.sim.result import SimulationResult
from pfaffian.sim.rolling_map import rolling_map_module
from pfaffian.sim.simulate import (
    Settings,
    SimulationDivergedError,
    SimulationRun,
    component_names,
    finish_run,
    run_attributes,
)
from pfaffian.sim.slip_layout import (
    SlipInputs,
    SlipLogs,
    SlipSizes,
    SlipStatus,
    TyreLaw,
    make_slip_logs,
    make_slip_work,
)
from pfaffian.sim.slip_loop import check_reference_table, check_slip_settings
from pfaffian.sim.slip_plant import DIFFERENCE_STEP, PASSES, SlipPlant

_HERE = Path(__file__).parent
LOOP_SOURCE = read_template(_HERE / "slip_compiled.py.tmpl")
#: The sources the loop's machine code depends on besides its own text (numba's cache does
#: not follow calls into other files): part of the generated text, so editing one recompiles.
_LOOP_FINGERPRINT = fingerprint(
    LOOP_SOURCE,
    *((_HERE / name).read_text() for name in ("slip_layout.py", "plant.py", "slip_compiled.py")),
    (_HERE.parent / "mechanics" / "solver.py").read_text(),
    (_HERE.parent / "control" / "actuators.py").read_text(),
)

#: Kernels of the slip model the loop calls (``slip_NAME`` in the template).
SLIP_KERNELS = (
    "M_r_into", "bias_into", "B_r_into", "N_into", "delta_M_r_into", "delta_bias_into",
    "full_coordinates_into", "full_velocities_into", "contact_jacobian_into",
    "rolling_rows_into", "wheel_steer_into",
)  # fmt: skip
#: Kernels of the rolling model the loop calls (``rolling_NAME`` in the template).
ROLLING_KERNELS = ("full_coordinates_into",)
#: The rolling model's compiled controller, sampled measurement and assumption monitors
#: (``closed_loop.py.tmpl``), called by the slip loop under their own names.
ROLLING_CONTROL = ("control_update", "control_terms", "measure", "closed_loop_monitors")

_STOP_TEXT = {
    SlipStatus.DIVERGED: "non-finite state",
    SlipStatus.MEASUREMENT: "singular measurement (weighted least-squares) matrix",
    SlipStatus.CONTROLLER: "controller failed: singular F or B_r B_rᵀ, or non-finite control",
    SlipStatus.STEP: "singular slip step matrix",
}


def slip_loop_module(plant: SlipPlant, rolling: NumericModel) -> ModuleType:
    """The compiled slip loop of a slip plant and the controller's rolling model.

    Parameters
    ----------
    plant : SlipPlant
        The slip plant (its model compiled with an uncertainty and the contact kernels).
    rolling : NumericModel
        The controller's model, compiled with the closed loop
        (:func:`pfaffian.sim.compiled.compile_plant_model`).

    Returns
    -------
    types.ModuleType
        The generated module (``slip_loop``), loaded (from numba's cache when warm).
    """
    slip = plant.model
    if slip.backend != rolling.backend:
        raise ValidationError("backend", f"{slip.backend} and {rolling.backend}", "one backend")
    measurement = rolling_map_module(rolling.module)
    lines = [
        f"# sources {_LOOP_FINGERPRINT}",
        "import sys",
        f"_slip = sys.modules[{slip.module.__name__!r}]",
        f"_rolling = sys.modules[{rolling.module.__name__!r}]",
        f"_map = sys.modules[{measurement.__name__!r}]",
        *(f"slip_{name} = _slip.{name}" for name in SLIP_KERNELS),
        *(f"rolling_{name} = _rolling.{name}" for name in ROLLING_KERNELS),
        *(f"{name} = _rolling.{name}" for name in ROLLING_CONTROL),
        "rolling_dependent_start = _rolling.dependent_start",
        "rolling_state_into = _map.rolling_state_into",
        "MAP_OK = _map.OK",
        f"N_SLIP = {slip.n}",
        f"N_WHEELS = {plant.n_wheels}",
        f"N_ROLLING = {rolling.n}",
        f"B_ROLLING = {rolling.n_eta}",
        f"N_FULL = {len(rolling.full_coordinate_names)}",
        f"N_INPUTS = {rolling.n_inputs}",
        f"PASSES = {PASSES}",
        f"DIFFERENCE_STEP = {DIFFERENCE_STEP!r}",
    ]
    extra = "\n".join(lines) + "\n" + LOOP_SOURCE
    source = generate_source(
        [], None, extra, title="compiled slip loop (pfaffian.sim.slip_compiled)"
    )
    return load_module(source, slip.backend)


def tyre_law(plant: SlipPlant) -> TyreLaw:
    """The tyre and load numbers of a slip plant as the compiled loop reads them.

    Parameters
    ----------
    plant : SlipPlant
        The plant.

    Returns
    -------
    TyreLaw
        μ, v_ε, stiffnesses, static loads and the load geometry of eq. (T5).
    """
    positions = plant.positions
    mean = positions.mean(axis=0)
    offsets = positions - mean
    tyre = plant.tyre
    return TyreLaw(
        mu=float(tyre.friction_coefficient), speed_floor=float(tyre.speed_floor_mps),
        C_x=np.ascontiguousarray(plant.C_x, dtype=float),
        C_y=np.ascontiguousarray(plant.C_y, dtype=float),
        lateral=plant.lateral.astype(float), static_loads=np.array(plant.static_loads),
        offsets=np.ascontiguousarray(offsets), mean=np.ascontiguousarray(mean),
        inverse=np.linalg.pinv(offsets.T @ offsets), weight=float(plant.weight),
        mass=float(plant.contact.mass), centre=np.array(plant.contact.centre, dtype=float),
        gravity=float(tyre.gravity_mps2),
    )  # fmt: skip


def run_slip_compiled(
    plant: SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    q0: np.ndarray,
    eta0: np.ndarray,
    settings: Settings,
    spec: MetricSpec | None = None,
) -> SimulationRun:
    """Run the closed loop on a slip plant in the compiled loop (module docstring).

    Parameters
    ----------
    plant : SlipPlant
        The true plant.
    tracker : OutputTracker
        OPID or ORS (with a boundary layer) on the rolling model compiled with the closed
        loop, default allocator (:class:`~pfaffian.sim.compiled.CompiledController`).
    reference : ReferenceTable
        The reference at spacing dt/2.
    q0, eta0 : numpy.ndarray
        Initial rolling state (the slip plant starts on it, without slip).
    settings : Settings
        Euler only; motor limits and a sampled-data controller (delay, seeded noise) as on
        the reference engine.
    spec : MetricSpec, optional
        Metric definitions (without: no metrics).

    Returns
    -------
    SimulationRun
        The run decimated to ``settings.log_every`` and its metrics; a run that leaves the
        region the models cover ends there, a valid result (attributes ``stopped_at_s``,
        ``stop_reason``).
    """
    check_slip_settings(settings)
    model = tracker.model
    dt, steps = settings.dt_s, settings.steps
    check_reference_table(reference, dt, steps)
    if not plant.model.has_uncertainty:
        raise ValidationError("plant", "the compiled slip loop needs a true plant", "uncertain")
    controller = CompiledController(tracker, reference)
    module = slip_loop_module(plant, model)
    y_d0, y_dot_d0, _ = reference.at(0)
    int_e, int2_e = tracker.initial_integral_states(q0, eta0, y_d0, y_dot_d0)
    q_s, eta_s = plant.initial_state(q0, eta0)
    sizes = SlipSizes(
        plant.n, plant.n_wheels, model.n, model.n_eta, model.n_inputs,
        len(model.full_coordinate_names), len(Signal),
    )  # fmt: skip
    full_names = model.full_coordinate_names
    inputs = SlipInputs(
        z0=np.concatenate([q_s, eta_s, int_e, int2_e]).astype(float),
        theta=np.ascontiguousarray(plant.theta, dtype=float),
        law=controller.law,
        reference=ReferenceTables(reference.y, reference.y_dot, reference.y_ddot),
        ref_q=np.ascontiguousarray(reference.q, dtype=float),
        tyre=tyre_law(plant),
        restricted=np.array([full_names.index(n) for n in model.coordinate_names], np.int64),
        weights=np.ascontiguousarray(plant.weights, dtype=float),
        dt_s=float(dt),
        steps=int(steps),
        actuators=_actuator_parameters(settings, model.n_inputs),
        sampling=_sampling_parameters(settings, model.n, model.n_eta),
        slip_index=np.array([full_names.index(n) for n in plant.model.coordinate_names], np.int64),
        monitor_every=int(settings.log_every),
    )
    history = settings.sampling.delay_steps + 1 if settings.sampling is not None else 1
    work, logs = make_slip_work(sizes, history), make_slip_logs(sizes, steps + 1)
    start = time.perf_counter()
    module.slip_loop(inputs, work, logs)
    wall = time.perf_counter() - start
    status, rows = SlipStatus(int(logs.status[0])), int(logs.status[1])
    if rows == 0:
        if status == SlipStatus.DIVERGED:
            raise SimulationDivergedError(0.0, _STOP_TEXT[status])
        raise SingularityError(_STOP_TEXT[status], "at t = 0")
    every_step = replace(settings, log_every=1)
    full = _result(plant, tracker, reference, logs, rows, dt)
    updates, saturated, infeasible = (int(v) for v in logs.counts)
    full.attributes.update(
        {**run_attributes(tracker, every_step), "engine": "compiled", "wall_s": wall,
         "contact": "slip", "control_updates": updates, "saturated": saturated,
         "allocation_infeasible": infeasible}
    )  # fmt: skip
    if status != SlipStatus.FINISHED:
        full.attributes.update(
            {"stopped_at_s": rows * dt, "stop_reason": f"at t = {rows * dt:.4f} s: "
             + _STOP_TEXT[status]}
        )  # fmt: skip
    if spec is not None:
        return finish_run(full, spec, settings, tracker.allocator.bounded)
    for count in ("control_updates", "saturated", "allocation_infeasible"):
        full.attributes.pop(count)
    every = settings.log_every
    decimated = SimulationResult(
        full.time[::every], {k: v[::every] for k, v in full.series.items()}, full.names,
        {**full.attributes, "log_every": every},
    )  # fmt: skip
    return SimulationRun(decimated, None)


def _result(
    plant: SlipPlant,
    tracker: OutputTracker,
    reference: ReferenceTable,
    logs: SlipLogs,
    rows: int,
    dt: float,
) -> SimulationResult:
    """The every-step result of the loop's logs (monitors as the loop evaluated them)."""
    model = tracker.model
    index = 2 * np.arange(rows)
    sample = logs.sample[:rows]
    series = {
        "q": logs.q[:rows],
        "eta": logs.eta[:rows],
        "q_full": logs.q_full[:rows],
        "q_desired": reference.q[index],
        "q_full_desired": logs.q_full_desired[:rows],
        "q_full_dot": logs.q_full_dot[:rows],
        "y": logs.y[:rows],
        "y_desired": reference.y[index],
        "e": sample[:, Signal.E],
        "e_dot": sample[:, Signal.E_DOT],
        "s": sample[:, Signal.S],
        "v_eq": sample[:, Signal.V_EQ],
        "v_s": sample[:, Signal.V_S],
        "tau": logs.tau[:rows],
        "beta": sample[:, Signal.BETA, 0],
        "slip_ratio": logs.slip_ratio[:rows],
        "slip_angle": logs.slip_angle[:rows],
        "traction_utilisation": logs.utilisation[:rows],
        "normal_load": logs.load[:rows],
        "contact_dissipation": logs.dissipation[:rows],
        "uncertainty_ratio": logs.ratio[:rows],
        "sigma_e_norm": logs.sigma[:rows],
    }
    names = {**component_names(model), "wheel": [w.name for w in plant.contact.wheels]}
    return SimulationResult(np.arange(rows) * dt, series, names, {})
