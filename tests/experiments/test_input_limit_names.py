"""The motor limits' unit-neutral names, their old names as aliases, and their units (issue 17).

``[actuators] input_limit`` and ``input_rate_limit_per_s`` (once ``torque_limit_Nm`` and
``rate_limit_Nm_per_s``) are in each input's unit: N·m for the rover's torques, N for the
Chaplygin sleigh's thrust. Every error path is one line naming the field, exit 2 at the CLI.
"""

from __future__ import annotations

import copy
from pathlib import Path

import pytest

from pfaffian import cli, schema
from pfaffian.errors import ValidationError
from pfaffian.experiments.control_sections import RENAMED, group_units, limit_unit
from pfaffian.experiments.scenario import parse_scenario
from pfaffian.experiments.sweep_spec import input_units, parse_sweep_spec
from pfaffian.metric_names import RENAMED_AXES, current_name
from pfaffian.models.vehicle import vehicle_by_name

ROOT = Path(__file__).resolve().parents[2]
SCENARIOS = ROOT / "scenarios"
BASE = {"vehicle": {"name": "rover"}, "simulation": {"duration_s": 1.0},
        "metrics": {"steady_state_start_s": 0.5}}  # fmt: skip
SLEIGH = {**BASE, "vehicle": {"name": "chaplygin-sleigh"}, "reference": {"kind": "lane-change"}}
BOTH = (
    "actuators.torque_limit_Nm: is also given as actuators.input_limit, its name now "
    "(allowed: one of the two)"
)


def scenario(base=BASE, **sections):
    return parse_scenario({**base, **sections})


def test_old_and_new_names_read_the_same_limits():
    for old, new in RENAMED.items():
        for value in (25.0, {"front": 10.0, "steering": 1.5}):
            assert scenario(actuators={old: value}).section("actuators") == scenario(
                actuators={new: value}
            ).section("actuators")
    assert set(scenario().section("actuators")) == set(RENAMED.values())


def test_both_spellings_in_one_section_are_one_error_naming_both():
    with pytest.raises(ValidationError) as info:
        scenario(actuators={"torque_limit_Nm": 20.0, "input_limit": 30.0})
    assert str(info.value) == BOTH
    with pytest.raises(ValidationError) as info:
        scenario(actuators={"input_rate_limit_per_s": 1.0, "rate_limit_Nm_per_s": 1.0})
    assert info.value.field == "actuators.rate_limit_Nm_per_s"
    assert "actuators.input_rate_limit_per_s" in info.value.message


def test_changes_by_the_old_name_replace_a_value_given_by_the_new_one():
    base = scenario(actuators={"input_limit": 30.0})
    changed = base.with_changes({"actuators": {"torque_limit_Nm": 40.0}})
    assert changed.section("actuators")["input_limit"] == 40.0
    with pytest.raises(ValidationError) as info:  # both in one change: still an error
        base.with_changes({"actuators": {"torque_limit_Nm": 40.0, "input_limit": 1.0}})
    assert str(info.value) == BOTH


def test_an_unknown_key_lists_the_names_now():
    with pytest.raises(ValidationError) as info:
        scenario(actuators={"torque_limit": 20.0})
    assert info.value.field == "actuators.torque_limit"
    assert "input_limit" in info.value.allowed and "input_rate_limit_per_s" in info.value.allowed


def test_the_messages_state_the_units_of_the_vehicle_inputs():
    rover, sleigh = vehicle_by_name("rover"), vehicle_by_name("chaplygin-sleigh")
    assert set(group_units(rover).values()) == {"N·m"}
    assert group_units(sleigh) == {"thrust": "N", "yaw": "N·m"}
    assert limit_unit("input_limit", rover) == "N·m"
    assert limit_unit("input_rate_limit_per_s", rover) == "N·m/s"
    assert limit_unit("input_limit", sleigh) == "in each input's unit (thrust: N, yaw: N·m)"
    with pytest.raises(ValidationError) as info:
        scenario(actuators={"input_limit": -1.0})
    assert "0 < value ≤ 1e6 N·m," in info.value.allowed
    with pytest.raises(ValidationError) as info:
        scenario(SLEIGH, actuators={"input_rate_limit_per_s": {"thrust": 0.0}})
    assert str(info.value) == (
        "actuators.input_rate_limit_per_s.thrust: is 0.0 (allowed: 0 < value ≤ 1e6 N/s)"
    )
    with pytest.raises(ValidationError) as info:
        scenario(SLEIGH, actuators={"input_limit": {"yaw": "big"}})
    assert info.value.field == "actuators.input_limit.yaw" and "1e6 N·m" in info.value.allowed
    with pytest.raises(ValidationError) as info:
        scenario(SLEIGH, actuators={"input_limit": {"wheels": 1.0}})
    assert str(info.value) == (
        "actuators.input_limit.wheels: is not an input group (allowed: thrust, yaw)"
    )


