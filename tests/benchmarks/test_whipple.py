"""The Whipple bicycle from its nonlinear description to Table 2 of Meijaard et al. (2007)."""

import numpy as np
import pytest

from pfaffian.benchmarks.whipple import (
    CAPSIZE_SPEED,
    PRINTED_M,
    TABLE_2,
    WEAVE_SPEED,
    match_eigenvalues,
    printed_state_matrix,
)
from pfaffian.errors import ValidationError

#: Meijaard's steer axis points down, ours up: δ here = −δ there.
SIGN = np.diag([1.0, -1.0, 1.0, -1.0])


@pytest.mark.parametrize("speed", sorted(TABLE_2))
def test_table_2_eigenvalues(whipple, speed):
    computed = whipple.eigenvalues(speed)
    assert computed.shape == (4,)
    assert match_eigenvalues(computed, np.array(TABLE_2[speed])) < 1e-10


def test_weave_and_capsize_speeds(whipple):
    assert abs(whipple.weave_speed - WEAVE_SPEED) < 1e-9
    assert abs(whipple.capsize_speed - CAPSIZE_SPEED) < 1e-9
    # self-stable between the two, unstable on either side
    assert np.max(whipple.eigenvalues(5.0).real) < 0
    assert np.max(whipple.eigenvalues(4.0).real) > 0
    assert np.max(whipple.eigenvalues(7.0).real) > 0


@pytest.mark.parametrize("speed", [0.0, 2.5, 4.6, 8.0])
def test_linearization_matches_printed_matrices(whipple, speed):
    lin = whipple.linearization(speed)
    assert lin.states == ("phi", "delta", "phi_dot", "delta_dot")
    np.testing.assert_allclose(SIGN @ lin.A @ SIGN, printed_state_matrix(speed), atol=2e-11)
    # the lean and steer torques enter through M⁻¹ (the third input, the hub torque, only
    # changes the speed, to first order)
    B = SIGN @ lin.B
    np.testing.assert_allclose(
        B[2:, :2] @ np.diag([1.0, -1.0]), np.linalg.inv(PRINTED_M), atol=1e-12
    )
    np.testing.assert_allclose(B[:, 2], 0.0, atol=1e-12)
    np.testing.assert_allclose(B[:2, :], 0.0, atol=0)


def test_any_speed_agrees_with_printed_matrices(whipple):
    for speed in (0.3, 4.29238253634111, 12.0):
        expected = np.linalg.eigvals(printed_state_matrix(speed))
        assert match_eigenvalues(whipple.eigenvalues(speed), expected) < 1e-9


def test_upright_pitch_is_zero_and_leaned_pitch_is_implicit(whipple):
    reduction = whipple.reduction
    upright = reduction.full_coordinates(np.zeros(reduction.n))
    assert abs(upright[4]) < 1e-15
    leaned = np.zeros(reduction.n)
    leaned[3], leaned[4] = 0.3, 0.4  # roll, steer
    q_hat = reduction.full_coordinates(leaned)
    assert abs(reduction._phi(q_hat)[0, 0]) < 1e-14
    assert q_hat[4] != 0.0


def test_bad_speed_is_refused(whipple):
    with pytest.raises(ValidationError, match="speeds"):
        whipple.linearization(float("nan"))


def test_classification_by_numeric_brackets(whipple):
    closure = whipple.reduction.verify_classification()
    # dim D̄ = 7 = n̂ − p: one holonomic constraint (pitch), m = 4 nonholonomic
    assert closure.dimensions == (7, 7, 7)
    assert closure.labels[:3] == ("X1", "X2", "X3")
    assert closure.margin > 1e3


def test_declaring_no_holonomic_constraint_is_refused(whipple):
    from pfaffian.mechanics import ImplicitReduction

    system = whipple.reduction.system
    v = {str(s): s for s in system.velocities}
    undeclared = ImplicitReduction(
        system,
        holonomic=[],
        dependent=[],
        quasi_velocities=[v["phi_dot"], v["delta_dot"], v["theta_R_dot"]],
    )
    with pytest.raises(ValidationError, match="p = 1"):
        undeclared.verify_classification()
