"""Proposition 1: the reachability distribution of the partially linearized system (12)."""

import numpy as np
import sympy as sp

from pfaffian.analysis import partially_linearized_fields, reachability
from pfaffian.analysis.reachability import Reachability, invariant_distribution


def test_rover_is_locally_reachable(rover_analysis):
    reach = rover_analysis.reachability
    assert reach.state_dimension == 9  # 2n − m = 14 − 5
    assert reach.ranks == [9] * 8
    assert reach.generic_rank == 9
    assert reach.reachable
    # eq. (15): im G¹ ⊕ im [−N; 0] has dimension 2(n − m) = 4 before any bracket of N
    assert reach.distribution.labels[:4] == ["G1_1", "G1_2", "[f1,G1_1]", "[f1,G1_2]"]


def test_rover_brackets_of_N_add_m_directions(rover_analysis):
    """The 5 directions beyond 𝒦 (eq. 15) are brackets of the columns of N (m = 5)."""
    labels = rover_analysis.reachability.distribution.labels
    assert len(labels) == 9
    assert all(label.count("f1") >= 1 for label in labels[2:])


def test_differential_drive_is_locally_reachable(drive_analysis):
    reach = drive_analysis.reachability
    assert reach.state_dimension == 6
    assert reach.ranks == [6] * 8
    assert reach.reachable


def test_sleigh_is_locally_reachable(sleigh):
    result = reachability(sleigh, samples=4, seed=2)
    assert result.generic_rank == 5
    assert result.as_dict()["reachable"] is True


def test_partially_linearized_fields(drive):
    f1, G1 = partially_linearized_fields(drive)
    eta = sp.Matrix(drive.quasi_velocities)
    assert f1[:4, 0] == drive.N * eta
    assert f1[4:, 0] == sp.zeros(2, 1)
    assert G1 == sp.Matrix.vstack(sp.zeros(4, 2), sp.eye(2))


def test_unreachable_toy_system():
    """ẋ₁ = u, ẋ₂ = 0: the distribution stays one-dimensional and reachability fails."""
    x1, x2 = sp.symbols("x1 x2")
    states = np.random.default_rng(0).uniform(-1, 1, (4, 2))
    g = sp.Matrix([1, 0])
    distribution = invariant_distribution([g], [sp.zeros(2, 1), g], (x1, x2), states, ["g"],
                                          ["f", "g"])  # fmt: skip
    assert distribution.numeric_ranks == [1] * 4
    assert not Reachability(distribution, 2).reachable
