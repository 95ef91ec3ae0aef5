"""Long work is visible, results go to stdout and diagnostics to stderr (issue 12, item 5)."""

import json
import logging

from pfaffian import cli, console


def test_simulate_prints_its_metrics_table_to_stdout(short, capsys):
    assert cli.main(["simulate", short, "--controller", "ors"]) == 0
    captured = capsys.readouterr()
    assert captured.out.startswith("| metric | unit | ORS |")
    assert "| metric" not in captured.err and "loop" in captured.err


def test_analyze_shows_progress_and_an_aligned_table(capsys):
    assert cli.main(["analyze", "chaplygin-sleigh"]) == 0
    captured = capsys.readouterr()
    stages = [line for line in captured.err.splitlines() if line.startswith("analyze ")]
    assert len(stages) >= 6 and stages[-1].endswith("zero dynamics (eqs 33, 97)")
    lines = captured.out.splitlines()
    assert lines[0].startswith("Chaplygin sleigh: control analysis at 8 sample states")
    rows = [line for line in lines[2:] if line.startswith("  ")]
    value_columns = {len(row) - len(row[2:].split("  ", 1)[1].lstrip()) for row in rows}
    assert len(rows) >= 10 and len(value_columns) == 1  # aligned
    assert any("det F (eq. 26)" in row and row.rstrip().endswith("l") for row in rows)
    assert "{" not in captured.out  # not a dict dump


def test_analyze_json_is_unchanged_json(capsys):
    assert cli.main(["analyze", "chaplygin-sleigh", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["det_F"] == "l"


def test_status_lines_come_from_the_log_and_only_while_a_command_runs(capsys):
    logger = logging.getLogger("pfaffian.mechanics.numeric")

    def work(_args):
        logger.info("deriving and compiling the test model — first run, about 20 s")
        return 0

    assert console.run_command(work, None) == 0
    assert capsys.readouterr().err == (
        "pfaffian: deriving and compiling the test model — first run, about 20 s\n"
    )
    logger.info("not shown outside a command")
    assert capsys.readouterr().err == ""
    assert logging.getLogger("pfaffian").handlers == []
