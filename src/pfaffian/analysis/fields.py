"""Symbolic Lie derivatives of functions, vector fields and covector fields.

* :func:`covector_lie_derivative` – L_f ω = (∂ωᵀ/∂x f)ᵀ + ω ∂f/∂x (eq. 91).

Lie derivatives of functions and brackets of vector fields are the core's
(:func:`pfaffian.mechanics.lie.lie_derivative`, :func:`pfaffian.mechanics.lie.lie_bracket`),
which skip zero components and variables an entry does not depend on.

For an exact covector ω = dφ, L_f dφ = d(L_f φ); the observability analysis uses this to work
with functions (small) instead of covectors (n times larger).
"""

from __future__ import annotations

import sympy as sp

from pfaffian.mechanics.lie import Coordinates, TotalDerivative


def covector_lie_derivative(
    omega: sp.MatrixBase, f: sp.MatrixBase, coordinates: Coordinates
) -> sp.Matrix:
    """Lie derivative of a covector field along a vector field, eq. (91).

    L_f ω = (∂ωᵀ/∂x f)ᵀ + ω (∂f/∂x), with ω a row. For ω = dφ this is d(L_f φ).

    Parameters
    ----------
    omega : sympy.MatrixBase
        Row covector field ω(x), shape 1×n.
    f : sympy.MatrixBase
        Column vector field f(x), shape n×1.
    coordinates : TotalDerivative or sequence of sympy.Symbol
        The coordinates x (total derivatives through dependent coordinates).

    Returns
    -------
    sympy.Matrix
        The row covector L_f ω.
    """
    x = TotalDerivative.of(coordinates)
    omega = sp.Matrix(omega).reshape(1, len(x.coordinates))
    f = sp.Matrix(f)
    return (x.jacobian(omega.T) * f).T + omega * x.jacobian(f)
