"""Streamed runs: a chunked run equals a one-shot run bit for bit, and so do its files."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from pfaffian.experiments.case import build_case, result_layout, run_case, stream_case
from pfaffian.experiments.scenario import load_scenario
from pfaffian.sim.compiled import run_compiled
from pfaffian.sim.result import ResultWriter
from pfaffian.sim.streaming import SeriesCollector, chunks, logged_steps

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]


def _parts(case):
    return (case.plant, case.tracker), (case.q0, case.eta0, case.settings, case.spec)


def _same_run(a, b):
    """Same times, series and metrics (but the wall time), exactly."""
    assert np.array_equal(a.result.time, b.result.time)
    assert a.result.series.keys() == b.result.series.keys()
    for key, values in a.result.series.items():
        assert np.array_equal(values, b.result.series[key]), key
    ra, rb = a.metrics.report(), b.metrics.report()
    ra.pop("wall_s"), rb.pop("wall_s")
    assert ra == rb


def test_chunks_cover_every_step_once():
    for steps, size in [(5, 2), (6, 3), (7, 100), (1, 1)]:
        plan = chunks(steps, size)
        evaluated = [k for c in plan for k in range(c.first, c.last + 1)]
        assert evaluated == list(range(steps + 1))
        assert plan[-1].stop == steps + 1
        logged = np.concatenate([logged_steps(c, 3) for c in plan])
        assert logged.tolist() == list(range(0, steps + 1, 3))


@pytest.fixture(scope="module")
def paper_case():
    """The paper case shortened to 3 s, logged every 10th step (as the paper scenario)."""
    scenario = load_scenario(ROOT / "scenarios" / "paper.toml").with_changes(
        {
            "simulation": {"duration_s": 3.0},
            "metrics": {"steady_state_start_s": 1.0, "speed_window_start_s": 2.0},
        }
    )
    return build_case(scenario, "ors")


def test_chunked_run_equals_one_shot_run(paper_case):
    controls, rest = _parts(paper_case)
    whole = run_compiled(*controls, paper_case.reference, *rest, chunk_steps=10**9)
    # chunks that do not divide the horizon nor the log decimation; the reference as one
    # table (every dt/2) and produced window by window (every dt only: Euler)
    _same_run(whole, run_compiled(*controls, paper_case.reference, *rest, chunk_steps=693))
    source = build_case(paper_case.scenario, "ors").reference_source
    _same_run(whole, run_compiled(*controls, source, *rest, chunk_steps=400))
    assert source.cached is None  # the whole table was never made


def test_chunked_rk4_run_equals_one_shot_run(paper_case):
    case = build_case(
        paper_case.scenario.with_changes({"simulation": {"integrator": "rk4"}}), "opid"
    )
    controls, rest = _parts(case)
    whole = run_compiled(*controls, case.reference, *rest, chunk_steps=10**9)
    source = build_case(case.scenario, "opid").reference_source
    _same_run(whole, run_compiled(*controls, source, *rest, chunk_steps=517))


def test_path_reference_windows_equal_the_table():
    scenario = load_scenario(ROOT / "scenarios/vehicles/differential-drive-lane-change.toml")
    scenario = scenario.with_changes(
        {"simulation": {"duration_s": 12.0}, "metrics": {"steady_state_start_s": 5.0}}
    )
    case = build_case(scenario, "ors")
    controls, rest = _parts(case)
    whole = run_compiled(*controls, case.reference, *rest, chunk_steps=10**9)
    source = build_case(scenario, "ors").reference_source
    _same_run(whole, run_compiled(*controls, source, *rest, chunk_steps=2500))


def test_streamed_files_equal_the_in_memory_result(paper_case, tmp_path):
    result, metrics = run_case(paper_case)
    result.to_netcdf(tmp_path / "whole.nc")
    result.to_csv(tmp_path / "whole.csv")
    names, units = result_layout(paper_case)
    netcdf, csv = tmp_path / "streamed.nc", tmp_path / "streamed.csv"
    with ResultWriter(names, units, netcdf=netcdf, csv=csv) as writer:
        streamed, attributes = stream_case(build_case(paper_case.scenario, "ors"), writer)
        writer.attributes.update(attributes)
    assert streamed.report()["max_position_error_m"] == metrics.max_position_error_m
    expected = result.to_dataset()
    with xr.open_dataset(netcdf) as got, xr.open_dataset(tmp_path / "whole.nc") as whole:
        for data in (got, whole):
            assert data.attrs.pop("wall_s") > 0
        expected.attrs.pop("wall_s")
        assert got.identical(expected)
        assert whole.identical(expected)
        assert got["q_full"].sizes["time"] == result.time.size == 301
    assert csv.read_text() == (tmp_path / "whole.csv").read_text()
    # the CSV holds the same numbers (text that reads back to the same floats)
    table = np.loadtxt(csv, delimiter=",", skiprows=1)
    assert np.array_equal(table[:, 0], result.time)
    assert np.array_equal(table[:, 1:8], result.series["q"])


def test_collector_concatenates_in_order():
    collector = SeriesCollector()
    for start in (0, 3):
        time = np.arange(start, start + 3, dtype=float)
        collector.append(time, {"beta": time * 2, "q": np.ones((3, 2)) * start})
    times, series = collector.concatenated()
    assert times.tolist() == [0, 1, 2, 3, 4, 5]
    assert series["beta"].tolist() == [0, 2, 4, 6, 8, 10]
    assert series["q"].shape == (6, 2)


def test_chunked_streamed_files_hold_the_numbers_of_the_savetxt_files(
    paper_case, tmp_path, monkeypatch
):
    """Long-run files (chunks dividing neither the horizon nor the log decimation, written by
    the background thread) equal the in-memory result's: the netCDF dataset identically, the
    CSV as numbers (the %.18e text of np.savetxt, as written before, reads to the same bits)."""
    import pfaffian.sim.compiled as compiled

    result, _ = run_case(paper_case)
    run_chunks, calls = compiled.run_chunks, []

    def chunked(*args):  # 693 steps a call: 70 logged rows, then 69, ...
        def on_chunk(*chunk):
            calls.append(chunk[2])
            args[6](*chunk)

        return run_chunks(*args[:6], on_chunk, 693, *args[8:])

    monkeypatch.setattr(compiled, "run_chunks", chunked)
    names, units = result_layout(paper_case)
    netcdf, csv = tmp_path / "streamed.nc", tmp_path / "streamed.csv"
    with ResultWriter(names, units, netcdf=netcdf, csv=csv) as writer:
        _, attributes = stream_case(build_case(paper_case.scenario, "ors"), writer)
        writer.attributes.update(attributes)
        assert writer._thread is not None  # written in the background
    assert len(calls) == 5 and sum(calls) == 301
    expected = result.to_dataset()
    expected.attrs.pop("wall_s")
    with xr.open_dataset(netcdf) as got:
        got.attrs.pop("wall_s")
        assert got.identical(expected)
    table = np.hstack(
        [result.time[:, None]] + [v.reshape(v.shape[0], -1) for v in result.series.values()]
    )
    before = tmp_path / "before.csv"
    header = csv.read_text().splitlines()[0]
    np.savetxt(before, table, delimiter=",", header=header, comments="")
    assert before.read_text().splitlines()[0] == header
    old, new = (np.loadtxt(p, delimiter=",", skiprows=1) for p in (before, csv))
    assert old.shape == new.shape == (301, table.shape[1])
    assert np.array_equal(old.view(np.int64), new.view(np.int64))


def test_smoothstep_is_its_polynomials_everywhere():
    from pfaffian.sim.reference import _smoothstep_polynomials, smoothstep

    x = np.concatenate([np.linspace(-1.0, 2.0, 3001), [0.0, -0.0, 1.0, 5e-324, 1 - 1e-16]])
    for part in (x, x[x > 1.0], x[x < 0.0], x[(x > 0.0) & (x < 1.0)]):
        everywhere = _smoothstep_polynomials(np.clip(part, 0.0, 1.0))
        for got, want in zip(smoothstep(part), everywhere, strict=True):
            assert np.array_equal(got.view(np.int64), want.view(np.int64))
