"""One reduced Whipple bicycle per test session (its kernels take ~20 s to compile)."""

import pytest

from pfaffian.benchmarks.whipple import WhippleBenchmark


@pytest.fixture(scope="session")
def whipple():
    return WhippleBenchmark()
