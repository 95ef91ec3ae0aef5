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
    # every Padé degree (norms below θ_3 … above θ_13, with squarings) and the sizes in use;
    # at ‖A‖₁ = 300 (six squarings) both algorithms carry the problem's conditioning: 1e-12
    rng = np.random.default_rng(n)
    A = rng.standard_normal((n, n))
    A *= scale / np.max(np.sum(np.abs(A), axis=0))
    assert _relative_gap(expm(A), scipy_expm(A)) < (1e-13 if scale <= 20 else 1e-12)


def test_rotation_and_nilpotent_closed_forms() -> None:
    angle = 2.7
    rotation = expm(np.array([[0.0, angle], [-angle, 0.0]]))
    closed = np.array([[np.cos(angle), np.sin(angle)], [-np.sin(angle), np.cos(angle)]])
    assert np.max(np.abs(rotation - closed)) < 1e-15 * 4
    shift = np.diag([1.0, 1.0, 1.0], k=1)  # exp = I + N + N²/2 + N³/6 exactly
    nilpotent = np.eye(4) + shift + shift @ shift / 2 + shift @ shift @ shift / 6
    assert np.max(np.abs(expm(shift) - nilpotent)) < 1e-15


@pytest.mark.parametrize(
    ("Kv", "Ke", "tf"), [([1.0, 1.0], [1.0, 1.0], 10.0), ([1.0, 2.0], [30.0, 40.0], 0.6)]
)
def test_gains_match_scipy_expm(monkeypatch, Kv: list[float], Ke: list[float], tf: float) -> None:
    # the paper's design (Kv = Ke = I, tf = 10 s) and a stiff one: exp(-A_L tf/steps) of the
    # sweep and the gains built on it, with this expm and with scipy's
    import pfaffian.control.sliding_manifold as sm

    ours = OptimalSlidingManifold(np.diag(Kv), np.diag(Ke), tf)
    step = -ours.A_L * tf / 64
    assert _relative_gap(expm(step), scipy_expm(step)) < 1e-13
    monkeypatch.setattr(sm, "expm", scipy_expm)
    theirs = OptimalSlidingManifold(np.diag(Kv), np.diag(Ke), tf)
    # the sweep applies the step hundreds of times: the step's 1e-16 gap grows to ~1e-13
    assert _relative_gap(ours.gain_matrix, theirs.gain_matrix) < 1e-12


def test_refuses_a_non_square_matrix() -> None:
    with pytest.raises(ValueError, match="square"):
        expm(np.zeros((2, 3)))
