"""A shipped vehicle's compiled model loads from the cache without any symbolic work."""

import dataclasses
from pathlib import Path

from pfaffian.experiments import case
from pfaffian.experiments.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[2]


def test_a_shipped_vehicle_loads_from_the_cache_without_deriving(request):
    scenario = load_scenario(ROOT / "scenarios" / "paper.toml")
    parameters = tuple(sorted(scenario.values["vehicle"].items()))
    vehicle = case.vehicle_by_name("rover")
    first = case.vehicle_model.__wrapped__("rover", parameters, "paper")  # stores the key
    calls = request.getfixturevalue("reduce_calls")
    again = case.vehicle_model.__wrapped__("rover", parameters, "paper")
    assert calls == []
    assert again.source == first.source
    # other parameters are another model: derived, not loaded
    other = dict(parameters) | {"m_r": 601.0}
    assert case._shipped_vehicle_key(vehicle, "rover", tuple(sorted(other.items())), "paper") != (
        case._shipped_vehicle_key(vehicle, "rover", parameters, "paper")
    )


def test_a_users_vehicle_has_no_such_key():
    vehicle = case.vehicle_by_name("rover")
    users = dataclasses.replace(vehicle, reduce=lambda values: vehicle.reduce(values))
    assert case._shipped_vehicle_key(users, "mine", (), "paper") is None
