"""Frozen, validated records of a model's physical parameters.

A model subclasses :class:`PhysicalParameters` as a frozen dataclass of float fields and sets
four class attributes: the field prefix of its errors (``"rover"`` → ``rover.l``), the unit
of each field, the fields that may be negative or zero, and the module that holds the sympy
symbol of each field. The record itself imports no sympy: a warm run validates a scenario's
``[vehicle]`` section with it and never derives anything.
Every field is checked on construction; a bad one raises a
:class:`~pfaffian.errors.ValidationError` naming ``<prefix>.<field>`` and its range.
"""

from __future__ import annotations

import importlib
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import TYPE_CHECKING, ClassVar, Self

import pfaffian.checks as checks
from pfaffian.errors import ValidationError

if TYPE_CHECKING:
    import sympy as sp


@dataclass(frozen=True)
class PhysicalParameters:
    """Base of the models' parameter records: real, finite fields, positive unless signed.

    Class attributes (set by each subclass): ``PREFIX`` (str), ``UNITS`` (field → unit; the
    default unit is m), ``SIGNED`` (fields allowed to be zero or negative, e.g. a center of
    mass offset) and ``SYMBOLS_MODULE`` (the module whose ``PARAMETER_SYMBOLS`` maps each
    field to its sympy symbol; imported by :meth:`symbol_values` only).
    """

    PREFIX: ClassVar[str] = "parameters"
    UNITS: ClassVar[Mapping[str, str]] = {}
    SIGNED: ClassVar[frozenset[str]] = frozenset()
    SYMBOLS_MODULE: ClassVar[str] = ""

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            name = f"{self.PREFIX}.{item.name}"
            checks.number(value, name, "a real number")
            if item.name not in self.SIGNED and value <= 0:
                unit = self.UNITS.get(item.name, "m")
                raise ValidationError(name, f"is {value} {unit}", f"> 0 {unit}")

    def symbol_values(self) -> dict[sp.Symbol, float]:
        """Values keyed by the model's sympy symbols (``SYMBOLS_MODULE.PARAMETER_SYMBOLS``).

        Returns
        -------
        dict
            ``{symbol: value}`` for every field.
        """
        symbols: Mapping[str, sp.Symbol] = importlib.import_module(
            self.SYMBOLS_MODULE
        ).PARAMETER_SYMBOLS
        return {symbols[k]: float(v) for k, v in asdict(self).items()}

    @classmethod
    def from_mapping(cls, values: Mapping[str, float]) -> Self:
        """Build from a mapping, rejecting unknown keys.

        Parameters
        ----------
        values : Mapping[str, float]
            Field names and values; missing fields take the defaults.

        Returns
        -------
        PhysicalParameters
            The validated parameters (an instance of the subclass).
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise ValidationError(
                f"{cls.PREFIX}.{unknown[0]}",
                f"is not a {cls.PREFIX} parameter",
                ", ".join(sorted(known)),
            )
        return cls(**dict(values))
