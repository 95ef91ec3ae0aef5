"""docs/defining-a-vehicle.md runs as written: a new vehicle from an empty file to ORS vs OPID."""

from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "defining-a-vehicle.md"


def test_tutorial_runs(tmp_path, monkeypatch, capsys, run_markdown):
    monkeypatch.chdir(tmp_path)
    namespace = run_markdown(PAGE)
    printed = capsys.readouterr().out
    assert "holonomic constraints p = 0, nonholonomic m = 2" in printed
    assert "energy drift" in printed and "| max position error" in printed
    assert (tmp_path / "results" / "unicycle" / "path.png").is_file()
    metrics = namespace["metrics"]
    assert metrics["ORS"].assumption9_fraction == 1.0
