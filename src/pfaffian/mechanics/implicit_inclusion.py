"""The compiled source of ι_Q for the kernels of a model: Newton's method for q_d, or nothing.

Every compiled model defines three functions of its dependent coordinates q_d, so that
compiled code (the closed loop of :mod:`pfaffian.sim.compiled`) calls them the same way for
an explicit and an implicit ι_Q:

===============================  ==========================================================
``dependent_start(q_dep)``       writes the declared starting values of q_d
``dependent_into(q, q_dep)``     Newton's method for φ(q, q_d) = 0 from the values in
                                 ``q_dep`` (a warm start), in place; ``False`` on a
                                 singular ∂φ/∂q_d or no convergence
``dependent_coordinates(q)``     q_d from the declared start (NaN where Newton fails); the
                                 kernels called from Python compute their q_d with it
===============================  ==========================================================

For an explicit ι_Q (p = 0 solved coordinates) they do nothing and ``dependent_into``
returns ``True``; for an implicit one
(:class:`~pfaffian.mechanics.implicit_reduced.ImplicitReducedSystem`) they run the template
``implicit_newton.py.tmpl`` over the kernels ``phi`` and ``phi_dependent``.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from pfaffian.mechanics.codegen import read_template

#: Newton iterations before the solve counts as failed.
NEWTON_ITERATIONS = 50
#: A Newton step at most this times max(1, |q_d|) ends the iteration (the step before it
#: was about its square root: the residual is at rounding level).
NEWTON_STEP_TOLERANCE = 1e-13

_NEWTON_SOURCE = read_template(Path(__file__).parent / "implicit_newton.py.tmpl")

_EXPLICIT_SOURCE = """
@jit
def dependent_start(q_dep):
    pass


@jit
def dependent_into(q, q_dep):
    return True


@jit
def dependent_coordinates(q):
    return np.empty(0)
"""


def explicit_inclusion_source() -> str:
    """The three functions for an explicit ι_Q: nothing to solve.

    Returns
    -------
    str
        Source appended to the model's module.
    """
    return _EXPLICIT_SOURCE


def implicit_inclusion_source(initial: Sequence[float]) -> str:
    """Newton's method for q_d over the kernels ``phi`` and ``phi_dependent``.

    Parameters
    ----------
    initial : sequence of float
        The declared starting values of q_d (units of the coordinates).

    Returns
    -------
    str
        Source appended to the model's module (after the kernels).
    """
    starts = "\n".join(f"    q_dep[{i}] = {float(v)!r}" for i, v in enumerate(initial))
    constants = (
        f"N_DEPENDENT = {len(initial)}\n"
        f"NEWTON_ITERATIONS = {NEWTON_ITERATIONS}\n"
        f"NEWTON_STEP_TOLERANCE = {NEWTON_STEP_TOLERANCE!r}\n\n\n"
        f"@jit\ndef dependent_start(q_dep):\n{starts}\n\n"
    )
    return constants + _NEWTON_SOURCE
