"""How the ``pfaffian`` executable ends: its status, and after Ctrl-C nothing more runs.

:func:`pfaffian.console.exit_program` ends an interrupted command with status 130 directly
(no interpreter finalization, which could turn a late SIGINT into death by SIGINT, status
-2); every other status leaves through ``SystemExit`` as usual.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from pfaffian.console import INTERRUPTED_STATUS, exit_program

PROGRAM = """
import atexit, signal, sys
from pfaffian.console import exit_program
atexit.register(lambda: print("exit handler ran"))
print("before", end="")  # buffered: must still come out
sys.stderr.write("one line\\n")
exit_program({status})
"""


@pytest.mark.parametrize("status", [0, 1, 2])
def test_ordinary_statuses_leave_through_system_exit(status):
    with pytest.raises(SystemExit) as raised:
        exit_program(status)
    assert raised.value.code == status


def test_an_interrupted_program_ends_with_130_its_streams_flushed():
    done = subprocess.run(
        [sys.executable, "-c", PROGRAM.format(status=INTERRUPTED_STATUS)],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert done.returncode == 130
    assert done.stdout == "before"  # flushed, and no exit handler ran afterwards
    assert done.stderr == "one line\n"


def test_an_ordinary_program_runs_its_exit_handlers():
    done = subprocess.run(
        [sys.executable, "-c", PROGRAM.format(status=0)],
        capture_output=True, text=True, timeout=60, check=False,
    )  # fmt: skip
    assert done.returncode == 0
    assert done.stdout == "beforeexit handler ran\n"
