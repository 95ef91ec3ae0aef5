"""The top view of a result folder as a film: ``animation.gif`` or ``animation.mp4``.

Reads the folder's runs and scenario and hands them to the film engine,
:func:`pfaffian.plotting.animation.film_renderer` (two panels: the whole run, and a close-up
following the desired position with each controller's vehicle drawn from its outline).
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.folders import write_result_file
from pfaffian.plotting.animation import FORMATS, FRAMES, film_renderer
from pfaffian.report.folders import load_run_folder


def write_animation(folder: str | Path, fmt: str = "gif", frames: int = FRAMES) -> Path:
    """Write ``animation.gif`` or ``animation.mp4`` into a ``simulate`` or ``compare`` folder.

    Parameters
    ----------
    folder : str or pathlib.Path
        The result folder.
    fmt : {"gif", "mp4"}
        GIF through Pillow (always available), MP4 through an ``ffmpeg`` on the PATH.
    frames : int
        Number of frames (≥ 2), spread evenly over the run.

    Returns
    -------
    pathlib.Path
        The written file.

    Raises
    ------
    ValidationError
        For an unknown format, MP4 without ffmpeg, fewer than 2 frames, or a folder that is
        not a run or comparison.
    """
    if fmt not in FORMATS:
        raise ValidationError("animation", f"is {fmt!r}", " or ".join(FORMATS))
    if fmt == "mp4" and shutil.which("ffmpeg") is None:
        raise ValidationError("animation", "mp4 needs ffmpeg on the PATH", "gif, or install ffmpeg")
    checks.whole(frames, "frames", "an integer ≥ 2", lambda v: v >= 2)
    run = load_run_folder(folder)
    vehicle, outline = run.vehicle_and_outline()
    name = run.scenario["name"]
    render = film_renderer(run.results, outline, vehicle.position, name, fmt, frames)
    return write_result_file(folder, FORMATS[fmt], render)
