"""The control layer's own checks: the bounds of Assumptions 9 and 11, invertible gains.

The generic checks (numbers, vectors, matrices) are :mod:`pfaffian.checks`; ``vector`` is
named here too for the callers that still import it from this module.
"""

from __future__ import annotations

import math

import numpy as np

from pfaffian.checks import real_scalar, vector
from pfaffian.errors import SingularityError

__all__ = ["EPS1_MAX", "SINGULAR_COND", "check_invertible", "eps1_bound", "eps2_bound", "vector"]

#: A square matrix whose 2-norm condition number exceeds this is treated as singular.
SINGULAR_COND = 1e12

#: Upper bound of :math:`\epsilon_1` in Assumption 9: :math:`1/(1+\sqrt 2)`.
EPS1_MAX = 1.0 / (1.0 + math.sqrt(2.0))


def eps1_bound(value: object) -> float:
    """Validate :math:`\\epsilon_1` of Assumption 9: ``0 < eps1 < 1/(1+sqrt(2))``.

    Parameters
    ----------
    value : object
        Candidate bound.

    Returns
    -------
    float
        The validated bound.

    Raises
    ------
    ValidationError
        If out of range or not a finite real number (field ``eps1``).
    """
    return real_scalar(
        value,
        "eps1",
        lower=0.0,
        upper=EPS1_MAX,
        allowed=f"0 < eps1 < 1/(1+sqrt(2)) = {EPS1_MAX:.6f}",
    )


def eps2_bound(value: object) -> float:
    """Validate :math:`\\epsilon_2` of Assumption 11: ``0 < eps2 < inf``.

    Parameters
    ----------
    value : object
        Candidate bound.

    Returns
    -------
    float
        The validated bound.

    Raises
    ------
    ValidationError
        If not positive or not a finite real number (field ``eps2``).
    """
    return real_scalar(value, "eps2", lower=0.0, allowed="0 < eps2 < inf")


def check_invertible(value: np.ndarray, what: str) -> None:
    """Raise :class:`SingularityError` if a square matrix is numerically singular.

    Parameters
    ----------
    value : numpy.ndarray
        Square matrix.
    what : str
        Name of the matrix for the error message, e.g. ``"decoupling matrix F"``.

    Raises
    ------
    SingularityError
        If the 2-norm condition number exceeds ``SINGULAR_COND``.
    """
    cond = float(np.linalg.cond(value))
    if not cond < SINGULAR_COND:
        raise SingularityError(what, f"condition number {cond:.3g} exceeds {SINGULAR_COND:.0e}")
