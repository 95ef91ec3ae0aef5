"""The compiled traction allocation (``traction_allocation.py.tmpl``) on its own.

The closed loop compiles the template in (:mod:`pfaffian.sim.compiled` puts it in front of
``closed_loop.py.tmpl``); this module loads it alone, for Python callers, the tests that hold
it to :mod:`pfaffian.control.traction` and the benchmark. :func:`compiled_allocate` runs one
allocation of an allocator exactly as the loops do.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from types import ModuleType

import numpy as np

from pfaffian.control.allocation import PseudoInverseAllocator
from pfaffian.mechanics.codegen import fingerprint, generate_source, load_module, read_template
from pfaffian.sim.traction_layout import (
    AllocationStatus,
    AllocationWork,
    WheelAllocation,
    wheel_allocation,
)

__all__ = ["SOURCE", "SOURCES", "allocation_module", "compiled_allocate", "compiled_box_qp"]

_HERE = Path(__file__).parent

#: The template's source, without its stub header.
SOURCE = read_template(_HERE / "traction_allocation.py.tmpl")
#: The sources the machine code depends on besides the template (the layout, the solver):
#: part of the generated text (and of the loop's fingerprint), so editing one recompiles.
SOURCES = (
    (_HERE / "traction_layout.py").read_text(),
    (_HERE.parent / "mechanics" / "solver.py").read_text(),
    (_HERE.parent / "control" / "traction.py").read_text(),
    (_HERE.parent / "control" / "loads.py").read_text(),
)


@cache
def allocation_module(backend: str = "numba") -> ModuleType:
    """The template loaded alone (once per process; numba's machine code cached on disk).

    Parameters
    ----------
    backend : {"numba", "python"}
        The code backend.

    Returns
    -------
    types.ModuleType
        With ``allocate_wheels``, ``box_qp_into`` and their helpers.
    """
    header = "# sources: " + fingerprint(SOURCE, *SOURCES) + "\n"
    source = generate_source([], extra=header + SOURCE, title="compiled traction allocation")
    return load_module(source, backend)


def compiled_allocate(
    record: WheelAllocation, B: np.ndarray, b: np.ndarray, lateral_mps2: float = 0.0
) -> tuple[np.ndarray, bool] | None:
    """One compiled allocation (``allocate_wheels``) of B τ = b.

    Parameters
    ----------
    record : WheelAllocation
        From :func:`pfaffian.sim.traction_layout.wheel_allocation` (not the pseudo-inverse).
    B : numpy.ndarray
        (k, s) B_r.
    b : numpy.ndarray
        (k,) demand.
    lateral_mps2 : float, optional
        The lateral acceleration a_n (eqs A3–A4), m/s².

    Returns
    -------
    tuple or None
        τ and whether the demand was met within the box; ``None`` if B W^-1/2 is rank
        deficient (the loop's singular status).
    """
    tau = np.zeros(B.shape[1])
    B = np.ascontiguousarray(B, dtype=float)
    demand = np.asarray(b, dtype=float)
    if not allocation_module().allocate_wheels(record, B, demand, tau, float(lateral_mps2)):
        return None
    return tau, not bool(record.work.status[AllocationStatus.INFEASIBLE])


def compiled_box_qp(
    H: np.ndarray,
    g: np.ndarray,
    E: np.ndarray,
    d: np.ndarray,
    upper: np.ndarray,
    x0: np.ndarray,
) -> tuple[np.ndarray, bool]:
    """The compiled ``box_qp_into`` (:func:`pfaffian.control.traction.box_qp`'s twin).

    Parameters
    ----------
    H, g, E, d, upper, x0 : numpy.ndarray
        As :func:`pfaffian.control.traction.box_qp` (E may have 0 rows).

    Returns
    -------
    tuple
        x and whether the active set converged within the iteration limit.
    """
    s, k = H.shape[0], E.shape[0]
    work = _work_for(s, max(k, 1))
    rows = np.zeros((max(k, 1), s))
    rows[:k] = E
    rhs = np.zeros(max(k, 1))
    rhs[:k] = d
    x = np.zeros(s)
    f = np.ascontiguousarray
    converged = allocation_module().box_qp_into(
        f(H, dtype=float), f(g, dtype=float), rows, k, rhs, f(upper, dtype=float),
        f(x0, dtype=float), work, x,
    )  # fmt: skip
    return x, bool(converged)


def _work_for(s: int, k: int) -> AllocationWork:
    """Work arrays for s inputs and k rows."""
    return wheel_allocation(PseudoInverseAllocator(), s, k).work
