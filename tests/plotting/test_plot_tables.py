"""metrics_table: a markdown table of the metrics, None-safe, with an optional paper column."""

import pytest

from pfaffian.plotting import metrics_table
from pfaffian.plotting.tables import format_value
from pfaffian.sim.metrics import Metrics


def metrics(scale, **changes):
    values = dict(
        max_position_error_m=0.315 * scale,
        rms_position_error_m=0.146 * scale,
        max_output_error_m=0.306 * scale,
        rms_output_error_m=0.142 * scale,
        max_angle_error_rad={"theta": 0.00783 * scale, "delta_p": 0.000725, "delta_s": None},
        peak_input={"front": 26.63, "center": 26.59, "rear": 26.59, "steering": 0.725},
        peak_wheel_input=26.63,
        peak_steering_input=0.725,
        chattering_rms=0.0732,
        chattering_peak=7.48,
        convergence_time_s=2.756,
        settling_time_s=None,
        circling_speed_mps=17.507,
        boundary_layer_fraction=None,
        assumption9_fraction=1.0,
        assumption11_fraction=0.9951,
        min_eps1_margin=0.0191,
        min_eps2_margin=-0.004,
        wall_s=17.78,
        steps=120000,
    )
    values.update(changes)
    return Metrics(**values)


def rows(table):
    lines = table.strip().splitlines()
    return {line.split(" | ")[0].lstrip("| "): line for line in lines[2:]}


def cells(line):
    return [c.strip() for c in line.strip().strip("|").split("|")]


def test_rows_units_and_formatting():
    table = metrics_table({"OPID": metrics(1.0), "ORS": metrics(0.1)})
    lines = table.strip().splitlines()
    assert cells(lines[0]) == ["metric", "unit", "OPID", "ORS"]
    assert set(cells(lines[1])) <= {":---", "---:"}
    assert all(len(cells(line)) == 4 for line in lines)
    by_name = rows(table)
    expected = [
        "max position error",
        "RMS position error",
        "max output error",
        "RMS output error",
        "max θ error",
        "max δ_p error",
        "max δ_s error",
        "peak input, front",
        "peak input, center",
        "peak input, rear",
        "peak input, steering",
        "chattering RMS",
        "chattering peak",
        "convergence time",
        "mean speed in the speed window (circling)",
        "Assumption 9 held",
        "Assumption 11 held",
        "wall time",
    ]
    for name in expected:
        assert any(row.startswith(name) for row in by_name), name
    position = cells(next(v for k, v in by_name.items() if k.startswith("max position")))
    assert position[1:] == ["m", "0.315", "0.0315"]
    theta = cells(next(v for k, v in by_name.items() if k.startswith("max θ")))
    assert theta[1:] == ["deg", "0.449", "0.0449"]  # radians shown in degrees
    a11 = cells(next(v for k, v in by_name.items() if k.startswith("Assumption 11")))
    assert a11[1:] == ["%", "99.5", "99.5"]
    speed = cells(next(v for k, v in by_name.items() if k.startswith("mean speed")))
    assert speed[1:] == ["m/s", "17.5", "17.5"]
    steps = cells(next(v for k, v in by_name.items() if k.startswith("integration steps")))
    assert steps[2:] == ["120000", "120000"]


def test_none_values_print_as_dash():
    table = metrics_table({"OPID": metrics(1.0, max_position_error_m=None)})
    by_name = rows(table)
    for prefix in ("max position error", "settling time", "max δ_s error", "inside boundary"):
        row = cells(next(v for k, v in by_name.items() if k.startswith(prefix)))
        assert row[2] == "—", prefix


def test_paper_column():
    paper = {
        "OPID": {"max_position_error_m": 0.2},
        "ORS": {
            "max_position_error_m": 0.02,
            "peak_input": {"front": 30.0},
            "max_angle_error_rad.delta_p": 0.001,
        },
    }
    table = metrics_table({"OPID": metrics(1.0), "ORS": metrics(0.1)}, paper=paper)
    lines = table.strip().splitlines()
    assert cells(lines[0]) == ["metric", "unit", "OPID", "OPID (paper)", "ORS", "ORS (paper)"]
    by_name = rows(table)
    position = cells(next(v for k, v in by_name.items() if k.startswith("max position")))
    assert position[2:] == ["0.315", "0.200", "0.0315", "0.0200"]
    front = cells(next(v for k, v in by_name.items() if k.startswith("peak input, front")))
    assert front[3] == "—" and front[5] == "30.0"
    delta = cells(next(v for k, v in by_name.items() if k.startswith("max δ_p")))
    assert delta[5] == format_value(0.001, 57.29577951308232)
    rms = cells(next(v for k, v in by_name.items() if k.startswith("RMS position")))
    assert rms[3] == rms[5] == "—"


def test_paper_only_for_some_controllers():
    table = metrics_table({"OPID": metrics(1.0), "ORS": metrics(0.1)}, {"ORS": {}})
    assert cells(table.splitlines()[0]) == ["metric", "unit", "OPID", "ORS", "ORS (paper)"]


def test_empty_rejected():
    with pytest.raises(ValueError):
        metrics_table({})


@pytest.mark.parametrize(
    "value, text",
    [
        (None, "—"),
        (float("nan"), "—"),
        (0.0, "0"),
        (0.31483, "0.315"),
        (0.0209, "0.0209"),
        (26.6314, "26.6"),
        (9.9996, "10.0"),
        (17.5072, "17.5"),
        (120000, "120000"),
        (0.000725, "7.25e-4"),
        (-0.004074, "-0.00407"),
        (123456.0, "1.23e5"),
    ],
)
def test_format_value(value, text):
    assert format_value(value) == text
