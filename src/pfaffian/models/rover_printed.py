"""The rover's matrices exactly as printed in the paper, kept to check the derivation.

Nothing here is used to build the model: :mod:`pfaffian.models.rover` derives everything
from the kinetic energy and the wheel kinematics. The tests compare these printed forms with
the derived ones and ``docs/errata.md`` records where they differ. (N of eq. 86 is the one
printed matrix the model does use, as the user's choice of quasi-velocities; the core
verifies it, and the tests compare it with the N the core solves for.)
"""

from __future__ import annotations

import sympy as sp

from pfaffian.models import rover as rv
from pfaffian.models.rover import (
    L0,
    J_r,
    J_wy,
    J_wz,
    L,
    R_w,
    c,
    delta_p,
    delta_s,
    l,
    m_r,
    m_w,
    theta,
    x_cm,
    y_cm,
)  # fmt: skip

S, C = sp.sin, sp.cos


def printed_constraints() -> sp.Matrix:
    """Â of eq. (75), 9×11.

    Returns
    -------
    sympy.Matrix
        The printed constraint matrix.
    """
    dfA = sp.diff(rv.ackermann(delta_p), delta_p)
    rows = [
        [0, 0, 0, 0, 1, 0, 0, 0, 0, 0, -dfA],
        [-S(delta_p + theta), C(delta_p + theta), L * C(delta_p) + c * S(delta_p), *[0] * 8],
        [-S(theta), C(theta), *[0] * 9],
        [
            C(delta_p + theta),
            S(delta_p + theta),
            L * S(delta_p) - c * C(delta_p),
            *[0] * 6,
            -R_w,
            0,
        ],
        [C(delta_s + theta), S(delta_s + theta), L * S(delta_s) + c * C(delta_s), -R_w, *[0] * 7],
        [C(theta), S(theta), -c, 0, 0, -R_w, 0, 0, 0, 0, 0],
        [C(theta), S(theta), c, 0, 0, 0, -R_w, 0, 0, 0, 0],
        [C(theta), S(theta), -c, 0, 0, 0, 0, -R_w, 0, 0, 0],
        [C(theta), S(theta), c, 0, 0, 0, 0, 0, -R_w, 0, 0],
    ]
    return sp.Matrix(rows)


def printed_full_null_basis() -> sp.Matrix:
    """N̂ of eq. (78), 11×2 over q̂.

    Returns
    -------
    sympy.Matrix
        The printed basis of ker Â.
    """
    forward = R_w / L * (L * C(delta_p) + c * S(delta_p))
    N41 = S(delta_p) * (2 * c / L * C(delta_s) + S(delta_s)) + C(delta_p) * C(delta_s)
    N52 = L**2 / (2 * c**2 + L**2 - 2 * c**2 * C(2 * delta_p) + 2 * c * L * S(2 * delta_p))
    center = 2 * c / L * S(delta_p) + C(delta_p)
    return sp.Matrix(
        [
            [forward * C(theta), 0], [forward * S(theta), 0], [R_w / L * S(delta_p), 0],
            [N41, 0], [0, N52], [C(delta_p), 0], [center, 0], [C(delta_p), 0], [center, 0],
            [1, 0], [0, 1],
        ]
    )  # fmt: skip


def printed_jacobian() -> sp.Matrix:
    """J of eq. (85), 11×7 (nonzero entries as printed).

    Returns
    -------
    sympy.Matrix
        The printed Jacobian of ι_Q.
    """
    J = sp.zeros(11, 7)
    for i, j in [(1, 1), (2, 2), (4, 3), (6, 4), (7, 5), (8, 4), (9, 5), (10, 6), (11, 7)]:
        J[i - 1, j - 1] = 1
    J[2, 3] = -R_w / (2 * c)
    J[2, 4] = R_w / (2 * c)
    J[4, 6] = sp.diff(rv.ackermann(delta_p), delta_p)
    return J


def printed_output() -> sp.Matrix:
    """y of eq. (87) over q̂.

    Returns
    -------
    sympy.Matrix
        The printed look-ahead output.
    """
    x_b, y_b = rv.x_b, rv.y_b
    return sp.Matrix(
        [
            x_b + L * C(theta) - c * S(theta) + l * C(delta_p + theta),
            y_b + L * S(theta) + c * C(theta) + l * S(delta_p + theta),
        ]
    )


def printed_decoupling_matrix() -> sp.Matrix:
    """F of eq. (88) over q̂ (θ from eq. 83).

    Returns
    -------
    sympy.Matrix
        The printed decoupling matrix.
    """
    a = theta + delta_p
    return sp.Matrix(
        [
            [R_w / L * (L * C(a) - l * S(a) * S(delta_p)), -l * S(a)],
            [R_w / L * (L * S(a) + l * C(a) * S(delta_p)), l * C(a)],
        ]
    )


def printed_mass_matrix() -> sp.Matrix:
    """M̂ of Appendix II, 11×11 (with the unbalanced parenthesis of M̂₃₃ closed).

    Returns
    -------
    sympy.Matrix
        The printed mass matrix.
    """
    M = sp.zeros(11, 11)
    M[0, 0] = M[1, 1] = m_r + 6 * m_w
    M[0, 2] = M[2, 0] = (2 * (L0 - L) * m_w - x_cm * m_r) * S(theta) - y_cm * m_r * C(theta)
    M[1, 2] = M[2, 1] = 2 * m_w * (L - L0) * C(theta) + m_r * (x_cm * C(theta) - y_cm * S(theta))
    M[2, 2] = 6 * (m_w * c**2 + J_wz) + 2 * m_w * (L**2 + L0**2) + m_r * (x_cm**2 + y_cm**2) + J_r
    M[2, 4] = M[4, 2] = M[2, 10] = M[10, 2] = M[4, 4] = M[10, 10] = J_wz
    for k in (3, 5, 6, 7, 8, 9):
        M[k, k] = J_wy
    return M


def printed_coriolis_matrix() -> sp.Matrix:
    """Ĉ of Appendix II: (∂M̂/∂θ)θ̇ + [0₁₁ₓ₂, ½(q̂̇ᵀ ∂M̂/∂θ)ᵀ, 0₁₁ₓ₈]ᵀ.

    Returns
    -------
    sympy.Matrix
        The printed Coriolis matrix over (q̂, q̂̇).
    """
    M = printed_mass_matrix()
    qd = sp.Matrix(rv.FULL_VELOCITIES)
    dM = M.diff(theta)
    C_hat = dM * rv.FULL_VELOCITIES[2]
    C_hat[2, :] += (qd.T * dM) / 2
    return C_hat
