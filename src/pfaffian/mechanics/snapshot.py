"""An implicit reduction restored from the kernel cache without redoing its symbolic description.

Once the numeric pieces of an :class:`~pfaffian.mechanics.implicit.ImplicitReduction` are in
the kernel cache (:mod:`pfaffian.mechanics.implicit_kernels`), what the reduction still needs
of its description is small: the symbols of the coordinates, velocities and parameters, the
parameter values, the input names, the number of constraint rows, the sampling ranges and the
description's fingerprint (the key of its pieces). :func:`cached_reduction` stores that
record next to the pieces — checksummed, in the same cache
(:func:`~pfaffian.mechanics.codegen.cached_source`) — under a key that the caller derives
from what *produces* the description (e.g. the source of the model's module and its
parameter values), so that a second process rebuilds neither the symbolic description nor
its derivatives. A damaged or missing record, or missing pieces, means a full build.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import sympy as sp

from pfaffian.mechanics.codegen import cached_source, store_source
from pfaffian.mechanics.implicit import ImplicitReduction
from pfaffian.mechanics.implicit_kernels import has_cached_pieces, kernel_key
from pfaffian.mechanics.sampling import SamplePoints
from pfaffian.mechanics.system import fingerprint

#: Bump when the record changes shape.
SNAPSHOT_VERSION = "1"


@dataclass(frozen=True)
class DescriptionRecord:
    """The part of a description that a reduction with cached pieces uses.

    Parameters
    ----------
    name : str
        Name of the system.
    coordinates, velocities : tuple of sympy.Symbol
        q̂ and the velocities (coordinate rates or generalized speeds).
    parameters : dict
        Parameter values (SI units).
    input_names : tuple of str
        Names of the inputs.
    n_constraints : int
        r, the number of constraint rows.
    coordinate_ranges : dict
        Sampling intervals of the checks.
    fingerprint : str
        The fingerprint of the original description (the key of its numeric pieces).
    kane_form : bool
        Whether the description is in Kane form (:class:`~pfaffian.mechanics.kane.KaneSystem`).
    samples : int
        Default number of sample points.
    """

    name: str
    coordinates: tuple[sp.Symbol, ...]
    velocities: tuple[sp.Symbol, ...]
    parameters: dict[sp.Symbol, float]
    input_names: tuple[str, ...]
    n_constraints: int
    coordinate_ranges: dict[sp.Symbol, tuple[float, float]]
    fingerprint: str
    kane_form: bool
    samples: int = 6

    @property
    def n_coordinates(self) -> int:
        """n̂."""
        return len(self.coordinates)

    @property
    def n_inputs(self) -> int:
        """s."""
        return len(self.input_names)

    @property
    def n_speeds(self) -> int:
        """The number of velocities (generalized speeds of a description in Kane form)."""
        return len(self.velocities)

    @property
    def speeds(self) -> tuple[sp.Symbol, ...]:
        """The velocities (generalized speeds of a description in Kane form)."""
        return self.velocities

    def sample_points(self, count: int | None = None, seed: int = 0) -> SamplePoints:
        """Random points over the coordinates, as the original description draws them.

        Parameters
        ----------
        count : int, optional
            Number of points.
        seed : int, optional
            Random seed.

        Returns
        -------
        SamplePoints
            The points.
        """
        return SamplePoints.draw(
            self.coordinates, self.parameters, count or self.samples, seed, self.coordinate_ranges
        )


def _record(reduction: ImplicitReduction) -> str:
    system = reduction.system
    data = {
        "name": system.name,
        "coordinates": [sp.srepr(q) for q in system.coordinates],
        "velocities": [sp.srepr(v) for v in system.velocities],
        "parameters": [[sp.srepr(k), v] for k, v in system.parameters.items()],
        "input_names": list(system.input_names),
        "n_constraints": system.n_constraints,
        "coordinate_ranges": [[sp.srepr(k), *v] for k, v in system.coordinate_ranges.items()],
        "fingerprint": system.fingerprint,
        "kane_form": reduction.kane_form,
        "holonomic": [sp.srepr(h) for h in reduction.holonomic],
        "dependent": [sp.srepr(d) for d in reduction.dependent],
        "quasi_velocities": [sp.srepr(v) for v in reduction.quasi_velocities],
        "initial": reduction.initial.tolist(),
    }
    return json.dumps(data)


def _restore(text: str) -> ImplicitReduction | None:
    """The reduction of a record, or ``None`` if the record or the pieces are unusable."""
    try:
        data = json.loads(text)
        parse = sp.sympify
        record = DescriptionRecord(
            name=data["name"],
            coordinates=tuple(parse(s) for s in data["coordinates"]),
            velocities=tuple(parse(s) for s in data["velocities"]),
            parameters={parse(k): float(v) for k, v in data["parameters"]},
            input_names=tuple(data["input_names"]),
            n_constraints=int(data["n_constraints"]),
            coordinate_ranges={
                parse(k): (float(lo), float(hi)) for k, lo, hi in data["coordinate_ranges"]
            },
            fingerprint=str(data["fingerprint"]),
            kane_form=bool(data["kane_form"]),
        )
        holonomic = [parse(h) for h in data["holonomic"]]
        dependent = [parse(d) for d in data["dependent"]]
        quasi_velocities = [parse(v) for v in data["quasi_velocities"]]
        initial = [float(v) for v in data["initial"]]
    except (ValueError, KeyError, TypeError, sp.SympifyError):
        return None
    matrix = sp.Matrix(len(holonomic), 1, holonomic)
    names = [str(d) for d in dependent]
    if not has_cached_pieces(kernel_key(record.fingerprint, matrix, names, record.kane_form)):
        return None
    return ImplicitReduction(
        record,  # type: ignore[arg-type]  # it has every attribute a reduction with cached pieces reads
        holonomic=holonomic,
        dependent=dependent,
        quasi_velocities=quasi_velocities,
        initial=initial,
    )


def cached_reduction(
    key_parts: Sequence[object], build: Callable[[], ImplicitReduction]
) -> ImplicitReduction:
    """A reduction from the cache, or ``build()`` (then cached).

    Parameters
    ----------
    key_parts : sequence
        Everything the description depends on: the source of the code that builds it, its
        parameter values (the code of ``pfaffian.mechanics`` is added by the cache).
    build : callable
        ``build() -> ImplicitReduction``; called on a miss, a damaged record or missing
        numeric pieces.

    Returns
    -------
    ImplicitReduction
        Over a :class:`DescriptionRecord` when restored, over the built description
        otherwise; the same numbers either way.
    """
    key = fingerprint("reduction snapshot", SNAPSHOT_VERSION, *key_parts)
    text = cached_source(key)
    if text is not None:
        restored = _restore(text)
        if restored is not None:
            return restored
    reduction = build()  # its checks have generated and stored the numeric pieces
    store_source(key, _record(reduction))
    return reduction
