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

Every kernel also exists in the generated module as ``NAME_into(..., out)``, which writes
into ``out`` and allocates nothing; compiled code (the templates, the closed loop) calls
those, typed in ``generated.pyi``. :class:`NumericModel` declares each kernel as a typed
attribute; with an uncertainty (:func:`compile_reduced_system`) it also has

==============================================  ============================================
``delta_M_r(q, t, theta)``                      ΔM_r (eq. 38)
``delta_bias(q, eta, t, theta)``                ΔC_r η + Δg_r − ϖ_r (eqs 35, 39, 40)
``total_energy(q, eta, t, theta)``              energy function, J (Lagrangian uncertainty)
``external_power(q, eta, t, theta)``            −∂L_Δ/∂t + ϖ̂·q̂̇, W (Lagrangian uncertainty)
==============================================  ============================================

and with the contact extension of a slip reduction
(:func:`pfaffian.mechanics.contact.contact_extension`) ``contact_jacobian(q)``,
``rolling_rows(q)`` and ``wheel_steer(q)``.
"""

from __future__ import annotations

import json
import logging
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Any, Generic, TypeVar, overload

import numpy as np
from numpy.typing import NDArray

from pfaffian.errors import ConvergenceError, ValidationError
from pfaffian.mechanics.codegen import (
    JointKernel,
    Kernel,
    cached_source,
    fingerprint,
    generate_source,
    load_module,
    read_template,
    store_source,
)

#: Reports a cache miss ("deriving and compiling ...") at level INFO; the command line shows
#: it, the library itself never prints.
LOG = logging.getLogger(__name__)
if TYPE_CHECKING:
    import sympy as sp

    from pfaffian.mechanics.reduction import ReducedSystem
    from pfaffian.mechanics.uncertainty import ReducedUncertainty, Uncertainty


FloatArray = NDArray[np.float64]

#: Kernel signatures (arrays in the orders of the model's names; t in s).
OfQ = Callable[[FloatArray], FloatArray]
OfState = Callable[[FloatArray, FloatArray], FloatArray]
ScalarOfState = Callable[[FloatArray, FloatArray], float]
OfQTime = Callable[[FloatArray, float, FloatArray], FloatArray]
OfStateTime = Callable[[FloatArray, FloatArray, float, FloatArray], FloatArray]
ScalarOfStateTime = Callable[[FloatArray, FloatArray, float, FloatArray], float]

_F = TypeVar("_F")


class KernelAttribute(Generic[_F]):
    """A typed kernel of a :class:`NumericModel`, read from its generated module.

    Parameters
    ----------
    needs : str
        What a model must have been compiled with for the kernel to exist (for the error).
    """

    def __init__(self, needs: str = "") -> None:
        self.needs = needs
        self.name = ""

    def __set_name__(self, owner: type, name: str) -> None:
        self.name = name

    @overload
    def __get__(self, model: None, owner: type) -> KernelAttribute[_F]: ...

    @overload
    def __get__(self, model: NumericModel, owner: type) -> _F: ...

    def __get__(self, model: NumericModel | None, owner: type) -> KernelAttribute[_F] | _F:
        if model is None:
            return self
        if self.name not in model.metadata["kernels"]:
            raise ValidationError(
                f"model.{self.name}", "is not a kernel of this model", f"compile it {self.needs}"
            )
        function: _F = getattr(model.module, self.name)
        return function


class NumericModel:
    """Compiled kernels of one reduced model, with names and sizes.

    The kernels are typed attributes (see the module docstring); those of an output or an
    uncertainty raise :class:`~pfaffian.errors.ValidationError` on a model compiled without.

    Parameters
    ----------
    module : types.ModuleType
        The generated module (its ``METADATA`` dict names the kernels and sizes).
    source : str
        The module source (kept so that the model can be pickled to other processes).
    backend : str
        ``"numba"`` or ``"python"``.
    """

    M_r: KernelAttribute[OfQ] = KernelAttribute()
    bias: KernelAttribute[OfState] = KernelAttribute()
    B_r: KernelAttribute[OfQ] = KernelAttribute()
    N: KernelAttribute[OfQ] = KernelAttribute()
    full_coordinates: KernelAttribute[OfQ] = KernelAttribute()
    full_velocities: KernelAttribute[OfState] = KernelAttribute()
    constraint_residual: KernelAttribute[OfState] = KernelAttribute()
    kinetic_energy: KernelAttribute[ScalarOfState] = KernelAttribute()
    output: KernelAttribute[OfQ] = KernelAttribute("from a reduction with an output")
    F: KernelAttribute[OfQ] = KernelAttribute("from a reduction with an output")
    w: KernelAttribute[OfState] = KernelAttribute("from a reduction with an output")
    delta_M_r: KernelAttribute[OfQTime] = KernelAttribute("with an uncertainty")
    delta_bias: KernelAttribute[OfStateTime] = KernelAttribute("with an uncertainty")
    total_energy: KernelAttribute[ScalarOfStateTime] = KernelAttribute(
        "with a Lagrangian uncertainty"
    )
    external_power: KernelAttribute[ScalarOfStateTime] = KernelAttribute(
        "with a Lagrangian uncertainty"
    )
    contact_jacobian: KernelAttribute[OfQ] = KernelAttribute("with a contact extension")
    rolling_rows: KernelAttribute[OfQ] = KernelAttribute("with a contact extension")
    wheel_steer: KernelAttribute[OfQ] = KernelAttribute("with a contact extension")
    payload_position: KernelAttribute[Callable[[float, FloatArray], FloatArray]] = KernelAttribute(
        "with an uncertainty that gives a payload position"
    )

    def __init__(self, module: ModuleType, source: str, backend: str) -> None:
        self.module = module
        self.source = source
        self.backend = backend
        self.metadata: dict[str, Any] = dict(module.METADATA)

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
    def input_names(self) -> list[str]:
        """Names of the inputs τ, in kernel order."""
        return list(self.metadata["input_names"])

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
    def dependent_coordinate_names(self) -> list[str]:
        """Names of the coordinates of q̂ solved from an implicit ι_Q (empty if explicit)."""
        return list(self.metadata.get("dependent_coordinates", []))

    def dependent_coordinates(self, q: FloatArray) -> FloatArray:
        """The dependent coordinates at q, by the kernels' Newton solve from the declared start.

        Parameters
        ----------
        q : numpy.ndarray
            Restricted coordinates.

        Returns
        -------
        numpy.ndarray
            q_d (empty for an explicit ι_Q).

        Raises
        ------
        ConvergenceError
            If ∂φ/∂q_d is singular or Newton's method does not converge at q (every kernel
            would return NaN there).
        """
        point = np.ascontiguousarray(q, dtype=float)
        values: FloatArray = np.asarray(self.module.dependent_coordinates(point))
        if not np.all(np.isfinite(values)):
            raise ConvergenceError(
                f"Newton's method for {', '.join(self.dependent_coordinate_names)} of ι_Q",
                f"singular ∂φ/∂q_d or no root from the declared start at q = {point.tolist()}",
            )
        return values

    @property
    def has_output(self) -> bool:
        """Whether output, F and w kernels exist."""
        return "output" in self.metadata["kernels"]

    @property
    def has_uncertainty(self) -> bool:
        """Whether the uncertain kernels ``delta_M_r`` and ``delta_bias`` exist."""
        return "delta_M_r" in self.metadata["kernels"]

    @property
    def uncertainty_parameters(self) -> list[str]:
        """Names of the runtime uncertainty parameters θ (empty without an uncertainty)."""
        return list(self.metadata.get("uncertainty_parameters", []))

    @property
    def uncertainty_defaults(self) -> FloatArray:
        """Default θ, in the order of :attr:`uncertainty_parameters`."""
        return np.array(self.metadata.get("uncertainty_defaults", []), dtype=float)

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
PAYLOAD_BATCH_SOURCE = read_template(_HERE / "payload_batch.py.tmpl")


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
    import sympy as sp

    q = reduced.coordinate_arguments()
    eta = ("eta", reduced.quasi_velocities)
    system = reduced.system
    on_Q = dict(zip(system.coordinates, reduced.inclusion, strict=True))
    residual = system.constraints.xreplace(on_Q) * reduced.full_velocities
    kernels = [
        Kernel("M_r", q, reduced.M_r),
        Kernel("bias", (*q, eta), reduced.bias),
        Kernel("B_r", q, reduced.B_r),
        Kernel("N", q, reduced.N),
        Kernel("full_coordinates", q, reduced.inclusion),
        Kernel("full_velocities", (*q, eta), reduced.full_velocities),
        Kernel("constraint_residual", (*q, eta), residual),
        Kernel("kinetic_energy", (*q, eta), sp.Matrix([reduced.kinetic_energy]), scalar=True),
    ]
    if reduced.has_output:
        kernels += [
            Kernel("output", q, reduced.output),
            Kernel("F", q, reduced.F),
            Kernel("w", (*q, eta), reduced.w),
        ]
    return kernels


#: ``build() -> (kernels, constants, metadata, extra_source)`` of :func:`compile_kernels`.
KernelBuild = Callable[
    [], tuple[Sequence[Kernel | JointKernel], "dict[sp.Symbol, float]", dict[str, Any], str]
]


def compile_kernels(
    key_parts: Sequence[object],
    build: KernelBuild,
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


def cached_model(alias: str, backend: str = "numba") -> NumericModel | None:
    """A model stored under a caller's key by :func:`store_alias`, without symbolic work.

    :func:`compile_kernels` keys its cache by the derived description, which costs the
    derivation itself; a caller that knows a cheaper key that decides the description (a
    shipped vehicle's name, parameters and the hash of its code) stores the source under it
    too and loads it here. The entry carries :data:`~pfaffian.mechanics.codegen.
    DERIVATION_CODE_HASH` as every entry does.

    Parameters
    ----------
    alias : str
        The caller's key (a hash).
    backend : {"numba", "python"}
        Code backend.

    Returns
    -------
    NumericModel or None
        The model, or ``None`` on a miss.
    """
    source = cached_source("alias_" + alias)
    if source is None:
        return None
    return NumericModel(load_module(source, backend), source, backend)


def store_alias(alias: str, model: NumericModel) -> None:
    """Store a compiled model's source under a caller's key (see :func:`cached_model`).

    Parameters
    ----------
    alias : str
        The caller's key (a hash).
    model : NumericModel
        The model.
    """
    store_source("alias_" + alias, model.source)


#: What an extension adds to a compiled model: ``build(reduced, uncertainty, terms)`` →
#: (kernels, metadata, source appended to the module); see :class:`KernelExtension`.
ExtensionBuild = Callable[
    ["ReducedSystem", "Uncertainty | None", "ReducedUncertainty | None"],
    tuple[list[Kernel | JointKernel], dict[str, Any], str],
]


@dataclass(frozen=True)
class KernelExtension:
    """Kernels and code that a higher layer compiles into a model (e.g. the closed loop).

    Parameters
    ----------
    key : tuple
        What identifies the generated code in the cache key (fingerprints of its sources).
    build : callable
        ``build(reduced, uncertainty, terms)`` → (kernels, metadata, source); ``terms`` are
        the reduced uncertain terms (``None`` without an uncertainty).
    """

    key: tuple[object, ...]
    build: ExtensionBuild


def compile_reduced_system(
    reduced: ReducedSystem,
    uncertainty: Uncertainty | None = None,
    *,
    extension: KernelExtension | None = None,
    backend: str = "numba",
    cache: bool = True,
) -> NumericModel:
    """Compile a reduced system: its standard kernels, uncertain kernels and extensions.

    The one compile entry point (``ReducedSystem.numeric`` and
    :func:`pfaffian.sim.compiled.compile_plant_model` call it). With an uncertainty the
    model also has ``delta_M_r(q, t, theta)`` and ``delta_bias(q, eta, t, theta)`` (eqs
    35–40) and, for a Lagrangian uncertainty, ``total_energy`` (J) and ``external_power``
    (W) with d/dt total_energy = τᵀB_rᵀη + external_power along motions
    (:func:`pfaffian.mechanics.uncertainty.uncertain_kernels`).

    Parameters
    ----------
    reduced : ReducedSystem
        The reduction.
    uncertainty : Uncertainty, optional
        Uncertain terms of the true plant (runtime parameters θ stay inputs).
    extension : KernelExtension, optional
        Further kernels and code compiled with the model.
    backend : {"numba", "python"}
        Code backend.
    cache : bool
        Use the disk cache.

    Returns
    -------
    NumericModel
        The compiled model.
    """

    def build() -> tuple[list[Kernel | JointKernel], dict[sp.Symbol, float], dict[str, Any], str]:
        kernels: list[Kernel | JointKernel] = list(standard_kernels(reduced))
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
        inclusion_kernels, inclusion_source = reduced.inclusion_kernels()  # ι_Q by Newton
        kernels += inclusion_kernels
        extra += inclusion_source
        if reduced.dependent_coordinates:
            metadata["dependent_coordinates"] = [str(s) for s in reduced.dependent_coordinates]
        terms = None
        if uncertainty is not None:
            from pfaffian.mechanics.uncertainty import reduce_uncertainty, uncertain_kernels

            terms = reduce_uncertainty(reduced, uncertainty)
            kernels += uncertain_kernels(reduced, uncertainty, terms)
            metadata.update(uncertainty.metadata)
            if uncertainty.payload_position is not None:
                extra += PAYLOAD_BATCH_SOURCE
        if extension is not None:
            more, more_meta, more_source = extension.build(reduced, uncertainty, terms)
            kernels += more
            metadata.update(more_meta)
            extra += more_source
        return kernels, system.parameters, metadata, extra

    key = (
        reduced.fingerprint,
        None if uncertainty is None else uncertainty.fingerprint,
        *(() if extension is None else extension.key),
    )
    return compile_kernels(key, build, backend, cache, name=reduced.system.name)
