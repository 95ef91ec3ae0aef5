"""Analysis fixtures: each model is reduced and analyzed once per test session.

The rover's symbolic reduction takes ~6 s and its full analysis ~7 s, so every rover test
reads the one :class:`~pfaffian.analysis.SystemAnalysis` built here (8 sample states,
seed 0, the defaults of ``analysis_report``).
"""

import pytest

from pfaffian.analysis import analyze
from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh
from pfaffian.models.differential_drive import differential_drive
from pfaffian.models.rover import lunar_rover


@pytest.fixture(scope="session")
def rover():
    """The reduced lunar rover (Table I) with the look-ahead output (eq. 87)."""
    return lunar_rover()


@pytest.fixture(scope="session")
def rover_analysis(rover):
    """Every analysis of the rover."""
    return analyze(rover)


@pytest.fixture(scope="session")
def drive():
    """The reduced differential drive with its look-ahead output."""
    return differential_drive()


@pytest.fixture(scope="session")
def drive_analysis(drive):
    """Every analysis of the differential drive."""
    return analyze(drive)


@pytest.fixture(scope="session")
def drive_without_output():
    """The differential drive reduced without an output."""
    return differential_drive(look_ahead=False)


@pytest.fixture(scope="session")
def sleigh():
    """The reduced Chaplygin sleigh with its look-ahead output."""
    return chaplygin_sleigh()
