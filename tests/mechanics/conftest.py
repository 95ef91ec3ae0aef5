"""Fixtures shared by the mechanics tests (reductions are expensive: build each once)."""

import pytest

from pfaffian.models.chaplygin_sleigh import chaplygin_sleigh
from pfaffian.models.differential_drive import differential_drive


@pytest.fixture(scope="session")
def drive():
    """The reduced differential-drive robot."""
    return differential_drive()


@pytest.fixture(scope="session")
def drive_model(drive):
    """Its compiled numeric model."""
    return drive.numeric()


@pytest.fixture(scope="session")
def sleigh():
    """The reduced Chaplygin sleigh."""
    return chaplygin_sleigh()
