"""CSV text of float64 tables, fast and exact: 17 significant digits, compiled.

``np.savetxt`` formats one number at a time through Python (``%.18e``, ~1 µs a number), which
made the CSV most of a long run's time. :func:`csv_rows` writes a whole table in one compiled
call (no GIL held, so it can run beside the loop) with 17 significant digits, the fewest that
identify every double: the text of each number reads back (``float``, ``np.loadtxt``,
pandas) to the same double, bit for bit, as the ``%.18e`` text did.

Why 17 digits are exact here without exact big-number arithmetic: a double x in
[10^e, 10^(e+1)) is the only double within half its unit in the last place, at least
2^-53 · x ≈ 1.11·10^-16 · x; the 17-digit decimal D·10^(e−16) nearest to x is within half
a unit of its last digit, at most 5·10^-17 · x. The product x·10^(16−e) is formed in
double-double arithmetic (Dekker's exact product with 10^k as a sum of two doubles, a table
made from exact fractions), with an error below 10^-15 of the last digit, so D is the
nearest integer or off by that much at a tie — inside the margin either way. Numbers outside
[10^-280, 10^280] in magnitude (where the split of Dekker's product could overflow) are
left to Python's ``repr`` (shortest round trip), as are tables holding them.

The text of a number: ``nan``, ``inf``, ``-inf``, ``0``, ``-0`` or ``[-]d[.ddd]e±XX`` (the
17 digits without trailing zeros, an exponent of at least two digits, as C's ``%e``).
"""

from __future__ import annotations

import math
from fractions import Fraction
from functools import cache

import numba
import numpy as np

#: Powers 10^k of the table, k from ``-POWER_OFFSET`` to ``POWER_OFFSET``.
POWER_OFFSET = 300
#: Magnitudes formatted by the compiled code (Dekker's split of 10^k and x must not overflow).
SMALLEST, LARGEST = 1e-280, 1e280
#: Bytes a number takes at most: sign, 17 digits, point, ``e``, sign, three digits.
WIDTH = 24


@cache
def powers_of_ten() -> tuple[np.ndarray, np.ndarray]:
    """10^k as the sum hi + lo of two doubles, for |k| ≤ :data:`POWER_OFFSET`.

    Returns
    -------
    tuple of numpy.ndarray
        (hi, lo), index ``k + POWER_OFFSET``: hi the double nearest 10^k, lo the double
        nearest 10^k − hi (both from exact rationals).
    """
    hi = np.empty(2 * POWER_OFFSET + 1)
    lo = np.empty_like(hi)
    for index in range(hi.size):
        exact = Fraction(10) ** (index - POWER_OFFSET)
        hi[index] = float(exact)
        lo[index] = float(exact - Fraction(hi[index]))
    return hi, lo


