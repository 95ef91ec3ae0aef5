"""The slip plant: limit of a stiff contact, energy balance, stability, friction circle."""

import dataclasses
import itertools

import numpy as np
import pytest

from pfaffian.mechanics.contact import contact_extension, slip_reduction
from pfaffian.mechanics.numeric import compile_reduced_system
from pfaffian.models import car as cr
from pfaffian.models import rover as rv
from pfaffian.models.contact_wheels import car_contact, rover_contact
from pfaffian.sim.plant import NominalPlant
from pfaffian.sim.slip_plant import SlipPlant, TyreParameters
from pfaffian.sim.tyre import dugoff

DT = 1e-3
LUNAR_G = 1.636


@pytest.fixture(scope="module")
def rover_models():
    """Rolling rover, its contact and its slip reduction compiled without an uncertainty."""
    values = dataclasses.asdict(rv.PAPER_PARAMETERS)
    contact = rover_contact(values, {})
    reduced = slip_reduction(rv.rover_system(), contact)
    slip = compile_reduced_system(reduced, None, extension=contact_extension(contact))
    return rv.lunar_rover().numeric(), slip, contact


def _torques(t):
    """Drive all six wheels with 5 N·m, steer the port front wheel back and forth."""
    tau = np.array([5.0, 0.0, 5.0, 5.0, 5.0, 5.0, 5.0, 0.0])
    tau[7] = 0.3 * np.sin(2 * t)
    return tau


def _start(rolling):
    return np.zeros(rolling.n), np.array([1.0 / 0.3, 0.0])  # 1 m/s straight ahead


def _rolling_run(rolling, steps):
    plant, (q0, eta0) = NominalPlant(rolling), _start(rolling)
    x = np.concatenate([q0, eta0])
    for k in range(steps):
        x = x + DT * plant.derivative(k * DT, x, _torques(k * DT))
    return rolling.full_coordinates(x[: rolling.n])


def _slip_run(plant, rolling, steps):
    q, eta = plant.initial_state(*_start(rolling))
    worst = 0.0
    for k in range(steps):
        q, eta, sample = plant.step(k * DT, q, eta, _torques(k * DT), DT)
        worst = max(worst, float(sample.utilisation.max()))
    return plant.full_state(q, eta)[0], worst


def _car_models():
    values = dataclasses.asdict(cr.DEFAULT_PARAMETERS)
    contact = car_contact(values, {})
    reduced = slip_reduction(cr.car_system(), contact)
    slip = compile_reduced_system(reduced, None, extension=contact_extension(contact))
    return cr.car().numeric(), slip, contact


def _check_rolling_states(rolling, slip, contact):
    """Slip velocities vanish on rolling states, and the measurement is exact there."""
    rng = np.random.default_rng(3)
    plant = SlipPlant(slip, rolling, contact, TyreParameters())
    assert slip.n == len(slip.full_coordinate_names) - len(contact.holonomic)
    for _ in range(3):
        q = rng.uniform(-0.3, 0.3, rolling.n)
        eta = rng.uniform(-1, 1, rolling.n_eta)
        q_s, eta_s = plant.initial_state(q, eta)
        assert np.max(np.abs(slip.contact_jacobian(q_s) @ eta_s)) < 1e-12
        measured_q, measured_eta = plant.measure(q_s, eta_s)
        assert np.allclose(measured_q, q, atol=1e-9)
        assert np.allclose(measured_eta, eta, atol=1e-9)


def test_slip_velocities_vanish_on_every_rolling_motion(rover_models):
    """The contact rows are the wheels' slip velocities: zero on the constraint manifold."""
    _check_rolling_states(*rover_models)


@pytest.mark.slow
def test_the_car_slip_velocities_vanish_on_every_rolling_motion():
    """The same for the car (compiles the car's rolling and slip models)."""
    _check_rolling_states(*_car_models())


def test_the_slip_plant_tends_to_the_rolling_plant_as_the_contact_stiffens(rover_models):
    """Same open-loop torques for 0.6 s: the pose error falls ~10× per decade of stiffness."""
    rolling, slip, contact = rover_models
    steps = 600
    reference = _rolling_run(rolling, steps)
    errors = []
    for scale in (1.0, 10.0, 100.0, 1000.0):
        plant = SlipPlant(slip, rolling, contact, TyreParameters(100.0, LUNAR_G, scale))
        full, worst = _slip_run(plant, rolling, steps)
        errors.append(float(np.max(np.abs(full[:3] - reference[:3]))))
        assert worst < 0.5  # μ = 100: far from the friction circle, the linear range
    assert all(b < 0.3 * a for a, b in itertools.pairwise(errors)), errors
    assert errors[-1] < 1e-5, errors  # 1000× stiffer: within 10 µm of the rolling plant
    print("pose error vs stiffness scale 1, 10, 100, 1000 (m):", errors)


