"""Running the cases of a sweep, one batch at a time (no Dask here).

The body of a sweep's task is :func:`run_cases` (called by
:func:`pfaffian.experiments.sweep_tasks.run_batch`): in each process the compiled model is loaded
once and the reference trajectory, which no sweep axis changes, is computed once per sweep
(:func:`worker_template`, cached); every case of the batch is then derived from that template
(:func:`derive_case`) and run (:func:`run_one`). A case that diverges or raises is recorded
with its status and error and does not stop the others. :func:`run_in_process` runs a sweep
with the same code in the calling process (the benchmarks' baseline).

A row holds ``case``, ``point``, ``sample``, ``controller``, ``key``; the settings
``kappa``, ``eps1``, ``eps2``, ``beta0``, ``tf_s``, ``Kv_1``, ``Kv_2``, ``Ke_1``, ``Ke_2``,
``uncertainty_scale`` (κ and β₀ are NaN for OPID); every uncertainty parameter (``m_l``,
``friction``, …); ``status`` (:data:`~pfaffian.experiments.sweep_tasks.STATUSES`),
``error``, ``warning``; the metrics of :class:`~pfaffian.sim.metrics.Metrics` flattened
(``max_angle_error_rad_theta``,
``peak_input_front``, …; NaN where undefined or the case failed); ``wall_s`` (the
integration loop) and ``case_wall_s`` (the whole case), wall times, s; ``case_cpu_s``, the
CPU time of the whole case, s (below ``case_wall_s`` when the case waited for a core).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import math
import os
import time
import warnings
from collections.abc import Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from pfaffian.control import OptimalSlidingManifold
from pfaffian.errors import SingularityError, ValidationError
from pfaffian.experiments.case import Case, build_case, case_engine, controlled_parts, run_case
from pfaffian.experiments.scenario import Scenario
from pfaffian.experiments.sweep_spec import (
    CONTROLLER_AXES,
    SCENARIO_AXES,
    CaseSpec,
    SweepSpec,
    physical_check,
    scenario_ranges,
)
from pfaffian.sim.metrics import Metrics
from pfaffian.sim.simulate import SimulationDivergedError

_TEXT_LIMIT = 1000


def flatten_metrics(metrics: Metrics) -> dict[str, Any]:
    """The metrics as flat columns (``max_angle_error_rad_theta``, ``peak_input_front``).

    Parameters
    ----------
    metrics : Metrics
        A run's metrics.

    Returns
    -------
    dict
        Column → value (``None`` where undefined).
    """
    record = metrics.to_dict()
    record.pop("units", None)
    flat: dict[str, Any] = {}
    for name, value in record.items():
        if isinstance(value, dict):
            for part, item in value.items():
                flat[f"{name}_{part}"] = item
        else:
            flat[name] = value
    return flat


def case_identity(case: CaseSpec) -> dict[str, Any]:
    """The identifying and input columns of a case's row.

    Parameters
    ----------
    case : CaseSpec
        The case.

    Returns
    -------
    dict
        ``case``, ``point``, ``sample``, ``controller``, ``key``, the settings (pairs split
        into ``_1``/``_2``), ``uncertainty_scale`` and every uncertainty parameter.
    """
    row: dict[str, Any] = {
        "case": case.index,
        "point": case.point,
        "sample": case.sample,
        "controller": case.controller,
        "key": case.key,
    }
    for axis in CONTROLLER_AXES:
        value = case.settings[axis]
        if axis in ("Kv", "Ke"):
            row[f"{axis}_1"], row[f"{axis}_2"] = (float(v) for v in value)
        else:
            row[axis] = math.nan if value is None else float(value)
    row["uncertainty_scale"] = float(case.settings["uncertainty_scale"])
    for axis in SCENARIO_AXES:
        value = case.settings.get(axis)
        row[axis] = value if isinstance(value, str) else math.nan if value is None else float(value)
    row.update({name: float(value) for name, value in case.uncertainty.items()})
    return row


@lru_cache(maxsize=64)
def _manifold(Kv: tuple[float, ...], Ke: tuple[float, ...], tf_s: float) -> tuple[Any, tuple]:
    """The sliding manifold of some weights, and the warnings its design raised."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        manifold = OptimalSlidingManifold(np.diag(Kv), np.diag(Ke), tf_s)
        _ = manifold.K_I, manifold.K_p, manifold.K_d
    return manifold, tuple(str(w.message) for w in caught)


def _template_key(scenario: Scenario) -> str:
    values = {k: v for k, v in scenario.values.items() if k not in ("uncertainty", "controller")}
    values["variant"] = scenario.values["uncertainty"]["variant"]
    return hashlib.sha256(json.dumps(values, sort_keys=True).encode()).hexdigest()


def derive_case(template: Case, scenario: Scenario, controller: str) -> tuple[Case, tuple]:
    """A case from a template that shares its model, reference, initial state and settings.

    Equal to :func:`~pfaffian.experiments.case.build_case` ``(scenario, controller)`` when the
    scenario differs from the template's only in ``[uncertainty]`` parameters and
    ``[controller]`` settings (what a sweep varies), without recomputing the reference
    trajectory (as costly as the run itself for the paper's scenario). Otherwise it falls
    back to :func:`~pfaffian.experiments.case.build_case`.

    Parameters
    ----------
    template : Case
        A case of the same rover, variant, reference, simulation and metric settings.
    scenario : Scenario
        The case's scenario.
    controller : str
        ``"opid"`` or ``"ors"``.

    Returns
    -------
    case : Case
        The case.
    warnings : tuple of str
        Warnings of the manifold design (cached designs replay them, so every case reports
        its own).

    Raises
    ------
    ValidationError
        For an unknown controller.
    """
    if _template_key(scenario) != _template_key(template.scenario):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            case = build_case(scenario, controller)
        return case, tuple(str(w.message) for w in caught)
    ctl = scenario.section("controller")
    manifold, notes = _manifold(tuple(ctl["Kv"]), tuple(ctl["Ke"]), float(ctl["tf_s"]))
    plant, tracker, spec = controlled_parts(
        scenario, controller, template.model, manifold, template.spec
    )
    case = dataclasses.replace(
        template,
        scenario=scenario,
        controller=controller,
        plant=plant,
        tracker=tracker,
        spec=spec,
    )
    return case, notes