@numba.njit(cache=True, nogil=True, error_model="numpy", inline="always")
def _split(a: float) -> tuple[float, float]:
    """Veltkamp's split of a into 26- and 27-bit halves (a = hi + lo exactly)."""
    t = 134217729.0 * a  # 2^27 + 1
    hi = t - (t - a)
    return hi, a - hi


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _digits(x: float, hi: np.ndarray, lo: np.ndarray) -> tuple[int, int]:
    """(D, e) with 10^16 ≤ D < 10^17 and D·10^(e−16) the 17-digit decimal of x > 0."""
    _, binary = math.frexp(x)  # x in [2^(binary−1), 2^binary)
    e = math.floor((binary - 1) * 0.30102999566398120)  # log10 2: e or one less
    for _ in range(3):  # log10 may be one off near a power of ten
        big, small = hi[16 - e + POWER_OFFSET], lo[16 - e + POWER_OFFSET]
        p = x * big
        x_hi, x_lo = _split(x)
        b_hi, b_lo = _split(big)
        error = ((x_hi * b_hi - p) + x_hi * b_lo + x_lo * b_hi) + x_lo * b_lo
        digits = np.int64(p) + np.int64(np.floor(error + x * small + 0.5))
        if digits >= 100000000000000000:
            e += 1
        elif digits < 10000000000000000:
            e -= 1
        else:
            return int(digits), e
    return -1, e  # not reached for magnitudes in [SMALLEST, LARGEST]


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _put_number(x: float, hi: np.ndarray, lo: np.ndarray, out: np.ndarray, pos: int) -> int:
    """Write the text of x at ``out[pos:]``; the position after it, or −1 (out of range)."""
    if x != x:
        out[pos], out[pos + 1], out[pos + 2] = 110, 97, 110  # nan
        return pos + 3
    if np.copysign(1.0, x) < 0:
        out[pos] = 45  # -
        pos += 1
        x = -x
    if x == 0.0:
        out[pos] = 48
        return pos + 1
    if x == np.inf:
        out[pos], out[pos + 1], out[pos + 2] = 105, 110, 102  # inf
        return pos + 3
    if not SMALLEST <= x <= LARGEST:
        return -1
    digits, e = _digits(x, hi, lo)
    if digits < 0:
        return -1
    count = 17
    while digits % 10 == 0:
        digits //= 10
        count -= 1
    k = count - 1
    while k >= 2:  # the digits, last first, two at a time (after the point but the first)
        pair = digits % 100
        digits //= 100
        out[pos + k] = 48 + pair // 10
        out[pos + k + 1] = 48 + pair % 10
        k -= 2
    if k == 1:
        out[pos + 2] = 48 + digits % 10
        digits //= 10
    out[pos] = 48 + digits
    if count > 1:
        out[pos + 1] = 46  # .
        pos += count + 1
    else:
        pos += 1
    out[pos] = 101  # e
    out[pos + 1] = 45 if e < 0 else 43
    e = abs(e)
    pos += 2
    if e >= 100:
        out[pos] = 48 + e // 100
        pos += 1
    out[pos] = 48 + (e // 10) % 10
    out[pos + 1] = 48 + e % 10
    return pos + 2


@numba.njit(cache=True, nogil=True, error_model="numpy")
def _format_rows(table: np.ndarray, hi: np.ndarray, lo: np.ndarray, out: np.ndarray) -> int:
    """Rows of ``table`` as CSV lines into ``out``; the bytes written, or −1."""
    pos = 0
    rows, columns = table.shape
    for i in range(rows):
        for j in range(columns):
            pos = _put_number(table[i, j], hi, lo, out, pos)
            if pos < 0:
                return -1
            out[pos] = 44 if j < columns - 1 else 10  # , or newline
            pos += 1
    return pos


def csv_rows(table: np.ndarray, buffer: np.ndarray | None = None) -> memoryview:
    """The CSV lines of a table of float64 (one line a row, comma-separated, ``\\n`` ended).

    Parameters
    ----------
    table : numpy.ndarray
        ``(rows, columns)`` float64.
    buffer : numpy.ndarray, optional
        uint8 work space to reuse (grown when too small; see :class:`CsvText`).

    Returns
    -------
    memoryview
        The text (ASCII), valid until the buffer is reused.
    """
    return CsvText().rows(table, buffer)


class CsvText:
    """A reusable CSV formatter: one work buffer for the rows of every chunk of a run."""

    def __init__(self) -> None:
        self.buffer = np.empty(0, dtype=np.uint8)

    def rows(self, table: np.ndarray, buffer: np.ndarray | None = None) -> memoryview:
        """The CSV lines of a float64 table (see :func:`csv_rows`).

        Parameters
        ----------
        table : numpy.ndarray
            ``(rows, columns)`` float64.
        buffer : numpy.ndarray, optional
            uint8 work space to use instead of this formatter's.

        Returns
        -------
        memoryview
            The text, valid until the next call.
        """
        table = np.ascontiguousarray(table, dtype=np.float64)
        if table.ndim != 2:
            raise ValueError(f"a CSV table has two dimensions, not {table.ndim}")
        needed = table.size * (WIDTH + 1)
        if buffer is not None:
            self.buffer = buffer
        if self.buffer.size < needed:
            self.buffer = np.empty(needed, dtype=np.uint8)
        hi, lo = powers_of_ten()
        written = _format_rows(table, hi, lo, self.buffer)
        if written < 0:  # a magnitude beyond the compiled range: Python's shortest repr
            text = "".join(",".join(map(float.__repr__, row)) + "\n" for row in table.tolist())
            return memoryview(text.encode("ascii"))
        return self.buffer[:written].data