def test_the_linearly_implicit_step_is_stable_for_a_very_stiff_contact(rover_models):
    """10⁶ × the nominal stiffness at dt = 1 ms, μ = 10: within 1 µm of the rolling plant."""
    rolling, slip, contact = rover_models
    steps = 500
    plant = SlipPlant(slip, rolling, contact, TyreParameters(10.0, LUNAR_G, 1e6))
    full, _ = _slip_run(plant, rolling, steps)
    assert np.all(np.isfinite(full))
    assert np.max(np.abs(full[:3] - _rolling_run(rolling, steps)[:3])) < 1e-6


def test_energy_balance_input_power_minus_contact_dissipation(rover_models):
    """d/dt ½ηᵀMη = τᵀBᵀη + fᵀWη pointwise; over a run ΔT = ∫(P_in − D) dt; D ≥ 0."""
    rolling, slip, contact = rover_models
    plant = SlipPlant(slip, rolling, contact, TyreParameters(0.3, LUNAR_G, 1.0))
    q, eta = plant.initial_state(*_start(rolling))
    energy = [slip.kinetic_energy(q, eta)]
    work = 0.0
    for k in range(800):
        tau = 8.0 * _torques(k * DT)  # strong enough to saturate some wheels at μ = 0.3
        power_in, contact_power = plant.power(q, eta, tau)
        # pointwise identity on the continuous-time right-hand side (eq. S1)
        mass, bias = plant.mass_and_bias(0.0, q, eta)
        f, sample = plant.contact_forces(q, eta)
        W = slip.contact_jacobian(q)
        eta_dot = np.linalg.solve(mass, slip.B_r(q) @ tau - bias + W.T @ f)
        h = 1e-6
        q_dot = slip.N(q) @ eta
        mass_dot = (slip.M_r(q + h * q_dot) - slip.M_r(q - h * q_dot)) / (2 * h)
        energy_rate = eta @ mass @ eta_dot + 0.5 * eta @ mass_dot @ eta
        assert energy_rate == pytest.approx(power_in + contact_power, rel=1e-6, abs=1e-6)
        assert sample.dissipation >= 0.0
        q, eta, step_sample = plant.step(k * DT, q, eta, tau, DT)
        assert step_sample.dissipation >= -1e-9
        work += DT * (power_in + contact_power)
        energy.append(slip.kinetic_energy(q, eta))
    change = energy[-1] - energy[0]
    assert abs(change - work) < 0.02 * abs(change), (change, work)


def test_the_friction_circle_bounds_the_force_and_the_law_only_dissipates():
    """|F| ≤ μN for any slip, F·s ≤ 0, F = −K s with the secant factor g ∈ [0, 1]."""
    rng = np.random.default_rng(0)
    v_r, C_x, C_y, limit = 0.5, 3000.0, 2400.0, 150.0
    for _ in range(200):
        s = rng.normal(0, 0.5, 2) * rng.choice([1e-4, 1e-2, 1.0])
        fx, fy, g = dugoff(s[0], s[1], v_r, C_x, C_y, limit)
        assert np.hypot(fx, fy) <= limit * (1 + 1e-12)
        assert fx * s[0] + fy * s[1] <= 0.0
        assert 0.0 < g <= 1.0
        assert (fx, fy) == pytest.approx((-g * C_x * s[0] / v_r, -g * C_y * s[1] / v_r))
    small = dugoff(1e-6, -2e-6, v_r, C_x, C_y, limit)  # linear range: g = 1
    assert small[2] == 1.0
    large = dugoff(10.0, 0.0, v_r, C_x, C_y, limit)  # deep saturation: |F| → μN
    assert abs(large[0]) == pytest.approx(limit, rel=1e-3)


def test_at_low_friction_the_wheels_spin_and_the_force_saturates(rover_models):
    """μ = 0.05 and 60 N·m per wheel: traction-limited, large slip ratios, no crash."""
    rolling, slip, contact = rover_models
    plant = SlipPlant(slip, rolling, contact, TyreParameters(0.05, LUNAR_G, 1.0))
    q, eta = plant.initial_state(*_start(rolling))
    tau = np.array([60.0, 0, 60, 60, 60, 60, 60, 0])
    for k in range(300):
        q, eta, sample = plant.step(k * DT, q, eta, tau, DT)
    assert np.all(np.isfinite(eta))
    assert np.min(sample.utilisation) > 0.9
    assert np.max(sample.utilisation) < 1.05  # the linearly implicit force, O(dt) beyond μN
    assert np.min(sample.slip_ratio) > 0.5  # spinning
    assert sample.load.sum() == pytest.approx(contact.mass * LUNAR_G)