_TEMPLATES: dict[str, tuple[Case, tuple[str, ...]]] = {}


def worker_template(base: Scenario, fingerprint: str) -> tuple[Case, tuple[str, ...]]:
    """The template case of a sweep in this process, and the metric columns (cached).

    The first call loads (or compiles) the model, computes the reference trajectory, and runs
    a two-step case so that the compiled loop is loaded before the first timed case.

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario.
    fingerprint : str
        Its fingerprint (the cache key).

    Returns
    -------
    template : Case
        OPID case of the base scenario.
    columns : tuple of str
        The flattened metric columns.
    """
    entry = _TEMPLATES.get(fingerprint)
    if entry is None:
        template = build_case(base, "opid")
        dt = base.values["simulation"]["dt_s"]
        tiny = base.with_changes(
            {
                "simulation": {"duration_s": 2 * dt, "log_every": 1},
                "metrics": {"steady_state_start_s": 0.0},
            }
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            warm = build_case(tiny, "ors")
            _, metrics = run_case(warm, case_engine(warm))
        entry = (template, tuple(flatten_metrics(metrics)))
        if len(_TEMPLATES) >= 2:
            _TEMPLATES.clear()
        _TEMPLATES[fingerprint] = entry
    return entry


def _status(error: Exception) -> str:
    if isinstance(error, SimulationDivergedError):
        return "diverged"
    if isinstance(error, SingularityError):
        return "singular"
    if isinstance(error, ValidationError):
        return "invalid"
    return "error"


def run_one(
    template: Case, columns: Sequence[str], base: Scenario, case: CaseSpec
) -> dict[str, Any]:
    """Run one case and return its row; failures are recorded, never raised.

    Parameters
    ----------
    template : Case
        The sweep's template case (:func:`worker_template`).
    columns : sequence of str
        The metric columns (NaN when the case fails).
    base : Scenario
        The sweep's base scenario.
    case : CaseSpec
        The case.

    Returns
    -------
    dict
        The row (see the module docstring).
    """
    row = case_identity(case)
    row.update(status="ok", error=None, warning=None)
    row.update(dict.fromkeys(columns))
    start, cpu_start = time.perf_counter(), time.thread_time()
    notes: tuple[str, ...] = ()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            ranges = {**base.vehicle.uncertainty_ranges, **scenario_ranges(base.vehicle)}
            for name in case.drawn:
                physical_check(name, case.uncertainty[name], ranges)
            scenario = base.with_changes(case.changes)
            built, notes = derive_case(template, scenario, case.controller)
            _, metrics = run_case(built, case_engine(built))
            row.update(flatten_metrics(metrics))
        except Exception as error:  # a failing case must not stop the sweep
            row["status"] = _status(error)
            text = str(error) if row["status"] != "error" else f"{type(error).__name__}: {error}"
            row["error"] = text[:_TEXT_LIMIT]
    row["case_wall_s"] = time.perf_counter() - start
    row["case_cpu_s"] = time.thread_time() - cpu_start
    messages = list(dict.fromkeys([*notes, *(str(w.message) for w in caught)]))
    row["warning"] = "; ".join(messages)[:_TEXT_LIMIT] if messages else None
    return row


def run_cases(base: Scenario, fingerprint: str, cases: Sequence[CaseSpec]) -> list[dict[str, Any]]:
    """Run a batch of cases (the body of one Dask task).

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario.
    fingerprint : str
        Its fingerprint.
    cases : sequence of CaseSpec
        The cases.

    Returns
    -------
    list of dict
        One row per case, in the given order.
    """
    template, columns = worker_template(base, fingerprint)
    return [run_one(template, columns, base, case) for case in cases]


def warm_template(base: Scenario, fingerprint: str) -> dict[str, Any]:
    """Prepare a worker process (model, reference, compiled loop) and report on it.

    Parameters
    ----------
    base : Scenario
        The sweep's base scenario.
    fingerprint : str
        Its fingerprint.

    Returns
    -------
    dict
        ``pid`` and ``seconds`` spent.
    """
    start = time.perf_counter()
    worker_template(base, fingerprint)
    return {"pid": os.getpid(), "seconds": time.perf_counter() - start}


def run_in_process(spec: SweepSpec, cases: Sequence[CaseSpec] | None = None) -> list[dict]:
    """Run cases in this process with the same code as the workers (no Dask).

    The baseline of the benchmarks, and a way to debug one case.

    Parameters
    ----------
    spec : SweepSpec
        The sweep.
    cases : sequence of CaseSpec, optional
        The cases (default: all of them).

    Returns
    -------
    list of dict
        The rows.
    """
    chosen = spec.iter_cases() if cases is None else cases
    return run_cases(spec.base, spec.base_fingerprint, list(chosen))
