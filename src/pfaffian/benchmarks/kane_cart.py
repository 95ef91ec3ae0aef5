"""Kane & Levinson's cart: a two-wheeled vehicle on an inclined plane, in Kane form.

Kane & Levinson (1985), *Dynamics: Theory and Applications*, Exercises 8.12 and 8.17 (built
the same way in sympy's ``test_kane2.py``, ``test_non_central_inertia``): a body A carries
two wheels B and C (radius R, on a common axle at ±b along A.z) that roll without slipping on
a plane P inclined by θ. Coordinates: q1, the rotation of A about the plane's normal P.x, and
the wheel angles q2, q3; the position of A on the plane is ignorable and has no coordinate.
Speeds: u1 (A's rotation rate), u2 (the speed of the axle's midpoint D along A.y, with no
coordinate), the wheel rates u4, u5 (dependent: no slip of the wheels' contact points along
A.y), and the auxiliary u3 (a rotation about A.z, the axle, which the ground forbids; it serves
only to bring the contact forces into evidence).

The published generalized inertia forces (Kane & Levinson's answer to 8.12, with mass
centres A* at a A.y and B*, C* at ±b A.z) are

    F̃1* = −(I_A + 2 J b²/R² + 2 K + m_A a² + 2 m_B b²) u̇1 − m_A a u1 u2,
    F̃2* = −(m_A + 2 m_B + 2 J/R²) u̇2 + m_A a u1²,

so the reduced model of eq. (8) has M_r = diag(·,·) and C_r η = [m_A a u1 u2, −m_A a u1²].
Gravity −M g F.x acts at the system's mass centre S* = D + e A.y (M = m_A + 2 m_B,
e = m_A a / M), and a force Q2 A.y + Q3 A.z at Q = D + f A.y − R A.x; their generalized
active forces, from the partial velocities v_S*,1 = e A.z, v_S*,2 = A.y, v_Q,1 = f A.z,
v_Q,2 = A.y and A.y·F.x = −sin θ sin q1, A.z·F.x = −sin θ cos q1, are

    F1 = M g e sin θ cos q1 + f Q3,   F2 = M g sin θ sin q1 + Q2,

so g_r = −[M g e sin θ cos q1, M g sin θ sin q1] and B_r = [[0, f], [1, 0]] for τ = [Q2, Q3].
"""

from __future__ import annotations

from typing import Any

import numpy as np
import sympy as sp
from sympy.physics.mechanics import Point, ReferenceFrame, RigidBody, dot, dynamicsymbols, inertia

from pfaffian.interop.kane_mechanics import from_kane
from pfaffian.mechanics.implicit import ImplicitReduction

NAMES = "a b R e f theta m_A m_B I_A J K M g I_A22 I_A23 I_A33 Q_2 Q_3"
a, b, R, e, f, theta, m_A, m_B, I_A, J, K, M, g, I_A22, I_A23, I_A33, Q2, Q3 = sp.symbols(NAMES)
_m_A, _m_B, _a = 8.0, 1.5, 0.12
#: Lengths m, angle rad, masses kg, inertias kg·m², gravity m/s² (I_A22, I_A23, I_A33 do not
#: enter the motion); M and e make S* the mass centre of A, B and C.
PARAMETERS: dict[sp.Symbol, float] = {
    a: _a, b: 0.25, R: 0.15, f: 0.3, theta: 0.2, m_A: _m_A, m_B: _m_B,
    I_A: 0.4, J: 0.02, K: 0.011, g: 9.81, I_A22: 0.3, I_A23: 0.01, I_A33: 0.35,
    M: _m_A + 2 * _m_B, e: _m_A * _a / (_m_A + 2 * _m_B),
}  # fmt: skip


