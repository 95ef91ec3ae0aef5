"""Tests of the optimal sliding manifold (eqs. 47–58, Appendix I)."""

from __future__ import annotations

import warnings

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.linalg import expm

from pfaffian.control import IllConditionedWarning, OptimalSlidingManifold, solve_tpbvp
from pfaffian.control.sliding_manifold import MAX_SWEEP_STEPS
from pfaffian.errors import PfaffianError, ValidationError

I2 = np.eye(2)


@pytest.fixture(scope="module")
def paper() -> OptimalSlidingManifold:
    """The paper's design, Table I: Kv = Ke = I2, tf = 10 s."""
    return OptimalSlidingManifold(I2, I2, 10.0)


def literal_eq56(m: OptimalSlidingManifold) -> np.ndarray:
    """Eq. (56) evaluated exactly as printed, from the full-horizon transition matrix."""
    b = m.b
    return -np.linalg.solve(m.Kv, np.linalg.solve(m.B_Lf12, m.B_Lf11)[2 * b :, :])


def mpmath_eq56(kv: float, ke: float, tf: float, dps: int = 80) -> np.ndarray:
    """Eq. (56) for b = 1 in 80-digit arithmetic: the reference where float64 fails."""
    A_L = OptimalSlidingManifold(np.array([[kv]]), np.array([[ke]]), 1.0).A_L  # checked above
    with mpmath.workdps(dps):
        B_Lf = mpmath.expm(mpmath.matrix(A_L.tolist()) * tf)
        X = B_Lf[0:3, 3:6] ** -1 * B_Lf[0:3, 0:3]
        return np.array([[-float(X[2, j]) / kv for j in range(3)]])


# ----------------------------------------------------------------------------- paper values
def test_paper_gains_six_digits(paper: OptimalSlidingManifold) -> None:
    np.testing.assert_allclose(np.diag(paper.K_I), 0.138973, atol=5e-7)
    np.testing.assert_allclose(np.diag(paper.K_p), 1.196069, atol=5e-7)
    np.testing.assert_allclose(np.diag(paper.K_d), 1.552854, atol=5e-7)
    for K in (paper.K_I, paper.K_p, paper.K_d):
        assert abs(K[0, 1]) < 1e-12 and abs(K[1, 0]) < 1e-12


def test_paper_gains_match_printed_matrix(paper: OptimalSlidingManifold) -> None:
    printed = np.array(
        [[0.14, 0, 1.19, 0, 1.55, 0], [0, 0.14, 0, 1.19, 0, 1.55]]
    )  # Section V, two decimals (1.196 is printed truncated as 1.19)
    np.testing.assert_allclose(paper.gain_matrix, printed, atol=0.01)


def test_paper_determinant(paper: OptimalSlidingManifold) -> None:
    assert paper.det_BLf12 == pytest.approx(1.547285e12, rel=1e-6)
    assert paper.det_BLf12 == pytest.approx(1.54e12, rel=0.01)  # Appendix I
    assert paper.cond_BLf12 == pytest.approx(459.87, rel=1e-4)


def test_A_L_matches_appendix_I() -> None:
    Kv = np.diag([2.0, 3.0])
    Ke = np.diag([5.0, 7.0])
    expected = np.zeros((12, 12))
    ones = [(1, 3), (2, 4), (3, 5), (4, 6)]
    minus_ones = [(9, 7), (10, 8), (11, 9), (12, 10)]
    for i, j in ones:
        expected[i - 1, j - 1] = 1.0
    for i, j in minus_ones:
        expected[i - 1, j - 1] = -1.0
    expected[5 - 1, 11 - 1] = -1.0 / Kv[0, 0]
    expected[6 - 1, 12 - 1] = -1.0 / Kv[1, 1]
    expected[9 - 1, 3 - 1] = -Ke[0, 0]
    expected[10 - 1, 4 - 1] = -Ke[1, 1]
    m = OptimalSlidingManifold(Kv, Ke, 10.0)
    np.testing.assert_array_equal(m.A_L, expected)


