"""Top-view animation of a wheeled vehicle's run (GIF through matplotlib and imageio).

Each frame draws the body's box and the wheels (steered ones at their steering angle) at the
logged pose, the output's path so far and the desired output path; on a long path the view follows
the vehicle. Rendering is matplotlib's Agg
canvas, so no display or OpenGL context is needed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon

from pfaffian.files import atomic_write
from pfaffian.models.multibody import MultibodyDescription
from pfaffian.sim.result import SimulationResult

#: Beyond this extent of the whole path (m) the view follows the vehicle in a window of half
#: this size.
FOLLOW_EXTENT_M = 40.0


def _rectangle(centre: np.ndarray, heading: float, half: tuple[float, float]) -> np.ndarray:
    c, s = math.cos(heading), math.sin(heading)
    corners = np.array([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * np.array(half)
    return centre + corners @ np.array([[c, s], [-s, c]])


def _shapes(description: MultibodyDescription, full: dict[str, float]) -> list[np.ndarray]:
    """Body box and wheel rectangles (world frame) at one logged configuration."""
    x, y, heading = (full[p] for p in description.pose)
    rotation = np.array(
        [[math.cos(heading), -math.sin(heading)], [math.sin(heading), math.cos(heading)]]
    )
    origin = np.array([x, y])
    half = description.body_size
    shapes = [_rectangle(origin + rotation @ (description.body_offset, 0.0), heading, half[:2])]
    for wheel in description.wheels:
        centre = origin + rotation @ np.array(wheel.position)
        steer = full.get(wheel.steer, 0.0) if wheel.steer else 0.0
        shapes.append(_rectangle(centre, heading + steer, (wheel.radius, wheel.half_width)))
    return shapes


def top_view_frames(
    result: SimulationResult,
    description: MultibodyDescription,
    frame_every_s: float = 0.5,
    title: str = "",
) -> list[np.ndarray]:
    """RGB frames of the run seen from above.

    Parameters
    ----------
    result : SimulationResult
        A logged run of the vehicle (``q_full``, ``y``, ``y_desired``).
    description : MultibodyDescription
        The vehicle's bodies (sizes of the body and wheels).
    frame_every_s : float, optional
        Simulated time between frames, s.
    title : str, optional
        Title over every frame.

    Returns
    -------
    list of numpy.ndarray
        (height, width, 3) uint8 images.
    """
    names = result.names["full_coordinate"]
    q_full = result["q_full"]
    xi, yi = names.index(description.pose[0]), names.index(description.pose[1])
    desired, output = result["y_desired"], result["y"]
    margin = 2.0 * max(description.body_size[:2]) + 1.0
    points = np.vstack([q_full[:, [xi, yi]], desired])
    low, high = points.min(axis=0) - margin, points.max(axis=0) + margin
    follow = float(np.max(high - low)) > FOLLOW_EXTENT_M
    step = max(round(frame_every_s / float(result.time[1] - result.time[0])), 1)
    figure = Figure(figsize=(6, 6), dpi=80)
    canvas = FigureCanvasAgg(figure)
    axes = figure.add_subplot()
    frames = []
    for k in range(0, len(result.time), step):
        axes.clear()
        if follow:  # a window around the vehicle on a long path
            centre = q_full[k, [xi, yi]]
            low, high = centre - FOLLOW_EXTENT_M / 4, centre + FOLLOW_EXTENT_M / 4
        axes.set_xlim(low[0], high[0])
        axes.set_ylim(low[1], high[1])
        axes.set_aspect("equal")
        axes.plot(desired[:, 0], desired[:, 1], color="0.7", lw=1, label="desired output")
        axes.plot(output[: k + 1, 0], output[: k + 1, 1], color="C0", lw=1.5, label="output")
        full = dict(zip(names, q_full[k], strict=True))
        for index, shape in enumerate(_shapes(description, full)):
            colour = "0.55" if index == 0 else "0.1"
            axes.add_patch(Polygon(shape, closed=True, color=colour, alpha=0.85))
        axes.set_title(f"{title}  t = {result.time[k]:.1f} s")
        axes.set_xlabel("x, m")
        axes.set_ylabel("y, m")
        axes.legend(loc="upper right", fontsize=8)
        canvas.draw()
        frames.append(np.asarray(canvas.buffer_rgba())[..., :3].copy())
    return frames


def write_animation(
    path: str | Path,
    result: SimulationResult,
    description: MultibodyDescription,
    frame_every_s: float = 0.5,
    fps: float = 10.0,
    title: str = "",
) -> Path:
    """Write the top view of a run as a GIF, atomically.

    Parameters
    ----------
    path : str or pathlib.Path
        Destination (``.gif``).
    result : SimulationResult
        The run.
    description : MultibodyDescription
        The vehicle's bodies.
    frame_every_s : float, optional
        Simulated time between frames, s.
    fps : float, optional
        Frames per second of the GIF.
    title : str, optional
        Title over every frame.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    import imageio.v3 as iio

    frames = top_view_frames(result, description, frame_every_s, title)

    def write(tmp: str) -> None:
        iio.imwrite(tmp, np.stack(frames), extension=".gif", duration=1000 / fps, loop=0)

    return atomic_write(path, write)
