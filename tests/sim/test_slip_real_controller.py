"""Motor limits and sampled-data control with noise on the slip plant: both engines agree.

The rover on the paper's scenario with ``[contact] model = "slip"`` (μ = 0.6), ORS, 0.3 s:
torque and rate limits, a 100 Hz controller with a 2 ms delay and seeded measurement noise;
the compiled slip loop against the reference engine (the oracle), and the limits in which
the two sections change nothing.
"""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from pfaffian.control import ActuatorLimits, Sampling
from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]
TORQUE_LIMIT_NM = 10.0
RATE_LIMIT = 300.0  # N·m/s: 3 N·m per 10 ms update
METRICS = (
    "saturated_fraction", "max_slip_ratio", "max_slip_angle_rad", "max_traction_utilisation",
    "traction_limited_fraction", "max_position_error_m", "rms_position_error_m",
    "max_output_error_m", "chattering_rms", "peak_wheel_input", "boundary_layer_fraction",
)  # fmt: skip


def _slip(**sections):
    return load_scenario(ROOT / "scenarios/paper.toml").with_changes(
        {"contact": {"model": "slip", "friction_coefficient": 0.6},
         "simulation": {"duration_s": 0.3, "log_every": 1},
         "metrics": {"steady_state_start_s": 0.0}, **sections}
    )  # fmt: skip


REAL = {
    "actuators": {"torque_limit_Nm": TORQUE_LIMIT_NM, "rate_limit_Nm_per_s": RATE_LIMIT},
    "sampling": {"controller_rate_hz": 100.0, "delay_s": 0.002, "position_noise_m": 0.001,
                 "angle_noise_rad": 0.001, "velocity_noise": 0.01, "seed": 1},
}  # fmt: skip


@pytest.fixture(scope="module")
def real_runs():
    case = build_case(_slip(**REAL), "ors")
    return case, run_case(case, "compiled"), run_case(case, "reference")


def test_limits_delay_and_noise_give_the_same_run_on_both_slip_engines(real_runs):
    _, (compiled, metrics), (reference, expected) = real_runs
    assert compiled.attributes["engine"] == "compiled"
    assert reference.attributes["engine"] == "reference"
    assert set(compiled.series) == set(reference.series)
    for name, values in reference.series.items():
        scale = max(1.0, float(np.max(np.abs(values))))
        np.testing.assert_allclose(compiled[name], values, rtol=0, atol=1e-9 * scale, err_msg=name)
    for name in METRICS:
        want, got = getattr(expected, name), getattr(metrics, name)
        assert want is not None, name
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12), name
    assert metrics.stopped_at_s is None and expected.stopped_at_s is None


def test_the_limits_hold_and_the_torque_is_held_between_updates(real_runs):
    case, (compiled, metrics), _ = real_runs
    tau = compiled["tau"]
    assert np.max(np.abs(tau)) <= TORQUE_LIMIT_NM
    hold = case.settings.sampling.hold_steps
    assert hold == 10
    changes = np.flatnonzero(np.any(np.diff(tau, axis=0) != 0.0, axis=1)) + 1
    assert changes.size > 0 and np.all(changes % hold == 0)  # zero-order hold
    jumps = np.abs(np.diff(tau[::hold], axis=0))
    assert np.max(jumps) <= RATE_LIMIT * hold * case.settings.dt_s * (1 + 1e-12)
    assert 0.0 < metrics.saturated_fraction <= 1.0  # 31 updates, most of them limited
    updates = math.ceil((case.settings.steps + 1) / hold)
    assert metrics.saturated_fraction * updates == pytest.approx(
        round(metrics.saturated_fraction * updates)
    )


def test_the_controller_sees_the_noisy_measurement_and_the_log_the_true_error(real_runs):
    case, (compiled, _), _ = real_runs
    quiet = replace(case.settings.sampling, q_sigma=(0.0,) * case.model.n,
                    eta_sigma=(0.0,) * case.model.n_eta)  # fmt: skip
    noiseless, _ = run_case(
        replace(case, settings=replace(case.settings, sampling=quiet)), "compiled"
    )
    assert not np.array_equal(noiseless["s"], compiled["s"])  # the controller saw the noise
    # the logged output error is the true one: y (of the plant's measured rolling state) − y_d
    np.testing.assert_allclose(compiled["e"], compiled["y"] - compiled["y_desired"], atol=1e-15)
    again, _ = run_case(case, "compiled")
    np.testing.assert_array_equal(again["tau"], compiled["tau"])  # seeded: reproducible


@pytest.mark.parametrize("engine", ["compiled", "reference"])
@pytest.mark.parametrize("limit", ["unlimited actuators", "controller at the plant rate"])
def test_the_limits_of_the_sections_give_the_plain_run(engine, limit):
    case = build_case(_slip(), "ors")
    plain, plain_metrics = run_case(case, engine)
    s = case.model.n_inputs
    if limit == "unlimited actuators":
        settings = replace(
            case.settings, actuators=ActuatorLimits((math.inf,) * s, (math.inf,) * s)
        )
    else:
        every_step = Sampling(1, 0, (0.0,) * case.model.n, (0.0,) * case.model.n_eta, 3)
        settings = replace(case.settings, sampling=every_step)
    run, metrics = run_case(replace(case, settings=settings), engine)
    for name, values in plain.series.items():  # measured: bit-equal on both engines
        np.testing.assert_array_equal(run[name], values, err_msg=name)
    assert metrics.max_position_error_m == pytest.approx(plain_metrics.max_position_error_m,
                                                         rel=1e-12)  # fmt: skip
    if limit == "unlimited actuators":
        assert metrics.saturated_fraction == 0.0
        assert plain_metrics.saturated_fraction is None


def test_a_slip_scenario_reads_the_controller_sections():
    scenario = _slip(**REAL)
    case = build_case(scenario, "opid")
    assert case.settings.actuators.torque_limit == (TORQUE_LIMIT_NM,) * case.model.n_inputs
    assert (case.settings.sampling.hold_steps, case.settings.sampling.delay_steps) == (10, 2)
