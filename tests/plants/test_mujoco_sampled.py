"""The MuJoCo adapter with the real controller: motor limits, sampled updates, noise."""

import numpy as np

from pfaffian.experiments.case import build_case
from pfaffian.experiments.comparison import shortened
from pfaffian.experiments.mujoco_case import run_mujoco_case
from pfaffian.experiments.scenario import load_scenario

CAR = "scenarios/vehicles/car-lane-change.toml"


def test_sampled_noisy_limited_controller_on_mujoco():
    scenario = shortened(load_scenario(CAR), 1.0).with_changes(
        {
            "metrics": {"steady_state_start_s": 0.5},
            "simulation": {"log_every": 1},
            "actuators": {"torque_limit_Nm": 40.0},
            "sampling": {"controller_rate_hz": 100.0, "delay_s": 0.002,
                         "position_noise_m": 0.001, "velocity_noise": 0.01, "seed": 3},
        }
    )  # fmt: skip
    case = build_case(scenario, "ors")
    result, metrics, _ = run_mujoco_case(case)
    tau = result["tau"]
    assert np.all(np.isfinite(tau)) and np.all(np.abs(tau) <= 40.0)
    changes = np.flatnonzero(np.any(np.diff(tau, axis=0) != 0, axis=1)) + 1
    assert changes.size > 0 and np.all(changes % 10 == 0)  # held between 100 Hz updates
    assert 0.0 <= metrics.saturated_fraction <= 1.0
    again, _, _ = run_mujoco_case(case)
    assert np.array_equal(again["tau"], tau)  # the noise is seeded
    # the logged errors are the true ones, not the controller's noisy view
    np.testing.assert_allclose(result["e"], result["y"] - result["y_desired"], atol=1e-12)
