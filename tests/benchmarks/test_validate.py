"""pfaffian validate: benchmarks pass, the JSON has the documented shape, errors are one line."""

import json

import pytest

from pfaffian.benchmarks import BENCHMARKS, run_benchmarks
from pfaffian.cli import main
from pfaffian.errors import ValidationError


def test_small_benchmarks_pass():
    results = run_benchmarks(["chaplygin_sleigh", "kane_cart", "rolling_disk"])
    assert [r.name for r in results] == ["rolling_disk", "chaplygin_sleigh", "kane_cart"]
    for result in results:
        assert result.passed, result.errors
        assert all(e < 1e-12 for e in result.errors.values())


def test_whipple_json_at_user_speeds(whipple, capsys):
    assert main(["validate", "whipple", "--speeds", "3", "4.6", "--json"]) == 0
    record = json.loads(capsys.readouterr().out)
    assert set(record["eigenvalues"]) == {"3", "4.6"}
    assert all(len(pair) == 2 for pair in record["eigenvalues"]["4.6"])
    assert len(record["eigenvalues"]["3"]) == 4
    assert abs(record["weave_speed"] - 4.29238253634111) < 1e-9
    assert abs(record["capsize_speed"] - 6.02426201538837) < 1e-9
    assert record["passed"] is True
    assert max(record["errors"].values()) < 1e-10


def test_all_benchmarks_human_output(whipple, capsys):
    assert main(["validate"]) == 0
    out = capsys.readouterr().out
    for name in BENCHMARKS:
        assert f"{name}: pass" in out


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["validate", "unicycle"], "name"),
        (["validate", "rolling_disk", "--speeds", "3"], "--speeds"),
        (["validate", "whipple", "--speeds", "nan"], "--speeds"),
        (["validate", "whipple", "--speeds", "-1"], "--speeds"),
    ],
)
def test_bad_input_is_one_line(argv, field, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and field in err


def test_unknown_name_in_python():
    with pytest.raises(ValidationError, match="name"):
        run_benchmarks(["unicycle"])
