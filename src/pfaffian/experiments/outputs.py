"""Result folders written atomically: a run fills a temporary folder, then renames it.

A crash (or Ctrl-C) therefore never leaves a half-written folder under the requested name.
Replacing an existing folder takes two renames (old folder aside, new folder in); a crash in
the microseconds between them leaves the old folder under a hidden ``.NAME.*.old`` name next
to the target instead of under its own. Folders that are complete contain ``COMPLETE``
(written last), which readers can check.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from pfaffian.errors import ValidationError
from pfaffian.files import publish

MARKER = "COMPLETE"


@contextmanager
def atomic_directory(target: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary folder that replaces ``target`` when the block succeeds.

    Parameters
    ----------
    target : path-like
        The final folder. An existing folder is replaced only after the new one is complete
        (see the module docstring for the two-rename window).

    Yields
    ------
    pathlib.Path
        The temporary folder to write into (same parent, so the rename is atomic).

    Raises
    ------
    ValidationError
        If ``target`` exists and is a file.
    """
    target = Path(target)
    if target.exists() and not target.is_dir():
        raise ValidationError("out", f"{target} exists and is not a folder", "a folder path")
    target.parent.mkdir(parents=True, exist_ok=True)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent))
    publish(work)
    try:
        yield work
        (work / MARKER).write_text("complete\n")
        if target.exists():
            old = Path(
                tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent)
            )
            os.replace(target, old / target.name)
            os.replace(work, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(work, target)
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