def cart_model() -> dict[str, Any]:
    """The cart as ``KanesMethod`` receives it (sympy's ``test_non_central_inertia``).

    Returns
    -------
    dict
        Keyword arguments of :func:`pfaffian.interop.kane_mechanics.from_kane`.
    """
    q1, q2, q3 = dynamicsymbols("q1:4")
    q1d, q2d, q3d = dynamicsymbols("q1:4", level=1)
    u1, u2, u3, u4, u5 = dynamicsymbols("u1:6")
    F = ReferenceFrame("F")
    P = F.orientnew("P", "axis", [-theta, F.y])
    A = P.orientnew("A", "axis", [q1, P.x])
    A.set_ang_vel(F, u1 * A.x + u3 * A.z)
    B = A.orientnew("B", "axis", [q2, A.z])
    C = A.orientnew("C", "axis", [q3, A.z])
    B.set_ang_vel(A, u4 * A.z)
    C.set_ang_vel(A, u5 * A.z)
    pD = Point("D")
    pD.set_vel(A, 0)
    pD.set_vel(F, u2 * A.y)  # the wheels roll: u3 does not move D
    pS_star = pD.locatenew("S*", e * A.y)
    pQ = pD.locatenew("Q", f * A.y - R * A.x)
    pA_star = pD.locatenew("A*", a * A.y)
    pB_star = pD.locatenew("B*", b * A.z)
    pC_star = pD.locatenew("C*", -b * A.z)
    for point in (pS_star, pQ, pA_star, pB_star, pC_star):
        point.v2pt_theory(pD, F, A)
    pB_hat = pB_star.locatenew("B^", -R * A.x)
    pC_hat = pC_star.locatenew("C^", -R * A.x)
    pB_hat.v2pt_theory(pB_star, F, B)
    pC_hat.v2pt_theory(pC_star, F, C)
    bodies = [
        RigidBody("rbA", pA_star, A, m_A, (inertia(A, I_A, I_A22, I_A33, 0, I_A23, 0), pA_star)),
        RigidBody("rbB", pB_star, B, m_B, (inertia(B, K, K, J), pB_star)),
        RigidBody("rbC", pC_star, C, m_B, (inertia(C, K, K, J), pC_star)),
    ]
    return {
        "frame": F,
        "bodies": bodies,
        "loads": [(pS_star, -M * g * F.x), (pQ, Q2 * A.y + Q3 * A.z)],
        "q_ind": [q1, q2, q3],
        "u_ind": [u1, u2],
        "kd_eqs": [q1d - u1, q2d - u4, q3d - u5],
        "u_dependent": [u4, u5],
        "velocity_constraints": [dot(p.vel(F), A.y) for p in (pB_hat, pC_hat)],
        "u_auxiliary": [u3],
        "inputs": [Q2, Q3],
        "parameters": PARAMETERS,
        "name": "Kane & Levinson cart",
    }


def cart_reduction() -> ImplicitReduction:
    """The cart reduced by the core: x = [q1, q2, q3, u1, u2], τ = [Q2, Q3] (N)."""
    return from_kane(**cart_model())


def published_terms(q1: float, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M_r, C_r η + g_r and B_r from Kane & Levinson's answer (module docstring).

    Parameters
    ----------
    q1 : float
        Rotation of A on the plane, rad.
    u : numpy.ndarray
        [u1 (rad/s), u2 (m/s)].

    Returns
    -------
    tuple of numpy.ndarray
        ``(M_r, bias, B_r)`` in kg·m², kg·m, kg and N·m, N.
    """
    p = {str(k): v for k, v in PARAMETERS.items()}
    mass = np.diag(
        [
            p["I_A"] + 2 * p["J"] * p["b"] ** 2 / p["R"] ** 2 + 2 * p["K"]
            + p["m_A"] * p["a"] ** 2 + 2 * p["m_B"] * p["b"] ** 2,
            p["m_A"] + 2 * p["m_B"] + 2 * p["J"] / p["R"] ** 2,
        ]
    )  # fmt: skip
    weight = p["M"] * p["g"] * np.sin(p["theta"])
    coupling = p["m_A"] * p["a"]
    bias = np.array(
        [
            coupling * u[0] * u[1] - weight * p["e"] * np.cos(q1),
            -coupling * u[0] ** 2 - weight * np.sin(q1),
        ]
    )
    return mass, bias, np.array([[0.0, p["f"]], [1.0, 0.0]])


def cart_agreement(points: int = 20, seed: int = 5) -> dict[str, float]:
    """Largest deviation of the core's reduced cart from the published terms.

    Parameters
    ----------
    points : int, optional
        Number of random states (q1, q2, q3 in (−π, π), u1, u2 in (−2, 2)).
    seed : int, optional
        Seed of the states.

    Returns
    -------
    dict
        ``"M_r"``, ``"C_r eta + g_r"`` and ``"B_r"`` → largest absolute deviation.
    """
    model = cart_reduction()
    rng = np.random.default_rng(seed)
    errors = {"M_r": 0.0, "C_r eta + g_r": 0.0, "B_r": 0.0}
    for _ in range(points):
        q = rng.uniform(-np.pi, np.pi, model.n)
        eta = rng.uniform(-2.0, 2.0, model.n_eta)
        M_r, bias, B_r, _ = model.reduced_terms(model.full_coordinates(q), eta)
        published = published_terms(q[0], eta)
        for key, mine, theirs in zip(errors, (M_r, bias, B_r), published, strict=True):
            errors[key] = max(errors[key], float(np.max(np.abs(mine - theirs))))
    return errors
