"""The base checks: one type test, one wording, field and allowed range in every error."""

import math

import numpy as np
import pytest

from pfaffian import checks, schema
from pfaffian.errors import ValidationError


@pytest.mark.parametrize(
    ("value", "real", "integer"),
    [(1, True, True), (1.5, True, False), (np.float64(2.0), True, False),
     (np.int64(3), True, True), (True, False, False), (np.bool_(True), False, False),
     ("1", False, False), (None, False, False), (1 + 0j, False, False)],
)  # fmt: skip
def test_type_tests(value, real, integer):
    assert checks.is_real(value) is real
    assert checks.is_integer(value) is integer


@pytest.mark.parametrize(
    ("value", "message"),
    [("ice", "x: is 'ice', not a number (allowed: > 0 m)"),
     (True, "x: is True, not a number (allowed: > 0 m)"),
     (math.inf, "x: is inf, not a finite number (allowed: > 0 m)"),
     (math.nan, "x: is nan, not a finite number (allowed: > 0 m)"),
     (-1.0, "x: is -1.0 (allowed: > 0 m)")],
)  # fmt: skip
def test_number_wording(value, message):
    with pytest.raises(ValidationError) as info:
        checks.number(value, "x", "> 0 m", lambda v: v > 0)
    assert str(info.value) == message and info.value.field == "x"


def test_whole_rejects_floats_and_booleans():
    assert checks.whole(np.int64(4), "n", "≥ 1", lambda v: v >= 1) == 4
    for bad in (2.0, True, "2"):
        with pytest.raises(ValidationError, match="not an integer"):
            checks.whole(bad, "n", "≥ 1")
    with pytest.raises(ValidationError, match=r"^n: is 0 \(allowed: ≥ 1\)$"):
        checks.whole(0, "n", "≥ 1", lambda v: v >= 1)


def test_tables_and_unknown_keys():
    with pytest.raises(ValidationError, match=r"a table \[grid\]"):
        checks.table([1], "grid")
    with pytest.raises(ValidationError) as info:
        checks.reject_unknown({"b": 1, "zz": 2, "aa": 3}, ("b", "c"), "t")
    assert info.value.field == "t.aa" and info.value.allowed == "b, c"


FIELDS = {
    "speed_mps": schema.bounded(5.0, 0.01, 100.0, "m/s"),
    "count": schema.integer(3, 1, 10),
    "gain": schema.pair([1.0, 1.0], "two numbers > 0", lambda v: min(v) > 0),
    "surface": schema.choice("dry", ("dry", "wet")),
    "path": schema.text(schema.REQUIRED, "a path"),
}


def test_parse_table_fills_defaults_and_converts():
    values = schema.parse_table({"path": "a.toml", "speed_mps": 2, "gain": [1, 2]}, "t", FIELDS)
    assert values == {"speed_mps": 2.0, "count": 3, "gain": [1.0, 2.0], "surface": "dry",
                      "path": "a.toml"}  # fmt: skip
    assert type(values["speed_mps"]) is float


@pytest.mark.parametrize(
    ("given", "field", "allowed"),
    [({}, "t.path", "a path"),
     ({"path": "a", "extra": 1}, "t.extra", ", ".join(FIELDS)),
     ({"path": "a", "count": 1.0}, "t.count", "integer 1 … 10"),
     ({"path": "a", "count": 11}, "t.count", "integer 1 … 10"),
     ({"path": "a", "gain": [1.0, math.inf]}, "t.gain", "two numbers > 0"),
     ({"path": "a", "gain": [1.0, True]}, "t.gain", "two numbers > 0"),
     ({"path": "a", "surface": "ice"}, "t.surface", "dry | wet"),
     ({"path": 3}, "t.path", "a path")],
)  # fmt: skip
def test_parse_table_errors_name_the_key_and_the_range(given, field, allowed):
    with pytest.raises(ValidationError) as info:
        schema.parse_table(given, "t", FIELDS)
    assert (info.value.field, info.value.allowed) == (field, allowed)


def test_parse_tagged_selects_the_fields_by_kind():
    variants = {
        "uniform": {"low": schema.real(schema.REQUIRED, "a number"),
                    "high": schema.real(schema.REQUIRED, "a number")},
        "normal": {"mean": schema.real(schema.REQUIRED, "a number"),
                   "std": schema.positive(schema.REQUIRED, "")},
    }  # fmt: skip
    assert schema.parse_tagged({"kind": "normal", "mean": 1, "std": 2}, "d", variants) == (
        "normal",
        {"mean": 1.0, "std": 2.0},
    )
    for given, field, fragment in [
        ({"kind": "beta"}, "d.kind", "uniform | normal"),
        ({"low": 1.0}, "d.kind", "uniform | normal"),
        (
            {"kind": "uniform", "low": 1.0},
            "d.high",
            r"missing \(kind 'uniform'\) \(allowed: low, high\)",
        ),
        ({"kind": "uniform", "low": 1.0, "high": 2.0, "std": 1.0}, "d.std", "not a known key"),
        ({"kind": "normal", "mean": 1.0, "std": 0.0}, "d.std", "> 0"),
    ]:
        with pytest.raises(ValidationError, match=fragment) as info:
            schema.parse_tagged(given, "d", variants)
        assert info.value.field == field
