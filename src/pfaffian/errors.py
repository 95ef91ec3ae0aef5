"""Exceptions raised by pfaffian.

Every error caused by bad input is a :class:`ValidationError` that names the offending
field and, where one exists, the allowed range, so that the command line can print one
line and exit with status 2.
"""

from __future__ import annotations


class PfaffianError(Exception):
    """Base class of every error raised deliberately by pfaffian."""


class ValidationError(PfaffianError, ValueError):
    """Bad input: names the field, what is wrong, and the allowed range.

    Parameters
    ----------
    field : str
        Dotted name of the offending input (``"constraints"``, ``"rover.l"``,
        ``"controller.eps1"``).
    message : str
        What is wrong with it.
    allowed : str, optional
        The allowed range or form, e.g. ``"0 < eps1 < 1/(1+sqrt(2)) = 0.4142"``.
    """

    def __init__(self, field: str, message: str, allowed: str | None = None) -> None:
        self.field = field
        self.message = message
        self.allowed = allowed
        text = f"{field}: {message}"
        if allowed:
            text += f" (allowed: {allowed})"
        super().__init__(text)


class SingularityError(PfaffianError, ArithmeticError):
    """A matrix that must be invertible (decoupling matrix F, reduced mass matrix) is singular.

    Parameters
    ----------
    what : str
        Name of the matrix, e.g. ``"decoupling matrix F"``.
    detail : str
        Where it happened (state, time) and how close to singular it was.
    """

    def __init__(self, what: str, detail: str) -> None:
        self.what = what
        self.detail = detail
        super().__init__(f"{what} is singular: {detail}")


class ConvergenceError(PfaffianError, ArithmeticError):
    """An iterative solve (Newton's method for implicit coordinates) did not converge.

    Parameters
    ----------
    what : str
        The iteration, e.g. ``"Newton's method for the dependent coordinates"``.
    detail : str
        Where it happened and the residual reached.
    """

    def __init__(self, what: str, detail: str) -> None:
        self.what = what
        self.detail = detail
        super().__init__(f"{what} did not converge: {detail}")