def test_transition_blocks_partition_B_Lf(paper: OptimalSlidingManifold) -> None:
    # against exp(A_L tf) to 60 digits, normwise (largest entry 589; scipy's expm is
    # 4e-14 away in this norm, pfaffian.control.expm 2e-15)
    with mpmath.workdps(60):
        exact = np.array(mpmath.expm(mpmath.matrix((paper.A_L * 10.0).tolist())).tolist(), float)
    assert np.max(np.abs(paper.B_Lf - exact)) <= 1e-14 * np.max(np.abs(exact))
    np.testing.assert_allclose(paper.B_Lf, expm(paper.A_L * 10.0), rtol=0, atol=1e-13 * 600)
    top = np.hstack([paper.B_Lf11, paper.B_Lf12])
    bottom = np.hstack([paper.B_Lf21, paper.B_Lf22])
    np.testing.assert_array_equal(np.vstack([top, bottom]), paper.B_Lf)


# --------------------------------------------------------------- gain computation accuracy
def test_sweep_equals_literal_eq56_when_well_conditioned(paper: OptimalSlidingManifold) -> None:
    np.testing.assert_allclose(paper.gain_matrix, literal_eq56(paper), rtol=1e-12, atol=1e-14)


@pytest.mark.parametrize(
    ("kv", "ke", "tf"), [(1.0, 1.0, 10.0), (1.0, 100.0, 20.0), (0.1, 10.0, 20.0), (10.0, 0.1, 2.0)]
)
def test_gains_match_80_digit_reference(kv: float, ke: float, tf: float) -> None:
    m = OptimalSlidingManifold(np.array([[kv]]), np.array([[ke]]), tf)
    np.testing.assert_allclose(m.gain_matrix, mpmath_eq56(kv, ke, tf), rtol=1e-11)


def test_literal_eq56_fails_where_sweep_does_not() -> None:
    """tf = 20 s, Ke = 100 Kv: cond(B_Lf12) ~ 1e18, eq. (56) in float64 is garbage."""
    m = OptimalSlidingManifold(np.eye(1), 100.0 * np.eye(1), 20.0)
    assert m.cond_BLf12 > 1e16
    with pytest.warns(IllConditionedWarning, match="condition number"):
        literal = literal_eq56(m)
    reference = mpmath_eq56(1.0, 100.0, 20.0)
    assert np.max(np.abs(literal - reference)) > 0.1
    np.testing.assert_allclose(m.gain_matrix, reference, rtol=1e-11)
    assert m.is_hurwitz()


def test_ill_conditioned_warning_only_on_reading_B_Lf() -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = OptimalSlidingManifold(I2, I2, 30.0)  # cond(B_Lf12) = 2.4e8
        assert m.cond_BLf12 > 1e8
        assert m.is_hurwitz()
    with pytest.warns(IllConditionedWarning, match="B_Lf12"):
        _ = m.det_BLf12


def test_no_warning_for_paper_settings(paper: OptimalSlidingManifold) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _ = paper.B_Lf, paper.det_BLf12


def test_non_diagonal_weights_are_symmetric_in_structure() -> None:
    Kv = np.array([[2.0, 0.5], [0.5, 1.0]])
    Ke = np.array([[1.0, -0.3], [-0.3, 4.0]])
    m = OptimalSlidingManifold(Kv, Ke, 8.0)
    np.testing.assert_allclose(m.gain_matrix, literal_eq56(m), rtol=1e-10, atol=1e-12)
    assert m.is_hurwitz()


# ---------------------------------------------------------------- independent BVP solution
BVP_CASES = [
    (I2, I2, 10.0, 0),
    (I2, I2, 10.0, 1),
    (I2, I2, 10.0, 2),
    (np.diag([0.5, 2.0]), np.diag([3.0, 0.2]), 6.0, 3),
    (np.array([[2.0, 0.5], [0.5, 1.0]]), np.array([[1.0, -0.3], [-0.3, 4.0]]), 8.0, 4),
]


