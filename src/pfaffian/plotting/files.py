"""Saving figures: PNG and SVG, written atomically.

Both files are first written to temporary files in the destination directory and only then
renamed into place with :func:`os.replace`, so an interrupted or failing save never leaves a
half-written figure that looks complete.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from matplotlib.figure import Figure

from pfaffian.files import publish
from pfaffian.plotting.style import style_context

#: Resolution of the PNG files, dots per inch.
PNG_DPI = 200
FORMATS = ("png", "svg")


def save_figure(
    fig: Figure, directory: str | os.PathLike[str], stem: str, dpi: int = PNG_DPI
) -> list[Path]:
    """Write ``stem.png`` and ``stem.svg`` into ``directory`` atomically.

    Each format is rendered into a temporary file in ``directory``; only when both have been
    written are they renamed to their final names. On any error the temporary files are
    removed and no ``stem.png`` / ``stem.svg`` is created or changed.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure.
    directory : path-like
        Destination folder (created if missing).
    stem : str
        File name without extension.
    dpi : int
        PNG resolution, dots per inch (at least 150).

    Returns
    -------
    list of pathlib.Path
        The PNG and SVG paths.

    Raises
    ------
    ValueError
        For an empty stem, a stem with a path separator, or ``dpi`` < 150.
    """
    if not stem or os.sep in stem or (os.altsep and os.altsep in stem):
        raise ValueError(f"stem must be a plain file name, got {stem!r}")
    if dpi < 150:
        raise ValueError(f"dpi must be at least 150, got {dpi}")
    folder = Path(directory)
    folder.mkdir(parents=True, exist_ok=True)
    temporary: dict[str, str] = {}
    try:
        for fmt in FORMATS:
            fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{stem}.", suffix=f".{fmt}.part")
            temporary[fmt] = tmp
            with os.fdopen(fd, "wb") as handle, style_context():
                fig.savefig(
                    handle,
                    format=fmt,
                    dpi=dpi,
                    metadata={"Date": None} if fmt == "svg" else None,
                )
        targets = []
        for fmt in FORMATS:
            target = folder / f"{stem}.{fmt}"
            publish(temporary[fmt])
            os.replace(temporary.pop(fmt), target)
            targets.append(target)
        return targets
    finally:
        for tmp in temporary.values():
            if os.path.exists(tmp):
                os.remove(tmp)
