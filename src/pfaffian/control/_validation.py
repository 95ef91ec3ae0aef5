"""Input checks shared by the control modules.

Every failure raises :class:`pfaffian.errors.ValidationError` naming the field and the
allowed range, so that the command line can print one line and exit with status 2.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

from pfaffian.errors import SingularityError, ValidationError

#: Relative tolerance of the symmetry check ``|K - K^T| <= SYMMETRY_RTOL * max|K|``.
SYMMETRY_RTOL = 1e-10

#: A square matrix whose 2-norm condition number exceeds this is treated as singular.
SINGULAR_COND = 1e12

#: Upper bound of :math:`\epsilon_1` in Assumption 9: :math:`1/(1+\sqrt 2)`.
EPS1_MAX = 1.0 / (1.0 + math.sqrt(2.0))


def real_scalar(
    value: object,
    field: str,
    *,
    lower: float | None = None,
    upper: float | None = None,
    allowed: str,
) -> float:
    """Return ``value`` as a finite float strictly inside ``(lower, upper)``.

    Parameters
    ----------
    value : object
        Candidate number; booleans and non-real numbers are rejected.
    field : str
        Field name used in the error message.
    lower, upper : float, optional
        Open bounds; ``None`` means unbounded on that side.
    allowed : str
        Human-readable allowed range, e.g. ``"0 < tf < inf (s)"``.

    Returns
    -------
    float
        The validated number.

    Raises
    ------
    ValidationError
        If ``value`` is not a finite real number inside the open interval.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValidationError(field, f"must be a real number, got {value!r}", allowed)
    number = float(value)
    if not np.isfinite(number):
        raise ValidationError(field, f"must be finite, got {number!r}", allowed)
    if (lower is not None and number <= lower) or (upper is not None and number >= upper):
        raise ValidationError(field, f"out of range, got {number!r}", allowed)
    return number


def integer(value: object, field: str, *, minimum: int) -> int:
    """Return ``value`` as an int ``>= minimum``.

    Parameters
    ----------
    value : object
        Candidate integer; booleans and floats are rejected.
    field : str
        Field name used in the error message.
    minimum : int
        Smallest allowed value.

    Returns
    -------
    int
        The validated integer.

    Raises
    ------
    ValidationError
        If ``value`` is not an integer or is below ``minimum``.
    """
    allowed = f"an integer >= {minimum}"
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValidationError(field, f"must be an integer, got {value!r}", allowed)
    if value < minimum:
        raise ValidationError(field, f"out of range, got {value!r}", allowed)
    return int(value)


def nonnegative_scalar(value: object, field: str, *, allowed: str) -> float:
    """Return ``value`` as a finite float ``>= 0``.

    Parameters
    ----------
    value : object
        Candidate number.
    field : str
        Field name used in the error message.
    allowed : str
        Human-readable allowed range.

    Returns
    -------
    float
        The validated number.

    Raises
    ------
    ValidationError
        If ``value`` is not a finite real number or is negative.
    """
    number = real_scalar(value, field, allowed=allowed)
    if number < 0.0:
        raise ValidationError(field, f"is negative, got {number!r}", allowed)
    return number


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


def real_array(value: object, field: str) -> np.ndarray:
    """Return ``value`` as a finite float array.

    Parameters
    ----------
    value : array_like
        Candidate array.
    field : str
        Field name used in the error message.

    Returns
    -------
    numpy.ndarray
        A float64 copy of ``value``.

    Raises
    ------
    ValidationError
        If ``value`` is not numeric or has a non-finite entry.
    """
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValidationError(
            field, f"must be a real array ({exc})", "finite real numbers"
        ) from exc
    if not np.all(np.isfinite(array)):
        raise ValidationError(field, "has a non-finite entry", "finite real numbers")
    return array


def any_vector(value: object, field: str) -> np.ndarray:
    """Return ``value`` as a finite, non-empty 1-D array of any length.

    Parameters
    ----------
    value : array_like
        Candidate vector.
    field : str
        Field name used in the error message.

    Returns
    -------
    numpy.ndarray
        Float vector.

    Raises
    ------
    ValidationError
        If it is not 1-D and non-empty, or an entry is not finite.
    """
    array = real_array(value, field)
    if array.ndim != 1 or array.size == 0:
        raise ValidationError(field, f"has shape {array.shape}", "a non-empty 1-D vector")
    return array


