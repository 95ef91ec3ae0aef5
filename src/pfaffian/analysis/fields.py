"""Symbolic Lie derivatives of functions, vector fields and covector fields.

* :func:`lie_derivative` – L_v φ = (∂φ/∂x) v of a function (eqs 19–20);
* :func:`bracket` – [f, g] = (∂g/∂x) f − (∂f/∂x) g (eq. 14), skipping zero components and
  variables an entry does not depend on (the same result as
  :func:`pfaffian.mechanics.lie.lie_bracket`, much faster for the rover's drift whose
  velocity rows have ~10⁴ operations while most other rows are zero or small);
* :func:`covector_lie_derivative` – L_f ω = (∂ωᵀ/∂x f)ᵀ + ω ∂f/∂x (eq. 91).

For an exact covector ω = dφ, L_f dφ = d(L_f φ); the observability analysis uses this to work
with functions (small) instead of covectors (n times larger).
"""

from __future__ import annotations

from collections.abc import Sequence

import sympy as sp


def lie_derivative(phi: sp.Expr, v: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Expr:
    """Lie derivative of a function along a vector field, L_v φ = Σᵢ (∂φ/∂xᵢ) vᵢ.

    Parameters
    ----------
    phi : sympy.Expr
        The function φ(x).
    v : sympy.MatrixBase
        Column vector field over ``coordinates``.
    coordinates : sequence of sympy.Symbol
        The coordinates x.

    Returns
    -------
    sympy.Expr
        L_v φ (exactly ``0`` when φ does not depend on any coordinate along which v is
        non-zero).
    """
    phi = sp.sympify(phi)
    free = phi.free_symbols
    terms = [
        sp.diff(phi, x) * vi
        for x, vi in zip(coordinates, sp.Matrix(v), strict=True)
        if vi != 0 and x in free
    ]
    return sp.Add(*terms) if terms else sp.S.Zero


def bracket(f: sp.MatrixBase, g: sp.MatrixBase, coordinates: Sequence[sp.Symbol]) -> sp.Matrix:
    """Lie bracket [f, g] = (∂g/∂x) f − (∂f/∂x) g of two vector fields (eq. 14).

    Parameters
    ----------
    f, g : sympy.MatrixBase
        Column vector fields over ``coordinates``.
    coordinates : sequence of sympy.Symbol
        The coordinates x.

    Returns
    -------
    sympy.Matrix
        The bracket.
    """
    f = sp.Matrix(f)
    g = sp.Matrix(g)
    return sp.Matrix(
        [lie_derivative(g[i], f, coordinates) - lie_derivative(f[i], g, coordinates)
         for i in range(f.rows)]
    )  # fmt: skip


def covector_lie_derivative(
    omega: sp.MatrixBase, f: sp.MatrixBase, coordinates: Sequence[sp.Symbol]
) -> sp.Matrix:
    """Lie derivative of a covector field along a vector field, eq. (91).

    L_f ω = (∂ωᵀ/∂x f)ᵀ + ω (∂f/∂x), with ω a row. For ω = dφ this is d(L_f φ).

    Parameters
    ----------
    omega : sympy.MatrixBase
        Row covector field ω(x), shape 1×n.
    f : sympy.MatrixBase
        Column vector field f(x), shape n×1.
    coordinates : sequence of sympy.Symbol
        The coordinates x.

    Returns
    -------
    sympy.Matrix
        The row covector L_f ω.
    """
    x = sp.Matrix(coordinates)
    omega = sp.Matrix(omega).reshape(1, len(coordinates))
    f = sp.Matrix(f)
    return (omega.T.jacobian(x) * f).T + omega * f.jacobian(x)
