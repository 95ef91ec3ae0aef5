"""The compiled loop against the plain-Python reference path (issue 6)."""

from pathlib import Path

import numpy as np
import pytest

from pfaffian.errors import SingularityError, ValidationError
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.sim.compiled import CompiledCase, run_batch, run_compiled
from pfaffian.sim.plant import UncertainPlant
from pfaffian.sim.simulate import Settings

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]

SIGNALS = (
    "q",
    "eta",
    "tau",
    "s",
    "e",
    "e_dot",
    "v_eq",
    "v_s",
    "beta",
    "uncertainty_ratio",
    "sigma_e_norm",
)


def relative_gap(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("controller", ["ors", "opid"])
def test_compiled_matches_reference_path(short_scenario, integrator, controller):
    scenario = short_scenario.with_changes({"simulation": {"integrator": integrator}})
    case = build_case(scenario, controller)
    compiled, m_compiled = run_case(case, "compiled")
    reference, m_reference = run_case(case, "reference")
    assert compiled.attributes["engine"] == "compiled"
    for key in SIGNALS:
        assert relative_gap(compiled[key], reference[key]) < 1e-9, key
    a, b = m_compiled.to_dict(), m_reference.to_dict()
    for key in ("max_output_error_m", "chattering_rms", "chattering_peak", "min_eps1_margin"):
        if b[key] is not None:
            assert a[key] == pytest.approx(b[key], rel=1e-9), key
    assert a["convergence_time_s"] == b["convergence_time_s"]


@pytest.mark.slow
@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("stem", ["car-lane-change", "differential-drive", "chaplygin-sleigh"])
def test_compiled_matches_reference_path_on_other_vehicles(stem, integrator):
    scenario = load_scenario(ROOT / "scenarios" / "vehicles" / f"{stem}.toml").with_changes(
        {
            "simulation": {"duration_s": 1.0, "log_every": 1, "integrator": integrator},
            "metrics": {"steady_state_start_s": 0.5},
        }
    )
    case = build_case(scenario, "ors")
    compiled, metrics = run_case(case, "compiled")
    reference, _ = run_case(case, "reference")
    for key in SIGNALS:
        assert relative_gap(compiled[key], reference[key]) < 1e-9, key
    vehicle = scenario.vehicle
    assert compiled.input_units == reference.input_units
    assert compiled.input_units == [vehicle.input_unit(n) for n in compiled.names["input"]]
    assert metrics.units == case.spec.metric_units(compiled.names["input"])


def test_decimated_log_and_metrics_from_every_step(short_scenario):
    every = short_scenario.with_changes({"simulation": {"log_every": 1}})
    sparse = short_scenario.with_changes({"simulation": {"log_every": 50}})
    dense_result, dense_metrics = run_case(build_case(every, "ors"))
    sparse_result, sparse_metrics = run_case(build_case(sparse, "ors"))
    assert sparse_result.time.size == 5000 // 50 + 1
    np.testing.assert_allclose(sparse_result["q"], dense_result["q"][::50], rtol=1e-12, atol=1e-15)
    # metrics that need every step do not depend on the log decimation
    assert sparse_metrics.chattering_rms == pytest.approx(dense_metrics.chattering_rms, rel=1e-12)
    assert sparse_metrics.convergence_time_s == dense_metrics.convergence_time_s


def test_batch_runs_many_uncertainty_draws(ors_case):
    case = ors_case
    names = case.model.metadata["uncertainty_parameters"]
    settings = Settings(case.settings.dt_s, 3000, "euler", 100)
    batch = []
    for mass in (0.0, 150.0, 300.0):
        theta = case.plant.theta.copy()
        theta[names.index("m_l")] = mass
        plant = UncertainPlant(case.model, theta)
        batch.append(
            CompiledCase(
                plant, case.tracker, case.reference, case.q0, case.eta0, settings, case.spec
            )
        )
    outcomes = run_batch(batch)
    errors = [metrics.max_output_error_m for _, metrics in outcomes]
    assert len(set(errors)) == 3
    lone = run_compiled(*batch[1])[1]
    assert lone.max_output_error_m == errors[1]


def test_compiled_loop_needs_the_shared_model(ors_case):
    other = UncertainPlant(ors_case.model)
    other.model = object()
    with pytest.raises(ValidationError, match="share one compiled model"):
        run_compiled(
            other,
            ors_case.tracker,
            ors_case.reference,
            ors_case.q0,
            ors_case.eta0,
            ors_case.settings,
            ors_case.spec,
        )


def test_compiled_loop_refuses_other_allocators(ors_case):
    from pfaffian.control import WeightedPseudoInverseAllocator
    from pfaffian.control.tracker import OutputTracker

    c = ors_case
    weighted = OutputTracker(
        c.model,
        c.tracker.manifold,
        c.tracker.switching,
        WeightedPseudoInverseAllocator(np.eye(8) * 2),
    )
    with pytest.raises(ValidationError, match="minimum-norm allocation only") as info:
        run_compiled(c.plant, weighted, c.reference, c.q0, c.eta0, c.settings, c.spec)
    assert info.value.field == "tracker.allocator"


def test_initial_integral_choice_reaches_both_engines(short_scenario):
    double = short_scenario.with_changes({"controller": {"initial_integral": "double_integral"}})
    a = run_case(build_case(short_scenario, "opid"))[1]
    b = run_case(build_case(double, "opid"))[1]
    c = run_case(build_case(double, "opid"), "reference")[1]
    assert a.max_output_error_m != b.max_output_error_m
    assert b.max_output_error_m == pytest.approx(c.max_output_error_m, rel=1e-9)


@pytest.mark.parametrize("engine", ["compiled", "reference"])
@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_divergence_is_reported_as_divergence(short_scenario, engine, integrator):
    from pfaffian.sim.simulate import SimulationDivergedError

    # Euler/RK4 at dt = 10 ms with very stiff gains (K_e = 1e6) is numerically unstable
    wild = short_scenario.with_changes(
        {
            "controller": {"Ke": [1e6, 1e6]},
            "simulation": {"integrator": integrator, "dt_s": 0.01},
        }
    )
    with pytest.raises(SimulationDivergedError, match="diverged"):
        run_case(build_case(wild, "ors"), engine)


@pytest.mark.parametrize("engine", ["compiled", "reference"])
def test_both_engines_refuse_a_singular_decoupling_matrix(short_scenario, engine):
    # a look-ahead of 1e-12 m: the output barely sees the heading, F is singular (Assumption 5)
    bad = short_scenario.with_changes({"vehicle": {"l": 1e-12}})
    with pytest.raises(SingularityError, match="singular"):
        run_case(build_case(bad, "ors"), engine)


def test_both_engines_return_a_run_that_python_control_reads(ors_case):
    import control

    from pfaffian.sim.metrics import Metrics
    from pfaffian.sim.simulate import SimulationRun, simulate

    c = ors_case
    settings = Settings(c.settings.dt_s, 200, "euler", 10)
    parts = (c.plant, c.tracker, c.reference, c.q0, c.eta0, settings, c.spec)
    compiled, reference = run_compiled(*parts), simulate(*parts)
    for run in (compiled, reference):
        assert isinstance(run, SimulationRun) and isinstance(run.metrics, Metrics)
        assert run.result.attributes["wall_s"] > 0 and run.result.time.size == 21
        response = run.result.to_time_response()
        assert isinstance(response, control.TimeResponseData)
        np.testing.assert_array_equal(response.outputs, run.result["y"].T)
        assert response.input_labels == run.result.names["input"]
    assert relative_gap(compiled.result["tau"], reference.result["tau"]) < 1e-9
    assert simulate(*parts[:6]).metrics is None  # no spec, no metrics
