"""The rolling state nearest a measured full state: weighted least squares, compiled.

A plant whose vehicle can leave the constraint manifold Q (the slip plant, an external engine)
shows the controller the nearest rolling state (q, η) of its full state (q̂, q̂̇):

* q minimises ‖W (ι_Q(q) − q̂)‖: Gauss–Newton from the measured restricted coordinates, with
  a forward-difference Jacobian of ι_Q (step h);
* η minimises ‖W (J N(q) η − q̂̇)‖: linear least squares on the velocity columns of J N
  (``full_velocities`` of each unit quasi-velocity).

Each least-squares problem argmin ‖W (A x − b)‖ is solved by the normal equations
(Aᵀ W² A) x = Aᵀ W² b with :func:`~pfaffian.mechanics.solver.solve_in_place` (the project's one
linear solver and its singularity rule). The scalar code is the template
``rolling_map.py.tmpl``: :func:`rolling_state_kernel` loads it on a model's kernels,
:func:`least_squares_kernel` without them; numba compiles both once and caches their machine
code on disk.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cache
from pathlib import Path
from types import ModuleType

from pfaffian.mechanics.codegen import load_module, read_template

#: The template's source, without its stub header.
SOURCE = read_template(Path(__file__).with_name("rolling_map.py.tmpl"))

#: Outcomes of the ``rolling_state`` kernel (the template's ``OK, NOT_FINITE, SINGULAR``).
OK, NOT_FINITE, SINGULAR = 0, 1, 2

_ON_MODEL = "from {module} import full_coordinates_into, full_velocities_into, jit, jit_inline\n"
_ALONE = (
    "import numba\n\njit = numba.njit(cache=True, error_model='numpy')\n"
    "jit_inline = numba.njit(cache=True, error_model='numpy', inline='always')\n"
)


def rolling_state_kernel(module: ModuleType) -> Callable[..., int]:
    """The template's ``rolling_state`` on the kernels of a generated model module.

    Parameters
    ----------
    module : types.ModuleType
        A model's generated module (``NumericModel.module``; its backend is kept).

    Returns
    -------
    callable
        ``rolling_state(q_full, q_full_dot, w, restricted, step, iterations, q, eta,
        columns, jacobian, base, moved, residual, delta, unit, normal, work) -> int``: q, η
        and the velocity columns J N(q) (n̂×b) into ``q``, ``eta``, ``columns``; the rest is
        scratch (``jacobian`` n̂×n, ``base``, ``moved``, ``residual`` n̂, ``delta`` n,
        ``unit`` b, ``normal`` and ``work`` at least max(n, b) square). Returns :data:`OK`,
        :data:`NOT_FINITE` (a non-finite measurement; nothing computed) or :data:`SINGULAR`.
    """
    source = _ON_MODEL.format(module=module.__name__) + SOURCE
    kernel: Callable[..., int] = load_module(source, module.BACKEND).rolling_state
    return kernel


@cache
def least_squares_kernel() -> Callable[..., bool]:
    """The template's ``weighted_least_squares_in_place``, compiled (once per process).

    Returns
    -------
    callable
        ``weighted_least_squares_in_place(A, b, w, x, normal, work) -> bool``: x =
        argmin ‖diag(w) (A x − b)‖ into ``x``; ``normal`` and ``work`` are k×k scratch;
        ``False`` if Aᵀ W² A is singular.
    """
    module = load_module(_ALONE + SOURCE, "numba")
    kernel: Callable[..., bool] = module.weighted_least_squares_in_place
    return kernel
