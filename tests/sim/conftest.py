"""A short paper case shared by the simulation tests (compiled model built once)."""

from pathlib import Path

import pytest

from pfaffian.experiments.case import build_case
from pfaffian.experiments.scenario import load_scenario

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def short_scenario():
    """The paper scenario shortened to 5 s (steady state from 2 s), logged at every step."""
    return load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {
            "simulation": {"duration_s": 5.0, "log_every": 1},
            "metrics": {"steady_state_start_s": 2.0},
        }
    )


@pytest.fixture(scope="session")
def ors_case(short_scenario):
    """ORS on the shortened paper scenario."""
    return build_case(short_scenario, "ors")
