"""Euler and RK4 converge at their orders on a smooth case; the adaptive reference agrees."""

import numpy as np
import pytest

from pfaffian.experiments.case import build_case
from pfaffian.sim.adaptive import reference_at, simulate_adaptive
from pfaffian.sim.simulate import Settings, simulate

SMOOTH = {"friction": 0.0}  # OPID and no Coulomb friction: a smooth right-hand side
DURATION = 1.0


def final_state(scenario, integrator, dt):
    changed = scenario.with_changes(
        {
            "uncertainty": SMOOTH,
            "simulation": {"integrator": integrator, "dt_s": dt, "duration_s": DURATION},
            "metrics": {"steady_state_start_s": 0.5},
        }
    )
    case = build_case(changed, "opid")
    settings = Settings(dt, round(DURATION / dt), integrator, round(DURATION / dt))
    result, _ = simulate(case.plant, case.tracker, case.reference, case.q0, case.eta0, settings)
    return np.concatenate([result["q"][-1], result["eta"][-1]]), case


@pytest.fixture(scope="module")
def truth(short_scenario):
    state, _ = final_state(short_scenario, "rk4", 2.5e-4)
    return state


def test_euler_is_first_order(short_scenario, truth):
    coarse = np.max(np.abs(final_state(short_scenario, "euler", 2e-3)[0] - truth))
    fine = np.max(np.abs(final_state(short_scenario, "euler", 1e-3)[0] - truth))
    assert coarse / fine == pytest.approx(2.0, rel=0.1)


def test_rk4_is_fourth_order(short_scenario, truth):
    coarse = np.max(np.abs(final_state(short_scenario, "rk4", 4e-3)[0] - truth))
    fine = np.max(np.abs(final_state(short_scenario, "rk4", 2e-3)[0] - truth))
    assert coarse / fine == pytest.approx(16.0, rel=0.25)
    assert fine < 1e-8


def test_adaptive_reference_agrees_with_rk4(short_scenario, truth):
    _, case = final_state(short_scenario, "rk4", 1e-3)
    states = simulate_adaptive(
        case.plant, case.tracker, case.reference, case.q0, case.eta0, np.array([0.0, DURATION])
    )
    assert np.max(np.abs(states[-1, :9] - truth)) < 1e-6


def test_reference_interpolation_hits_the_samples(ors_case):
    table = ors_case.reference
    for j in (0, 17, 1000):
        y, y_dot, y_ddot = reference_at(table, j * table.spacing_s)
        np.testing.assert_allclose(y, table.y[j], atol=1e-12)
        np.testing.assert_allclose(y_dot, table.y_dot[j], atol=1e-12)
        np.testing.assert_allclose(y_ddot, table.y_ddot[j], atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (dict(dt_s="0.001"), "simulation.dt_s"),
        (dict(dt_s=0.5), "simulation.dt_s"),
        (dict(steps=10.0), "simulation.steps"),
        (dict(steps=1), "simulation.steps"),
        (dict(log_every=2.0), "simulation.log_every"),
        (dict(integrator="rk45"), "simulation.integrator"),
    ],
)
def test_settings_validation(kwargs, field):
    from pfaffian.errors import ValidationError

    with pytest.raises(ValidationError) as info:
        Settings(**{"dt_s": 1e-3, "steps": 100, **kwargs})
    assert info.value.field == field


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (dict(position=()), "metrics.position"),
        (dict(chattering_corner_hz=-1.0), "metrics.chattering_corner_hz"),
        (dict(steady_state_start_s=float("nan")), "metrics.steady_state_start_s"),
        (dict(kappa=0.0), "metrics.kappa"),
        (dict(chattering_exclusions=((5.0, 1.0),)), "metrics.chattering_exclusions"),
    ],
)
def test_metric_spec_validation(kwargs, field):
    from pfaffian.errors import ValidationError
    from pfaffian.sim.metrics import MetricSpec

    with pytest.raises(ValidationError) as info:
        MetricSpec(**{"position": ("x_b", "y_b"), **kwargs})
    assert info.value.field == field


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        (dict(acceleration_mps2=float("nan")), "reference.acceleration_mps2"),
        (dict(wheel_radius_m="0.3"), "reference.wheel_radius_m"),
        (dict(ramp_s=0.0), "reference.ramp_s"),
        (dict(first_steer_rad=2.0), "reference.first_steer_rad"),
    ],
)
def test_command_validation(kwargs, field):
    from pfaffian.errors import ValidationError
    from pfaffian.sim.reference import FigureEightCommand

    with pytest.raises(ValidationError) as info:
        FigureEightCommand(**{"wheel_radius_m": 0.3, **kwargs})
    assert info.value.field == field
