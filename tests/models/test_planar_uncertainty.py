"""The payload-and-friction uncertainty on every planar vehicle: energy identity, dissipation."""

import numpy as np
import pytest

from pfaffian.errors import ValidationError
from pfaffian.models import planar_uncertainty as pu
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.sim.integrators import rk4_step
from pfaffian.sim.plant import UncertainPlant

DT = 1e-3
VEHICLES = ["car", "differential-drive", "chaplygin-sleigh"]


@pytest.fixture(scope="module", params=VEHICLES)
def uncertain(request):
    vehicle = vehicle_by_name(request.param)
    reduced = vehicle.reduce(vehicle.default_parameters())
    unc = vehicle.uncertainty(reduced.system, "derived", {})
    return vehicle, reduced.numeric(uncertainty=unc)


def _moving_state(model):
    """A state moving forward and turning (η chosen so that the forward speed is > 0)."""
    q0 = np.zeros(model.n)
    F = model.F(q0)
    eta0 = np.linalg.solve(F, np.array([1.0, 0.3]))  # output moves forward and left
    return q0, eta0


def test_energy_changes_by_the_work_of_inputs_time_laws_and_friction(uncertain):
    _, model = uncertain
    plant = UncertainPlant(model)
    q0, eta0 = _moving_state(model)
    tau = 0.05 * np.ones(model.n_inputs)
    x = np.concatenate([q0, eta0])
    n, steps = model.n, 2000
    energy, power = np.empty(steps + 1), np.empty(steps + 1)
    for k in range(steps + 1):
        t = k * DT
        q, eta = x[:n], x[n:]
        energy[k] = model.total_energy(q, eta, t, plant.theta)
        power[k] = tau @ model.B_r(q).T @ eta + model.external_power(q, eta, t, plant.theta)
        if k < steps:
            x = rk4_step(lambda s, z: plant.derivative(s, z, tau), t, x, DT)
    simpson = DT / 3 * (power[0] + power[-1] + 4 * power[1:-1:2].sum() + 2 * power[2:-1:2].sum())
    gap = energy[-1] - energy[0] - simpson
    assert abs(gap) < 1e-7 * np.max(np.abs(energy)), gap


def test_friction_and_drag_dissipate(uncertain):
    _, model = uncertain
    names = model.metadata["uncertainty_parameters"]
    theta = np.array(model.metadata["uncertainty_defaults"])
    free = theta.copy()
    for name in ("friction", "drag"):
        free[names.index(name)] = 0.0
    q, eta = _moving_state(model)
    force = model.delta_bias(q, eta, 0.0, free) - model.delta_bias(q, eta, 0.0, theta)
    assert force @ eta < 0


def test_payload_values_are_checked():
    values = dict(vehicle_by_name("differential-drive").uncertainty_defaults)
    with pytest.raises(ValidationError, match=r"uncertainty\.m_l"):
        pu.check_payload_values({**values, "m_l": -1.0})
    with pytest.raises(ValidationError, match=r"uncertainty\.I_zl_amplitude"):
        pu.check_payload_values({**values, "I_zl_amplitude": 1.0, "I_zl_mean": 0.5})
    with pytest.raises(ValidationError, match=r"uncertainty\.payload"):
        pu.check_payload_values({**values, "payload": 1.0})
    del values["drag"]
    with pytest.raises(ValidationError, match=r"uncertainty\.drag"):
        pu.check_payload_values(values)


def test_pose_must_be_coordinates():
    import sympy as sp

    vehicle = vehicle_by_name("chaplygin-sleigh")
    system = vehicle.reduce(vehicle.default_parameters()).system
    x, y, _ = system.coordinates
    with pytest.raises(ValidationError, match=r"pose\.theta"):
        pu.payload_uncertainty(system, (x, y, sp.Symbol("psi")), vehicle.uncertainty_defaults)
    with pytest.raises(ValidationError, match=r"uncertainty\.variant"):
        vehicle.uncertainty(system, "paper", {})
