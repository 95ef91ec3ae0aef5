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
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any

import sympy as sp

from pfaffian.mechanics.codegen import (
    Kernel,
    cached_source,
    generate_source,
    load_module,
    read_template,
    store_source,
)
from pfaffian.mechanics.system import fingerprint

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


_HERE = Path(__file__).parent

#: Batch routines over the kernels, appended to every generated module (no allocation per
#: sample; compiled with the kernels by the numba backend) and, for a model with an output,
#: the output routines.
KINEMATICS_SOURCE = read_template(_HERE / "kinematics.py.tmpl")
OUTPUT_BATCH_SOURCE = read_template(_HERE / "output_batch.py.tmpl")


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
) -> NumericModel:
    """Compile kernels, or load them from the cache when the description is unchanged.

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

    Returns
    -------
    NumericModel
        The loaded model.
    """
    key = fingerprint(*key_parts)
    source = cached_source(key) if cache else None
    if source is None:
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
        extra = KINEMATICS_SOURCE + (OUTPUT_BATCH_SOURCE if reduced.has_output else "")
        if extra_kernels is not None:
            more, more_meta, more_source = extra_kernels(reduced)
            kernels += more
            metadata.update(more_meta)
            extra += more_source
        return kernels, system.parameters, metadata, extra

    return compile_kernels((reduced.fingerprint, *extra_key), build, backend, cache)
