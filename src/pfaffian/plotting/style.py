"""Shared look of the figures: colors per controller and per side, labels, the rc style.

One color per controller everywhere (OPID vermillion and dashed, ORS bluish green and solid:
:data:`CONTROLLER_STYLES`), the desired trajectory in black, port and starboard in black and
blue as in the paper's Fig. 3c (blue is therefore not a controller color). The rc style is
applied through :func:`style_context`, a :func:`matplotlib.rc_context`, so no global
matplotlib state is changed.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from typing import Any, cast

import matplotlib as mpl
import numpy as np
from matplotlib.figure import Figure

from pfaffian.sim.result import SimulationResult

#: Line properties of the controllers (color-blind safe Okabe–Ito colors). The dashed OPID
#: line is drawn above the solid ORS line so both stay visible where they coincide.
CONTROLLER_STYLES: dict[str, dict[str, Any]] = {
    "OPID": {"color": "#D55E00", "linestyle": "--", "zorder": 2.2},
    "ORS": {"color": "#009E73", "linestyle": "-", "zorder": 2.1},
}
#: Colors of further controllers, in order.
EXTRA_COLORS = ("#CC79A7", "#E69F00", "#56B4E9", "#7F7F7F")
#: The desired trajectory.
DESIRED_STYLE: dict[str, Any] = {"color": "black", "linestyle": ":", "linewidth": 1.2}
#: Port and starboard (paper Fig. 3c: port black, starboard blue).
PORT_COLOR = "black"
STARBOARD_COLOR = "#0072B2"
#: Band of the boundary layer and the assumption bounds.
BOUND_COLOR = "#7F7F7F"

#: rc parameters of every figure (applied only while a figure is built).
RC_STYLE: dict[str, Any] = {
    "font.size": 9,
    "axes.titlesize": 9,
    "axes.labelsize": 9,
    "legend.fontsize": 8,
    "xtick.labelsize": 8,
    "ytick.labelsize": 8,
    "axes.grid": True,
    "grid.alpha": 0.3,
    "grid.linewidth": 0.5,
    "lines.linewidth": 1.1,
    "legend.frameon": True,
    "legend.framealpha": 0.85,
    "axes.spines.top": False,
    "axes.spines.right": False,
    "mathtext.fontset": "dejavusans",
    "axes.formatter.useoffset": False,
    "axes.formatter.limits": (-5, 6),
    "svg.hashsalt": "pfaffian",
}

#: Readable labels of known input names (others are typeset from their name).
INPUT_LABELS: dict[str, str] = {
    "tau_psi_s": r"starboard $\tau_{\psi_s}$",
    "tau_psi_p": r"port $\tau_{\psi_p}$",
    "tau_1": r"port $\tau_1$",
    "tau_2": r"starboard $\tau_2$",
    "tau_3": r"port $\tau_3$",
    "tau_4": r"starboard $\tau_4$",
    "tau_delta_s": r"starboard $\tau_{\delta_s}$",
    "tau_delta_p": r"port $\tau_{\delta_p}$",
}
#: Side of known inputs (port or starboard), for their color.
INPUT_SIDES: dict[str, str] = {
    "tau_psi_s": "starboard",
    "tau_psi_p": "port",
    "tau_1": "port",
    "tau_2": "starboard",
    "tau_3": "port",
    "tau_4": "starboard",
    "tau_delta_s": "starboard",
    "tau_delta_p": "port",
}

_GREEK = {
    "alpha",
    "beta",
    "gamma",
    "delta",
    "eta",
    "theta",
    "kappa",
    "lambda",
    "mu",
    "psi",
    "phi",
    "sigma",
    "tau",
    "omega",
}


@contextmanager
def style_context() -> Iterator[None]:
    """Apply :data:`RC_STYLE` while figures are built, restoring the rc state afterwards.

    Yields
    ------
    None
        Inside the context the style is active.
    """
    with mpl.rc_context(cast(Any, RC_STYLE)):
        yield


def new_figure(width_in: float, height_in: float) -> Figure:
    """A detached :class:`~matplotlib.figure.Figure` with a constrained layout.

    The figure is not registered with :mod:`matplotlib.pyplot`, so building it neither needs a
    display nor leaks global state.

    Parameters
    ----------
    width_in : float
        Width, inches.
    height_in : float
        Height, inches.

    Returns
    -------
    matplotlib.figure.Figure
        The empty figure.
    """
    return Figure(figsize=(width_in, height_in), layout="constrained")


def controller_style(label: str, index: int = 0) -> dict[str, Any]:
    """Line properties of a controller: fixed for OPID and ORS, cycled for others.

    Parameters
    ----------
    label : str
        Controller label (``"OPID"``, ``"ORS"`` or any other).
    index : int
        Position of the controller among the plotted ones (used for unknown labels).

    Returns
    -------
    dict
        ``color``, ``linestyle`` and ``zorder``.
    """
    known = CONTROLLER_STYLES.get(label.upper())
    if known is not None:
        return dict(known)
    return {"color": EXTRA_COLORS[index % len(EXTRA_COLORS)], "linestyle": "-.", "zorder": 2.3}


def symbol(name: str) -> str:
    """Mathtext of a component name: ``delta_p`` → ``$\\delta_p$``, ``x_b`` → ``$x_b$``.

    Parameters
    ----------
    name : str
        Component name with ``_`` separating subscripts and Greek letters spelled out.

    Returns
    -------
    str
        A mathtext string.
    """
    parts = name.split("_")

    def tex(part: str) -> str:
        return "\\" + part if part in _GREEK else part

    head = tex(parts[0])
    if len(parts) == 1:
        return f"${head}$"
    if len(parts) > 2:
        sub = "{" + tex(parts[1]) + "_{" + "".join(tex(p) for p in parts[2:]) + "}}"
        return f"${head}_{sub}$"
    return f"${head}_{{{tex(parts[1])}}}$"


def input_label(name: str) -> str:
    """Legend label of an input (torque) channel.

    Parameters
    ----------
    name : str
        Input name such as ``tau_psi_p``.

    Returns
    -------
    str
        A readable label (side and symbol where known).
    """
    return INPUT_LABELS.get(name, symbol(name))


def input_axis_label(units: Iterable[str]) -> str:
    """Axis label of a group of inputs in their units (the vehicle's ``input_units``).

    Parameters
    ----------
    units : iterable of str
        The unit of each input of the group.

    Returns
    -------
    str
        ``"torque (N·m)"``, ``"force (N)"``, or ``"input (N, N·m)"`` for a mix.
    """
    found = sorted(set(units))
    if found == ["N·m"]:
        return "torque (N·m)"
    if found == ["N"]:
        return "force (N)"
    return f"input ({', '.join(found)})"


def input_colors(names: list[str] | tuple[str, ...]) -> list[str]:
    """Colors of the inputs of one group: port black, starboard blue, else a cycle.

    Parameters
    ----------
    names : sequence of str
        Input names of the group.

    Returns
    -------
    list of str
        One color per name.
    """
    cycle = [PORT_COLOR, STARBOARD_COLOR, *EXTRA_COLORS]
    colors = []
    for i, name in enumerate(names):
        side = INPUT_SIDES.get(name)
        if side == "port":
            colors.append(PORT_COLOR)
        elif side == "starboard":
            colors.append(STARBOARD_COLOR)
        else:
            colors.append(cycle[i % len(cycle)])
    return colors


def first_result(results: Mapping[str, SimulationResult]) -> SimulationResult:
    """The first result of a non-empty mapping (the desired trajectory is common to all).

    Parameters
    ----------
    results : mapping of str to SimulationResult
        Labeled results.

    Returns
    -------
    SimulationResult
        The first one.

    Raises
    ------
    ValueError
        If ``results`` is empty.
    """
    if not results:
        raise ValueError("results is empty: give at least one labeled SimulationResult")
    return next(iter(results.values()))


def forward_speed(
    result: SimulationResult, desired: bool = True, position: tuple[str, str] = ("x_b", "y_b")
) -> np.ndarray:
    """Forward speed of the frame origin, m/s, from the positions and the heading θ.

    Central differences of the position projected on the heading (cos θ, sin θ); without a
    ``theta`` coordinate the speed is the norm of the velocity.

    Parameters
    ----------
    result : SimulationResult
        The run.
    desired : bool
        Use the desired (True) or the actual (False) full coordinates.
    position : tuple of str
        Full coordinates of the frame origin.

    Returns
    -------
    numpy.ndarray
        Signed forward speed, m/s (length T).
    """
    key = "q_full_desired" if desired else "q_full"
    t = result.time
    x, y = result.component(key, position[0]), result.component(key, position[1])
    vx, vy = np.gradient(x, t), np.gradient(y, t)
    if "theta" in result.names.get("full_coordinate", []):
        theta = result.component(key, "theta")
        return vx * np.cos(theta) + vy * np.sin(theta)
    return np.hypot(vx, vy)


#: A path whose bounding box is this many times longer than wide (a lane change) is drawn
#: with free aspect: at equal aspect a 3.5 m lane change over 250 m would be a flat line.
ELONGATED = 6.0


def equal_aspect_fits(x: np.ndarray, y: np.ndarray) -> bool:
    """Whether a path reads well at equal aspect (its bounding box is not elongated).

    Parameters
    ----------
    x, y : numpy.ndarray
        The path, m.

    Returns
    -------
    bool
        False when one side of the bounding box exceeds :data:`ELONGATED` times the other.
    """
    sides = sorted([float(np.ptp(x)), float(np.ptp(y))])
    return sides[1] < ELONGATED * max(sides[0], 1e-9)
