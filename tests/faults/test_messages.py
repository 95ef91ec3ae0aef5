"""One failure contract (issue 12, item 2): exit 2 / 1 / 130 and one line, no traceback."""

import json
import sys
import warnings

import pytest

from pfaffian import __version__, cli, console
from pfaffian.errors import PfaffianError
from pfaffian.sim.plant import UncertainPlant


def stderr_lines(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err
    return err.splitlines()


def only_error(capsys):
    """The one ``pfaffian: error:`` line of the last command (and no other error line)."""
    lines = [line for line in stderr_lines(capsys) if "error" in line]
    assert len(lines) == 1, lines
    return lines[0]


@pytest.mark.parametrize(
    ("scenario", "message"),
    [
        ("faults_boom", "model: importing 'faults_boom' failed (RuntimeError: boom at import)"),
        ("faults_broken", "model: module 'faults_broken' has a syntax error (invalid syntax, "),
        ("misspelt", "model: module 'faults_glider' has no attribute 'vehicl'"),
    ],
)
def test_a_broken_vehicle_module_is_one_line(scenario, message, user_folder, capsys):
    path = user_folder / f"{scenario}.toml"
    assert cli.main(["simulate", str(path), "--controller", "ors"]) == 2
    assert only_error(capsys).startswith(f"pfaffian: error: {message}")


@pytest.mark.parametrize(
    ("model", "message"),
    [
        ("faults_boom:vehicle", "importing 'faults_boom' failed (RuntimeError: boom at import)"),
        ("faults_broken:vehicle", "module 'faults_broken' has a syntax error"),
        ("faults_glider:nothing", "module 'faults_glider' has no attribute 'nothing'"),
        ("json:__name__", "'json:__name__' is a str, not a Vehicle"),
    ],
)
def test_analyze_names_the_module_or_attribute(model, message, user_folder, monkeypatch, capsys):
    monkeypatch.chdir(user_folder)
    assert cli.main(["analyze", model]) == 2
    assert message in only_error(capsys)


def test_vehicle_modules_leave_sys_path_alone(user_folder, monkeypatch, capsys):
    before = list(sys.path)
    assert cli.main(["simulate", str(user_folder / "faults_boom.toml"), "--controller", "ors"]) == 2
    monkeypatch.chdir(user_folder)
    assert cli.main(["analyze", "faults_glider:vehicle", "--json"]) == 0
    assert sys.path == before
    capsys.readouterr()


def test_a_scenario_that_is_not_utf8(tmp_path, capsys):
    path = tmp_path / "latin.toml"
    path.write_bytes('name = "café"\n'.encode("latin-1"))
    assert cli.main(["simulate", str(path), "--controller", "ors"]) == 2
    line = only_error(capsys)
    assert line.startswith("pfaffian: error: scenario: ") and "is not UTF-8 text" in line


@pytest.mark.parametrize(
    "argv",
    [
        [],
        ["simulate"],
        ["simulate", "x.toml"],
        ["simulate", "x.toml", "--controller", "pid"],
        ["gains", "--kv", "one"],
        ["nonsense"],
    ],
)
def test_argument_errors_take_two_lines(argv, capsys):
    assert cli.main(argv) == 2
    lines = stderr_lines(capsys)
    assert len(lines) == 2 and "error:" in lines[0] and lines[1].startswith("see 'pfaffian")


def test_version(capsys):
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"pfaffian {__version__}"


def test_a_bug_is_one_line_and_debug_shows_the_traceback(monkeypatch, capsys):
    def bug(_args):
        raise KeyError("state")

    parser = cli.build_parser()
    args = parser.parse_args(["demo"])
    assert console.run_command(bug, args) == 1
    (line,) = stderr_lines(capsys)
    assert line == (
        "pfaffian: internal error: KeyError: 'state' (set PFAFFIAN_DEBUG=1 for the traceback)"
    )
    monkeypatch.setenv("PFAFFIAN_DEBUG", "1")
    assert console.run_command(bug, args) == 1
    err = capsys.readouterr().err
    assert "Traceback" in err and err.strip().endswith("for the traceback)")


def test_a_multi_line_message_is_printed_on_one_line(capsys):
    def fail(_args):
        raise PfaffianError("first\nsecond   third")

    assert console.run_command(fail, None) == 1
    assert stderr_lines(capsys) == ["pfaffian: error: first second third"]


def test_ctrl_c_is_exit_130_and_one_line(short, tmp_path, monkeypatch, capsys):
    def interrupt(*_args, **_kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr("pfaffian.experiments.comparison.run_case", interrupt)
    assert cli.main(["compare", short, "--out", str(tmp_path / "out")]) == 130
    assert stderr_lines(capsys)[-1] == (
        "pfaffian: interrupted; no result was written, an earlier one in --out is intact"
    )
    assert list(tmp_path.iterdir()) == []


def test_a_non_finite_state_mid_run_is_exit_1(short, tmp_path, monkeypatch, capsys):
    original = UncertainPlant.acceleration

    def blow_up(self, t, q, eta, tau):
        value = original(self, t, q, eta, tau)
        return value * float("inf") if t > 0.5 else value

    monkeypatch.setattr(UncertainPlant, "acceleration", blow_up)
    out = tmp_path / "out"
    argv = ["simulate", short, "--controller", "ors", "--engine", "reference", "--out", str(out)]
    assert cli.main(argv) == 1
    line = only_error(capsys)
    assert line.startswith("pfaffian: error: simulation diverged at t = 0.50")
    assert not out.exists()


def test_analyze_reports_a_singular_decoupling_matrix(user_folder, monkeypatch, capsys):
    monkeypatch.chdir(user_folder)
    assert cli.main(["analyze", "faults_singular:vehicle", "--json"]) == 0
    captured = capsys.readouterr()
    report = json.loads(captured.out)
    assert report["det_F"] == "0" and report["zero_dynamics"] is None
    assert "singular everywhere" in report["null_reasons"]["zero_dynamics"]
    warnings_ = [line for line in captured.err.splitlines() if "warning" in line]
    assert warnings_ == [
        "pfaffian: warning: the decoupling matrix F is singular everywhere (det F ≡ 0): "
        "this output cannot be tracked"
    ]


def test_compare_says_f_is_singular_everywhere(user_folder, capsys):
    path = user_folder / "faults_singular.toml"
    assert cli.main(["compare", str(path), "--out", str(user_folder / "out")]) == 2
    line = only_error(capsys)
    assert "F is singular everywhere (det F ≡ 0" in line and "along the path" not in line


def test_warnings_are_one_line_only_while_a_command_runs():
    original = warnings.formatwarning
    shown = []

    def warn(_args):
        shown.append(warnings.formatwarning("careful\nnow", RuntimeWarning, "f.py", 1))
        return 0

    assert console.run_command(warn, None) == 0
    assert shown == ["pfaffian: warning: careful now\n"]
    assert warnings.formatwarning is original
