"""Monitors of the assumptions of Theorem 1: Assumption 9 (eq. 43) and Assumption 11 (eq. 45).

**Where Λ and σ come from.** The true reduced dynamics, eqs. (35)–(40), are

.. math::  (M_r+\\Delta M_r)\\dot\\eta + (C_r+\\Delta C_r)\\eta + g_r + \\Delta g_r - \\varpi_r
           = B_r\\tau .

The controller applies the nominal feedbacks (11) and (25),
:math:`B_r\\tau = C_r\\eta + g_r + M_r\\mu`, :math:`\\mu = F^{-1}(u - w)`, and the output obeys
:math:`\\ddot y = w + F\\dot\\eta` (eq. 24, with :math:`w = \\dot F\\eta`). Substituting
:math:`\\dot\\eta = F^{-1}(\\ddot y - w)`:

.. math::  (M_r+\\Delta M_r)F^{-1}(\\ddot y - w) = M_r F^{-1}(u - w)
           - \\Delta C_r\\eta - \\Delta g_r + \\varpi_r .

Multiplying by :math:`F M_r^{-1}` and writing :math:`\\Lambda = I + F M_r^{-1}\\Delta M_r F^{-1}`
(eq. 43) gives :math:`\\Lambda(\\ddot y - w) = u - w + F M_r^{-1}(-\\Delta C_r\\eta - \\Delta g_r
+ \\varpi_r)`, i.e. :math:`\\Lambda\\ddot y = u + \\sigma` with

.. math::  \\sigma = F M_r^{-1}\\left(\\Delta M_r F^{-1} w - \\Delta C_r\\eta - \\Delta g_r
           + \\varpi_r\\right), \\qquad \\eta = F^{-1}\\dot y .

This is eq. (44): since :math:`\\tfrac{d}{dt}F^{-1} = -F^{-1}\\dot F F^{-1}`,
:math:`F^{-1}w = F^{-1}\\dot F F^{-1}\\dot y = -(\\tfrac{d}{dt}F^{-1})\\dot y
= -\\sum_j \\tfrac{\\partial F^{-1}_j}{\\partial q} N F^{-1}\\dot y\\,\\dot y_j`, the sum of
eq. (41). Hence eq. (42), :math:`\\ddot y = \\Lambda^{-1}(u + \\sigma)`, and the exact identity
:math:`\\sigma = \\Lambda\\ddot y - u`. With :math:`v = u - \\ddot y_d` and
:math:`e = y - y_d`, :math:`\\ddot e = \\Lambda^{-1}(v + \\sigma_e)` (eq. 45) holds exactly for
:math:`\\sigma_e = \\sigma + (I - \\Lambda)\\ddot y_d`.

**Norms.** The paper's "square Frobenius norm" is the Frobenius norm of a square matrix, not
its square: property (i) of the proof of Theorem 1, :math:`\\sqrt2 - \\epsilon_1 < \\|\\Lambda\\|
< \\sqrt2 + \\epsilon_1`, is the triangle inequality around :math:`\\|I_2\\|_F = \\sqrt 2`
(the squared norm of :math:`I_2` would be 2). Vectors use the Euclidean norm.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

import pfaffian.checks as check
from pfaffian.control import _validation as bounds

__all__ = [
    "AssumptionMargins",
    "assumption_margins",
    "lambda_matrix",
    "sigma_e",
    "sigma_from_uncertainty",
    "uncertainty_ratio",
]


def _validated_mass_terms(
    F: object, M_r: object, delta_M_r: object
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Validate F, M_r, ΔM_r (square, common size, finite) and check F, M_r invertible."""
    F_arr = check.square_matrix(F, "F")
    size = F_arr.shape[0]
    M = check.square_matrix(M_r, "M_r", size)
    dM = check.square_matrix(delta_M_r, "delta_M_r", size)
    bounds.check_invertible(F_arr, "decoupling matrix F")
    bounds.check_invertible(M, "reduced mass matrix M_r")
    return F_arr, M, dM


def _uncertainty_term(F: object, M_r: object, delta_M_r: object) -> np.ndarray:
    """Return :math:`F M_r^{-1}\\Delta M_r F^{-1}` after validation and singularity checks."""
    F_arr, M, dM = _validated_mass_terms(F, M_r, delta_M_r)
    left = F_arr @ np.linalg.solve(M, dM)
    return np.linalg.solve(F_arr.T, left.T).T


