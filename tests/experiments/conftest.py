"""Fixtures of the experiment tests."""

import dataclasses
import functools

import pytest

from pfaffian.experiments import case


@pytest.fixture
def reduce_calls(monkeypatch):
    """The calls of the rover's ``reduce`` from :mod:`pfaffian.experiments.case` (a list that
    grows with each derivation): ``vehicle_by_name`` there returns a counted copy."""
    vehicle = case.vehicle_by_name("rover")
    calls = []

    @functools.wraps(vehicle.reduce)
    def reduce(values):
        calls.append(values)
        return vehicle.reduce(values)

    counted = dataclasses.replace(vehicle, reduce=reduce)
    monkeypatch.setattr(case, "vehicle_by_name", lambda name: counted)
    return calls