def test_a_group_mixing_units_states_no_unit():
    import dataclasses

    sleigh = vehicle_by_name("chaplygin-sleigh")
    mixed = dataclasses.replace(sleigh, torque_groups={"all": ("F_thrust", "M_yaw")})
    assert group_units(mixed) == {"all": None}
    assert limit_unit("input_limit", mixed) == "in each input's unit"


SWEEP = {
    "scenario": "paper.toml",
    "duration_s": 0.2,
    "overrides": {"metrics": {"steady_state_start_s": 0.0, "speed_window_start_s": 0.0}},
    "grid": {"controller": ["ors"]},
}


def sweep_of(**changes):
    raw = copy.deepcopy(SWEEP)
    raw.update(changes)
    return parse_sweep_spec(raw, SCENARIOS)


def test_old_sweep_axes_read_under_their_names_now():
    assert set(RENAMED_AXES) == {f"actuators.{old}" for old in RENAMED}
    old = sweep_of(grid={"controller": ["ors"], "actuators": {"torque_limit_Nm": [20.0, 40.0]}})
    new = sweep_of(grid={"controller": ["ors"], "actuators.input_limit": [20.0, 40.0]})
    assert old.grid == new.grid and old.grid["actuators.input_limit"] == (20.0, 40.0)
    assert old.case(1).changes["actuators"] == {"input_limit": 40.0}
    drawn = {"kind": "uniform", "low": 1.0, "high": 2.0}
    spec = sweep_of(samples=2, distributions={"actuators.rate_limit_Nm_per_s": drawn})
    assert set(spec.distributions) == {"actuators.input_rate_limit_per_s"}


@pytest.mark.parametrize("table", ["grid", "distributions"])
def test_both_spellings_of_an_axis_are_one_error_naming_both(table):
    value = [20.0] if table == "grid" else {"kind": "uniform", "low": 1.0, "high": 2.0}
    axes = {"actuators": {"torque_limit_Nm": value, "input_limit": value}}
    changes = {"grid": {"controller": ["ors"], **axes}} if table == "grid" else {
        "distributions": axes, "samples": 2}  # fmt: skip
    with pytest.raises(ValidationError) as info:
        sweep_of(**changes)
    assert str(info.value) == (
        f"{table}.actuators.torque_limit_Nm: is also given as {table}.actuators.input_limit, "
        "its name now (allowed: one of the two)"
    )


def test_overrides_by_the_old_name():
    overrides = copy.deepcopy(SWEEP["overrides"])
    spec = sweep_of(overrides={**overrides, "actuators": {"torque_limit_Nm": 30.0}})
    assert spec.base.section("actuators")["input_limit"] == 30.0
    both = {"torque_limit_Nm": 30.0, "input_limit": 30.0}
    with pytest.raises(ValidationError) as info:
        sweep_of(overrides={**overrides, "actuators": both})
    assert info.value.field == "overrides.actuators.torque_limit_Nm"
    assert "\n" not in str(info.value)


def test_a_drawn_limit_out_of_range_states_the_unit():
    drawn = {"kind": "uniform", "low": 1.0, "high": 1e7}
    with pytest.raises(ValidationError) as info:
        sweep_of(samples=2, distributions={"actuators.input_limit": drawn})
    assert info.value.field == "distributions.actuators.input_limit.high"
    assert info.value.allowed.endswith("N·m")


def test_an_old_sweep_folder_reads_its_limit_axes_under_the_names_now(tmp_path):
    import pyarrow as pa
    import pyarrow.parquet as pq
    from tests.experiments.test_sweep_report import OPTIONS, synthetic_cases

    from pfaffian.experiments.sweep_report import summarize, summary_markdown
    from pfaffian.experiments.sweep_store import (
        CASES_FILE,
        load_cases,
        read_sweep_file,
        write_sweep_file,
    )

    assert current_name("actuators.rate_limit_Nm_per_s") == "actuators.input_rate_limit_per_s"
    spec = sweep_of(grid={"controller": ["opid", "ors"], "actuators.input_limit": [20.0, 40.0]})
    meta = spec.to_dict()
    old = {"actuators.input_limit": "actuators.torque_limit_Nm"}
    meta["grid"] = {old.get(axis, axis): values for axis, values in meta["grid"].items()}
    for key in ("given_axes", "varying_axes"):
        meta[key] = [old.get(axis, axis) for axis in meta[key]]
    del meta["input_units"]
    write_sweep_file(tmp_path, meta)
    cases = synthetic_cases().assign(**{"actuators.torque_limit_Nm": 20.0})
    pq.write_table(pa.Table.from_pandas(cases, preserve_index=False), tmp_path / CASES_FILE)
    read = read_sweep_file(tmp_path)
    assert "actuators.input_limit" in read["grid"]
    assert "actuators.input_limit" in read["varying_axes"]
    table = load_cases(tmp_path)
    assert "actuators.input_limit" in table and "actuators.torque_limit_Nm" not in table
    text = summary_markdown(read, table, summarize(table, OPTIONS))
    assert "actuators.input_limit" in text and "chattering (N·m)" in text


