"""Tests of the assumption monitors (Assumptions 9 and 11, eqs. 41–45)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from pfaffian.control import (
    AssumptionMargins,
    assumption_margins,
    lambda_matrix,
    sigma_e,
    sigma_from_uncertainty,
    uncertainty_ratio,
)
from pfaffian.errors import SingularityError, ValidationError


def random_spd(rng: np.random.Generator, size: int) -> np.ndarray:
    X = rng.normal(size=(size, size))
    return X @ X.T + size * np.eye(size)


@pytest.fixture(scope="module")
def smooth_example() -> dict:
    """A smooth output h(q) and null-space basis N(q) with n = 3, b = 2, built with sympy.

    Returns numeric functions for F (eq. 23), w by eq. (21), w as Ḟη, and the sum of
    eqs. (41)/(44), Σ_j ∂F⁻¹_j/∂q N F⁻¹ẏ ẏ_j with ẏ = Fη.
    """
    q = sp.symbols("q1:4")
    eta = sp.symbols("eta1:3")
    qv, etav = sp.Matrix(q), sp.Matrix(eta)
    h = sp.Matrix(
        [
            q[0] + 0.7 * sp.cos(q[2]) + 0.1 * q[1] ** 2,
            q[1] + 0.7 * sp.sin(q[2]) + 0.2 * q[0] * q[2],
        ]
    )
    N = sp.Matrix(
        [
            [sp.cos(q[2]), 0.1 * sp.sin(q[1])],
            [sp.sin(q[2]), 0.05 * q[0]],
            [0.3 * sp.sin(q[0]), 1],
        ]
    )
    F = h.jacobian(qv) * N
    q_dot = N * etav
    w21 = sp.Matrix(
        [
            (etav.T * N.T * sp.hessian(h[i], qv) * N * etav)[0]
            + sum((h[i].diff(qv).T * N[:, j].jacobian(qv) * N * etav)[0] * eta[j] for j in range(2))
            for i in range(2)
        ]
    )
    F_dot = sum((F.diff(q[k]) * q_dot[k] for k in range(3)), sp.zeros(2, 2))
    F_inv = F.adjugate() / F.det()  # F.inv() would simplify, needlessly slowly
    y_dot = F * etav
    eq41_sum = sum(
        (F_inv[:, j].jacobian(qv) * N * F_inv * y_dot * y_dot[j] for j in range(2)),
        sp.zeros(2, 1),
    )
    args = (q, eta)
    return {
        "F": sp.lambdify(args, F, "numpy"),
        "w21": sp.lambdify(args, w21, "numpy"),
        "w_from_F_dot": sp.lambdify(args, F_dot * etav, "numpy"),
        "eq41_sum": sp.lambdify(args, eq41_sum, "numpy"),
    }


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_sigma_eq44_equals_algebraic_form_and_identity(smooth_example: dict, seed: int) -> None:
    """Eq. (44) = F M⁻¹(ΔM F⁻¹w - ΔC η - Δg + ϖ) = Λÿ - u along the true dynamics (35)."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-0.5, 0.5, size=3)
    eta = rng.normal(size=2)
    F = np.asarray(smooth_example["F"](q, eta), dtype=float)
    w = np.asarray(smooth_example["w21"](q, eta), dtype=float).ravel()
    # eq. (21) is w = Ḟη, and F⁻¹w = -(d/dt F⁻¹)ẏ = -(eq. 41 sum)
    w_alt = np.asarray(smooth_example["w_from_F_dot"](q, eta), dtype=float).ravel()
    np.testing.assert_allclose(w, w_alt, rtol=1e-12, atol=1e-12)
    eq41 = np.asarray(smooth_example["eq41_sum"](q, eta), dtype=float).ravel()
    np.testing.assert_allclose(np.linalg.solve(F, w), -eq41, rtol=1e-10, atol=1e-12)

    M_r = random_spd(rng, 2)
    dM = 0.2 * random_spd(rng, 2)
    dC = rng.normal(size=(2, 2))
    C_r = rng.normal(size=(2, 2))
    g_r, dg, varpi, u, y_ddot_d = (rng.normal(size=2) for _ in range(5))
    y_dot = F @ eta

    sigma44 = F @ np.linalg.solve(
        M_r, -dM @ eq41 - dC @ np.linalg.solve(F, y_dot) - dg + varpi
    )  # eq. (44) as printed
    sigma = sigma_from_uncertainty(F, M_r, dM, w, dC, eta, dg, varpi)
    np.testing.assert_allclose(sigma, sigma44, rtol=1e-10, atol=1e-12)

    # true plant (35)-(40) under the nominal feedbacks (11), (25)
    B_tau = C_r @ eta + g_r + M_r @ np.linalg.solve(F, u - w)
    eta_dot = np.linalg.solve(M_r + dM, B_tau - (C_r + dC) @ eta - g_r - dg + varpi)
    y_ddot = w + F @ eta_dot  # eq. (24)
    Lam = lambda_matrix(F, M_r, dM)
    np.testing.assert_allclose(Lam @ y_ddot - u, sigma, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(y_ddot, np.linalg.solve(Lam, u + sigma), rtol=1e-10)  # (42)

    # eq. (45): ë = Λ⁻¹(v + σ_e) with v = u - ÿ_d
    s_e = sigma_e(Lam, y_ddot, u, y_ddot_d)
    np.testing.assert_allclose(s_e, sigma + (np.eye(2) - Lam) @ y_ddot_d, rtol=1e-12)
    np.testing.assert_allclose(
        y_ddot - y_ddot_d, np.linalg.solve(Lam, u - y_ddot_d + s_e), rtol=1e-10, atol=1e-12
    )


def test_sigma_identity_random_linear_example() -> None:
    """Without a geometric F(q): any invertible F, any w, same identity σ = Λÿ - u."""
    rng = np.random.default_rng(42)
    b = 3
    F = rng.normal(size=(b, b)) + 3 * np.eye(b)
    M_r = random_spd(rng, b)
    dM = 0.1 * rng.normal(size=(b, b))
    dC = rng.normal(size=(b, b))
    w, eta, dg, varpi, u = (rng.normal(size=b) for _ in range(5))
    # the nominal C_r η + g_r of feedback (11) cancels the same terms of the plant (36)
    eta_dot = np.linalg.solve(M_r + dM, M_r @ np.linalg.solve(F, u - w) - dC @ eta - dg + varpi)
    y_ddot = w + F @ eta_dot
    sigma = sigma_from_uncertainty(F, M_r, dM, w, dC, eta, dg, varpi)
    Lam = lambda_matrix(F, M_r, dM)
    np.testing.assert_allclose(Lam @ y_ddot - u, sigma, rtol=1e-10, atol=1e-12)
    assert sigma_e(Lam, y_ddot, u, np.zeros(b)) == pytest.approx(sigma)


def test_uncertainty_ratio_is_frobenius_norm() -> None:
    rng = np.random.default_rng(3)
    F = rng.normal(size=(2, 2)) + 2 * np.eye(2)
    M_r = random_spd(rng, 2)
    dM = 0.1 * random_spd(rng, 2)
    X = F @ np.linalg.inv(M_r) @ dM @ np.linalg.inv(F)
    assert uncertainty_ratio(F, M_r, dM) == pytest.approx(np.sqrt(np.sum(X**2)), rel=1e-12)
    np.testing.assert_allclose(lambda_matrix(F, M_r, dM), np.eye(2) + X, rtol=1e-12)


def test_no_uncertainty_gives_identity_and_sqrt2_norm() -> None:
    """Property (i): ‖Λ‖ ≈ √2 for Λ ≈ I, so the norm is not squared."""
    F = np.array([[1.0, 0.3], [0.0, 2.0]])
    M_r = np.diag([5.0, 2.0])
    assert uncertainty_ratio(F, M_r, np.zeros((2, 2))) == 0.0
    Lam = lambda_matrix(F, M_r, np.zeros((2, 2)))
    np.testing.assert_array_equal(Lam, np.eye(2))
    assert np.linalg.norm(Lam) == pytest.approx(math.sqrt(2.0))


def test_sigma_e_without_uncertainty_is_zero() -> None:
    acc = np.array([0.3, -1.0])
    np.testing.assert_allclose(sigma_e(np.eye(2), acc, acc, [5.0, 6.0]), 0.0)


def test_assumption_margins() -> None:
    margins = assumption_margins(0.1, 0.25, 0.31, 1.0)
    assert isinstance(margins, AssumptionMargins)
    assert margins.eps1_margin == pytest.approx(0.21)
    assert margins.eps2_margin == pytest.approx(0.75)
    assert assumption_margins(0.5, 2.0, 0.31, 1.0) == pytest.approx((-0.19, -1.0))


@pytest.mark.parametrize(
    ("args", "field", "allowed"),
    [
        ((-0.1, 0.2, 0.31, 1.0), "ratio", "0 <= ratio < inf"),
        ((np.nan, 0.2, 0.31, 1.0), "ratio", "0 <= ratio < inf"),
        ((0.1, -0.2, 0.31, 1.0), "sigma_e_norm", "0 <= sigma_e_norm < inf"),
        ((0.1, 0.2, 0.0, 1.0), "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ((0.1, 0.2, 0.45, 1.0), "eps1", "0 < eps1 < 1/(1+sqrt(2))"),
        ((0.1, 0.2, 0.31, 0.0), "eps2", "0 < eps2 < inf"),
    ],
)
def test_margin_validation(args: tuple, field: str, allowed: str) -> None:
    with pytest.raises(ValidationError) as info:
        assumption_margins(*args)
    assert info.value.field == field
    assert allowed in str(info.value)


def test_matrix_validation() -> None:
    good = np.eye(2)
    vec = np.ones(2)
    cases = [
        (lambda: uncertainty_ratio(np.ones((2, 3)), good, good), "F", "square matrix"),
        (lambda: uncertainty_ratio(good, np.eye(3), good), "M_r", "(2, 2)"),
        (lambda: lambda_matrix(good, good, [[np.nan, 0], [0, 0]]), "delta_M_r", "finite"),
        (lambda: sigma_e(np.ones((2, 3)), vec, vec, vec), "Lambda", "square matrix"),
        (lambda: sigma_e(good, np.ones(3), vec, vec), "y_ddot", "(2,)"),
        (lambda: sigma_e(good, vec, np.ones(1), vec), "u", "(2,)"),
        (lambda: sigma_e(good, vec, vec, [np.inf, 0]), "y_ddot_d", "finite"),
        (
            lambda: sigma_from_uncertainty(good, good, good, vec, np.eye(3), vec, vec, vec),
            "delta_C_r",
            "(2, 2)",
        ),
        (lambda: sigma_from_uncertainty(good, good, good, [1.0], good, vec, vec, vec), "w", "(2,)"),
        (
            lambda: sigma_from_uncertainty(good, good, good, vec, good, [1.0], vec, vec),
            "eta",
            "(2,)",
        ),
        (
            lambda: sigma_from_uncertainty(good, good, good, vec, good, vec, [1.0], vec),
            "delta_g_r",
            "(2,)",
        ),
        (
            lambda: sigma_from_uncertainty(good, good, good, vec, good, vec, vec, [1.0]),
            "varpi_r",
            "(2,)",
        ),
    ]
    for call, field, fragment in cases:
        with pytest.raises(ValidationError) as info:
            call()
        assert info.value.field == field, field
        assert fragment in str(info.value)


def test_singular_matrices() -> None:
    singular = np.array([[1.0, 2.0], [2.0, 4.0]])
    vec = np.ones(2)
    with pytest.raises(SingularityError, match="decoupling matrix F"):
        uncertainty_ratio(singular, np.eye(2), np.eye(2))
    with pytest.raises(SingularityError, match="reduced mass matrix M_r"):
        lambda_matrix(np.eye(2), singular, np.eye(2))
    with pytest.raises(SingularityError, match="decoupling matrix F"):
        sigma_from_uncertainty(singular, np.eye(2), np.eye(2), vec, np.eye(2), vec, vec, vec)
