"""Proposition 6: the observability codistribution, drift only (A) and invariant under f, G (B)."""

import numpy as np
import pytest
import sympy as sp

from pfaffian.analysis import observability
from pfaffian.analysis.evaluation import (
    CompiledColumns,
    numeric_parameters,
    row_rank,
    state_samples,
)
from pfaffian.analysis.fields import covector_lie_derivative
from pfaffian.errors import ValidationError
from pfaffian.mechanics.lie import lie_derivative

#: eq. (93): the annihilator at moving states, columns over x = [q, η].
EQ_93 = np.array(
    [
        [0, 0, 0, 1, 1, 0, 0, 0, 0],
        [0, 0, 0, 0, 0, 1, 0, 0, 0],
        [0, 0, 1, 0, 0, 0, 0, 0, 0],
    ],
    dtype=float,
)


def test_rover_moving_rank_and_eq_93(rover_analysis):
    A = rover_analysis.observability_drift
    assert A.ranks_moving == [6] * 8
    assert A.moving_exact and "symmetry" in A.moving_reason
    assert A.constant_annihilator and A.symmetries
    # same span as eq. (93): stacking adds no rank
    assert row_rank(A.annihilator) == 3
    assert row_rank(np.vstack([A.annihilator, EQ_93])) == 3
    assert A.unobservable == ["psi_s", "psi_1 + psi_2", "psi_p"]
    # the rank decision is clear: kept singular values ≥ 1e-4, nothing near the threshold
    assert A.gap_moving[0] > 1e-4


def test_rover_paper_G2_has_rank_4_and_order_2_gives_6(rover_analysis):
    """𝒢₂ = span{dh, dL_f h} (eq. 92) has dimension 4 and is already involutive (exact
    differentials); the rank 6 comes from d L_f² h, i.e. from invariance under f."""
    A = rover_analysis.observability_drift
    assert A.kept[:4] == ["h_1", "h_2", "L_f h_1", "L_f h_2"]
    assert [row_rank(r[:4]) for r in A.rows_moving] == [4] * 8
    assert A.kept[4:] == ["L_f L_f h_1", "L_f L_f h_2"]
    assert A.order == 2


def test_rover_at_rest_drift_only_is_4(rover_analysis):
    """Construction A at η = 0: only y and ẏ are observable (the paper's "4 at rest")."""
    A = rover_analysis.observability_drift
    assert A.ranks_rest == [4] * 8
    assert A.rest_exact and "spray" in A.rest_reason


def test_rover_at_rest_invariant_under_G_is_6(rover_analysis):
    """Construction B at η = 0: L_{G_j} L_f h = (F M_r⁻¹ B_r)_j depends on θ and δ_p, whose
    differentials make the rank 6 at rest, with the same unobservable directions (eq. 93)."""
    B = rover_analysis.observability_inputs
    assert B.ranks_moving == [6] * 8
    assert B.ranks_rest == [6] * 8
    assert B.rest_exact and "generic rank" in B.rest_reason
    assert B.constant_annihilator_rest
    assert B.unobservable_rest == ["psi_s", "psi_1 + psi_2", "psi_p"]
    assert any(word.startswith("L_G") for word in B.kept)


def test_rover_rank_does_not_depend_on_the_seed(rover):
    other = observability(rover, "drift", samples=4, seed=11)
    assert other.ranks_moving == [6] * 4 and other.ranks_rest == [4] * 4
    assert other.unobservable == ["psi_s", "psi_1 + psi_2", "psi_p"]


def test_differential_drive(drive_analysis):
    A, B = drive_analysis.observability_drift, drive_analysis.observability_inputs
    assert A.rank_moving == 5 and B.rank_moving == 5
    assert A.unobservable == ["phi_L + phi_R"]
    assert (A.rank_rest, B.rank_rest) == (4, 5)
    assert A.rest_exact and B.rest_exact


def test_sleigh_is_observable(sleigh):
    A = observability(sleigh, "drift", samples=4)
    B = observability(sleigh, "drift_and_inputs", samples=4)
    assert A.rank_moving == 5 and A.unobservable == [] and "full rank" in A.moving_reason
    assert (A.rank_rest, B.rank_rest) == (4, 5)


def test_covector_lie_derivative_of_exact_form(drive):
    """Eq. (91) applied to ω = dφ equals d(L_f φ): the construction with functions is eq. (91)."""
    values = numeric_parameters(drive)
    x = sp.Matrix(drive.state)
    f = drive.f.xreplace(values)
    phi = lie_derivative(drive.output[0].xreplace(values), f, drive.state)
    omega = sp.Matrix([phi]).jacobian(x)
    by_eq_91 = covector_lie_derivative(omega, f, drive.state)
    exact = sp.Matrix([lie_derivative(phi, f, drive.state)]).jacobian(x)
    states = state_samples(drive, 5, 2).moving
    np.testing.assert_allclose(
        CompiledColumns(list(by_eq_91), drive.state)(states),
        CompiledColumns(list(exact), drive.state)(states),
        atol=1e-12,
    )


def test_unknown_construction(drive):
    with pytest.raises(ValidationError) as info:
        observability(drive, "inputs_only")
    assert info.value.field == "construction"


def test_missing_output(drive_without_output):
    with pytest.raises(ValidationError, match="no output") as info:
        observability(drive_without_output)
    assert info.value.field == "output"
