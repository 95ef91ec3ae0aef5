"""The top view as a film: a GIF (Pillow) or an MP4 (ffmpeg), from a result folder.

Two panels as on the page: the whole run with the vehicles' positions so far, and a
close-up following the desired position with each controller's vehicle drawn from its
:class:`~pfaffian.models.outline.Outline` (steered wheels, payload). Frames are spread
evenly over the run (:data:`FRAMES` by default, played at :data:`FPS`).
"""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

import numpy as np

import pfaffian.checks as checks
from pfaffian.errors import ValidationError
from pfaffian.folders import write_result_file
from pfaffian.models.vehicle import vehicle_by_name
from pfaffian.plotting.style import (
    DESIRED_STYLE,
    controller_style,
    equal_aspect_fits,
    new_figure,
    style_context,
)
from pfaffian.report.folders import RunFolder, load_run_folder
from pfaffian.report.vehicle_view import close_up_half_width, payload_square

#: Frames of a film and its frame rate, 1/s.
FRAMES = 240
FPS = 20
#: Formats and their file names in the result folder.
FORMATS = {"gif": "animation.gif", "mp4": "animation.mp4"}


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
    from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

    with style_context():
        figure, update, count = _film(run, frames)
        animation = FuncAnimation(figure, update, frames=count, blit=False)
        writer = PillowWriter(fps=FPS) if fmt == "gif" else FFMpegWriter(fps=FPS)

        def render(tmp: str) -> None:
            # matplotlib picks the container by the file name, so render to a name that
            # ends in .gif/.mp4 in a private folder (never a name a user's file could have),
            # then move it onto atomic_write's temporary file
            with tempfile.TemporaryDirectory(prefix=".pfaffian-film.", dir=folder) as private:
                staged = Path(private) / FORMATS[fmt]
                animation.save(staged, writer=writer, dpi=90)
                staged.replace(tmp)

        return write_result_file(folder, FORMATS[fmt], render)


def _film(run: RunFolder, frames: int):
    """The figure, its per-frame update function and the number of frames."""
    scenario = run.scenario
    vehicle = vehicle_by_name(scenario["model"])
    outline = vehicle.outline(scenario["vehicle"]) if vehicle.outline else None
    position = vehicle.position
    first = next(iter(run.results.values()))
    t = first.time
    picks = np.unique(np.linspace(0, len(t) - 1, min(frames, len(t))).round().astype(int))
    x_d = first.component("q_full_desired", position[0])
    y_d = first.component("q_full_desired", position[1])
    span = float(max(np.ptp(x_d), np.ptp(y_d), 1e-3))
    half = close_up_half_width(outline, span)
    fig = new_figure(9.0, 4.4)
    whole, close = fig.subplots(1, 2, width_ratios=[1.3, 1.0])
    for ax in (whole, close):
        ax.plot(x_d, y_d, label="desired", **DESIRED_STYLE)
        ax.set_xlabel(f"{position[0]} (m)")
        ax.set_ylabel(f"{position[1]} (m)")
    if equal_aspect_fits(x_d, y_d):
        whole.set_aspect("equal", adjustable="datalim")
    close.set_aspect("equal", adjustable="box")
    trails = {}
    for i, (label, result) in enumerate(run.results.items()):
        style = controller_style(label, i)
        (trails[label],) = whole.plot(
            [], [], color=style["color"], linestyle=style["linestyle"], label=label
        )
        close.plot(
            result.component("q_full", position[0]),
            result.component("q_full", position[1]),
            color=style["color"],
            linestyle=style["linestyle"],
            linewidth=0.9,
        )
    whole.legend(loc="best")
    title = fig.suptitle("")
    drawn: list = []

    def update(frame: int):
        k = int(picks[frame])
        for artist in drawn:
            artist.remove()
        drawn.clear()
        for i, (label, result) in enumerate(run.results.items()):
            color = controller_style(label, i)["color"]
            x = result.component("q_full", position[0])
            y = result.component("q_full", position[1])
            trails[label].set_data(x[: k + 1], y[: k + 1])
            drawn.append(whole.plot(x[k], y[k], "o", color=color, markersize=5)[0])
            for shape in _shapes(result, outline, position, k):
                drawn.append(
                    close.fill(
                        shape[:, 0], shape[:, 1], facecolor=color, alpha=0.3, edgecolor=color
                    )[0]
                )
            if outline is not None and "payload" in result.series:
                heading = float(result.component("q_full", outline.heading)[k])
                turn = np.array(
                    [[np.cos(heading), -np.sin(heading)], [np.sin(heading), np.cos(heading)]]
                )
                square = payload_square(outline, *result["payload"][k]) @ turn.T
                square = square + np.array([x[k], y[k]])
                drawn.append(
                    close.fill(
                        square[:, 0], square[:, 1], facecolor="#E69F00", edgecolor="#7a4f00"
                    )[0]
                )
        close.set_xlim(x_d[k] - half, x_d[k] + half)
        close.set_ylim(y_d[k] - half, y_d[k] + half)
        title.set_text(f"{scenario['name']}: top view at t = {t[k]:.1f} s")
        return drawn

    return fig, update, len(picks)


def _shapes(result, outline, position, k: int) -> list[np.ndarray]:
    """The vehicle's polygons at log sample ``k`` (none without an outline)."""
    if outline is None:
        return []
    names = result.names["full_coordinate"]
    steering = {
        w.steering: float(result.component("q_full", w.steering)[k])
        for w in outline.wheels
        if w.steering in names
    }
    return outline.placed(
        float(result.component("q_full", position[0])[k]),
        float(result.component("q_full", position[1])[k]),
        float(result.component("q_full", outline.heading)[k]),
        steering,
    )
