"""What the command line shows when things go wrong, and while long work runs.

One contract for every command (:func:`run_command`):

========================================  ====  =========================================
failure                                   exit  stderr
========================================  ====  =========================================
bad input (:class:`ValidationError`)      2     ``pfaffian: error: FIELD: ...``
bad arguments (argparse)                  2     the error, then ``see 'pfaffian ... -h'``
a run that failed (:class:`PfaffianError`) 1     ``pfaffian: error: ...``
writing results failed (:class:`OSError`)  1     ``pfaffian: error: STRERROR: FILE``
any other exception (a bug)               1     ``pfaffian: internal error: TYPE: ...``
Ctrl-C                                    130   ``pfaffian: interrupted; ...``
========================================  ====  =========================================

Every message is one line. ``PFAFFIAN_DEBUG=1`` prints the traceback before it. While a
command runs, warnings are shown as one line each and the library's INFO log records
(``deriving and compiling ...``) as status lines (:func:`console_reporting`); both are
restored afterwards.
"""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
import traceback
import warnings
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any, NoReturn

from pfaffian.errors import PfaffianError, ValidationError

#: Environment variable that makes failures print their traceback.
DEBUG_VARIABLE = "PFAFFIAN_DEBUG"
#: Exit status of a command stopped by Ctrl-C (128 + SIGINT, the shells' convention).
INTERRUPTED_STATUS = 130


def one_line(text: object) -> str:
    """``text`` with its line breaks and runs of blanks collapsed to single spaces.

    Parameters
    ----------
    text : object
        A message (``str()`` is taken).

    Returns
    -------
    str
        One line.
    """
    return " ".join(str(text).split())


def say(text: str) -> None:
    """Print a diagnostic line on stderr (results go to stdout).

    Parameters
    ----------
    text : str
        The line.
    """
    print(text, file=sys.stderr, flush=True)


class _TwoLineParser(argparse.ArgumentParser):
    """An argument parser (and sub-parsers) whose errors take two lines."""

    def error(self, message: str) -> NoReturn:
        say(f"{self.prog}: error: {one_line(message)}")
        say(f"see '{self.prog} --help'")
        raise SystemExit(2)


def argument_parser(**options: Any) -> argparse.ArgumentParser:
    """An :class:`argparse.ArgumentParser` whose errors take two lines on stderr.

    The error, then ``see 'PROG --help'``; the exit status is 2. Its sub-parsers behave
    the same.

    Parameters
    ----------
    **options
        Keyword arguments of :class:`argparse.ArgumentParser`.

    Returns
    -------
    argparse.ArgumentParser
        The parser.
    """
    return _TwoLineParser(**options)


def _warning_line(
    message: Warning | str, category: type[Warning], *_args: object, **_kwargs: object
) -> str:
    return f"pfaffian: warning: {one_line(message)}\n"


class _StatusHandler(logging.Handler):
    def emit(self, record: logging.LogRecord) -> None:
        prefix = "pfaffian: warning: " if record.levelno >= logging.WARNING else "pfaffian: "
        say(prefix + one_line(record.getMessage()))


@contextmanager
def console_reporting() -> Iterator[None]:
    """Show warnings and pfaffian's INFO log records as one line each, for the block only.

    Yields
    ------
    None
        Inside the block ``warnings.formatwarning`` and the ``pfaffian`` logger are set;
        both are restored on exit.
    """
    logger = logging.getLogger("pfaffian")
    handler = _StatusHandler()
    level, propagate = logger.level, logger.propagate
    saved_format = warnings.formatwarning
    warnings.formatwarning = _warning_line
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    logger.propagate = False
    try:
        yield
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
        logger.propagate = propagate
        warnings.formatwarning = saved_format


def run_command(
    handler: Callable[[argparse.Namespace], int],
    args: argparse.Namespace,
    interrupted: str = "interrupted",
) -> int:
    """Run a command's handler under the failure contract of the module docstring.

    Parameters
    ----------
    handler : callable
        ``handler(args) -> exit status``.
    args : argparse.Namespace
        Its arguments.
    interrupted : str, optional
        The line printed after Ctrl-C.

    Returns
    -------
    int
        The exit status.
    """
    debug = os.environ.get(DEBUG_VARIABLE, "") not in ("", "0")
    try:
        with console_reporting():
            return handler(args)
    except BrokenPipeError:  # stdout closed early (e.g. piped into head)
        sys.stderr.close()
        return 0
    except (Exception, KeyboardInterrupt) as error:  # the one place failures are reported
        if debug:
            traceback.print_exc()
        status, line = _describe(error, interrupted)
        say(f"pfaffian: {line}")
        return status


def _describe(error: BaseException, interrupted: str) -> tuple[int, str]:
    """Exit status and message of a failure."""
    if isinstance(error, KeyboardInterrupt):
        return INTERRUPTED_STATUS, interrupted
    if isinstance(error, ValidationError):
        return 2, f"error: {one_line(error)}"
    if isinstance(error, PfaffianError):
        return 1, f"error: {one_line(error)}"
    if isinstance(error, OSError):
        where = f": {error.filename}" if error.filename else ""
        return 1, f"error: {one_line(error.strerror or error)}{where}"
    if isinstance(error, MemoryError):
        return 1, "error: out of memory"
    detail = one_line(f"{type(error).__name__}: {error}")
    return 1, f"internal error: {detail} (set {DEBUG_VARIABLE}=1 for the traceback)"


def exit_program(status: int) -> NoReturn:
    """End the program with ``status`` (the end of the ``pfaffian`` executable).

    After Ctrl-C the command has already stopped its work, closed its cluster and printed
    its one line; the process then ends at once with status 130 (standard streams flushed,
    further SIGINTs ignored) instead of through the interpreter's exit. That exit would run
    Dask's and multiprocessing's exit handlers again, and CPython reports a SIGINT that it
    still considers unhandled, or that arrives while it finalizes, by killing itself with
    SIGINT (exit status -2 to a parent) — seen once in CI after the one line was printed.

    Parameters
    ----------
    status : int
        The exit status (:func:`run_command`'s).
    """
    if status == INTERRUPTED_STATUS:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        for stream in (sys.stdout, sys.stderr):
            try:
                stream.flush()
            except (OSError, ValueError):  # closed or broken: nothing more can be said
                pass
        os._exit(INTERRUPTED_STATUS)
    sys.exit(status)
