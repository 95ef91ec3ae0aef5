"""Failed assumptions of Theorem 1 are not silent (issue 12, item 4)."""

import json
from pathlib import Path

import pytest

from pfaffian import cli


@pytest.fixture(scope="module")
def heavy(short, tmp_path_factory):
    """The short paper scenario with twice the payload: Assumption 9 fails throughout."""
    path = tmp_path_factory.mktemp("heavy") / "heavy.toml"
    text = Path(short).read_text()
    assert "m_l = 250.0" in text
    path.write_text(text.replace("m_l = 250.0", "m_l = 500.0"))
    return str(path)


def test_a_failed_assumption_warns_and_is_stored(heavy, tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main(["simulate", heavy, "--controller", "ors", "--out", str(out)]) == 0
    warnings = [line for line in capsys.readouterr().err.splitlines() if "warning" in line]
    assert len(warnings) == 1
    assert warnings[0].startswith(
        "pfaffian: warning: ORS: Assumption 9 (‖F M_r⁻¹ΔM_r F⁻¹‖_F < ε₁) held in 0.0 % of the "
        "run, worst margin -"
    )
    stored = json.loads((out / "ors_metrics.json").read_text())
    assert stored["assumption9_fraction"] == 0.0 and stored["min_eps1_margin"] < 0
    assert stored["assumption_warnings"] == [warnings[0].split("ORS: ")[1].split(" (Theorem")[0]]


def test_require_assumptions_makes_the_run_fail(heavy, capsys):
    argv = ["simulate", heavy, "--controller", "ors", "--json", "--require-assumptions"]
    assert cli.main(argv) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out)["assumption_warnings"]  # the results are still printed
    assert captured.err.splitlines()[-1] == (
        "pfaffian: error: an assumption of Theorem 1 failed (--require-assumptions)"
    )


def test_held_assumptions_are_quiet(short, capsys):
    argv = ["simulate", short, "--controller", "ors", "--json", "--require-assumptions"]
    assert cli.main(argv) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)["assumption_warnings"] == []
    assert "warning" not in captured.err
