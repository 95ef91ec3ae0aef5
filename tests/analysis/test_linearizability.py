"""Proposition 2: full-state feedback linearizability through the distributions F_k (eq. 16)."""

import numpy as np
import sympy as sp

from pfaffian.analysis import feedback_linearizability, partially_linearized_fields
from pfaffian.analysis.evaluation import state_samples
from pfaffian.analysis.linearizability import nested_distributions
from pfaffian.mechanics import ConstrainedSystem, reduce_system


def test_rover_is_not_full_state_linearizable(rover_analysis):
    result = rover_analysis.linearizability
    assert not result.linearizable
    assert result.failed == "F_2 is not involutive"
    F1, F2 = result.tests
    assert F1.ranks == [2] * 8 and F1.involutive
    # eq. (17): F_2 = im G ⊕ im [−N M_r⁻¹ B_r; W], dimension 2(n − m) = 4
    assert F2.ranks == [4] * 8 and F2.constant_rank
    assert F2.failing_bracket == "[ad_f G_1, ad_f G_2]"
    # G has s = 8 columns of rank n − m = 2: the first two span im G
    assert result.pivot_columns == [0, 1]


def test_differential_drive_is_not_full_state_linearizable(drive_analysis):
    result = drive_analysis.linearizability
    assert result.failed == "F_2 is not involutive"
    assert [t.ranks[0] for t in result.tests] == [2, 4]


def test_feedback_invariance_of_F2(drive):
    """F_1 = im G is involutive, so F_2 is the same for (f, G) and the feedback-equivalent
    (f¹, G¹) of eq. (12); both fail at F_2."""
    f1, G1 = partially_linearized_fields(drive)
    values = {k: sp.Float(v) for k, v in drive.system.parameters.items()}
    states = state_samples(drive, 6, 1).moving
    tests, pivots = nested_distributions(f1.xreplace(values), G1, drive.state, states)
    direct = feedback_linearizability(drive, samples=6, seed=1)
    assert [(t.ranks, t.involutive) for t in tests] == [
        (t.ranks, t.involutive) for t in direct.tests
    ]
    assert pivots == [0, 1]


def test_toy_linearizable_chain():
    """ẋ₁ = x₂, ẋ₂ = u is linearizable: F_1 = span ∂₂, F_2 = everything."""
    x1, x2 = sp.symbols("x1 x2")
    states = np.random.default_rng(0).uniform(-1, 1, (4, 2))
    tests, _ = nested_distributions(sp.Matrix([x2, 0]), sp.Matrix([[0], [1]]), (x1, x2), states)
    assert [t.ranks[0] for t in tests] == [1, 2]
    assert all(t.involutive and t.constant_rank for t in tests)


def test_holonomic_only_system_is_linearizable():
    """A disk rolling on a line (one holonomic constraint, m = 0) is full-state linearizable:
    the positive control of the whole pipeline."""
    x, phi, xd, phid = sp.symbols("x phi x_dot phi_dot", real=True)
    R, m, I = sp.symbols("R m I", positive=True)
    system = ConstrainedSystem(
        (x, phi),
        velocities=(xd, phid),
        kinetic_energy=(m * xd**2 + I * phid**2) / 2,
        constraints=sp.Matrix([[1, -R]]),
        inputs=sp.Matrix([[0], [1]]),
        parameters={R: 0.2, m: 1.0, I: 0.1},
        name="rolling disk",
    )
    reduced = reduce_system(system, eliminate=[x])
    result = feedback_linearizability(reduced, samples=4)
    assert result.linearizable and result.failed is None
    assert result.as_dict()["distributions"]["F_2"]["ranks"] == [2] * 4