@pytest.mark.parametrize(("Kv", "Ke", "tf", "seed"), BVP_CASES)
def test_bvp_initial_control_matches_gains(
    Kv: np.ndarray, Ke: np.ndarray, tf: float, seed: int
) -> None:
    """v*(0) from solve_bvp equals -[K_I K_p K_d] y_e(0).

    solve_bvp is asked for relative residuals below 1e-8 on a mesh it refines itself; the
    problem is linear and its solution grows at most like exp(max Re eig(A_L) t), so an
    error of 1e-7 relative to |v*(0)| leaves an order of magnitude of margin (observed:
    about 1e-12).
    """
    rng = np.random.default_rng(seed)
    y0 = rng.normal(size=6)
    m = OptimalSlidingManifold(Kv, Ke, tf)
    sol = solve_tpbvp(Kv, Ke, tf, y0)
    v0 = m.equivalent_control(y0)
    assert np.linalg.norm(sol.v_eq[0] - v0) <= 1e-7 * np.linalg.norm(v0)
    np.testing.assert_allclose(sol.y_e[0], y0, atol=1e-12)
    np.testing.assert_allclose(sol.y_e[-1], 0.0, atol=1e-12)


def test_optimal_feedback_is_time_varying() -> None:
    """Principle of optimality: v*(t) = -K(tf - t) y_e*(t), not -K(tf) y_e*(t)."""
    y0 = np.array([0.0, 0.0, 0.0, 0.5, 0.0, 0.0])
    sol = solve_tpbvp(I2, I2, 10.0, y0)
    frozen = OptimalSlidingManifold(I2, I2, 10.0)
    for t in (2.0, 5.0):
        x = sol.result.sol(t)
        v_opt = -x[10:]
        remaining = OptimalSlidingManifold(I2, I2, 10.0 - t)
        np.testing.assert_allclose(remaining.equivalent_control(x[:6]), v_opt, atol=1e-8)
        assert np.linalg.norm(frozen.equivalent_control(x[:6]) - v_opt) > 1e-3


def test_bvp_nonconvergence_raises() -> None:
    with pytest.raises(PfaffianError, match="solve_bvp did not converge"):
        solve_tpbvp(I2, 1e4 * I2, 50.0, np.ones(6), max_nodes=200)


# ----------------------------------------------------------------------------- closed loop
def test_paper_closed_loop_is_hurwitz(paper: OptimalSlidingManifold) -> None:
    cubic = np.array([1.0, paper.K_d[0, 0], paper.K_p[0, 0], paper.K_I[0, 0]])
    np.testing.assert_allclose(paper.characteristic_polynomial(), np.polymul(cubic, cubic))
    assert paper.is_hurwitz()
    kd, kp, ki = cubic[1:]
    assert kd > 0 and kp > 0 and ki > 0 and kd * kp > ki  # Routh–Hurwitz for a cubic


def test_closed_loop_matrix_realizes_eq57(paper: OptimalSlidingManifold) -> None:
    y = np.array([0.3, -0.2, 0.5, 0.1, -0.4, 0.7])
    dy = paper.closed_loop_matrix() @ y
    np.testing.assert_allclose(dy[:4], y[2:])
    np.testing.assert_allclose(dy[4:], paper.equivalent_control(y))


def test_equivalent_control_accepts_time_series(paper: OptimalSlidingManifold) -> None:
    Y = np.arange(18.0).reshape(3, 6)
    v = paper.equivalent_control(Y)
    assert v.shape == (3, 2)
    np.testing.assert_allclose(v[1], -paper.gain_matrix @ Y[1])


weights = st.lists(st.floats(0.1, 10.0), min_size=2, max_size=2)


