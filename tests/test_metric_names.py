"""Tables and options an earlier version wrote with the ``*_Nm`` names still read."""

import pyarrow as pa
import pyarrow.parquet as pq

from pfaffian.experiments.sweep_spec import ReportOptions, parse_report_options
from pfaffian.experiments.sweep_store import (
    CASES_FILE,
    PARTS_DIR,
    consolidate,
    load_cases,
    write_part,
)
from pfaffian.metric_names import RENAMED, current_names

OLD_ROW = {
    "case": 0,
    "status": "ok",
    "chattering_Nm": 0.07,
    "chattering_peak_Nm": 0.9,
    "peak_wheel_torque_Nm": 26.6,
    "peak_torque_Nm_front": 26.6,
    "max_position_error_m": 0.02,
}


def test_an_old_sweep_table_reads_with_the_current_names(tmp_path):
    pq.write_table(pa.Table.from_pylist([OLD_ROW]), tmp_path / CASES_FILE)
    table = load_cases(tmp_path)
    assert list(table.columns) == [
        "case", "status", "chattering_rms", "chattering_peak", "peak_wheel_input",
        "peak_input_front", "max_position_error_m",
    ]  # fmt: skip
    assert table["chattering_rms"].iloc[0] == 0.07
    chosen = load_cases(tmp_path, columns=["case", "chattering_rms"], exclude=["case"])
    assert list(chosen.columns) == ["chattering_rms"]


def test_a_resumed_old_sweep_merges_old_and_new_columns(tmp_path):
    pq.write_table(pa.Table.from_pylist([OLD_ROW]), tmp_path / CASES_FILE)
    (tmp_path / PARTS_DIR).mkdir()
    write_part(tmp_path, [{**current_names(OLD_ROW), "case": 1, "chattering_rms": 0.5}], "b0")
    consolidate(tmp_path, total=2)
    table = load_cases(tmp_path)
    assert "chattering_Nm" not in table.columns
    assert list(table["chattering_rms"]) == [0.07, 0.5]
    assert list(table["peak_input_front"]) == [26.6, 26.6]


def test_report_options_of_an_old_spec_or_sweep_json():
    assert parse_report_options({"chattering_metric": "chattering_peak_Nm"}).chattering_metric == (
        "chattering_peak"
    )
    assert ReportOptions(chattering_metric="chattering_Nm").chattering_metric == "chattering_rms"
    assert all(old.endswith("_Nm") and not new.endswith("_Nm") for old, new in RENAMED.items())
