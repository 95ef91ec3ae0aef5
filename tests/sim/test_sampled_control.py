"""Motor limits and sampled-data control with noise: both engines, the same numbers."""

from dataclasses import replace

import numba
import numpy as np
import pytest

from pfaffian.control import ActuatorLimits, Sampling, gaussian, limit_in_place
from pfaffian.experiments.case import build_case
from pfaffian.sim.compiled import run_compiled
from pfaffian.sim.simulate import simulate

SIGNALS = ("q", "eta", "tau", "s", "e", "e_dot", "v_eq", "v_s", "beta", "sigma_e_norm")


def gap(a, b):
    return np.max(np.abs(a - b)) / max(np.max(np.abs(b)), 1e-300)


@pytest.fixture(scope="module")
def one_second(short_scenario):
    return short_scenario.with_changes(
        {"simulation": {"duration_s": 0.5}, "metrics": {"steady_state_start_s": 0.25}}
    )


def limits_and_sampling(model):
    s = model.n_inputs
    limits = ActuatorLimits((20.0,) * (s - 2) + (0.5, 0.5), (3000.0,) * s)
    sampling = Sampling(4, 3, (0.002,) * model.n, (0.01,) * model.n_eta, 11)
    return limits, sampling


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
@pytest.mark.parametrize("parts", ["actuators", "sampling", "both"])
def test_compiled_matches_reference_with_limits_delay_and_noise(one_second, integrator, parts):
    case = build_case(one_second.with_changes({"simulation": {"integrator": integrator}}), "ors")
    limits, sampling = limits_and_sampling(case.model)
    settings = replace(
        case.settings,
        actuators=limits if parts != "sampling" else None,
        sampling=sampling if parts != "actuators" else None,
    )
    args = (case.plant, case.tracker, case.reference, case.q0, case.eta0, settings, case.spec)
    compiled, m_compiled = run_compiled(*args)
    reference, m_reference = simulate(*args)
    for key in SIGNALS:
        assert gap(compiled[key], reference[key]) < 1e-9, key
    assert m_compiled.saturated_fraction == m_reference.saturated_fraction
    if parts == "sampling":
        assert m_compiled.saturated_fraction is None
    else:
        assert 0 < m_compiled.saturated_fraction <= 1
        tau = compiled["tau"]
        assert np.all(np.abs(tau) <= np.array(limits.torque_limit) + 1e-12)
        hold = sampling.hold_steps if settings.sampling else 1  # a jump per update
        rate = np.abs(np.diff(tau, axis=0)) / (hold * case.settings.dt_s)
        assert np.all(rate <= np.array(limits.rate_limit) * (1 + 1e-9))
    if parts != "actuators":  # zero-order hold: the torque changes only at updates
        changes = np.flatnonzero(np.any(np.diff(compiled["tau"], axis=0) != 0, axis=1)) + 1
        assert np.all(changes % sampling.hold_steps == 0)


def test_noise_is_seeded_and_changes_what_the_controller_sees(one_second):
    case = build_case(one_second, "opid")
    _, sampling = limits_and_sampling(case.model)
    args = (case.plant, case.tracker, case.reference, case.q0, case.eta0)

    def run(s):
        return run_compiled(*args, replace(case.settings, sampling=s), case.spec)[0]["tau"]

    first, again = run(sampling), run(sampling)
    other = run(replace(sampling, seed=12))
    quiet = run(replace(sampling, q_sigma=(0.0,) * case.model.n, eta_sigma=(0.0,) * 2))
    assert np.array_equal(first, again)
    assert not np.array_equal(first, other) and not np.array_equal(first, quiet)


def test_counter_based_gaussian_same_bits_compiled_and_standard_normal():
    compiled = numba.njit(gaussian)
    counters = [*range(20000), 2**40 + 7, 2**62 + 1]
    python = np.array([gaussian(5, c) for c in counters])
    assert np.array_equal(python, np.array([compiled(5, c) for c in counters]))
    sample = python[:20000]
    assert abs(sample.mean()) < 0.03 and abs(sample.std() - 1) < 0.03
    assert abs(np.corrcoef(sample[:-1], sample[1:])[0, 1]) < 0.03  # white
    assert gaussian(5, 3) != gaussian(6, 3)


def test_limits_rate_then_saturation():
    tau = np.array([10.0, -10.0, 0.3])
    previous = np.array([0.0, 0.0, 0.0])
    limit, rate = np.array([5.0, 50.0, np.inf]), np.array([np.inf, 1000.0, np.inf])
    assert limit_in_place(tau, previous, 1e-3, limit, rate, False)
    assert tau.tolist() == [5.0, -1.0, 0.3]
    untouched = np.array([1.0, -0.5, 0.3])
    assert not limit_in_place(untouched, previous, 1e-3, limit, rate, False)
    first = np.array([1.0, -10.0, 0.0])
    limit_in_place(first, previous, 1e-3, limit, rate, True)  # no rate limit at the start
    assert first.tolist() == [1.0, -10.0, 0.0]
