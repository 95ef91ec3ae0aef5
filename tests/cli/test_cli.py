"""The pfaffian command: exit codes, JSON keys, files, atomic outputs (issues 4 and 5)."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from pfaffian import cli, folders

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]

SHORT = ["--duration", "2"]


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """A 3 s version of the paper scenario whose steady state starts at 1.5 s."""
    path = tmp_path_factory.mktemp("scenario") / "short.toml"
    text = (ROOT / "scenarios" / "paper.toml").read_text()
    text = text.replace("duration_s = 120.0", "duration_s = 3.0")
    text = text.replace("steady_state_start_s = 15.0", "steady_state_start_s = 1.5")
    path.write_text(text)
    return str(path)


def run(*args):
    return subprocess.run(
        [sys.executable, "-m", "pfaffian.cli", *args], capture_output=True, text=True, check=False
    )


def test_gains_json():
    done = run("gains", "--kv", "1", "1", "--ke", "1", "1", "--tf", "10", "--json")
    assert done.returncode == 0
    record = json.loads(done.stdout)
    assert set(record) >= {"K_I", "K_p", "K_d", "det_BLf12"}
    assert record["K_p"][0][0] == pytest.approx(1.1961, abs=1e-4)
    assert record["det_BLf12"] == pytest.approx(1.547e12, rel=1e-3)


def test_simulate_json_keys_and_files(tmp_path, short):
    out = tmp_path / "run"
    done = run("simulate", short, "--controller", "ors", "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    for key in (
        "max_position_error_m", "rms_position_error_m", "max_output_error_m",
        "rms_output_error_m", "peak_wheel_input", "peak_steering_input",
        "chattering_rms", "wall_s", "steps",
    ):  # fmt: skip
        assert key in record
    assert record["steps"] == 3000
    for key in ("max_position_error_m", "rms_output_error_m", "chattering_rms"):
        assert 0 < record[key] < 1, key
    assert {p.name for p in out.iterdir()} == {
        "ors.nc",
        "ors.csv",
        "ors_metrics.json",
        "COMPLETE",
        folders.MANIFEST,
    }


def test_bad_scenario_exits_2_with_one_line(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[controller]\neps1 = 0.9\n")
    done = run("simulate", str(bad), "--controller", "ors")
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and "controller.eps1" in lines[0] and "Traceback" not in done.stderr
    unknown = tmp_path / "unknown.toml"
    unknown.write_text("[simulation]\nsteps = 3\n")
    assert run("simulate", str(unknown), "--controller", "opid").returncode == 2


def test_compare_writes_figures_and_table(tmp_path, short):
    out = tmp_path / "paper"
    done = run("compare", short, "--out", str(out))
    assert done.returncode == 0, done.stderr
    assert "| metric |" in done.stdout
    names = {p.name for p in (out / "figures").iterdir()}
    for stem in (
        "fig3_reference",
        "fig4_errors",
        "fig5_torques",
        "path",
        "sliding_ors",
        "monitors",
    ):
        assert {f"{stem}.png", f"{stem}.svg"} <= names
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == {"OPID", "ORS"}
    assert (out / "COMPLETE").exists()


def test_interrupted_run_leaves_no_complete_folder(tmp_path, monkeypatch, short):
    """A crash while writing results leaves neither the target folder nor a temporary one."""
    out = tmp_path / "crashed"

    def explode(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("pfaffian.sim.result.ResultWriter.append", explode)  # streamed files
    status = cli.main(["simulate", short, "--controller", "opid", "--out", str(out)])
    assert status == 130
    assert not out.exists()
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("args", "fragment"),
    [
        (["--out", ""], "out: is empty"),
        (["--out", "."], "is the current folder"),
        (SHORT, "metrics.steady_state_start_s"),
    ],
)
def test_bad_options_exit_2_before_running(args, fragment):
    done = run("simulate", str(ROOT / "scenarios" / "paper.toml"), "--controller", "ors", *args)
    assert done.returncode == 2
    assert fragment in done.stderr and "Traceback" not in done.stderr


def test_json_never_contains_nan():
    done = run("gains", "--tf", "1000", "--json")
    assert done.returncode == 0
    assert "Infinity" not in done.stdout and "NaN" not in done.stdout
    json.loads(done.stdout)
    assert all(line.startswith("pfaffian: warning:") for line in done.stderr.splitlines())


def test_existing_folder_is_replaced_only_when_complete(tmp_path):
    out = tmp_path / "results"
    with folders.atomic_directory(out, "test") as work:
        (work / "old.txt").write_text("old")
    with pytest.raises(RuntimeError), folders.atomic_directory(out, "test") as work:
        (work / "new.txt").write_text("new")
        raise RuntimeError("crash")
    assert (out / "old.txt").exists()
    with folders.atomic_directory(out, "test") as work:
        (work / "new.txt").write_text("new")
    assert {p.name for p in out.iterdir()} == {"new.txt", "COMPLETE", folders.MANIFEST}
    assert folders.read_manifest(out)["files"] == ["COMPLETE", "new.txt"]
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


def test_analyze_json_keys():
    done = run("analyze", "differential-drive", "--json")
    assert done.returncode == 0, done.stderr
    report = json.loads(done.stdout)
    assert report["reachability_rank"] == 6 and report["holonomic"] == 1
    assert report["zero_dynamics"]["forward"] == "stable"


def test_unknown_controller_is_rejected_by_argparse():
    paper = str(ROOT / "scenarios" / "paper.toml")
    assert run("simulate", paper, "--controller", "pid").returncode == 2


def test_sweep_errors_exit_2(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('scenario = "missing.toml"\n')
    done = run("sweep", str(bad), "--out", str(tmp_path / "out"))
    assert done.returncode == 2 and "Traceback" not in done.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    done = run("sweep-report", str(empty))
    assert done.returncode == 2 and "cases.parquet" in done.stderr


@pytest.mark.parametrize("model", ["car", "differential-drive", "chaplygin-sleigh"])
def test_simulate_runs_every_vehicle(model, tmp_path, capsys):
    scenario = tmp_path / f"{model}.toml"
    scenario.write_text(
        f'model = "{model}"\n[reference]\nkind = "lane-change"\nspeed_mps = 1.0\n'
        "[simulation]\nduration_s = 2.0\n[metrics]\nsteady_state_start_s = 1.0\n"
    )
    out = tmp_path / "out"
    assert (
        cli.main(["simulate", str(scenario), "--controller", "ors", "--out", str(out), "--json"])
        == 0
    )
    record = json.loads(capsys.readouterr().out)
    assert record["steps"] == 2000 and record["max_output_error_m"] < 1.0
    assert (out / "ors.nc").is_file()


def test_simulate_on_mujoco_json_and_files(tmp_path):
    out = tmp_path / "mujoco"
    car = "scenarios/vehicles/car-lane-change.toml"
    done = run("simulate", car, "--controller", "opid", "--plant", "mujoco", "--duration", "12",
               "--out", str(out), "--json")  # fmt: skip
    assert done.returncode == 0, done.stderr
    record = json.loads(done.stdout)
    assert record["plant"] == "mujoco"
    assert record["real_time_factor"] > 0
    assert 0 < record["max_position_error_m"] < 1
    names = {p.name for p in out.iterdir()}
    assert names >= {"opid.nc", "model.xml", "mujoco.json", "animation_opid.gif", "COMPLETE"}


def test_export_mjcf_never_overwrites(tmp_path):
    target = tmp_path / "rover.xml"
    done = run("export-mjcf", "scenarios/paper.toml", "--out", str(target))
    assert done.returncode == 0, done.stderr
    assert target.read_text().startswith("<mujoco")
    again = run("export-mjcf", "scenarios/paper.toml", "--out", str(target))
    assert again.returncode == 2
    assert again.stderr.count("\n") == 1 and "out" in again.stderr
    stdout = run("export-mjcf", "scenarios/vehicles/car-lane-change.toml")
    assert stdout.returncode == 0 and 'model="car"' in stdout.stdout


def test_mujoco_plant_refuses_a_vehicle_without_bodies():
    done = run("export-mjcf", "scenarios/vehicles/differential-drive.toml")
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "model" in done.stderr
