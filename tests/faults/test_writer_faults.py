"""A result file that cannot be written (disk full) in the background writer: one line, the
user's earlier result untouched, and the thread neither hides its error nor hangs."""

import errno
import os
import threading

import numpy as np
import pytest

from pfaffian import cli
from pfaffian.sim import result as result_module
from pfaffian.sim.result import ResultWriter


def _full(*_args, **_kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _chunk(start):
    time = np.arange(start, start + 4, dtype=float)
    return time, {"q": np.ones((4, 2)) * start, "beta": time * 2}


NAMES = {"coordinate": ["x", "y"]}


@pytest.mark.parametrize("failing", [0, 2])
def test_the_writer_threads_error_reaches_the_caller(tmp_path, monkeypatch, failing):
    calls = []

    def rows(self, table, buffer=None):
        calls.append(table.shape[0])
        if len(calls) > failing:
            _full()
        return original(self, table, buffer)

    from pfaffian.sim.csv_text import CsvText

    original = CsvText.rows
    monkeypatch.setattr(CsvText, "rows", rows)
    writer = ResultWriter(NAMES, netcdf=tmp_path / "r.nc", csv=tmp_path / "r.csv")
    with pytest.raises(OSError, match="No space left on device"):
        with writer:
            for start in range(0, 4000, 4):  # the error is raised by an append or by close
                writer.append(*_chunk(start))
    assert not writer._thread.is_alive()
    assert len(calls) == failing + 1  # nothing written after the failure
    assert [t.name for t in threading.enumerate()].count("ResultWriter") == 0


def test_an_error_of_the_caller_is_not_replaced_by_the_writers(tmp_path, monkeypatch):
    monkeypatch.setattr(result_module._ResultFiles, "append", _full)
    writer = ResultWriter(NAMES, csv=tmp_path / "r.csv")
    with pytest.raises(KeyError):
        with writer:
            writer.append(*_chunk(0))
            raise KeyError("the run's own error")
    assert not writer._thread.is_alive()


def test_a_full_disk_in_the_writer_thread_is_one_line_and_keeps_the_old_result(
    short, tmp_path, monkeypatch, capsys
):
    out = tmp_path / "run"
    arguments = ["simulate", short, "--controller", "ors", "--out", str(out)]
    assert cli.main(arguments) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    capsys.readouterr()
    from pfaffian.sim.csv_text import CsvText

    monkeypatch.setattr(CsvText, "rows", _full)
    assert cli.main([*arguments, "--overwrite"]) == 1
    lines = capsys.readouterr().err.splitlines()
    errors = [line for line in lines if line.startswith("pfaffian: error:")]
    assert len(errors) == 1 and "No space left on device" in errors[0], lines
    assert "Traceback" not in "\n".join(lines)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no partial folder left
