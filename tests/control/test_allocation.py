"""Tests of torque allocation for B_r τ = b (Remark 8)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import null_space

from pfaffian.control import Allocator, PseudoInverseAllocator, WeightedPseudoInverseAllocator
from pfaffian.errors import SingularityError, ValidationError


def random_system(seed: int, rows: int = 2, cols: int = 8) -> tuple[np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    return rng.normal(size=(rows, cols)), rng.normal(size=rows)


def random_spd(seed: int, size: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(size, size))
    return X @ X.T + 0.5 * np.eye(size)


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 4), extra=st.integers(0, 6))
def test_pseudo_inverse_solves_and_is_minimum_norm(seed: int, rows: int, extra: int) -> None:
    B, b = random_system(seed, rows, rows + extra)
    tau = PseudoInverseAllocator().allocate(B, b)
    np.testing.assert_allclose(B @ tau, b, atol=1e-10 * (1 + np.abs(b).max()))
    np.testing.assert_allclose(tau, B.T @ np.linalg.solve(B @ B.T, b), rtol=1e-8, atol=1e-10)
    kernel = null_space(B)
    if kernel.size:
        z = np.random.default_rng(seed + 1).normal(size=kernel.shape[1])
        other = tau + kernel @ z
        np.testing.assert_allclose(B @ other, b, atol=1e-9 * (1 + np.abs(b).max()))
        assert np.linalg.norm(tau) < np.linalg.norm(other)
        np.testing.assert_allclose(kernel.T @ tau, 0.0, atol=1e-10 * (1 + np.abs(tau).max()))


@settings(max_examples=50, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), rows=st.integers(1, 3), extra=st.integers(1, 6))
def test_weighted_minimizes_weighted_norm(seed: int, rows: int, extra: int) -> None:
    B, b = random_system(seed, rows, rows + extra)
    W = random_spd(seed + 2, rows + extra)
    tau = WeightedPseudoInverseAllocator(W).allocate(B, b)
    np.testing.assert_allclose(B @ tau, b, atol=1e-9 * (1 + np.abs(b).max()))
    W_inv = np.linalg.inv(W)
    closed_form = W_inv @ B.T @ np.linalg.solve(B @ W_inv @ B.T, b)
    np.testing.assert_allclose(tau, closed_form, rtol=1e-7, atol=1e-9)
    kernel = null_space(B)
    z = np.random.default_rng(seed + 3).normal(size=kernel.shape[1])
    other = tau + kernel @ z
    assert tau @ W @ tau < other @ W @ other


def test_identity_weight_is_pseudo_inverse() -> None:
    B, b = random_system(7)
    np.testing.assert_allclose(
        WeightedPseudoInverseAllocator(np.eye(8)).allocate(B, b),
        PseudoInverseAllocator().allocate(B, b),
        rtol=1e-12,
    )


def test_heavy_weight_spares_an_actuator() -> None:
    B = np.array([[1.0, 1.0]])
    tau = WeightedPseudoInverseAllocator(np.diag([1.0, 100.0])).allocate(B, [1.0])
    np.testing.assert_allclose(tau, [100 / 101, 1 / 101])


def test_square_invertible_is_exact_inverse() -> None:
    B = np.array([[2.0, 1.0], [0.0, 3.0]])
    np.testing.assert_allclose(
        PseudoInverseAllocator().allocate(B, [1.0, 2.0]), np.linalg.solve(B, [1.0, 2.0])
    )


def test_allocator_is_abstract() -> None:
    with pytest.raises(TypeError):
        Allocator()  # type: ignore[abstract]


@pytest.mark.parametrize(
    "allocator", [PseudoInverseAllocator(), WeightedPseudoInverseAllocator(np.eye(3))]
)
def test_singular_systems(allocator: Allocator) -> None:
    rank_deficient = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0]])
    with pytest.raises(SingularityError, match="full row rank"):
        allocator.allocate(rank_deficient, [1.0, 2.0])
    with pytest.raises(SingularityError, match="full row rank"):
        allocator.allocate(np.zeros((1, 3)), [1.0])
    tall = np.arange(12.0).reshape(4, 3) + np.eye(4, 3)
    with pytest.raises(SingularityError, match="full row rank 4"):
        allocator.allocate(tall, np.ones(4))


@pytest.mark.parametrize(
    ("B_r", "b", "field", "fragment"),
    [
        (np.ones(3), [1.0], "B_r", "2-D matrix"),
        (np.ones((1, 3)), [1.0, 2.0], "b", "(1,)"),
        ([[1.0, np.nan, 0.0]], [1.0], "B_r", "finite"),
        (np.ones((1, 3)), [np.inf], "b", "finite"),
    ],
)
def test_input_validation(B_r: object, b: object, field: str, fragment: str) -> None:
    for allocator in (PseudoInverseAllocator(), WeightedPseudoInverseAllocator(np.eye(3))):
        with pytest.raises(ValidationError) as info:
            allocator.allocate(B_r, b)
        assert info.value.field == field
        assert fragment in str(info.value)


def test_weight_column_mismatch() -> None:
    with pytest.raises(ValidationError) as info:
        WeightedPseudoInverseAllocator(np.eye(3)).allocate(np.ones((1, 4)), [1.0])
    assert info.value.field == "B_r"
    assert "shape (k, 3)" in str(info.value)


@pytest.mark.parametrize(
    ("W", "fragment"),
    [
        (np.ones((2, 3)), "square matrix"),
        ([[1.0, 0.5], [0.0, 1.0]], "not symmetric"),
        ([[1.0, 0.0], [0.0, -1.0]], "not positive definite"),
        ([[1.0, 0.0], [0.0, np.nan]], "finite"),
    ],
)
def test_weight_validation(W: object, fragment: str) -> None:
    with pytest.raises(ValidationError) as info:
        WeightedPseudoInverseAllocator(W)
    assert info.value.field == "W"
    assert fragment in str(info.value)
    assert "(allowed: " in str(info.value)


def test_weight_is_read_only() -> None:
    allocator = WeightedPseudoInverseAllocator(np.eye(2))
    with pytest.raises(ValueError, match="read-only"):
        allocator.W[0, 0] = 2.0
