"""Output folders are never destroyed (issue 12, item 1), through the command and the API."""

import errno
import os
from pathlib import Path

import pytest

from pfaffian import cli, folders
from pfaffian.errors import ValidationError
from pfaffian.plotting import comparison


def simulate(short, out, *extra):
    return cli.main(["simulate", short, "--controller", "ors", "--out", str(out), *extra])


def error_line(capsys):
    """The stderr lines of the last command, checked to be exactly one error line."""
    lines = capsys.readouterr().err.splitlines()
    errors = [line for line in lines if line.startswith("pfaffian: error:")]
    assert len(errors) == 1 and "Traceback" not in "\n".join(lines), lines
    return errors[0]


def snapshot(folder):
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in folder.rglob("*.*")}


def test_a_users_folder_is_refused_and_untouched(short, tmp_path, capsys):
    mine = tmp_path / "mydata"
    (mine / "sub").mkdir(parents=True)
    (mine / "notes.txt").write_text("my notes")
    assert simulate(short, mine) == 2
    assert "--out" in error_line(capsys)
    assert (mine / "notes.txt").read_text() == "my notes" and (mine / "sub").is_dir()


def test_a_hidden_file_makes_a_folder_the_users(short, tmp_path, capsys):
    mine = tmp_path / "repo"
    (mine / ".git").mkdir(parents=True)
    assert simulate(short, mine) == 2
    assert "no pfaffian-manifest.json" in error_line(capsys)


@pytest.mark.parametrize("where", ["..", ".", "project", "home", "/"])
def test_folders_at_or_above_protected_ones_are_refused(
    where, short, tmp_path, monkeypatch, capsys
):
    project = tmp_path / "project-notes"
    inner = project / "inner"
    inner.mkdir(parents=True)
    (project / "pyproject.toml").write_text("")
    (project / "keep.txt").write_text("keep")
    monkeypatch.chdir(inner)
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    value = {"project": str(project), "home": str(tmp_path / "home")}.get(where, where)
    assert simulate(short, value) == 2
    line = error_line(capsys)
    assert line.startswith("pfaffian: error: --out:") and "allowed: a sub-folder" in line
    assert (project / "keep.txt").read_text() == "keep" and inner.is_dir()


def test_a_result_of_another_command_needs_overwrite(short, tmp_path, capsys):
    out = tmp_path / "results" / "car"
    with folders.atomic_directory(out, "compare") as work:
        (work / "metrics.md").write_text("| table |\n")
        (work / "figures").mkdir()
        (work / "figures" / "path.png").write_bytes(b"png")
    assert simulate(short, out) == 2
    assert "holds a compare result; pass --overwrite" in error_line(capsys)
    assert (out / "figures" / "path.png").exists()
    assert simulate(short, out, "--overwrite") == 0
    assert folders.read_manifest(out)["command"] == "simulate"
    assert not (out / "metrics.md").exists() and (out / "ors.nc").exists()


def test_a_result_of_the_same_command_is_replaced(short, tmp_path, capsys):
    out = tmp_path / "run"
    assert simulate(short, out) == 0
    first = folders.read_manifest(out)
    assert first["command"] == "simulate" and first["arguments"][0] == "simulate"
    assert set(first["files"]) == {"COMPLETE", "ors.csv", "ors.nc", "ors_metrics.json"}
    assert simulate(short, out) == 0
    capsys.readouterr()


def test_a_file_added_to_a_result_protects_it(short, tmp_path, capsys):
    out = tmp_path / "run"
    with folders.atomic_directory(out, "simulate") as work:
        (work / "ors.nc").write_bytes(b"old")
    (out / "my-analysis.ipynb").write_text("{}")
    assert simulate(short, out, "--overwrite") == 2
    assert "1 file(s) pfaffian did not write (my-analysis.ipynb)" in error_line(capsys)
    assert (out / "ors.nc").read_bytes() == b"old"


def test_a_file_added_while_running_is_kept(tmp_path):
    out = tmp_path / "run"
    with folders.atomic_directory(out, "simulate") as work:
        (work / "a.txt").write_text("old")
    with pytest.raises(ValidationError, match="did not write"):
        with folders.atomic_directory(out, "simulate") as work:
            (work / "a.txt").write_text("new")
            (out / "late.txt").write_text("added meanwhile")
    assert (out / "late.txt").exists() and (out / "a.txt").read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_an_unwritable_location_is_refused_before_any_run(short, monkeypatch, capsys):
    def no_run(*_args, **_kwargs):
        raise AssertionError("ran before checking --out")

    monkeypatch.setattr("pfaffian.experiments.case.run_case", no_run)
    assert cli.main(["compare", short, "--out", "/sys/kernel/x"]) == 2
    line = error_line(capsys)
    assert line.startswith("pfaffian: error: --out: cannot write in /sys/kernel")


def test_the_api_refuses_too(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ValidationError) as error:
        comparison.write_comparison(None, tmp_path)  # refused before the comparison is read
    assert error.value.field == "out" and (tmp_path / "notes.txt").exists()


def test_disk_full_while_writing_leaves_the_old_result(short, tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"
    assert simulate(short, out) == 0
    before = snapshot(out)
    capsys.readouterr()

    def full(path, _write):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))

    monkeypatch.setattr(folders, "atomic_write", full)  # the manifest, the last file written
    assert simulate(short, out) == 1
    line = error_line(capsys)
    assert line == (
        f"pfaffian: error: writing {out} failed (No space left on device); nothing was replaced"
    )
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no .partial left


def test_disk_full_in_a_result_file(short, tmp_path, monkeypatch, capsys):
    out = tmp_path / "run"

    def full(self, *_args, **_kwargs):  # simulate streams its files (ResultWriter)
        Path(self.csv_path).write_bytes(b"half")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(self.csv_path))

    monkeypatch.setattr("pfaffian.sim.result.ResultWriter.append", full)
    assert simulate(short, out) == 1
    assert "No space left on device" in error_line(capsys)
    assert list(tmp_path.iterdir()) == []


def test_sweep_folders_resume_only_their_own(tmp_path):
    out = tmp_path / "sweep"
    out.mkdir()
    folders.write_manifest(out, "sweep", [])
    (out / "parts").mkdir()
    (out / "parts" / "part-1.parquet").write_bytes(b"x")
    assert folders.check_output_folder(out, "sweep", resume=True) == out
    with pytest.raises(ValidationError, match="holds a sweep result"):
        folders.check_output_folder(out, "compare", overwrite=False)
    other = tmp_path / "compare"
    with folders.atomic_directory(other, "compare"):
        pass
    with pytest.raises(ValidationError, match="holds a compare result"):
        folders.check_output_folder(other, "sweep", resume=True, overwrite=True)


def test_sweep_report_needs_a_pfaffian_sweep_folder(tmp_path, capsys):
    (tmp_path / "cases.parquet").write_bytes(b"not mine")
    assert cli.main(["sweep-report", str(tmp_path)]) == 2
    assert "directory:" in error_line(capsys)


def test_a_bad_sweep_spec_leaves_no_folder(tmp_path, capsys):
    bad = tmp_path / "bad.toml"
    bad.write_text('scenario = "missing.toml"\n')
    assert cli.main(["sweep", str(bad), "--out", str(tmp_path / "out")]) == 2
    error_line(capsys)
    assert not (tmp_path / "out").exists()