def uncertainty_ratio(F: object, M_r: object, delta_M_r: object) -> float:
    """Return the Assumption 9 quantity :math:`\\|F M_r^{-1} \\Delta M_r F^{-1}\\|_F`.

    Parameters
    ----------
    F : array_like, shape (b, b)
        Decoupling matrix of eq. (23) (square by Assumption 4, ``b = n - m``).
    M_r : array_like, shape (b, b)
        Nominal reduced mass matrix of eq. (8).
    delta_M_r : array_like, shape (b, b)
        Mass-matrix uncertainty :math:`\\Delta M_r` of eq. (38), same units as ``M_r``.

    Returns
    -------
    float
        The Frobenius norm (dimensionless); Assumption 9 requires it below
        :math:`\\epsilon_1 < 1/(1+\\sqrt2)`.

    Raises
    ------
    ValidationError
        If a matrix is not finite and square of the common size.
    SingularityError
        If ``F`` or ``M_r`` is numerically singular.
    """
    return float(np.linalg.norm(_uncertainty_term(F, M_r, delta_M_r), "fro"))


def lambda_matrix(F: object, M_r: object, delta_M_r: object) -> np.ndarray:
    """Return :math:`\\Lambda = I + F M_r^{-1}\\Delta M_r F^{-1}` of eq. (43).

    Parameters
    ----------
    F : array_like, shape (b, b)
        Decoupling matrix of eq. (23).
    M_r : array_like, shape (b, b)
        Nominal reduced mass matrix of eq. (8).
    delta_M_r : array_like, shape (b, b)
        Mass-matrix uncertainty of eq. (38).

    Returns
    -------
    numpy.ndarray, shape (b, b)
        :math:`\\Lambda` (dimensionless).

    Raises
    ------
    ValidationError
        If a matrix is not finite and square of the common size.
    SingularityError
        If ``F`` or ``M_r`` is numerically singular.
    """
    term = _uncertainty_term(F, M_r, delta_M_r)
    Lambda: np.ndarray = np.eye(term.shape[0]) + term
    return Lambda


def sigma_e(Lambda: object, y_ddot: object, u: object, y_ddot_d: object) -> np.ndarray:
    """Return the lumped uncertainty :math:`\\sigma_e` of eq. (45) from measured signals.

    Uses the exact identities :math:`\\sigma = \\Lambda\\ddot y - u` (eq. 42, derived in the
    module docstring) and :math:`\\sigma_e = \\sigma + (I - \\Lambda)\\ddot y_d`, so that
    :math:`\\ddot e = \\Lambda^{-1}(v + \\sigma_e)` with :math:`v = u - \\ddot y_d`.

    Parameters
    ----------
    Lambda : array_like, shape (b, b)
        :math:`\\Lambda` of eq. (43), e.g. from :func:`lambda_matrix`.
    y_ddot : array_like, shape (b,)
        True output acceleration :math:`\\ddot y`, output unit/s².
    u : array_like, shape (b,)
        Linearized input :math:`u` applied through eq. (25), output unit/s².
    y_ddot_d : array_like, shape (b,)
        Desired output acceleration :math:`\\ddot y_d`, output unit/s².

    Returns
    -------
    numpy.ndarray, shape (b,)
        :math:`\\sigma_e`, output unit/s²; Assumption 11 requires
        :math:`\\|\\sigma_e\\|_2 < \\epsilon_2`.

    Raises
    ------
    ValidationError
        If the shapes do not match or an entry is not finite.
    """
    L = check.square_matrix(Lambda, "Lambda")
    size = L.shape[0]
    acc = check.vector(y_ddot, "y_ddot", size)
    u_arr = check.vector(u, "u", size)
    acc_d = check.vector(y_ddot_d, "y_ddot_d", size)
    sigma: np.ndarray = L @ acc - u_arr + acc_d - L @ acc_d
    return sigma


