"""Bridges between pfaffian and other Python libraries.

* :mod:`pfaffian.interop.sympy_mechanics` – build a
  :class:`~pfaffian.mechanics.system.ConstrainedSystem` from a model written with
  ``sympy.physics.mechanics`` (frames, points, rigid bodies, loads).
* :mod:`pfaffian.interop.kane_mechanics` – reduce a model prepared for sympy's
  ``KanesMethod`` (generalized speeds, dependent coordinates and speeds, auxiliary speeds).
* :mod:`pfaffian.interop.implicit_mechanics` – a ``from_mechanics`` model with configuration
  constraints, reduced with implicit dependent coordinates.
* :mod:`pfaffian.interop.python_control` – export the linear error dynamics of eqs (47) and
  (57) as ``control.StateSpace`` and the closed loop (plant, tracker, reference) as a
  ``control.NonlinearIOSystem``.

This layer sits beside the presentation layer: it may import the mechanics, control and
simulation layers, and nothing in the core imports it. The submodules are imported on first use,
so ``import pfaffian.interop`` needs neither sympy's mechanics nor python-control.
"""

from __future__ import annotations

import importlib
from types import ModuleType

__all__ = [
    "implicit_mechanics",
    "kane_mechanics",
    "open_loop_control",
    "python_control",
    "sympy_mechanics",
]


def __getattr__(name: str) -> ModuleType:
    """Import a bridge on first use (``pfaffian.interop.python_control``)."""
    if name in __all__:
        return importlib.import_module(f"{__name__}.{name}")
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