@settings(max_examples=60, deadline=None)
@given(
    kv=weights,
    ke=weights,
    tf=st.floats(2.0, 20.0),
    e0=st.lists(st.floats(-5, 5), min_size=2, max_size=2),
    e_dot0=st.lists(st.floats(-5, 5), min_size=2, max_size=2),
)
def test_property_hurwitz_and_s0_zero(
    kv: list[float], ke: list[float], tf: float, e0: list[float], e_dot0: list[float]
) -> None:
    m = OptimalSlidingManifold(np.diag(kv), np.diag(ke), tf)
    assert m.is_hurwitz()
    assert np.all(np.diag(m.K_I) > 0)
    for which in ("integral", "double_integral"):
        int_e0, int2_e0 = m.initial_integral_states(e0, e_dot0, which=which)
        s0 = m.sliding_variable(e0, e_dot0, int_e0, int2_e0)
        scale = 1.0 + np.max(np.abs(e_dot0)) + np.max(np.abs(m.K_d @ np.array(e0)))
        np.testing.assert_allclose(s0, 0.0, atol=1e-12 * scale)


# ------------------------------------------------------------------------ sliding variable
def _nominal_trajectory(
    m: OptimalSlidingManifold, e0: np.ndarray, which: str, times: np.ndarray
) -> np.ndarray:
    """States [∫∫e, ∫e, e, ė] of the nominal loop ë = v_eq (eq. 57) from Remark 9's start."""
    b = m.b
    int_e0, int2_e0 = m.initial_integral_states(e0, np.zeros(b), which=which)
    zero, eye = np.zeros((b, b)), np.eye(b)
    A = np.block(
        [
            [zero, eye, zero, zero],
            [zero, zero, eye, zero],
            [zero, zero, zero, eye],
            [zero, -m.K_I, -m.K_p, -m.K_d],
        ]
    )
    x0 = np.concatenate([int2_e0, int_e0, e0, np.zeros(b)])
    return np.array([expm(A * t) @ x0 for t in times])


@pytest.mark.parametrize("which", ["integral", "double_integral"])
def test_nominal_loop_stays_on_manifold(paper: OptimalSlidingManifold, which: str) -> None:
    times = np.linspace(0.0, 20.0, 41)
    X = _nominal_trajectory(paper, np.array([0.0, 0.5]), which, times)
    s = paper.sliding_variable(X[:, 4:6], X[:, 6:8], X[:, 2:4], X[:, 0:2])
    np.testing.assert_allclose(s, 0.0, atol=1e-12)


def test_integral_initialization_settles_faster(paper: OptimalSlidingManifold) -> None:
    """The documented reason for the default: the slow pole is barely excited."""
    times = np.array([6.5, 10.0, 17.8])
    e_int = _nominal_trajectory(paper, np.array([0.0, 0.5]), "integral", times)[:, 5]
    e_dbl = _nominal_trajectory(paper, np.array([0.0, 0.5]), "double_integral", times)[:, 5]
    assert np.all(np.abs(e_int) < 0.2 * np.abs(e_dbl))
    assert abs(e_int[0]) < 0.0101 and abs(e_dbl[2]) < 0.0101 < abs(e_dbl[1])


def test_paper_initial_integral(paper: OptimalSlidingManifold) -> None:
    int_e0, int2_e0 = paper.initial_integral_states([0.0, 0.5], [0.0, 0.0])
    np.testing.assert_allclose(int_e0, [0.0, -0.5 * 1.552854 / 1.196069], rtol=1e-6)
    np.testing.assert_array_equal(int2_e0, [0.0, 0.0])


