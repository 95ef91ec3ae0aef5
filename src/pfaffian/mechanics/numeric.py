"""Numeric model of a reduced system: compiled kernels with a stable, documented interface.

:func:`compile_reduced_system` generates (or loads from the disk cache) one module of
kernels for a :class:`~pfaffian.mechanics.reduction.ReducedSystem`. The cache is keyed by the
*description* (the system and every reduction choice), so a warm start performs no symbolic
derivation at all.

Kernels of every model, for restricted coordinates ``q`` (n), quasi-velocities ``eta``
(n − m), in the orders of ``coordinate_names`` and ``quasi_velocity_names``:

========================  ======================================================
``M_r(q)``                reduced mass matrix (eq. 8), (n−m)×(n−m)
``bias(q, eta)``          C_r(q, η) η + g_r(q) (eq. 8), n−m
``B_r(q)``                reduced input matrix (eq. 8), (n−m)×s
``N(q)``                  q̇ = N(q) η (eq. 6), n×(n−m)
``full_coordinates(q)``   ι_Q(q) (n̂)
``full_velocities``       q̂̇ = J N η as a function of (q, eta) (n̂)
``constraint_residual``   Â(ι_Q(q)) q̂̇ as a function of (q, eta) (r) – zero
``kinetic_energy``        ½ ηᵀ M_r η as a function of (q, eta), joules (float)
``output(q)``             y = h(q) (eq. 18), if an output was given
``F(q)``                  decoupling matrix (eq. 23)
``w(q, eta)``             output drift (eq. 21)
========================  ======================================================

Every kernel also exists as ``NAME_into(..., out)``, which writes into ``out`` and allocates
nothing; compiled code (the closed loop) calls those.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Sequence
from types import ModuleType
from typing import TYPE_CHECKING, Any

import sympy as sp

from pfaffian.mechanics.codegen import (
    Kernel,
    cached_source,
    generate_source,
    load_module,
    store_source,
)
from pfaffian.mechanics.system import fingerprint

#: Reports a cache miss ("deriving and compiling ...") at level INFO; the command line shows
#: it, the library itself never prints.
LOG = logging.getLogger(__name__)
if TYPE_CHECKING:
    from pfaffian.mechanics.reduction import ReducedSystem


class NumericModel:
    """Compiled kernels of one reduced model, with names and sizes.

    Parameters
    ----------
    module : types.ModuleType
        The generated module (its ``METADATA`` dict names the kernels and sizes).
    source : str
        The module source (kept so that the model can be pickled to other processes).
    backend : str
        ``"numba"`` or ``"python"``.
    """

    def __init__(self, module: ModuleType, source: str, backend: str) -> None:
        self.module = module
        self.source = source
        self.backend = backend
        self.metadata: dict[str, Any] = dict(module.METADATA)
        for name in self.metadata["kernels"]:
            setattr(self, name, getattr(module, name))
            setattr(self, f"{name}_into", getattr(module, f"{name}_into", None))

    def __reduce__(self) -> tuple[Any, ...]:
        return (_rebuild, (self.source, self.backend))

    @property
    def coordinate_names(self) -> list[str]:
        """Names of the restricted coordinates q, in kernel order."""
        return list(self.metadata["coordinates"])

    @property
    def quasi_velocity_names(self) -> list[str]:
        """Names of the quasi-velocities η, in kernel order."""
        return list(self.metadata["quasi_velocities"])

    @property
    def full_coordinate_names(self) -> list[str]:
        """Names of the unrestricted coordinates q̂, in kernel order."""
        return list(self.metadata["full_coordinates"])

    @property
    def n(self) -> int:
        """Number of restricted coordinates."""
        return len(self.metadata["coordinates"])

    @property
    def n_eta(self) -> int:
        """Number of quasi-velocities (n − m)."""
        return len(self.metadata["quasi_velocities"])

    @property
    def n_inputs(self) -> int:
        """Number of inputs s."""
        return int(self.metadata["inputs"])

    @property
    def has_output(self) -> bool:
        """Whether output, F and w kernels exist."""
        return "output" in self.metadata["kernels"]

    @property
    def report(self) -> dict[str, Any]:
        """The classification recorded when the model was derived (JSON-compatible)."""
        return dict(self.metadata.get("report", {}))

    def __repr__(self) -> str:
        return (
            f"NumericModel({self.metadata.get('name', '?')}, n={self.n}, n_eta={self.n_eta}, "
            f"s={self.n_inputs}, backend={self.backend!r})"
        )


def _rebuild(source: str, backend: str) -> NumericModel:
    return NumericModel(load_module(source, backend), source, backend)


def report_of(reduced: ReducedSystem) -> dict[str, Any]:
    """JSON-compatible summary of a reduction (stored with the compiled model).

    Parameters
    ----------
    reduced : ReducedSystem
        A reduction (its classification is computed if needed).

    Returns
    -------
    dict
        Dimensions, counts, holonomic constraints and the closure's labels.
    """
    c = reduced.verify()
    return {
        "n_hat": c.n_hat,
        "r": c.r,
        "closure_dimension_numeric": c.closure.numeric_dimension,
        "closure_dimension_certified": c.closure.certified_dimension,
        "closure_ranks": c.closure.numeric_ranks,
        "closure_basis": c.closure.labels,
        "holonomic": c.p,
        "nonholonomic": c.m,
        "n": c.n,
        "holonomic_constraints": [h.describe() for h in c.holonomic],
        "restricted_coordinates": [str(q) for q in c.restricted_coordinates],
    }


#: Batch routines over the kernels, appended to every generated module (no allocation per
#: sample; compiled with the kernels by the numba backend).
BATCH_SOURCE = """
@jit
def kinematics_rk4(q0, eta, eta_mid, h, out):
    # RK4 for q' = N(q) eta(t) on a uniform grid; eta at the nodes, eta_mid at midpoints.
    n = q0.shape[0]
    k = eta.shape[1]
    Nq = np.empty((n, k))
    x = np.empty(n)
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    out[0, :] = q0
    for j in range(out.shape[0] - 1):
        for stage in range(4):
            if stage == 0:
                for i in range(n):
                    x[i] = out[j, i]
            elif stage == 3:
                for i in range(n):
                    x[i] = out[j, i] + h * k3[i]
            else:
                prev = k1 if stage == 1 else k2
                for i in range(n):
                    x[i] = out[j, i] + 0.5 * h * prev[i]
            N_into(x, Nq)
            target = k1 if stage == 0 else (k2 if stage == 1 else (k3 if stage == 2 else k4))
            for i in range(n):
                acc = 0.0
                for c in range(k):
                    if stage == 0:
                        e = eta[j, c]
                    elif stage == 3:
                        e = eta[j + 1, c]
                    else:
                        e = eta_mid[j, c]
                    acc += Nq[i, c] * e
                target[i] = acc
        for i in range(n):
            out[j + 1, i] = out[j, i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
"""

OUTPUT_BATCH_SOURCE = """
@jit
def output_table(q, eta, eta_dot, y, y_dot, y_ddot):
    # y = h(q), y' = F eta, y'' = w + F eta' at every row.
    b = y.shape[1]
    F = np.empty((b, b))
    w = np.empty(b)
    yk = np.empty(b)
    for j in range(q.shape[0]):
        output_into(q[j], yk)
        F_into(q[j], F)
        w_into(q[j], eta[j], w)
        for i in range(b):
            y[j, i] = yk[i]
            acc1 = 0.0
            acc2 = 0.0
            for c in range(b):
                acc1 += F[i, c] * eta[j, c]
                acc2 += F[i, c] * eta_dot[j, c]
            y_dot[j, i] = acc1
            y_ddot[j, i] = w[i] + acc2


@jit
def solve_into(A, rhs, work, out):
    # out = A^-1 rhs by Gaussian elimination with partial pivoting (A is not modified).
    b = rhs.shape[0]
    for i in range(b):
        for c in range(b):
            work[i, c] = A[i, c]
        out[i] = rhs[i]
    for c in range(b):
        pivot = c
        for i in range(c + 1, b):
            if abs(work[i, c]) > abs(work[pivot, c]):
                pivot = i
        if pivot != c:
            for k in range(b):
                work[c, k], work[pivot, k] = work[pivot, k], work[c, k]
            out[c], out[pivot] = out[pivot], out[c]
        for i in range(c + 1, b):
            factor = work[i, c] / work[c, c]
            for k in range(c, b):
                work[i, k] -= factor * work[c, k]
            out[i] -= factor * out[c]
    for c in range(b - 1, -1, -1):
        acc = out[c]
        for k in range(c + 1, b):
            acc -= work[c, k] * out[k]
        out[c] = acc / work[c, c]


@jit
def output_path_rk4(q0, y_dot, y_dot_mid, h, out, eta_out):
    # RK4 for q' = N(q) F(q)^-1 y_dot(t) (the zero dynamics of an output path, eq. 20);
    # y_dot at the nodes, y_dot_mid at the midpoints; eta_out = F(q)^-1 y_dot at the nodes.
    n = q0.shape[0]
    b = y_dot.shape[1]
    Nq = np.empty((n, b))
    F = np.empty((b, b))
    work = np.empty((b, b))
    e = np.empty(b)
    x = np.empty(n)
    k = np.empty((4, n))
    out[0, :] = q0
    for j in range(out.shape[0]):
        F_into(out[j], F)
        solve_into(F, y_dot[j], work, eta_out[j])
        if j == out.shape[0] - 1:
            break
        for stage in range(4):
            if stage == 0:
                for i in range(n):
                    x[i] = out[j, i]
                for c in range(b):
                    e[c] = eta_out[j, c]
            else:
                step = h if stage == 3 else 0.5 * h
                for i in range(n):
                    x[i] = out[j, i] + step * k[stage - 1, i]
                F_into(x, F)
                solve_into(F, y_dot[j + 1] if stage == 3 else y_dot_mid[j], work, e)
            N_into(x, Nq)
            for i in range(n):
                acc = 0.0
                for c in range(b):
                    acc += Nq[i, c] * e[c]
                k[stage, i] = acc
        for i in range(n):
            increment = k[0, i] + 2.0 * k[1, i] + 2.0 * k[2, i] + k[3, i]
            out[j + 1, i] = out[j, i] + h / 6.0 * increment
"""


def standard_kernels(reduced: ReducedSystem) -> list[Kernel]:
    """The kernels every reduced model has (see the module docstring).

    Parameters
    ----------
    reduced : ReducedSystem
        The reduction.

    Returns
    -------
    list of Kernel
        Kernel descriptions (symbolic work happens here).
    """
    q = ("q", reduced.coordinates)
    eta = ("eta", reduced.quasi_velocities)
    system = reduced.system
    on_Q = dict(zip(system.coordinates, reduced.inclusion, strict=True))
    residual = system.constraints.xreplace(on_Q) * reduced.full_velocities
    kernels = [
        Kernel("M_r", (q,), reduced.M_r),
        Kernel("bias", (q, eta), reduced.bias),
        Kernel("B_r", (q,), reduced.B_r),
        Kernel("N", (q,), reduced.N),
        Kernel("full_coordinates", (q,), reduced.inclusion),
        Kernel("full_velocities", (q, eta), reduced.full_velocities),
        Kernel("constraint_residual", (q, eta), residual),
        Kernel("kinetic_energy", (q, eta), sp.Matrix([reduced.kinetic_energy]), scalar=True),
    ]
    if reduced.has_output:
        kernels += [
            Kernel("output", (q,), reduced.output),
            Kernel("F", (q,), reduced.F),
            Kernel("w", (q, eta), reduced.w),
        ]
    return kernels


def compile_kernels(
    key_parts: Sequence[object],
    build: Any,
    backend: str = "numba",
    cache: bool = True,
    name: str = "model",
) -> NumericModel:
    """Compile kernels, or load them from the cache when the description is unchanged.

    A cache miss is announced on :data:`LOG` (level INFO) before the symbolic work starts.

    Parameters
    ----------
    key_parts : sequence
        Everything that determines the generated code (fingerprints, options).
    build : callable
        ``build() -> (kernels, constants, metadata, extra_source)``; called only on a miss.
    backend : {"numba", "python"}
        Code backend.
    cache : bool
        Use the disk cache.
    name : str, optional
        What is compiled, for the announcement.

    Returns
    -------
    NumericModel
        The loaded model.
    """
    key = fingerprint(*key_parts)
    source = cached_source(key) if cache else None
    if source is None:
        LOG.info(
            "deriving and compiling the %s model — first run, about 20 s to a minute "
            "(cached afterwards)",
            name,
        )
        kernels, constants, metadata, extra = build()
        metadata = {**metadata, "kernels": [k.name for k in kernels]}
        meta = f"METADATA = json.loads({json.dumps(json.dumps(metadata))})\n"
        source = generate_source(kernels, constants, "import json\n" + meta + extra)
        if cache:
            store_source(key, source)
    return NumericModel(load_module(source, backend, cache), source, backend)


def compile_reduced_system(
    reduced: ReducedSystem,
    backend: str = "numba",
    cache: bool = True,
    extra_kernels: Any = None,
    extra_key: Sequence[object] = (),
) -> NumericModel:
    """Compile a reduced system's standard kernels (plus optional extra ones).

    Parameters
    ----------
    reduced : ReducedSystem
        The reduction.
    backend : {"numba", "python"}
        Code backend.
    cache : bool
        Use the disk cache.
    extra_kernels : callable, optional
        ``extra_kernels(reduced) -> (kernels, metadata, extra_source)`` adding kernels (used
        for uncertainty models and compiled loops).
    extra_key : sequence, optional
        Parts that identify the extra kernels in the cache key.

    Returns
    -------
    NumericModel
        The compiled model.
    """

    def build() -> tuple[list[Kernel], dict, dict, str]:
        kernels = standard_kernels(reduced)
        system = reduced.system
        metadata: dict[str, Any] = {
            "name": system.name,
            "coordinates": [str(s) for s in reduced.coordinates],
            "quasi_velocities": [str(s) for s in reduced.quasi_velocities],
            "full_coordinates": [str(s) for s in system.coordinates],
            "inputs": system.n_inputs,
            "input_names": list(system.input_names),
            "report": report_of(reduced),
        }
        extra = BATCH_SOURCE + (OUTPUT_BATCH_SOURCE if reduced.has_output else "")
        if extra_kernels is not None:
            more, more_meta, more_source = extra_kernels(reduced)
            kernels += more
            metadata.update(more_meta)
            extra += more_source
        return kernels, system.parameters, metadata, extra

    key = (reduced.fingerprint, *extra_key)
    return compile_kernels(key, build, backend, cache, name=reduced.system.name)
