"""Atomic file writes shared by every layer: temporary file in the same folder, then rename.

Temporary files and folders made by :mod:`tempfile` are private (mode 0600/0700); the
helpers here give the final files and folders the modes the user's umask asks for, as if
they had been created directly.
"""

from __future__ import annotations

import json
import math
import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any


def _current_umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


_UMASK = _current_umask()


def publish(path: str | os.PathLike[str]) -> None:
    """Give a file or folder made by :mod:`tempfile` the modes of a normally created one.

    Parameters
    ----------
    path : path-like
        The file (mode 0666 & ~umask) or folder (0777 & ~umask).
    """
    os.chmod(path, (0o777 if os.path.isdir(path) else 0o666) & ~_UMASK)


def atomic_write(path: str | os.PathLike[str], write: Callable[[str], object]) -> Path:
    """Write a file through a temporary file in the same folder, then rename it into place.

    A failure leaves no temporary file and no partial target.

    Parameters
    ----------
    path : path-like
        The final file.
    write : callable
        ``write(temporary_path)`` creates the content.

    Returns
    -------
    pathlib.Path
        The final path.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    os.close(fd)
    try:
        write(tmp)
        publish(tmp)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)
    return path


def json_safe(value: Any) -> Any:
    """A JSON-safe copy: non-finite floats become ``None`` (JSON has no NaN or Infinity).

    Parameters
    ----------
    value : object
        Numbers, strings, and dicts, lists or tuples of them.

    Returns
    -------
    object
        The same structure with NaN and ±inf replaced by ``None``.
    """
    if isinstance(value, float):
        return value if math.isfinite(value) else None
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    return value


def dumps_json(value: Any, indent: int | None = None) -> str:
    """``json.dumps`` of :func:`json_safe` ``(value)``, refusing NaN.

    Parameters
    ----------
    value : object
        See :func:`json_safe`.
    indent : int, optional
        Indentation.

    Returns
    -------
    str
        Valid JSON.
    """
    return json.dumps(json_safe(value), indent=indent, allow_nan=False)
