"""Declarative tables of input values: a :class:`Field` per key, checked by one function.

Files (scenarios, sweep specifications) are read into tables of keys; each table is declared
as a mapping ``key → Field`` and read with :func:`parse_table`, which rejects unknown keys,
fills in the defaults, converts and range-checks every given value with
:mod:`pfaffian.checks`, and raises :class:`~pfaffian.errors.ValidationError` naming
``<table>.<key>`` and the field's ``allowed`` text. A table whose keys depend on a ``kind``
(a discriminated union) is read with :func:`parse_tagged`.

Example – a table of two keys, one with a range, one a choice::

    >>> from pfaffian import schema
    >>> FIELDS = {
    ...     "speed_mps": schema.bounded(5.0, 0.01, 100.0, "m/s"),
    ...     "surface": schema.choice("dry", ("dry", "wet")),
    ... }
    >>> schema.parse_table({"speed_mps": 2}, "road", FIELDS)
    {'speed_mps': 2.0, 'surface': 'dry'}
    >>> schema.parse_table({"speed_mps": 200.0}, "road", FIELDS)
    Traceback (most recent call last):
    ...
    pfaffian.errors.ValidationError: road.speed_mps: is 200.0 (allowed: 0.01 ≤ value ≤ 100 m/s)

Why not pydantic: the tables of a scenario depend on its vehicle (its parameters and
uncertainty ranges are data of the :class:`~pfaffian.models.vehicle.Vehicle`), the messages
must be this package's one line (field, what is wrong, allowed range), and a warm command
must start fast; a table of ``Field`` records does all three with no dependency.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Final

import pfaffian.checks as checks
from pfaffian.errors import ValidationError

__all__ = [
    "REQUIRED",
    "Field",
    "bounded",
    "choice",
    "current_keys",
    "custom",
    "integer",
    "pair",
    "parse_table",
    "parse_tagged",
    "positive",
    "real",
    "subtable",
    "text",
]


class _Required:
    def __repr__(self) -> str:
        return "REQUIRED"


#: Default of a key that must be given.
REQUIRED: Final[Any] = _Required()


def _anything(_value: Any) -> bool:
    """Accept every value (the default check of a :class:`Field`).

    Parameters
    ----------
    _value : object
        The converted value.

    Returns
    -------
    bool
        Always ``True``.
    """
    return True


@dataclass(frozen=True)
class Field:
    """Schema of one value of a table.

    Parameters
    ----------
    kind : str
        ``"float"`` (a finite real number), ``"int"`` (an integer, not a float), ``"str"``,
        ``"pair"`` (a list of two finite numbers, e.g. a diagonal), ``"table"`` (a
        mapping, left as given) or ``"custom"`` (read by ``read``).
    default : object
        Value when the key is missing (:data:`REQUIRED`: the key must be given). A key
        whose default is ``None`` (optional, "not set") also reads ``None`` as not given.
    allowed : str
        Human-readable allowed range or form, used in every error of this key.
    check : callable, optional
        Predicate on the converted value (default: any value of the kind).
    read : callable, optional
        ``read(value, where) -> value`` of a ``"custom"`` field: converts and checks a
        value of its own form, raising :class:`~pfaffian.errors.ValidationError`.
    aliases : tuple of str, optional
        Earlier names of the key, still read (:func:`current_keys`; both spellings in one
        table are an error naming both).
    """

    kind: str
    default: Any
    allowed: str
    check: Callable[[Any], bool] = _anything
    read: Callable[[Any, str], Any] | None = None
    aliases: tuple[str, ...] = ()

    def convert(self, value: Any, where: str) -> Any:
        """Convert and check one given value.

        Parameters
        ----------
        value : object
            The value as read from the file.
        where : str
            Dotted field name for the error.

        Returns
        -------
        object
            The value: a float, an int, a str, a list of two floats or the table.

        Raises
        ------
        ValidationError
            If ``value`` is not of the kind or fails :attr:`check`.
        """
        if self.kind == "float":
            return checks.number(value, where, self.allowed, self.check)
        if self.kind == "int":
            return checks.whole(value, where, self.allowed, self.check)
        if self.kind == "table":
            return checks.table(value, where)
        if self.kind == "custom" and self.read is not None:
            return self.read(value, where)
        if self.kind == "pair":
            valid = isinstance(value, list) and len(value) == 2 and all(map(checks.is_real, value))
            converted: Any = [float(v) for v in value] if valid else None
            valid = valid and all(map(math.isfinite, converted))
        else:
            valid, converted = isinstance(value, str), value
        if not (valid and self.check(converted)):
            raise ValidationError(where, f"is {value!r}", self.allowed)
        return converted


def real(default: Any, allowed: str, check: Callable[[float], bool] = _anything) -> Field:
    """A finite real number (any, or those for which ``check`` holds).

    Parameters
    ----------
    default : float
        Default value (or :data:`REQUIRED`, or ``None`` for "not given").
    allowed : str
        The allowed range, e.g. ``"≥ 0 s"``.
    check : callable, optional
        Predicate on the number.

    Returns
    -------
    Field
        The field.
    """
    return Field("float", default, allowed, check)


def positive(default: Any, unit: str) -> Field:
    """A number ``> 0`` in ``unit`` (allowed text ``"> 0 unit"``).

    Parameters
    ----------
    default : float
        Default value.
    unit : str
        Unit, e.g. ``"m/s"`` (may be empty).

    Returns
    -------
    Field
        The field.
    """
    return real(default, f"> 0 {unit}".strip(), lambda v: v > 0)


def bounded(default: Any, low: float, high: float, unit: str) -> Field:
    """A number in ``[low, high]`` (allowed text ``"low ≤ value ≤ high unit"``).

    Parameters
    ----------
    default : float
        Default value.
    low, high : float
        Closed bounds.
    unit : str
        Unit.

    Returns
    -------
    Field
        The field.
    """
    return real(default, f"{low:g} ≤ value ≤ {high:g} {unit}", lambda v: low <= v <= high)


def integer(default: Any, low: int, high: int | None = None, allowed: str | None = None) -> Field:
    """An integer ``≥ low`` (and ``≤ high``).

    Parameters
    ----------
    default : int
        Default value.
    low : int
        Smallest value.
    high : int, optional
        Largest value.
    allowed : str, optional
        The allowed text (default ``"integer ≥ low"`` or ``"integer low … high"``).

    Returns
    -------
    Field
        The field.
    """
    if allowed is None:
        allowed = f"integer ≥ {low}" if high is None else f"integer {low} … {high}"
    return Field("int", default, allowed, lambda v: v >= low and (high is None or v <= high))


def choice(default: Any, choices: tuple[str, ...]) -> Field:
    """One of some strings (allowed text ``"a | b | c"``).

    Parameters
    ----------
    default : str
        Default value.
    choices : tuple of str
        The allowed strings.

    Returns
    -------
    Field
        The field.
    """
    return Field("str", default, " | ".join(choices), lambda v: v in choices)


def text(default: Any = "", allowed: str = "a string") -> Field:
    """Any string.

    Parameters
    ----------
    default : str, optional
        Default value.
    allowed : str, optional
        The allowed text.

    Returns
    -------
    Field
        The field.
    """
    return Field("str", default, allowed)


def pair(default: list[float], allowed: str, check: Callable[[list[float]], bool]) -> Field:
    """Two finite numbers (a list), e.g. the diagonal of a 2 × 2 gain.

    Parameters
    ----------
    default : list of float
        Default value.
    allowed : str
        The allowed text.
    check : callable
        Predicate on the list of two floats.

    Returns
    -------
    Field
        The field.
    """
    return Field("pair", default, allowed, check)


def custom(
    default: Any, allowed: str, read: Callable[[Any, str], Any], aliases: tuple[str, ...] = ()
) -> Field:
    """A value of its own form (e.g. a number or a table of numbers), read by ``read``.

    Parameters
    ----------
    default : object
        Default value.
    allowed : str
        The allowed text.
    read : callable
        ``read(value, where)``: the converted value, or a
        :class:`~pfaffian.errors.ValidationError` naming ``where`` (or a key below it).
    aliases : tuple of str, optional
        Earlier names of the key (:attr:`Field.aliases`).

    Returns
    -------
    Field
        The field.
    """
    return Field("custom", default, allowed, read=read, aliases=aliases)


def subtable() -> Field:
    """A table (``[section]``), validated by its reader; default empty.

    Returns
    -------
    Field
        The field.
    """
    return Field("table", {}, "a table")


def current_keys(raw: object, where: str, fields: Mapping[str, Field]) -> dict[str, Any]:
    """A table with every earlier name of a key (:attr:`Field.aliases`) replaced by its name.

    Parameters
    ----------
    raw : Mapping
        The table as read (or changes to one).
    where : str
        Dotted name of the table (``""`` for the top level of a file).
    fields : Mapping
        Key → :class:`Field`.

    Returns
    -------
    dict
        The same values, under the keys of ``fields`` where an alias was given.

    Raises
    ------
    ValidationError
        For a value that is not a table, or a key given under two of its names (naming both).

    Examples
    --------
    >>> limit = Field("float", None, "> 0", aliases=("limit_Nm",))
    >>> current_keys({"limit_Nm": 3.0}, "motor", {"limit": limit})
    {'limit': 3.0}
    >>> try:
    ...     current_keys({"limit_Nm": 3.0, "limit": 4.0}, "motor", {"limit": limit})
    ... except ValidationError as error:
    ...     print(error)
    motor.limit_Nm: is also given as motor.limit, its name now (allowed: one of the two)
    """
    given = dict(checks.table(raw, where))
    prefix = f"{where}." if where else ""
    for key, field in fields.items():
        for old in field.aliases:
            if old not in given:
                continue
            if key in given:
                message = f"is also given as {prefix}{key}, its name now"
                raise ValidationError(f"{prefix}{old}", message, "one of the two")
            given[key] = given.pop(old)
    return given


def parse_table(raw: object, where: str, fields: Mapping[str, Field]) -> dict[str, Any]:
    """Check a table against its fields: every key known, every value of its field.

    Parameters
    ----------
    raw : Mapping
        The table as read (keys → values).
    where : str
        Dotted name of the table (``""`` for the top level of a file).
    fields : Mapping
        Key → :class:`Field`, in the order the values are checked and listed.

    Returns
    -------
    dict
        Key → converted value for every field, defaults filled in, in ``fields`` order.

    Raises
    ------
    ValidationError
        For a value that is not a table, an unknown key (the first alphabetically), a key
        given under two names (:func:`current_keys`), a missing required key (the first in
        ``fields`` order) or a bad value (named as given: an alias by its old name).
    """
    table = checks.table(raw, where)
    given = current_keys(table, where, fields)
    checks.reject_unknown(given, fields, where)
    prefix = f"{where}." if where else ""
    spelled = {key: old for key, f in fields.items() for old in f.aliases if old in table}
    for key, field in fields.items():
        if field.default is REQUIRED and key not in given:
            raise ValidationError(f"{prefix}{key}", "is missing", field.allowed)
    return {
        key: field.default
        if key not in given or (given[key] is None and field.default is None)
        else field.convert(given[key], f"{prefix}{spelled.get(key, key)}")
        for key, field in fields.items()
    }


def parse_tagged(
    raw: object, where: str, variants: Mapping[str, Mapping[str, Field]], tag: str = "kind"
) -> tuple[str, dict[str, Any]]:
    """Check a table whose keys depend on its ``tag`` value (a discriminated union).

    Parameters
    ----------
    raw : Mapping
        The table as read.
    where : str
        Dotted name of the table.
    variants : Mapping
        Tag value → the fields of that variant (without the tag).
    tag : str, optional
        The key that selects the variant.

    Returns
    -------
    tuple
        The tag value and the variant's values (:func:`parse_table`).

    Raises
    ------
    ValidationError
        For an unknown tag value (field ``<where>.<tag>``) or a bad table of the variant.
    """
    given = checks.table(raw, where)
    kind = given.get(tag)
    if not isinstance(kind, str) or kind not in variants:
        raise ValidationError(f"{where}.{tag}", f"is {kind!r}", " | ".join(variants))
    fields = {tag: choice(kind, tuple(variants)), **variants[kind]}
    named = current_keys(given, where, fields)
    checks.reject_unknown(named, fields, where)
    for key in variants[kind]:
        if key not in named and variants[kind][key].default is REQUIRED:
            raise ValidationError(
                f"{where}.{key}", f"is missing ({tag} {kind!r})", ", ".join(variants[kind])
            )
    values = parse_table(given, where, fields)
    del values[tag]
    return kind, values
