"""One reduced Whipple bicycle per test session (its kernels take ~20 s to compile)."""

import pytest

from pfaffian.benchmarks.whipple import benchmark_bicycle


@pytest.fixture(scope="session")
def whipple():
    return benchmark_bicycle()
