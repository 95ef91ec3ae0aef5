"""Frozen, validated records of a model's physical parameters.

A model subclasses :class:`PhysicalParameters` as a frozen dataclass of float fields and sets
four class attributes: the field prefix of its errors (``"rover"`` → ``rover.l``), the unit
of each field, the fields that may be negative or zero, and the sympy symbol of each field.
Every field is checked on construction; a bad one raises a
:class:`~pfaffian.errors.ValidationError` naming ``<prefix>.<field>`` and its range.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import ClassVar, Self

import sympy as sp

import pfaffian.checks as checks
from pfaffian.errors import ValidationError


@dataclass(frozen=True)
class PhysicalParameters:
    """Base of the models' parameter records: real, finite fields, positive unless signed.

    Class attributes (set by each subclass): ``PREFIX`` (str), ``UNITS`` (field → unit; the
    default unit is m), ``SIGNED`` (fields allowed to be zero or negative, e.g. a center of
    mass offset) and ``SYMBOLS`` (field → sympy symbol).
    """

    PREFIX: ClassVar[str] = "parameters"
    UNITS: ClassVar[Mapping[str, str]] = {}
    SIGNED: ClassVar[frozenset[str]] = frozenset()
    SYMBOLS: ClassVar[Mapping[str, sp.Symbol]] = {}

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            name = f"{self.PREFIX}.{item.name}"
            checks.number(value, name, "a real number")
            if item.name not in self.SIGNED and value <= 0:
                unit = self.UNITS.get(item.name, "m")
                raise ValidationError(name, f"is {value} {unit}", f"> 0 {unit}")

    def symbol_values(self) -> dict[sp.Symbol, float]:
        """Values keyed by the model's sympy symbols.

        Returns
        -------
        dict
            ``{symbol: value}`` for every field.
        """
        return {self.SYMBOLS[k]: float(v) for k, v in asdict(self).items()}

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
