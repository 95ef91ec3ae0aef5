"""The checks of every input, in one place and one style (base layer).

Every check returns the value converted (a ``float``, an ``int``, a float array) or raises
:class:`pfaffian.errors.ValidationError` naming the field and the allowed range, so that the
command line prints one line and exits with status 2. The wording is the same everywhere:

* ``<field>: is 'ice', not a number (allowed: …)`` – wrong type (booleans are not numbers);
* ``<field>: is inf, not a finite number (allowed: …)`` – NaN or ±∞;
* ``<field>: is -1.0 (allowed: …)`` – a number outside the allowed range;
* ``<field>: has shape (3,) (allowed: a vector of shape (2,))`` – an array of the wrong shape.

:func:`is_real` and :func:`is_integer` are the only type tests (``isinstance(x, bool) or not
isinstance(x, int | float)`` is spelled once, here). Tables of values read from files (the
scenario and sweep sections) are declared with :mod:`pfaffian.schema`, built on these checks.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterable, Mapping
from typing import Any, TypeGuard

import numpy as np

from pfaffian.errors import ValidationError

__all__ = [
    "SYMMETRY_RTOL",
    "any_vector",
    "integer",
    "is_integer",
    "is_real",
    "matrix",
    "nonnegative_scalar",
    "number",
    "real_array",
    "real_scalar",
    "reject_unknown",
    "spd_matrix",
    "square_matrix",
    "table",
    "trailing_vectors",
    "vector",
    "whole",
]

#: Relative tolerance of the symmetry check ``|K - K^T| <= SYMMETRY_RTOL * max|K|``.
SYMMETRY_RTOL = 1e-10


def is_real(value: object) -> TypeGuard[float]:
    """Whether ``value`` is a real number (``int``, ``float``, numpy scalars; not ``bool``).

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    bool
        ``True`` for a real number that is not a boolean.
    """
    return not isinstance(value, bool | np.bool_) and isinstance(value, numbers.Real)


def is_integer(value: object) -> TypeGuard[int]:
    """Whether ``value`` is an integer (``int``, numpy integers; not ``bool``, not ``2.0``).

    Parameters
    ----------
    value : object
        Anything.

    Returns
    -------
    bool
        ``True`` for an integer that is not a boolean.
    """
    return not isinstance(value, bool | np.bool_) and isinstance(value, numbers.Integral)


def number(
    value: object, field: str, allowed: str, within: Callable[[float], bool] | None = None
) -> float:
    """Return ``value`` as a finite float for which ``within`` holds.

    Parameters
    ----------
    value : object
        Candidate number.
    field : str
        Dotted field name for the error (``"controller.kappa"``).
    allowed : str
        Human-readable allowed range, e.g. ``"> 0 m/s"``.
    within : callable, optional
        Predicate on the float (default: any finite number).

    Returns
    -------
    float
        The validated number.

    Raises
    ------
    ValidationError
        If ``value`` is not a real number, is not finite, or fails ``within``.

    Examples
    --------
    >>> number(2, "dt_s", "> 0 s", lambda v: v > 0)
    2.0
    >>> number(True, "dt_s", "> 0 s")
    Traceback (most recent call last):
    ...
    pfaffian.errors.ValidationError: dt_s: is True, not a number (allowed: > 0 s)
    """
    if not is_real(value):
        raise ValidationError(field, f"is {value!r}, not a number", allowed)
    converted = float(value)
    if not math.isfinite(converted):
        raise ValidationError(field, f"is {value!r}, not a finite number", allowed)
    if within is not None and not within(converted):
        raise ValidationError(field, f"is {value!r}", allowed)
    return converted


def whole(
    value: object, field: str, allowed: str, within: Callable[[int], bool] | None = None
) -> int:
    """Return ``value`` as an ``int`` for which ``within`` holds.

    Parameters
    ----------
    value : object
        Candidate integer; booleans and floats (even ``2.0``) are rejected.
    field : str
        Dotted field name for the error.
    allowed : str
        Human-readable allowed range, e.g. ``"integer ≥ 1"``.
    within : callable, optional
        Predicate on the integer (default: any integer).

    Returns
    -------
    int
        The validated integer.

    Raises
    ------
    ValidationError
        If ``value`` is not an integer or fails ``within``.
    """
    if not is_integer(value):
        raise ValidationError(field, f"is {value!r}, not an integer", allowed)
    converted = int(value)
    if within is not None and not within(converted):
        raise ValidationError(field, f"is {value!r}", allowed)
    return converted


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
    return number(
        value,
        field,
        allowed,
        lambda v: (lower is None or v > lower) and (upper is None or v < upper),
    )


def integer(value: object, field: str, *, minimum: int, maximum: int | None = None) -> int:
    """Return ``value`` as an int in ``[minimum, maximum]``.

    Parameters
    ----------
    value : object
        Candidate integer; booleans and floats are rejected.
    field : str
        Field name used in the error message.
    minimum : int
        Smallest allowed value.
    maximum : int, optional
        Largest allowed value (no limit if omitted).

    Returns
    -------
    int
        The validated integer.

    Raises
    ------
    ValidationError
        If ``value`` is not an integer or is out of range.
    """
    allowed = f"an integer ≥ {minimum}" if maximum is None else f"an integer {minimum} … {maximum}"
    return whole(
        value, field, allowed, lambda v: v >= minimum and (maximum is None or v <= maximum)
    )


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
    return number(value, field, allowed, lambda v: v >= 0.0)


def table(value: object, field: str) -> Mapping[str, Any]:
    """Return ``value`` if it is a table (a mapping, a TOML ``[section]``).

    Parameters
    ----------
    value : object
        Candidate table.
    field : str
        Dotted name of the table.

    Returns
    -------
    Mapping
        The table itself.

    Raises
    ------
    ValidationError
        If ``value`` is not a mapping.
    """
    if not isinstance(value, Mapping):
        raise ValidationError(field, f"is {value!r}, not a table", f"a table [{field}]")
    return value


def reject_unknown(given: Iterable[str], known: Iterable[str], where: str = "") -> None:
    """Raise for the first key of ``given`` (alphabetically) that is not in ``known``.

    Parameters
    ----------
    given : iterable of str
        The keys present.
    known : iterable of str
        The allowed keys, in the order they are listed in the error.
    where : str, optional
        Dotted name of the table (``""`` for the top level).

    Raises
    ------
    ValidationError
        Naming ``<where>.<key>`` and listing the known keys.
    """
    known = list(known)
    extra = sorted(set(given) - set(known))
    if extra:
        prefix = f"{where}." if where else ""
        raise ValidationError(f"{prefix}{extra[0]}", "is not a known key", ", ".join(known))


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
        The matrix, exactly symmetrized as ``(K + K^T) / 2``.

    Raises
    ------
    ValidationError
        If it is not square, not symmetric to relative tolerance ``SYMMETRY_RTOL``, or
        not positive definite (Cholesky factorization fails).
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
