"""The Wilson intervals of the sweep report's assumption figure contain their fraction."""

from hypothesis import given
from hypothesis import strategies as st

from pfaffian.plotting.sweep import _wilson


@given(st.integers(1, 10**6), st.data())
def test_wilson_interval_contains_the_fraction(n, data):
    held = data.draw(st.integers(0, n)) / n
    low, high = _wilson(held, n)
    assert 0.0 <= low <= held <= high <= 1.0


def test_all_held_in_866_cases_gives_a_drawable_interval():
    low, high = _wilson(1.0, 866)  # found by a sweep: high - 1 was -1.1e-16 (yerr < 0)
    assert high - 1.0 >= 0.0 and 1.0 - low > 0.0
