"""The numpy matrix exponential against scipy.linalg.expm and closed forms."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm as scipy_expm

from pfaffian.control.expm import expm
from pfaffian.control.sliding_manifold import OptimalSlidingManifold


def _relative_gap(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize("scale", [1e-3, 0.1, 0.5, 1.5, 4.0, 20.0, 300.0])
@pytest.mark.parametrize("n", [1, 2, 6, 12])
def test_matches_scipy(scale: float, n: int) -> None:
    # every Padé degree (norms below θ_3 … above θ_13, with squarings) and the sizes in use
    rng = np.random.default_rng(n)
    A = rng.standard_normal((n, n))
    A *= scale / np.max(np.sum(np.abs(A), axis=0))
    assert _relative_gap(expm(A), scipy_expm(A)) < 1e-13


def test_rotation_and_nilpotent_closed_forms() -> None:
    angle = 2.7
    rotation = expm(np.array([[0.0, angle], [-angle, 0.0]]))
    closed = np.array([[np.cos(angle), np.sin(angle)], [-np.sin(angle), np.cos(angle)]])
    assert np.max(np.abs(rotation - closed)) < 1e-15 * 4
    shift = np.diag([1.0, 1.0, 1.0], k=1)  # exp = I + N + N²/2 + N³/6 exactly
    nilpotent = np.eye(4) + shift + shift @ shift / 2 + shift @ shift @ shift / 6
    assert np.array_equal(expm(shift), nilpotent)


def test_gains_match_scipy_expm() -> None:
    # the sliding manifold's transition matrix exp(A_L tf), the paper's 6b × 6b Hamiltonian
    manifold = OptimalSlidingManifold(np.diag([1.0, 2.0]), np.diag([30.0, 40.0]), 0.6)
    A = manifold.A_L * 0.6
    assert _relative_gap(expm(A), scipy_expm(A)) < 1e-13
    assert _relative_gap(expm(-A / 64), scipy_expm(-A / 64)) < 1e-13


def test_refuses_a_non_square_matrix() -> None:
    with pytest.raises(ValueError, match="square"):
        expm(np.zeros((2, 3)))
