"""Fixtures of the MuJoCo plant tests: the compiled vehicles and their bodies without payload."""

import pytest

from pfaffian.experiments.case import vehicle_model
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.plants.mujoco.coordinates import CoordinateMap
from pfaffian.plants.mujoco.engine import MujocoVehicle
from pfaffian.plants.mujoco.mjcf import ContactSettings

#: Uncertainty values that leave only the nominal bodies.
BARE = {"m_l": 0.0, "m_u_mean": 0.0, "m_u_amplitude": 0.0, "friction": 0.0, "drag": 0.0}


def _bare(vehicle):
    return {k: BARE.get(k, v) for k, v in vehicle.uncertainty_defaults.items()}


@pytest.fixture(scope="session", params=["rover", "car"])
def setup(request):
    """(vehicle, compiled model, MuJoCo vehicle without payload, coordinate map)."""
    vehicle = vehicle_by_name(request.param)
    values = vehicle.default_parameters()
    model = vehicle_model(vehicle.name, tuple(sorted(values.items())), vehicle.variants[0])
    description = vehicle.multibody(values, _bare(vehicle))
    contact = ContactSettings(gravity_mps2=vehicle.gravity_mps2)
    engine = MujocoVehicle(description, contact, model.full_coordinate_names, vehicle.name)
    mapping = CoordinateMap(model, [w.spin for w in description.wheels])
    return vehicle, model, engine, mapping
