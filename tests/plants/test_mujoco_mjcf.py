"""The generated MJCF: a valid model whose masses and inertias are the vehicle's."""

import math

import mujoco
import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.plants.mujoco.mjcf import ContactSettings, mjcf, steering_polynomial


@pytest.mark.parametrize("name", ["rover", "car"])
def test_model_loads_with_the_vehicles_total_mass(name):
    vehicle = vehicle_by_name(name)
    values = vehicle.default_parameters()
    description = vehicle.multibody(values, vehicle.uncertainty_defaults)
    model = mujoco.MjModel.from_xml_string(mjcf(description, ContactSettings(0.7, 1.636, 2e-3)))
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "body")
    wheels = 6 if name == "rover" else 4
    body_mass = values["m_r"] if name == "rover" else values["m_b"]
    payload = vehicle.uncertainty_defaults["m_l"]
    unbalance = vehicle.uncertainty_defaults.get("m_u_mean", 0.0)
    expected = body_mass + wheels * values["m_w"] + payload + unbalance
    assert model.body_subtreemass[body] == pytest.approx(expected, rel=1e-12)
    assert description.total_mass == pytest.approx(expected, rel=1e-12)
    assert model.opt.timestep == 2e-3
    assert model.opt.gravity[2] == pytest.approx(-1.636)
    ground = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "ground")
    assert model.geom_friction[ground][0] == pytest.approx(0.7)
    assert model.nu == len(description.inputs) + (4 if payload > 0 else 0)
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC


def test_reduced_mass_matrix_equals_the_models(setup):
    """MuJoCo's mass matrix seen through J N is M_r: masses, inertias and geometry agree."""
    _, model, engine, mapping = setup
    rng = np.random.default_rng(1)
    for _ in range(3):
        q = rng.uniform(-0.25, 0.25, model.n)
        q[:2] = rng.uniform(-20, 20, 2)
        engine.set_state(model.full_coordinates(q), np.zeros(len(engine.names)))
        mujoco_mass = engine.reduced_mass_matrix(mapping.velocity_columns(q))
        np.testing.assert_allclose(mujoco_mass, model.M_r(q), rtol=1e-9, atol=1e-9)


def test_kinetic_energy_equals_the_models(setup):
    _, model, engine, _mapping = setup
    q = np.linspace(0.05, 0.3, model.n)
    eta = np.array([3.0, -0.4])
    engine.set_state(model.full_coordinates(q), model.full_velocities(q, eta))
    full = np.zeros((engine.model.nv, engine.model.nv))
    mujoco.mj_fullM(engine.model, engine.data, full)
    energy = 0.5 * engine.data.qvel @ full @ engine.data.qvel
    assert energy == pytest.approx(model.kinetic_energy(q, eta), rel=1e-9)


@pytest.mark.parametrize("name", ["rover", "car"])
def test_ackermann_linkage_fit(name):
    vehicle = vehicle_by_name(name)
    description = vehicle.multibody(vehicle.default_parameters(), vehicle.uncertainty_defaults)
    coefficients, error = steering_polynomial(description)
    assert error < 2e-4
    assert coefficients[1] == pytest.approx(1.0, abs=0.1)  # f_A'(0) = 1


def test_steering_follows_the_linkage_in_mujoco(setup):
    _, model, engine, _ = setup
    description = engine.description
    q = np.zeros(model.n)
    engine.set_state(model.full_coordinates(q), np.zeros(len(engine.names)))
    tau = np.zeros(len(description.inputs))
    tau[description.inputs.index(description.steering_leader)] = 2.0
    for _ in range(300):
        engine.step(tau)
    q_full, _ = engine.measure()
    leader = q_full[engine.names.index(description.steering_leader)]
    follower = q_full[engine.names.index(description.steering_follower)]
    assert 0.02 < leader < 0.3
    assert follower == pytest.approx(float(description.steering_map(leader)), abs=1e-3)


@pytest.mark.parametrize(
    ("field", "kwargs"),
    [
        ("contact.friction_coefficient", {"friction_coefficient": 0.0}),
        ("contact.friction_coefficient", {"friction_coefficient": math.nan}),
        ("contact.gravity_mps2", {"gravity_mps2": -9.8}),
        ("simulation.dt_s", {"timestep_s": 0.1}),
        ("contact.gravity_mps2", {"gravity_mps2": True}),
    ],
)
def test_contact_settings_refuse_bad_values(field, kwargs):
    with pytest.raises(ValidationError, match=field):
        ContactSettings(**kwargs)
