"""Fixtures shared by the interop tests (a reduction costs about a second: build it once)."""

import pytest

from pfaffian.models.differential_drive import differential_drive


@pytest.fixture(scope="session")
def hand_drive():
    """The hand-written, reduced differential drive of pfaffian.models."""
    return differential_drive()
