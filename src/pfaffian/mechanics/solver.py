"""The one small dense linear solver of pfaffian, and its singularity rule.

Both engines solve the same b×b systems at every evaluation – the decoupling matrix F
(eq. 25: μ = F⁻¹(u − w)), the true mass matrix M_r + ΔM_r (eq. 35) and, in the compiled
loop, the normal equations B_r B_rᵀ λ = b of the minimum-norm allocation – and both use
:func:`solve_in_place`: Gaussian elimination with partial pivoting in scalar code. The same
function is compiled into the generated modules (the closed loop, the reference tables) and
called through numba by :func:`solve` on the reference path, so the two engines refuse a
matrix under one rule:

    a matrix is singular when max |A_ij| = 0 or a pivot |p| ≤ PIVOT_RTOL · max |A_ij|.

With partial pivoting the smallest pivot relative to the largest entry is about 1/cond(A),
so the rule refuses matrices with cond(A) ≳ 10¹⁰, where a solution would keep fewer than
six correct digits.
"""

from __future__ import annotations

from functools import cache
from typing import Any

import numpy as np
from numpy.typing import NDArray

from pfaffian.errors import SingularityError

#: Relative pivot below which a matrix counts as singular (see the module docstring).
PIVOT_RTOL = 1e-10

FloatArray = NDArray[np.float64]


def solve_in_place(A: FloatArray, x: FloatArray, work: FloatArray, k: int) -> bool:
    """Solve A y = x for a square A by Gaussian elimination with partial pivoting.

    Plain scalar code that numba compiles (the generated modules inline it where it is
    called, so a size given as a compile-time constant, such as the closed loop's ``N_ETA``,
    unrolls its loops); it allocates nothing.

    Parameters
    ----------
    A : numpy.ndarray, shape (k, k)
        The matrix (not modified).
    x : numpy.ndarray, shape (k,)
        Right-hand side on entry, the solution y on return.
    work : numpy.ndarray, shape (≥ k, ≥ k)
        Scratch space for the factorization.
    k : int
        The size.

    Returns
    -------
    bool
        ``False`` if A is singular under the rule of the module docstring (x is then
        partly overwritten).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.array([3.0, 5.0])
    >>> solve_in_place(np.array([[2.0, 0.0], [1.0, 4.0]]), x, np.empty((2, 2)), 2)
    True
    >>> x
    array([1.5  , 0.875])
    >>> solve_in_place(np.array([[1.0, 2.0], [2.0, 4.0]]), x, np.empty((2, 2)), 2)
    False
    """
    scale = 0.0
    for i in range(k):
        for j in range(k):
            work[i, j] = A[i, j]
            scale = max(scale, abs(A[i, j]))
    if scale == 0.0:
        return False
    for col in range(k):
        pivot = col
        for row in range(col + 1, k):
            if abs(work[row, col]) > abs(work[pivot, col]):
                pivot = row
        if abs(work[pivot, col]) <= PIVOT_RTOL * scale:
            return False
        if pivot != col:
            for j in range(k):
                tmp = work[col, j]
                work[col, j] = work[pivot, j]
                work[pivot, j] = tmp
            tmp = x[col]
            x[col] = x[pivot]
            x[pivot] = tmp
        for row in range(col + 1, k):
            factor = work[row, col] / work[col, col]
            for j in range(col, k):
                work[row, j] -= factor * work[col, j]
            x[row] -= factor * x[col]
    for row in range(k - 1, -1, -1):
        acc = x[row]
        for j in range(row + 1, k):
            acc -= work[row, j] * x[j]
        x[row] = acc / work[row, row]
    return True


@cache
def _compiled() -> Any:
    """:func:`solve_in_place` compiled by numba (once per process, machine code cached)."""
    import numba

    return numba.njit(cache=True, error_model="numpy")(solve_in_place)


def solve(A: FloatArray, b: FloatArray, what: str, where: str) -> FloatArray:
    """Solve A y = b with :func:`solve_in_place`, raising on a singular A.

    Parameters
    ----------
    A : numpy.ndarray, shape (k, k)
        The matrix.
    b : numpy.ndarray, shape (k,)
        Right-hand side.
    what : str
        Name of the matrix for the error, e.g. ``"decoupling matrix F"``.
    where : str
        Where it was evaluated (state, time), for the error.

    Returns
    -------
    numpy.ndarray
        y.

    Raises
    ------
    SingularityError
        If A is singular under :data:`PIVOT_RTOL`.

    Examples
    --------
    >>> import numpy as np
    >>> solve(np.array([[2.0, 0.0], [0.0, 4.0]]), np.array([1.0, 1.0]), "M", "at rest")
    array([0.5 , 0.25])
    """
    matrix = np.ascontiguousarray(A, dtype=np.float64)
    x = np.array(b, dtype=np.float64)
    if not _compiled()(matrix, x, np.empty(matrix.shape), x.shape[0]):
        raise SingularityError(what, f"pivot ≤ {PIVOT_RTOL:g}·max|entry| {where}")
    return x
