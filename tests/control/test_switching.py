"""Tests of the switching law of Theorem 1 (eqs. 59–62, 72, 102) and of its proof."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from pfaffian.control import EPS1_MAX, OptimalSlidingManifold, SwitchingLaw, sat
from pfaffian.errors import ValidationError

PAPER = {"eps1": 0.31, "eps2": 1.0, "beta0": 1e-4, "kappa": 0.55}  # Table I

finite = st.floats(-1e3, 1e3, allow_nan=False)
unit_vector4 = st.lists(st.floats(-1, 1), min_size=4, max_size=4)
unit_vector2 = st.lists(st.floats(-1, 1), min_size=2, max_size=2)


# ------------------------------------------------------------------------------------- sat
@given(x=st.floats(-1e6, 1e6))
def test_sat_properties(x: float) -> None:
    y = float(sat(x))
    assert -1.0 <= y <= 1.0
    assert float(sat(-x)) == -y
    if abs(x) < 1.0:
        assert y == x
    else:
        assert y == math.copysign(1.0, x)


@given(x=st.floats(-10, 10), dx=st.floats(0, 10))
def test_sat_monotone(x: float, dx: float) -> None:
    assert sat(x) <= sat(x + dx)


def test_sat_elementwise() -> None:
    np.testing.assert_array_equal(sat([-3.0, -0.5, 0.0, 0.25, 1.0, 7.0]), [-1, -0.5, 0, 0.25, 1, 1])


# --------------------------------------------------------------------------- law, eqs 59-62
def test_paper_constants() -> None:
    law = SwitchingLaw(**PAPER)
    assert law.k0 == pytest.approx(0.31 / 0.69)
    assert 1.0 - math.sqrt(2.0) * law.k0 > 0.0
    v_eq = np.array([3.0, -4.0])  # |v_eq| = 5
    alpha = ((math.sqrt(2.0) + 0.31) * (5.0 + 1.0) + 5.0) / 0.69
    assert law.alpha(v_eq) == pytest.approx(alpha, rel=1e-14)
    assert law.beta(v_eq) == pytest.approx(alpha / (1 - math.sqrt(2) * law.k0) + 1e-4, rel=1e-14)


@settings(max_examples=200)
@given(
    eps1=st.floats(1e-3, EPS1_MAX * (1 - 1e-6)),
    eps2=st.floats(1e-3, 1e3),
    beta0=st.floats(1e-6, 1e3),
    kappa=st.one_of(st.none(), st.floats(1e-4, 10)),
    v_eq=st.lists(finite, min_size=2, max_size=2),
    s=st.lists(finite, min_size=2, max_size=2),
)
def test_beta_bound_and_control_bounded(
    eps1: float, eps2: float, beta0: float, kappa: float | None, v_eq: list, s: list
) -> None:
    law = SwitchingLaw(eps1, eps2, beta0, kappa)
    beta = law.beta(v_eq)
    bound = law.alpha(v_eq) / (1.0 - math.sqrt(2.0) * law.k0) + beta0  # eq. (61)
    assert beta >= bound * (1 - 1e-15)
    assert beta == pytest.approx(bound, rel=1e-15)  # equality, eq. (102)
    v_s = law.control(s, v_eq)
    assert np.all(np.abs(v_s) <= beta * (1 + 1e-15))
    assert np.linalg.norm(v_s) <= math.sqrt(2.0) * beta * (1 + 1e-15)
    for i in range(2):
        if kappa is None or abs(s[i]) >= kappa:
            assert v_s[i] == pytest.approx(-beta * np.sign(s[i]), rel=1e-15)
        else:
            assert v_s[i] == pytest.approx(-beta * s[i] / kappa, rel=1e-12)


def test_sign_law_is_zero_on_the_manifold() -> None:
    law = SwitchingLaw(0.31, 1.0, 1e-4)
    np.testing.assert_array_equal(law.control([0.0, 2.0], [1.0, 1.0])[0], 0.0)


# -------------------------------------------------------------------- Lyapunov inequality
def _random_lambda(direction: list[float], radius: float, eps1: float) -> np.ndarray:
    X = np.array(direction).reshape(2, 2)
    norm = np.linalg.norm(X)
    assume(norm > 1e-6)
    return np.eye(2) + X * (radius * eps1 / norm)


def _random_sigma(direction: list[float], radius: float, eps2: float) -> np.ndarray:
    sigma = np.array(direction)
    norm = np.linalg.norm(sigma)
    return np.zeros(2) if norm == 0 else sigma * (radius * eps2 / norm)


lyapunov_inputs = {
    "eps1": st.floats(1e-3, EPS1_MAX * (1 - 1e-6)),
    "eps2": st.floats(1e-2, 10.0),
    "beta0": st.floats(1e-4, 10.0),
    "kappa": st.floats(1e-3, 1.0),
    "x_dir": unit_vector4,
    "x_rad": st.floats(0.0, 1 - 1e-9),
    "sig_dir": unit_vector2,
    "sig_rad": st.floats(0.0, 1 - 1e-9),
    "v_eq": st.lists(st.floats(-100, 100), min_size=2, max_size=2),
    "s_abs": st.lists(st.floats(0.0, 100.0), min_size=2, max_size=2),
    "s_sign": st.lists(st.sampled_from([-1.0, 1.0]), min_size=2, max_size=2),
}


@settings(max_examples=400, deadline=None)
@given(**lyapunov_inputs)
def test_lyapunov_inequality_71_per_component(
    eps1: float,
    eps2: float,
    beta0: float,
    kappa: float,
    x_dir: list,
    x_rad: float,
    sig_dir: list,
    sig_rad: float,
    v_eq: list,
    s_abs: list,
    s_sign: list,
) -> None:
    """V̇_i / (Λ⁻¹)_ii <= -|s_i| β0 (1 - √2 k0) wherever |s_i| >= κ (eqs. 71, 73).

    ṡ = ë + K_d ė + K_p e + K_I ∫e = Λ⁻¹(v_eq + v_s + σ_e) - v_eq, from eqs. (45), (55),
    (58); eq. (64) prints "+ v_eq" (docs/errata.md, C1). The bound holds for either
    sign, since the proof only uses |v_eq,i| <= ‖v_eq‖; both are checked.
    """
    law = SwitchingLaw(eps1, eps2, beta0, kappa)
    Lam = _random_lambda(x_dir, x_rad, eps1)
    sigma = _random_sigma(sig_dir, sig_rad, eps2)
    v = np.array(v_eq)
    s = np.array(s_sign) * (kappa + np.array(s_abs))  # |s_i| >= kappa
    v_s = law.control(s, v)
    L_inv = np.linalg.inv(Lam)
    beta = law.beta(v)
    margin = beta0 * (1.0 - math.sqrt(2.0) * law.k0)
    for s_dot in (L_inv @ (v + v_s + sigma) - v, L_inv @ (v + v_s + sigma) + v):
        for i in range(2):
            lhs = s[i] * s_dot[i] / L_inv[i, i]
            assert L_inv[i, i] > 0.0
            assert lhs <= -abs(s[i]) * margin + 1e-9 * beta * abs(s[i])


@settings(max_examples=400, deadline=None)
@given(
    eps1=st.floats(1e-3, EPS1_MAX * (1 - 1e-6)),
    x_dir=unit_vector4,
    x_rad=st.floats(0.0, 1 - 1e-9),
)
def test_lambda_properties_used_in_the_proof(eps1: float, x_dir: list, x_rad: float) -> None:
    """Properties (i)-(v) of Λ, and det(Λ)/Λ_jj <= 1/(1-ε1) which closes the gap in eq. (68)."""
    Lam = _random_lambda(x_dir, x_rad, eps1)
    L_inv = np.linalg.inv(Lam)
    det = np.linalg.det(Lam)
    fro = np.linalg.norm
    off = Lam - np.diag(np.diag(Lam))
    off_inv = L_inv - np.diag(np.diag(L_inv))
    assert math.sqrt(2) - eps1 < fro(Lam) < math.sqrt(2) + eps1  # (i)
    assert fro(off) < eps1 and np.all(np.diag(Lam) > 1 - eps1)  # (ii)
    assert det > 0  # (iii)
    assert fro(L_inv) == pytest.approx(fro(Lam) / det, rel=1e-12)  # (iv)
    assert fro(off_inv) == pytest.approx(fro(off) / det, rel=1e-12, abs=1e-15)  # (v)
    for i, j in ((0, 1), (1, 0)):
        assert 1.0 / L_inv[i, i] == pytest.approx(det / Lam[j, j], rel=1e-12)
        assert det / Lam[j, j] <= 1.0 / (1.0 - eps1)


def test_sdot_sign_eq64_is_minus_v_eq() -> None:
    """Finite differences of s along a simulated trajectory of eq. (45) give -v_eq, not +v_eq."""
    m = OptimalSlidingManifold(np.eye(2), np.eye(2), 10.0)
    law = SwitchingLaw(**PAPER)
    Lam = np.array([[1.2, 0.1], [-0.05, 0.9]])
    sigma_e = np.array([0.3, -0.2])

    def parts(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        int2_e, int_e, e, e_dot = z[0:2], z[2:4], z[4:6], z[6:8]
        v_eq = m.equivalent_control(np.concatenate([int_e, e, e_dot]))
        s = m.sliding_variable(e, e_dot, int_e, int2_e)
        return v_eq, s, v_eq + law.control(s, v_eq)

    def rhs(_t: float, z: np.ndarray) -> np.ndarray:
        _, _, v = parts(z)
        return np.concatenate([z[2:4], z[4:6], z[6:8], np.linalg.solve(Lam, v + sigma_e)])

    z0 = np.array([0.4, -0.3, 0.2, 0.1, 0.0, 0.5, 0.3, -0.2])
    sol = solve_ivp(rhs, (0.0, 2.0), z0, rtol=1e-12, atol=1e-12, dense_output=True)
    t, h = 0.05, 1e-5
    s_of = lambda tt: parts(sol.sol(tt))[1]  # noqa: E731
    s_dot_fd = (s_of(t + h) - s_of(t - h)) / (2 * h)
    v_eq, _, v = parts(sol.sol(t))
    corrected = np.linalg.solve(Lam, v + sigma_e) - v_eq
    printed = np.linalg.solve(Lam, v + sigma_e) + v_eq
    np.testing.assert_allclose(s_dot_fd, corrected, atol=1e-6)
    assert np.linalg.norm(s_dot_fd - printed) > 0.1


# ------------------------------------------------------------------------------ validation
@pytest.mark.parametrize(
    ("changes", "field", "allowed"),
    [
        ({"eps1": 0.0}, "eps1", "0 < eps1 < 1/(1+sqrt(2)) = 0.414214"),
        ({"eps1": -0.1}, "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ({"eps1": EPS1_MAX}, "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ({"eps1": 0.5}, "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ({"eps1": math.nan}, "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ({"eps1": "0.3"}, "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ({"eps1": True}, "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ({"eps2": 0.0}, "eps2", "0 < eps2 < inf"),
        ({"eps2": math.inf}, "eps2", "0 < eps2 < inf"),
        ({"beta0": 0.0}, "beta0", "0 < beta0 < inf"),
        ({"beta0": -1.0}, "beta0", "0 < beta0 < inf"),
        ({"kappa": 0.0}, "kappa", "0 < kappa < inf, or None for sgn"),
        ({"kappa": math.nan}, "kappa", "0 < kappa < inf"),
        ({"kappa": -0.5}, "kappa", "0 < kappa < inf"),
    ],
)
def test_parameter_validation(changes: dict, field: str, allowed: str) -> None:
    with pytest.raises(ValidationError) as info:
        SwitchingLaw(**(PAPER | changes))
    assert info.value.field == field
    assert str(info.value).startswith(f"{field}: ")
    assert allowed in str(info.value)


def test_argument_validation() -> None:
    law = SwitchingLaw(**PAPER)
    cases = [
        (lambda: law.control([1.0, 2.0, 3.0], [1.0, 1.0]), "s", "(2,)"),
        (lambda: law.control([1.0, 2.0], [[1.0, 1.0]]), "v_eq", "1-D vector"),
        (lambda: law.alpha([np.inf, 0.0]), "v_eq", "finite"),
        (lambda: law.beta([]), "v_eq", "1-D vector"),
    ]
    for call, field, fragment in cases:
        with pytest.raises(ValidationError) as info:
            call()
        assert info.value.field == field
        assert fragment in str(info.value)


def test_law_is_frozen_and_normalizes_numbers() -> None:
    law = SwitchingLaw(np.float32(0.25), 1, 1e-4, 1)
    assert type(law.eps1) is float and type(law.eps2) is float and type(law.kappa) is float
    with pytest.raises(dataclasses.FrozenInstanceError):
        law.eps1 = 0.1  # type: ignore[misc]
