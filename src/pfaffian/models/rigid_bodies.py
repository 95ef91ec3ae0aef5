"""Mass matrices of rigid-body models written with ``sympy.physics.mechanics`` vectors.

M̂_ij = Σ_b m_b v_b,i·v_b,j + ω_b,i·I_b·ω_b,j over the partial velocities v_b,i = ∂v_b/∂q̇_i
and ω_b,i = ∂ω_b/∂q̇_i (Kane): the Hessian of the kinetic energy in the velocities, formed
without expanding T (which costs minutes on a bicycle), and symmetric by construction.
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp
from sympy.physics.mechanics import ReferenceFrame, RigidBody, dynamicsymbols
from sympy.physics.vector import partial_velocity


def partial_velocity_mass_matrix(
    frame: ReferenceFrame, bodies: Sequence[RigidBody], coordinates: Sequence[sp.Function]
) -> sp.Matrix:
    """M̂(q) of rigid bodies whose velocities are written in the rates q'(t).

    Parameters
    ----------
    frame : ReferenceFrame
        The inertial frame.
    bodies : sequence of RigidBody
        The bodies (mass, central inertia, mass centre velocity and angular velocity defined
        in ``frame``).
    coordinates : sequence of dynamicsymbols
        The coordinates q(t).

    Returns
    -------
    sympy.Matrix
        The symmetric n×n mass matrix, in q(t).
    """
    rates = [q.diff(dynamicsymbols._t) for q in coordinates]
    n = len(rates)
    M = sp.zeros(n, n)
    for body in bodies:
        linear = partial_velocity([body.masscenter.vel(frame)], rates, frame)[0]
        angular = partial_velocity([body.frame.ang_vel_in(frame)], rates, frame)[0]
        for i in range(n):
            for j in range(i, n):
                M[i, j] += body.mass * linear[i].dot(linear[j]) + angular[i].dot(
                    body.central_inertia.dot(angular[j])
                )
    for i in range(n):
        for j in range(i):
            M[i, j] = M[j, i]
    return M


def plain(expression: object, coordinates: Sequence[sp.Function], names: Sequence[str]) -> sp.Expr:
    """Replace q(t), q'(t) by real symbols ``<name>``, ``<name>_dot``.

    Parameters
    ----------
    expression : sympy expression or matrix
        In the dynamicsymbols.
    coordinates : sequence of dynamicsymbols
        q(t).
    names : sequence of str
        The plain names, one per coordinate.

    Returns
    -------
    sympy expression or matrix
        The same in plain symbols.
    """
    t = dynamicsymbols._t
    rates = {
        q.diff(t): sp.Symbol(f"{n}_dot", real=True) for q, n in zip(coordinates, names, strict=True)
    }
    positions = {q: sp.Symbol(n, real=True) for q, n in zip(coordinates, names, strict=True)}
    return sp.sympify(expression).xreplace(rates).xreplace(positions)
