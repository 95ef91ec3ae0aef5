"""The top view as a film: a GIF (Pillow) or an MP4 (ffmpeg) of one or more runs.

Two panels: the whole run with each vehicle's position so far, and a close-up following the
desired position with each run's vehicle drawn from its
:class:`~pfaffian.models.outline.Outline` (steered wheels, payload where the run logged it).
Frames are spread evenly over the run (:data:`FRAMES` by default, played at :data:`FPS`).
Rendering is matplotlib's (Agg), so no display or OpenGL context is needed.

The one film engine: the MuJoCo files (:mod:`pfaffian.plotting.mujoco`) call
:func:`write_animation`, the animation of a result folder
(:func:`pfaffian.report.animation.write_animation`) reads the folder and calls
:func:`film_renderer`.
"""

from __future__ import annotations

import tempfile
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from pfaffian.files import atomic_write
from pfaffian.models.outline import Outline
from pfaffian.plotting.style import (
    DESIRED_STYLE,
    controller_style,
    equal_aspect_fits,
    new_figure,
    style_context,
)
from pfaffian.sim.result import SimulationResult

#: Frames of a film and its frame rate, 1/s.
FRAMES = 240
FPS = 20
#: Formats and the file names of a result folder's film.
FORMATS = {"gif": "animation.gif", "mp4": "animation.mp4"}


def close_up_half_width(outline: Outline | None, path_span_m: float) -> float:
    """Half the close-up's side, m: about twice the vehicle, at most half the path.

    Parameters
    ----------
    outline : Outline or None
        The vehicle's top view.
    path_span_m : float
        Larger side of the desired path's bounding box, m.

    Returns
    -------
    float
        Half-width, m.
    """
    if outline is None:
        return max(0.05 * path_span_m, 1.0)
    reach = float(np.max(np.abs(np.asarray(outline.body))))
    for wheel in outline.wheels:
        reach = max(reach, abs(wheel.x_m) + wheel.radius_m, abs(wheel.y_m) + wheel.width_m)
    return min(2.2 * reach, max(path_span_m / 2, reach))


def payload_square(outline: Outline, x_m: float, y_m: float) -> np.ndarray:
    """The payload's square in the body frame, m (shape ``(4, 2)``).

    Parameters
    ----------
    outline : Outline
        Gives the square's size.
    x_m, y_m : float
        The payload's position in the body frame, m.

    Returns
    -------
    numpy.ndarray
        Corners.
    """
    h = outline.payload_size_m / 2
    return np.array([(h, h), (-h, h), (-h, -h), (h, -h)]) + np.array([x_m, y_m])


def film_renderer(
    results: Mapping[str, SimulationResult],
    outline: Outline | None,
    position: Sequence[str],
    title: str,
    fmt: str = "gif",
    frames: int = FRAMES,
) -> Callable[[str], None]:
    """A function that renders the film of some runs into a given file name.

    Parameters
    ----------
    results : Mapping[str, SimulationResult]
        Label → run (``q_full`` and ``q_full_desired``; ``payload`` drawn when logged); the
        first run's time and desired path set the frames and the close-up.
    outline : Outline or None
        The vehicle's top view (``None``: positions only).
    position : sequence of str
        The full coordinates of the vehicle's position (x, y).
    title : str
        Shown before the time in every frame's title.
    fmt : {"gif", "mp4"}
        GIF through Pillow, MP4 through ffmpeg (the caller checks it is there).
    frames : int
        Number of frames (≥ 2), spread evenly over the run.

    Returns
    -------
    callable
        ``render(tmp)``: writes the film to the path ``tmp`` (for
        :func:`~pfaffian.files.atomic_write` or
        :func:`~pfaffian.folders.write_result_file`).
    """

    def render(tmp: str) -> None:
        from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter

        with style_context():
            figure, update, count = _film(results, outline, position, title, frames)
            animation = FuncAnimation(figure, update, frames=count, blit=False)
            writer = PillowWriter(fps=FPS) if fmt == "gif" else FFMpegWriter(fps=FPS)
            # matplotlib picks the container by the file name, so render to a name that ends
            # in .gif/.mp4 in a private folder (never a name a user's file could have), then
            # move it onto the temporary file
            parent = Path(tmp).parent
            with tempfile.TemporaryDirectory(prefix=".pfaffian-film.", dir=parent) as private:
                staged = Path(private) / FORMATS[fmt]
                animation.save(staged, writer=writer, dpi=90)
                staged.replace(tmp)

    return render


def write_animation(
    path: str | Path,
    results: Mapping[str, SimulationResult],
    outline: Outline | None,
    position: Sequence[str],
    title: str = "",
    frames: int = FRAMES,
) -> Path:
    """Write the film of some runs as a GIF, atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        Destination (``.gif``).
    results, outline, position, title, frames
        As for :func:`film_renderer`.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    return atomic_write(path, film_renderer(results, outline, position, title, "gif", frames))


def _film(
    results: Mapping[str, SimulationResult],
    outline: Outline | None,
    position: Sequence[str],
    title: str,
    frames: int,
) -> tuple[Any, Callable[[int], list[Any]], int]:
    """The figure, its per-frame update function and the number of frames."""
    first = next(iter(results.values()))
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
    for i, (label, result) in enumerate(results.items()):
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
    heading = fig.suptitle("")
    drawn: list[Any] = []

    def update(frame: int) -> list[Any]:
        k = int(picks[frame])
        for artist in drawn:
            artist.remove()
        drawn.clear()
        for i, (label, result) in enumerate(results.items()):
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
                angle = float(result.component("q_full", outline.heading)[k])
                turn = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
                square = payload_square(outline, *result["payload"][k]) @ turn.T
                square = square + np.array([x[k], y[k]])
                drawn.append(
                    close.fill(
                        square[:, 0], square[:, 1], facecolor="#E69F00", edgecolor="#7a4f00"
                    )[0]
                )
        close.set_xlim(x_d[k] - half, x_d[k] + half)
        close.set_ylim(y_d[k] - half, y_d[k] + half)
        heading.set_text(f"{title}: top view at t = {t[k]:.1f} s")
        return drawn

    return fig, update, len(picks)


def _shapes(
    result: SimulationResult, outline: Outline | None, position: Sequence[str], k: int
) -> list[np.ndarray]:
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
