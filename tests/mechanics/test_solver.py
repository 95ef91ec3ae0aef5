"""The one linear solver and singularity rule of both engines (pfaffian.mechanics.solver)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from pfaffian.errors import SingularityError
from pfaffian.mechanics.solver import PIVOT_RTOL, solve, solve_in_place


@settings(max_examples=50, deadline=None)
@given(st.data(), st.integers(1, 5))
def test_solution_agrees_with_lapack_on_well_conditioned_systems(data, k):
    entries = st.floats(-10.0, 10.0, allow_nan=False)
    values = data.draw(st.lists(entries, min_size=k * k + k, max_size=k * k + k))
    A = np.array(values[: k * k]).reshape(k, k) + 60.0 * np.eye(k)  # diagonally dominant
    b = np.array(values[k * k :])
    expected = np.linalg.solve(A, b)
    np.testing.assert_allclose(solve(A, b, "A", "here"), expected, rtol=1e-12, atol=1e-12)


def test_interpreted_and_compiled_solver_agree_bit_for_bit():
    rng = np.random.default_rng(3)
    A, b = rng.normal(size=(3, 3)), rng.normal(size=3)
    x = b.copy()
    assert solve_in_place(A, x, np.empty((3, 3)), 3)
    assert np.array_equal(x, solve(A, b, "A", "here"))


@pytest.mark.parametrize(
    "matrix",
    [np.zeros((2, 2)), np.array([[1.0, 2.0], [2.0, 4.0]]), np.diag([1.0, 0.1 * PIVOT_RTOL])],
    ids=["zero", "rank-one", "below-the-pivot-rule"],
)
def test_singular_matrices_raise_a_singularity_error_naming_the_matrix(matrix):
    with pytest.raises(SingularityError, match=r"true mass matrix is singular: .* at t = 1 s"):
        solve(matrix, np.ones(2), "true mass matrix", "at t = 1 s")


def test_the_rule_is_relative_to_the_largest_entry():
    # the same matrix scaled by 1e-20 is as regular as before
    A = np.diag([1.0, 10.0 * PIVOT_RTOL]) * 1e-20
    assert solve_in_place(A, np.ones(2), np.empty((2, 2)), 2)