def vector(value: object, field: str, length: int) -> np.ndarray:
    """Return ``value`` as a finite vector of the given length.

    Parameters
    ----------
    value : array_like
        Candidate vector.
    field : str
        Field name used in the error message.
    length : int
        Required number of entries.

    Returns
    -------
    numpy.ndarray
        Float vector of shape ``(length,)``.

    Raises
    ------
    ValidationError
        If the shape is wrong or an entry is not finite.
    """
    array = real_array(value, field)
    if array.shape != (length,):
        raise ValidationError(field, f"has shape {array.shape}", f"a vector of shape ({length},)")
    return array


def trailing_vectors(value: object, field: str, length: int) -> np.ndarray:
    """Return ``value`` as one vector or a stack of vectors with last dimension ``length``.

    Parameters
    ----------
    value : array_like
        Shape ``(length,)`` or ``(..., length)``, e.g. a time series with one row per step.
    field : str
        Field name used in the error message.
    length : int
        Required size of the last axis.

    Returns
    -------
    numpy.ndarray
        Float array with ``shape[-1] == length``.

    Raises
    ------
    ValidationError
        If the last axis has the wrong size or an entry is not finite.
    """
    array = real_array(value, field)
    if array.ndim == 0 or array.shape[-1] != length:
        raise ValidationError(
            field, f"has shape {array.shape}", f"shape ({length},) or (..., {length})"
        )
    return array


def matrix(value: object, field: str, shape: tuple[int, int] | None = None) -> np.ndarray:
    """Return ``value`` as a finite 2-D array, optionally of a given shape.

    Parameters
    ----------
    value : array_like
        Candidate matrix.
    field : str
        Field name used in the error message.
    shape : tuple of int, optional
        Required shape.

    Returns
    -------
    numpy.ndarray
        Float matrix.

    Raises
    ------
    ValidationError
        If it is not 2-D, has the wrong shape, or a non-finite entry.
    """
    array = real_array(value, field)
    if array.ndim != 2 or 0 in array.shape:
        raise ValidationError(field, f"has shape {array.shape}", "a non-empty 2-D matrix")
    if shape is not None and array.shape != shape:
        raise ValidationError(field, f"has shape {array.shape}", f"shape {shape}")
    return array


def square_matrix(value: object, field: str, size: int | None = None) -> np.ndarray:
    """Return ``value`` as a finite square matrix, optionally of a given size.

    Parameters
    ----------
    value : array_like
        Candidate matrix.
    field : str
        Field name used in the error message.
    size : int, optional
        Required number of rows (and columns).

    Returns
    -------
    numpy.ndarray
        Float square matrix.

    Raises
    ------
    ValidationError
        If it is not square (of the given size) or has a non-finite entry.
    """
    array = matrix(value, field)
    rows, cols = array.shape
    if rows != cols or (size is not None and rows != size):
        wanted = f"a square matrix of shape ({size}, {size})" if size else "a square matrix"
        raise ValidationError(field, f"has shape {array.shape}", wanted)
    return array


def spd_matrix(value: object, field: str, size: int | None = None) -> np.ndarray:
    """Return ``value`` as a symmetric positive definite matrix.

    Parameters
    ----------
    value : array_like
        Candidate matrix.
    field : str
        Field name used in the error message.
    size : int, optional
        Required number of rows (and columns).

    Returns
    -------
    numpy.ndarray
        The matrix, exactly symmetrised as ``(K + K^T) / 2``.

    Raises
    ------
    ValidationError
        If it is not square, not symmetric to relative tolerance ``SYMMETRY_RTOL``, or
        not positive definite (Cholesky factorisation fails).
    """
    array = square_matrix(value, field, size)
    allowed = "a symmetric positive definite matrix"
    scale = float(np.max(np.abs(array)))
    if np.max(np.abs(array - array.T)) > SYMMETRY_RTOL * scale:
        raise ValidationError(field, "is not symmetric", allowed)
    array = 0.5 * (array + array.T)
    try:
        np.linalg.cholesky(array)
    except np.linalg.LinAlgError as exc:
        eig_min = float(np.min(np.linalg.eigvalsh(array)))
        raise ValidationError(
            field, f"is not positive definite (smallest eigenvalue {eig_min:.3g})", allowed
        ) from exc
    symmetric: np.ndarray = array
    return symmetric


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
