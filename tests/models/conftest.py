"""Rover fixtures: the reduction and its compiled models are built once per test session."""

import pytest

from pfaffian.models.rover import lunar_rover
from pfaffian.models.rover_uncertainty import rover_uncertainty


@pytest.fixture(scope="session")
def rover():
    """The reduced lunar rover (Table I)."""
    return lunar_rover()


@pytest.fixture(scope="session")
def rover_model(rover):
    """Its nominal compiled model."""
    return rover.numeric()


@pytest.fixture(scope="session")
def derived_plant(rover):
    """Compiled model with the first-principles uncertainty."""
    return rover.numeric(uncertainty=rover_uncertainty(rover.system, "derived"))


@pytest.fixture(scope="session")
def paper_plant(rover):
    """Compiled model with the uncertainty as printed."""
    return rover.numeric(uncertainty=rover_uncertainty(rover.system, "paper"))
