"""The matrix exponential in numpy: scaling and squaring with a Padé approximant.

The sliding manifold's gains need ``exp(A)`` of a small (6b × 6b) matrix once per controller.
:func:`scipy.linalg.expm` would do, but importing :mod:`scipy.linalg` costs a quarter of a
second of a warm ``pfaffian simulate``; this is the algorithm of Higham (2005), "The scaling
and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal. Appl. 26(4),
Algorithm 2.3: the [m/m] Padé approximant r_m(A) = (V − U)⁻¹(V + U) with the smallest
m ∈ {3, 5, 7, 9, 13} whose backward error bound θ_m covers ‖A‖₁, and for m = 13 the scaling
A/2ˢ with s = ⌈log₂(‖A‖₁/θ₁₃)⌉ followed by s squarings. In exact arithmetic its backward
error is at most the unit roundoff (Higham's Table 2.3); ``tests/control/test_expm.py``
holds it to :func:`scipy.linalg.expm` at 1e-13 relative.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

__all__ = ["expm"]

#: θ_m of Higham (2005), Table 2.3: ‖A‖₁ ≤ θ_m bounds r_m's backward error by 2⁻⁵³.
_THETA = {
    3: 1.495585217958292e-2,
    5: 2.539398330063230e-1,
    7: 9.504178996162932e-1,
    9: 2.097847961257068e0,
    13: 5.371920351148152e0,
}

#: Coefficients b_0 … b_m of the [m/m] Padé approximant of exp (Higham 2005, eq. 2.2:
#: b_j = (2m − j)! m! / ((2m)! j! (m − j)!), scaled to integers).
_PADE = {
    3: (120.0, 60.0, 12.0, 1.0),
    5: (30240.0, 15120.0, 3360.0, 420.0, 30.0, 1.0),
    7: (17297280.0, 8648640.0, 1995840.0, 277200.0, 25200.0, 1512.0, 56.0, 1.0),
    9: (
        17643225600.0,
        8821612800.0,
        2075673600.0,
        302702400.0,
        30270240.0,
        2162160.0,
        110880.0,
        3960.0,
        90.0,
        1.0,
    ),
    13: (
        64764752532480000.0,
        32382376266240000.0,
        7771770303897600.0,
        1187353796428800.0,
        129060195264000.0,
        10559470521600.0,
        670442572800.0,
        33522128640.0,
        1323241920.0,
        40840800.0,
        960960.0,
        16380.0,
        182.0,
        1.0,
    ),
}


def _pade_terms(A: NDArray[np.float64], m: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """U (odd part) and V (even part) of the [m/m] Padé approximant, r_m = (V − U)⁻¹(V + U)."""
    b = _PADE[m]
    identity = np.eye(A.shape[0])
    A2 = A @ A
    if m < 13:
        powers = [identity, A2]
        while len(powers) <= m // 2:
            powers.append(powers[-1] @ A2)
        odd = sum(b[2 * k + 1] * powers[k] for k in range(m // 2 + 1))
        even = sum(b[2 * k] * powers[k] for k in range(m // 2 + 1))
        return A @ odd, np.asarray(even)
    A4 = A2 @ A2
    A6 = A4 @ A2
    U = A @ (A6 @ (b[13] * A6 + b[11] * A4 + b[9] * A2) + b[7] * A6 + b[5] * A4 + b[3] * A2
             + b[1] * identity)  # fmt: skip
    V = (
        A6 @ (b[12] * A6 + b[10] * A4 + b[8] * A2)
        + b[6] * A6
        + b[4] * A4
        + b[2] * A2
        + b[0] * identity
    )
    return U, V


def expm(A: NDArray[np.float64]) -> NDArray[np.float64]:
    """exp(A) of a square real matrix (Higham 2005, Algorithm 2.3).

    Parameters
    ----------
    A : numpy.ndarray
        Square matrix, shape (n, n).

    Returns
    -------
    numpy.ndarray
        exp(A), shape (n, n). Entries beyond the float range are ``inf`` (or ``nan``), as
        with :func:`scipy.linalg.expm`; the caller decides what that means.

    Examples
    --------
    >>> import numpy as np
    >>> bool(np.allclose(expm(np.array([[0.0, 1.0], [-1.0, 0.0]])),
    ...                  [[np.cos(1), np.sin(1)], [-np.sin(1), np.cos(1)]], rtol=1e-15, atol=0))
    True
    """
    A = np.asarray(A, dtype=float)
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"expm needs a square matrix, got shape {A.shape}")
    if A.size == 0:
        return np.zeros_like(A)
    norm = float(np.max(np.sum(np.abs(A), axis=0)))
    if not math.isfinite(norm):
        return np.full_like(A, np.nan)
    for m in (3, 5, 7, 9):
        if norm <= _THETA[m]:
            U, V = _pade_terms(A, m)
            approximant = np.asarray(np.linalg.solve(V - U, V + U), dtype=np.float64)
            return approximant
    s = max(0, math.ceil(math.log2(norm / _THETA[13])))
    U, V = _pade_terms(A / 2.0**s, 13)
    R = np.asarray(np.linalg.solve(V - U, V + U), dtype=np.float64)
    for _ in range(s):
        R = R @ R
    return R
