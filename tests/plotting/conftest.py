"""Small synthetic results with the rover's signal names (no simulation needed)."""

import numpy as np
import pytest

from pfaffian.sim.metrics import MetricSpec
from pfaffian.sim.result import SimulationResult

COORDINATES = ["x_b", "y_b", "psi_s", "psi_1", "psi_2", "psi_p", "delta_p"]
FULL = ["x_b", "y_b", "theta", "psi_s", "delta_s", "psi_1", "psi_2", "psi_3", "psi_4"]
FULL += ["psi_p", "delta_p"]
INPUTS = ["tau_psi_s", "tau_delta_s", "tau_1", "tau_2", "tau_3", "tau_4", "tau_psi_p"]
INPUTS += ["tau_delta_p"]
GROUPS = {
    "front": ("tau_psi_s", "tau_psi_p"),
    "center": ("tau_1", "tau_2"),
    "rear": ("tau_3", "tau_4"),
    "steering": ("tau_delta_s", "tau_delta_p"),
}


def synthetic_result(controller: str, error_scale: float, duration_s: float = 30.0):
    """A circle at 2 m/s with sinusoidal errors of size ``error_scale`` (m, rad)."""
    t = np.arange(0.0, duration_s + 1e-9, 0.1)
    n = t.size
    radius, speed = 10.0, 2.0
    theta = speed * t / radius
    q_full_d = np.zeros((n, len(FULL)))
    q_full_d[:, 0] = radius * np.sin(theta)
    q_full_d[:, 1] = radius * (1 - np.cos(theta))
    q_full_d[:, 2] = theta
    q_full_d[:, FULL.index("delta_p")] = 0.1 + 0.01 * np.sin(t)
    q_full_d[:, FULL.index("delta_s")] = 0.095 + 0.01 * np.sin(t)
    wobble = error_scale * np.sin(0.7 * t)[:, None]
    q_full = q_full_d + wobble
    q_full[:, 1] += 0.5 * np.exp(-t)  # initial lateral offset
    pick = [FULL.index(c) for c in COORDINATES]
    y_d = q_full_d[:, :2] + 2.0 * np.c_[np.cos(theta), np.sin(theta)]
    e = np.c_[error_scale * np.sin(0.5 * t), 0.5 * np.exp(-t) + error_scale * np.cos(t)]
    rng = np.random.default_rng(0)
    tau = 10 + 5 * np.sin(0.3 * t)[:, None] + rng.normal(0, 0.2, (n, len(INPUTS)))
    series = {
        "q": q_full[:, pick],
        "eta": np.zeros((n, 2)),
        "q_full": q_full,
        "q_desired": q_full_d[:, pick],
        "q_full_desired": q_full_d,
        "y": y_d + e,
        "y_desired": y_d,
        "e": e,
        "e_dot": np.gradient(e, t, axis=0),
        "s": 0.05 * np.c_[np.sin(t), np.cos(t)],
        "v_eq": np.zeros((n, 2)),
        "v_s": np.zeros((n, 2)),
        "tau": tau,
        "beta": np.full(n, 7.0 if controller == "ORS" else 0.0),
        "uncertainty_ratio": 0.27 + 0.01 * np.sin(t),
        "sigma_e_norm": 0.5 + 0.4 * np.sin(3 * t) ** 2,
    }
    names = {
        "coordinate": COORDINATES,
        "full_coordinate": FULL,
        "quasi_velocity": ["psi_p_dot", "delta_p_dot"],
        "output": ["y_1", "y_2"],
        "input": INPUTS,
    }
    return SimulationResult(t, series, names, {"controller": controller, "dt_s": 0.1})


@pytest.fixture(scope="session")
def make_result():
    return synthetic_result


@pytest.fixture(scope="session")
def groups():
    return GROUPS


@pytest.fixture(scope="session")
def results():
    return {"OPID": synthetic_result("OPID", 0.2), "ORS": synthetic_result("ORS", 0.02)}


@pytest.fixture(scope="session")
def spec():
    return MetricSpec(
        position=("x_b", "y_b"),
        angles=("theta", "delta_p", "delta_s"),
        torque_groups=GROUPS,
        kappa=0.55,
        eps1=0.31,
    )