def test_input_units_name_every_input_of_the_groups():
    assert input_units(vehicle_by_name("chaplygin-sleigh")) == {"F_thrust": "N", "M_yaw": "N·m"}
    assert set(input_units(vehicle_by_name("rover")).values()) == {"N·m"}


def test_current_keys_on_its_own():
    fields = {"limit": schema.real(None, "> 0"), "other": schema.real(None, "any")}
    fields["limit"] = schema.Field("float", None, "> 0", aliases=("old",))
    assert schema.current_keys({"old": 1.0, "other": 2.0}, "t", fields) == {
        "other": 2.0,
        "limit": 1.0,
    }
    with pytest.raises(ValidationError) as info:
        schema.current_keys([1.0], "t", fields)
    assert info.value.field == "t"


def write(tmp_path, name, text):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def one_error_line(capsys):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "Traceback" not in err[0]
    return err[0]


PAPER = (SCENARIOS / "paper.toml").read_text()


@pytest.mark.parametrize(
    ("actuators", "expected"),
    [
        ("torque_limit_Nm = 20.0\ninput_limit = 30.0\n", f"pfaffian: error: {BOTH}"),
        ("torque_limit = 20.0\n", "pfaffian: error: actuators.torque_limit: "),
        ("input_limit = { wheels = 3.0 }\n", "pfaffian: error: actuators.input_limit.wheels: "),
        ("rate_limit_Nm_per_s = -1.0\n", "pfaffian: error: actuators.rate_limit_Nm_per_s: "),
    ],
)
def test_cli_exits_2_with_one_line(tmp_path, capsys, actuators, expected):
    path = write(tmp_path, "bad.toml", f"{PAPER}\n[actuators]\n{actuators}")
    status = cli.main(["simulate", path, "--controller", "ors"])
    line = one_error_line(capsys)
    assert status == 2 and line.startswith(expected), line


def test_cli_names_the_thrust_unit_of_the_sleigh(tmp_path, capsys):
    text = (SCENARIOS / "vehicles" / "chaplygin-sleigh.toml").read_text()
    path = write(tmp_path, "sleigh.toml", f"{text}\n[actuators]\ninput_limit = {{ thrust = -2 }}\n")
    status = cli.main(["simulate", path, "--controller", "ors"])
    line = one_error_line(capsys)
    assert status == 2
    assert line == (
        "pfaffian: error: actuators.input_limit.thrust: is -2 (allowed: 0 < value ≤ 1e6 N)"
    )


def test_cli_sweep_with_both_axis_spellings_exits_2(tmp_path, capsys):
    spec = (
        f'scenario = "{(SCENARIOS / "paper.toml").as_posix()}"\n'
        "[grid]\nactuators.torque_limit_Nm = [20.0]\nactuators.input_limit = [30.0]\n"
    )
    path = write(tmp_path, "sweep.toml", spec)
    status = cli.main(["sweep", path, "--out", str(tmp_path / "out")])
    line = one_error_line(capsys)
    assert status == 2
    assert line == (
        "pfaffian: error: grid.actuators.torque_limit_Nm: is also given as "
        "grid.actuators.input_limit, its name now (allowed: one of the two)"
    )
    assert not (tmp_path / "out").exists()


def test_a_tagged_table_reads_an_alias_too():
    variants = {"box": {"side": schema.Field("float", schema.REQUIRED, "> 0", aliases=("a",))}}
    assert schema.parse_tagged({"kind": "box", "a": 2.0}, "shape", variants) == (
        "box",
        {"side": 2.0},
    )
    with pytest.raises(ValidationError) as info:
        schema.parse_tagged({"kind": "box", "a": 2.0, "side": 1.0}, "shape", variants)
    assert info.value.field == "shape.a"
