"""docs/defining-a-vehicle.md runs as written: a new vehicle from an empty file to ORS vs OPID."""

import json
import sys
from pathlib import Path

import pytest

PAGE = Path(__file__).resolve().parents[1] / "docs" / "defining-a-vehicle.md"
pytestmark = pytest.mark.slow


def test_tutorial_runs(tmp_path, monkeypatch, capsys, run_markdown):
    monkeypatch.chdir(tmp_path)
    namespace = run_markdown(PAGE)
    printed = capsys.readouterr().out
    assert "holonomic constraints p = 0, nonholonomic m = 2" in printed
    assert "energy drift" in printed and "| max position error" in printed
    assert (tmp_path / "results" / "unicycle" / "path.png").is_file()
    metrics = namespace["metrics"]
    assert metrics["ORS"].assumption9_fraction == 1.0


def test_tutorial_command_line_section_runs(tmp_path, monkeypatch, capsys, named_blocks):
    """Section 8: the describe, reduce, uncertainty and vehicle blocks as a module, the
    page's TOML next to it, `compare`."""
    import re

    from pfaffian.cli import main

    text = PAGE.read_text()
    blocks = named_blocks(PAGE)
    module = "\n".join(blocks[name] for name in ("describe", "reduce", "uncertainty", "vehicle"))
    module = "\n".join(
        line for line in module.splitlines() if "register_vehicle(vehicle)" not in line
    )
    (tmp_path / "my_unicycle.py").write_text(module)
    (toml,) = re.findall(r"```toml\n(.*?)```", text, flags=re.DOTALL)
    short = "[simulation]\nduration_s = 20.0\n[metrics]\nsteady_state_start_s = 10.0\n"
    (tmp_path / "unicycle.toml").write_text(toml + short)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", list(sys.path))
    assert main(["compare", "unicycle.toml", "--out", "results/unicycle", "--json"]) == 0
    metrics = json.loads(capsys.readouterr().out.strip().splitlines()[-1])  # after its prints
    assert metrics["ORS"]["max_output_error_m"] < 0.2 * metrics["OPID"]["max_output_error_m"]
    assert (tmp_path / "results" / "unicycle" / "figures" / "path.png").is_file()