# ---------------------------------------------------------------------------- validation
@pytest.mark.parametrize(
    ("kwargs", "field", "fragment"),
    [
        ({"Kv": np.ones((2, 3))}, "Kv", "square matrix"),
        ({"Kv": np.ones(2)}, "Kv", "2-D matrix"),
        ({"Kv": [[1.0, 0.2], [0.0, 1.0]]}, "Kv", "symmetric positive definite"),
        ({"Kv": [[1.0, 2.0], [2.0, 1.0]]}, "Kv", "positive definite"),
        ({"Kv": [[np.nan, 0.0], [0.0, 1.0]]}, "Kv", "finite"),
        ({"Kv": "eye"}, "Kv", "finite real numbers"),
        ({"Ke": np.eye(3)}, "Ke", "shape (2, 2)"),
        ({"Ke": -np.eye(2)}, "Ke", "positive definite"),
        ({"tf": 0.0}, "tf", "0 < tf < inf"),
        ({"tf": -1.0}, "tf", "0 < tf < inf"),
        ({"tf": np.inf}, "tf", "0 < tf < inf"),
        ({"tf": True}, "tf", "0 < tf < inf"),
        ({"tf": "10"}, "tf", "0 < tf < inf"),
        ({"tf": 1e-80}, "tf", "longer horizon tf"),
        ({"tf": 1e6}, "tf", f"<= {MAX_SWEEP_STEPS}"),
    ],
)
def test_validation_errors(kwargs: dict, field: str, fragment: str) -> None:
    args = {"Kv": I2, "Ke": I2, "tf": 10.0} | kwargs
    with pytest.raises(ValidationError) as info:
        OptimalSlidingManifold(**args)
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ")
    assert fragment in str(info.value)


def test_method_argument_errors(paper: OptimalSlidingManifold) -> None:
    cases = [
        (lambda: paper.equivalent_control(np.ones(5)), "y_e", "(6,)"),
        (
            lambda: paper.sliding_variable(np.ones(3), np.ones(2), np.ones(2), np.ones(2)),
            "e",
            "(2,)",
        ),
        (
            lambda: paper.sliding_variable(np.ones(2), [np.nan, 0], np.ones(2), np.ones(2)),
            "e_dot",
            "finite",
        ),
        (lambda: paper.sliding_variable(np.ones(2), np.ones(2), 1.0, np.ones(2)), "int_e", "(2,)"),
        (lambda: paper.sliding_variable(np.ones(2), np.ones(2), np.ones(2), [1]), "int2_e", "(2,)"),
        (lambda: paper.initial_integral_states([1.0], [0.0, 0.0]), "e0", "(2,)"),
        (lambda: paper.initial_integral_states([1.0, 0.0], [0.0]), "e_dot0", "(2,)"),
        (
            lambda: paper.initial_integral_states([1.0, 0.0], [0.0, 0.0], which="both"),
            "which",
            '"integral" or "double_integral"',
        ),
        (lambda: solve_tpbvp(I2, I2, 10.0, np.ones(4)), "y_e0", "(6,)"),
        (lambda: solve_tpbvp(I2, I2, 10.0, np.ones(6), tol=0.0), "tol", "0 < tol < 1"),
        (lambda: solve_tpbvp(I2, I2, -1.0, np.ones(6)), "tf", "0 < tf < inf"),
        (lambda: solve_tpbvp(I2, I2, 1.0, np.ones(6), max_nodes=100), "max_nodes", ">= 101"),
        (lambda: solve_tpbvp(I2, I2, 1.0, np.ones(6), max_nodes=1e3), "max_nodes", ">= 101"),
    ]
    for call, field, fragment in cases:
        with pytest.raises(ValidationError) as info:
            call()
        assert info.value.field == field
        assert fragment in str(info.value)


def test_gain_arrays_are_read_only(paper: OptimalSlidingManifold) -> None:
    with pytest.raises(ValueError, match="read-only"):
        paper.gain_matrix[0, 0] = 1.0
    with pytest.raises(ValueError, match="read-only"):
        paper.A_L[0, 0] = 1.0


@pytest.mark.parametrize("tf", [1e-3, 1e-20])
def test_short_horizon_tends_to_minimum_energy_gains(tf: float) -> None:
    """As tf -> 0 the error cost is negligible: K -> [60/tf³, 36/tf², 9/tf] (minimum energy)."""
    m = OptimalSlidingManifold(np.eye(1), np.eye(1), tf)
    np.testing.assert_allclose(m.gain_matrix[0], [60 / tf**3, 36 / tf**2, 9 / tf], rtol=1e-4)
