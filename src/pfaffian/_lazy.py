"""Lazy re-exports: a package lists its public names, and imports a module on first use.

``import pfaffian`` (and ``import pfaffian.experiments``) stays cheap – no sympy, numba,
Dask or matplotlib – because the names are resolved by the package's module-level
``__getattr__`` only when first read.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """``__getattr__`` and ``__dir__`` for a package that re-exports names lazily.

    Parameters
    ----------
    package : str
        The package's ``__name__`` (for the error message).
    exports : Mapping[str, str]
        Public name → the module that defines it.

    Returns
    -------
    tuple of callable
        The module's ``__getattr__`` and ``__dir__``.

    Examples
    --------
    >>> getattr_, dir_ = lazy_exports("demo", {"sqrt": "math"})
    >>> getattr_("sqrt")(4.0)
    2.0
    """

    def get_attribute(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        return getattr(importlib.import_module(module), name)

    def list_names() -> list[str]:
        return sorted(exports)

    return get_attribute, list_names