def sigma_from_uncertainty(
    F: object,
    M_r: object,
    delta_M_r: object,
    w: object,
    delta_C_r: object,
    eta: object,
    delta_g_r: object,
    varpi_r: object,
) -> np.ndarray:
    """Return :math:`\\sigma` of eq. (44) from the model uncertainties.

    Evaluates the algebraically equivalent form derived in the module docstring,
    :math:`\\sigma = F M_r^{-1}(\\Delta M_r F^{-1} w - \\Delta C_r\\eta - \\Delta g_r + \\varpi_r)`,
    which avoids the derivative of :math:`F^{-1}` in eq. (44).

    Parameters
    ----------
    F : array_like, shape (b, b)
        Decoupling matrix of eq. (23).
    M_r : array_like, shape (b, b)
        Nominal reduced mass matrix of eq. (8).
    delta_M_r : array_like, shape (b, b)
        :math:`\\Delta M_r` of eq. (38).
    w : array_like, shape (b,)
        Drift term :math:`w` of eq. (24), output unit/s².
    delta_C_r : array_like, shape (b, b)
        :math:`\\Delta C_r` of eq. (39).
    eta : array_like, shape (b,)
        Quasi-velocities :math:`\\eta` (eq. 41: :math:`\\eta = F^{-1}\\dot y`).
    delta_g_r : array_like, shape (b,)
        :math:`\\Delta g_r` of eq. (40), generalized-force unit.
    varpi_r : array_like, shape (b,)
        Reduced disturbance :math:`\\varpi_r` of eq. (40), generalized-force unit.

    Returns
    -------
    numpy.ndarray, shape (b,)
        :math:`\\sigma`, output unit/s².

    Raises
    ------
    ValidationError
        If the shapes do not match or an entry is not finite.
    SingularityError
        If ``F`` or ``M_r`` is numerically singular.
    """
    F_arr, M, dM = _validated_mass_terms(F, M_r, delta_M_r)
    size = F_arr.shape[0]
    dC = check.square_matrix(delta_C_r, "delta_C_r", size)
    w_arr = check.vector(w, "w", size)
    eta_arr = check.vector(eta, "eta", size)
    dg = check.vector(delta_g_r, "delta_g_r", size)
    dist = check.vector(varpi_r, "varpi_r", size)
    force = dM @ np.linalg.solve(F_arr, w_arr) - dC @ eta_arr - dg + dist
    return F_arr @ np.linalg.solve(M, force)


class AssumptionMargins(NamedTuple):
    """Margins of Assumptions 9 and 11; both must be positive for Theorem 1 to apply.

    Parameters
    ----------
    eps1_margin : float
        :math:`\\epsilon_1 - \\|F M_r^{-1}\\Delta M_r F^{-1}\\|_F` (dimensionless).
    eps2_margin : float
        :math:`\\epsilon_2 - \\|\\sigma_e\\|_2`, output unit/s².
    """

    eps1_margin: float
    eps2_margin: float


def assumption_margins(
    ratio: float, sigma_e_norm: float, eps1: float, eps2: float
) -> AssumptionMargins:
    """Return the margins of Assumption 9 (eq. 43) and Assumption 11 (eq. 45).

    Parameters
    ----------
    ratio : float
        :math:`\\|F M_r^{-1}\\Delta M_r F^{-1}\\|_F` from :func:`uncertainty_ratio`;
        ``ratio >= 0``.
    sigma_e_norm : float
        :math:`\\|\\sigma_e\\|_2` from :func:`sigma_e`, output unit/s²; ``>= 0``.
    eps1 : float
        Bound of Assumption 9; ``0 < eps1 < 1/(1+sqrt(2))``.
    eps2 : float
        Bound of Assumption 11, output unit/s²; ``eps2 > 0``.

    Returns
    -------
    AssumptionMargins
        ``(eps1 - ratio, eps2 - sigma_e_norm)``; a negative entry means the assumption is
        violated at that instant.

    Raises
    ------
    ValidationError
        If an argument is not finite or out of range.
    """
    ratio_val = check.nonnegative_scalar(ratio, "ratio", allowed="0 <= ratio < inf")
    norm_val = check.nonnegative_scalar(
        sigma_e_norm, "sigma_e_norm", allowed="0 <= sigma_e_norm < inf"
    )
    eps1_val = bounds.eps1_bound(eps1)
    eps2_val = bounds.eps2_bound(eps2)
    return AssumptionMargins(eps1_val - ratio_val, eps2_val - norm_val)
