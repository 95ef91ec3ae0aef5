"""Real result folders, made once per session: short runs of the paper's scenario."""

from pathlib import Path

import pytest

from pfaffian.experiments.case import build_case, run_case
from pfaffian.experiments.comparison import compare_controllers, shortened
from pfaffian.experiments.scenario import load_scenario
from pfaffian.folders import atomic_directory
from pfaffian.plotting.comparison import write_run

SCENARIOS = Path(__file__).resolve().parents[2] / "scenarios"
#: Long enough for the vehicle to move a few meters, short enough for a test.
DURATION_S = 4.0


@pytest.fixture(scope="session")
def paper_short():
    return shortened(load_scenario(SCENARIOS / "paper.toml"), DURATION_S)


@pytest.fixture(scope="session")
def compare_folder(paper_short, tmp_path_factory):
    """A comparison's run files (its figures are left out: they take long to save)."""
    out = tmp_path_factory.mktemp("report") / "compare"
    comparison = compare_controllers(paper_short)
    with atomic_directory(out, "compare") as work:
        for label, result in comparison.results.items():
            write_run(work, label.lower(), result, comparison.metrics[label])
        (work / "metrics.json").write_text("{}\n")
    return out


@pytest.fixture(scope="session")
def simulate_folder(paper_short, tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "simulate"
    result, metrics = run_case(build_case(paper_short, "ors"), "compiled")
    with atomic_directory(out, "simulate") as work:
        write_run(work, "ors", result, metrics)
    return out


@pytest.fixture(scope="session")
def sweep_folder(tmp_path_factory):
    """The folder a sweep writes, from the same rows run in this process (no Dask)."""
    from pfaffian.experiments.sweep_runner import run_in_process
    from pfaffian.experiments.sweep_spec import parse_sweep_spec
    from pfaffian.experiments.sweep_store import (
        CASES_FILE,
        rows_frame,
        write_parquet,
        write_sweep_file,
    )
    from pfaffian.folders import write_manifest, written_files

    spec = parse_sweep_spec(
        {
            "name": "report-test",
            "scenario": "paper.toml",
            "samples": 2,
            "seed": 3,
            "duration_s": 2.0,
            "overrides": {"metrics": {"steady_state_start_s": 0.5}},
            "grid": {"controller": ["opid", "ors"], "kappa": [0.2, 0.55]},
            "distributions": {"friction": {"kind": "uniform", "low": 100.0, "high": 180.0}},
        },
        SCENARIOS,
    )
    out = tmp_path_factory.mktemp("report") / "sweep"
    out.mkdir()
    write_sweep_file(out, spec.to_dict())
    write_parquet(rows_frame(run_in_process(spec)), out / CASES_FILE)
    write_manifest(out, "sweep", written_files(out))
    return out
