"""Every shipped vehicle: the classification the theory predicts, energy and constraints."""

import numpy as np
import pytest

from pfaffian.models import VEHICLE_NAMES
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.sim.integrators import rk4_step
from pfaffian.sim.plant import NominalPlant

#: (closure dimension, holonomic p, nonholonomic m) of each vehicle.
EXPECTED = {
    "rover": (7, 4, 5),
    "car": (7, 2, 5),
    "differential-drive": (4, 1, 2),
    "chaplygin-sleigh": (3, 0, 1),
}


@pytest.fixture(scope="module", params=VEHICLE_NAMES)
def vehicle(request):
    vehicle = vehicle_by_name(request.param)
    reduced = vehicle.reduce(vehicle.default_parameters())
    return request.param, reduced, reduced.numeric()


def test_every_shipped_vehicle_is_listed():
    assert set(EXPECTED) == set(VEHICLE_NAMES)


def test_classification(vehicle):
    name, reduced, _ = vehicle
    c = reduced.classification
    assert (c.closure_dimension, c.p, c.m) == EXPECTED[name]
    assert len(reduced.coordinates) == c.n_hat - c.p
    assert len(reduced.quasi_velocities) == c.n_hat - c.p - c.m == 2


def test_energy_conserved_and_constraints_hold_with_zero_input(vehicle):
    _, _, model = vehicle
    plant = NominalPlant(model)
    q0 = np.zeros(model.n)
    eta0 = np.linalg.solve(model.F(q0), np.array([1.0, 0.4]))  # moving and turning
    x = np.concatenate([q0, eta0])
    energy0 = model.kinetic_energy(q0, eta0)
    zero = np.zeros(model.n_inputs)
    worst = 0.0
    for k in range(1500):
        x = rk4_step(lambda t, z: plant.derivative(t, z, zero), k * 1e-3, x, 1e-3)
        if k % 100 == 0:
            worst = max(
                worst, np.max(np.abs(model.constraint_residual(x[: model.n], x[model.n :])))
            )
    drift = abs(model.kinetic_energy(x[: model.n], x[model.n :]) - energy0) / energy0
    assert drift < 1e-10
    assert worst < 1e-10
    assert np.linalg.norm(x[: model.n] - q0) > 0.5  # it did move
