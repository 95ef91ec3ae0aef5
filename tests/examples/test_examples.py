"""Every script in examples/ runs, shortened, and writes its comparison (the gallery is a test)."""

import runpy
import sys
from pathlib import Path

import pytest

#: The repository (tests do not depend on the working directory).
ROOT = Path(__file__).resolve().parents[2]

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
pytestmark = pytest.mark.slow


def test_every_vehicle_has_an_example():
    from pfaffian.models import VEHICLE_NAMES

    named = {"chaplygin-sleigh": "glider"}
    assert {p.stem for p in EXAMPLES} >= {named.get(m, m.replace("-", "_")) for m in VEHICLE_NAMES}


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.stem)
def test_example_runs_shortened(script, tmp_path, monkeypatch, capsys):
    out = tmp_path / script.stem
    monkeypatch.setattr(sys, "argv", [str(script), "--duration", "2", "--out", str(out)])
    runpy.run_path(str(script), run_name="__main__")
    printed = capsys.readouterr().out
    assert "| max position error" in printed
    tables = sorted(out.glob("**/metrics.md"))
    assert tables, "no comparison written"
    for table in tables:
        assert (table.parent / "figures" / "path.png").is_file()
        assert (table.parent / "ors.nc").is_file()
