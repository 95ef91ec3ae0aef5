"""Chaplygin sleigh against sympy.physics.mechanics (issue 2, test 2).

LagrangesMethod with the knife-edge row as a nonholonomic constraint is an independent
derivation (Lagrange multipliers, no null-space reduction); its accelerations must agree with
q̈ = Ṅη + Nη̇ of the reduced model at random states and inputs to 1e-9.
"""

import numpy as np
import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, dynamicsymbols

from pfaffian.models.chaplygin_sleigh import I_c, a, chaplygin_sleigh_system, m


def lagrange_accelerations(parameters):
    x, y, th = dynamicsymbols("x y theta")
    F_, T_ = sp.symbols("F T")
    xd, yd, thd = (s.diff() for s in (x, y, th))
    v_cm = sp.Matrix([xd - a * thd * sp.sin(th), yd + a * thd * sp.cos(th)])
    L = (m * (v_cm.T * v_cm)[0, 0] + I_c * thd**2) / 2
    # generalized forces of a forward force F at the contact point and a yaw torque T
    forces = [F_ * sp.cos(th), F_ * sp.sin(th), T_]
    method = LagrangesMethod(L, [x, y, th], nonhol_coneqs=[-sp.sin(th) * xd + sp.cos(th) * yd])
    method.form_lagranges_equations()
    M = method.mass_matrix_full  # rows: 3 kinematic, 3 dynamic, 1 constraint
    rhs = method.forcing_full + sp.Matrix([0, 0, 0, *forces, 0])
    solution = M.LUsolve(rhs)
    qdd = solution[3:6, 0]
    symbols = [th, xd, yd, thd, F_, T_]
    plain = sp.symbols("th xd yd thd F T")
    qdd = qdd.xreplace(dict(zip(symbols, plain, strict=True))).xreplace(parameters)
    return sp.lambdify(plain, qdd)


def test_accelerations_agree_with_sympy_mechanics(sleigh):
    system = chaplygin_sleigh_system()
    reference = lagrange_accelerations(system.parameters)
    model = sleigh.numeric()
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(20):
        q = np.array([0.0, 0.0, rng.uniform(-3, 3)])
        eta = rng.uniform(-2, 2, 2)
        tau = rng.uniform(-5, 5, 2)
        eta_dot = np.linalg.solve(model.M_r(q), model.B_r(q) @ tau - model.bias(q, eta))
        N = model.N(q)
        theta_dot = eta[1]
        N_dot = np.array([[-np.sin(q[2]), 0], [np.cos(q[2]), 0], [0, 0]]) * theta_dot
        qdd_ours = N_dot @ eta + N @ eta_dot
        qd = N @ eta
        qdd_ref = np.array(reference(q[2], qd[0], qd[1], qd[2], tau[0], tau[1]), float).ravel()
        worst = max(worst, np.max(np.abs(qdd_ours - qdd_ref)))
    assert worst < 1e-9, worst
