"""The numbers a page shows of a run, decimated for display.

A 120 s run logged every 10 ms has 12 001 samples per signal; a browser draws 2 500 just as
well. :func:`display_stride` picks every k-th logged sample; :func:`run_columns` and
:func:`desired_columns` turn a :class:`~pfaffian.sim.result.SimulationResult` into flat,
named float32 columns (positions, heading, steering angles, payload, errors, torques,
sliding variables, monitors) at those samples. Peaks quoted on the page come from the
metrics, which used every integration step.
"""

from __future__ import annotations

import math

import numpy as np

from pfaffian.sim.result import SimulationResult

#: At most this many samples per trace on a page.
MAX_POINTS = 2500


def display_stride(samples: int, max_points: int = MAX_POINTS) -> int:
    """Every how many logged samples one is shown.

    Parameters
    ----------
    samples : int
        Logged samples.
    max_points : int
        Upper bound of shown samples.

    Returns
    -------
    int
        The stride k ≥ 1 (shown: ``ceil(samples / k)`` ≤ ``max_points``).
    """
    return max(1, math.ceil(samples / max_points))


def _has(result: SimulationResult, signal: str, dimension: str, name: str) -> bool:
    return signal in result.series and name in result.names.get(dimension, [])


def run_columns(
    result: SimulationResult,
    position: tuple[str, str],
    angles: tuple[str, ...],
    stride: int,
) -> dict[str, np.ndarray]:
    """The shown columns of one run.

    Parameters
    ----------
    result : SimulationResult
        The run.
    position : tuple of str
        Full coordinates of the reference point, m.
    angles : tuple of str
        Further full coordinates to carry (heading, steering angles), rad.
    stride : int
        From :func:`display_stride`.

    Returns
    -------
    dict of str to numpy.ndarray
        ``t``, ``x``, ``y``, each angle by name, ``ox``, ``oy`` (output point), ``err``
        (position error norm, m), ``e_1``…, the inputs by name, ``s_1``…, ``beta``,
        ``ratio`` (Assumption 9 monitor), ``sigma`` (Assumption 11 monitor), and ``px``,
        ``py`` (payload in the body frame) when logged.
    """
    pick = slice(None, None, stride)
    x = result.component("q_full", position[0])
    y = result.component("q_full", position[1])
    x_d = result.component("q_full_desired", position[0])
    y_d = result.component("q_full_desired", position[1])
    columns = {
        "t": result.time,
        "x": x,
        "y": y,
        "ox": result["y"][:, 0],
        "oy": result["y"][:, 1],
        "err": np.hypot(x - x_d, y - y_d),
    }
    for name in angles:
        if _has(result, "q_full", "full_coordinate", name):
            columns[name] = result.component("q_full", name)
    for k, name in enumerate(result.names["output"]):
        suffix = name.split("_", 1)[-1]
        columns[f"e_{suffix}"] = result["e"][:, k]
        columns[f"s_{suffix}"] = result["s"][:, k]
    for k, name in enumerate(result.names["input"]):
        columns[name] = result["tau"][:, k]
    columns["beta"] = result["beta"]
    columns["ratio"] = result["uncertainty_ratio"]
    columns["sigma"] = result["sigma_e_norm"]
    if "payload" in result.series:
        columns["px"] = result["payload"][:, 0]
        columns["py"] = result["payload"][:, 1]
    return {key: np.asarray(value[pick], dtype=np.float32) for key, value in columns.items()}


def desired_columns(
    result: SimulationResult, position: tuple[str, str], heading: str | None, stride: int
) -> dict[str, np.ndarray]:
    """The shown columns of the desired trajectory.

    Parameters
    ----------
    result : SimulationResult
        Any run on the reference.
    position : tuple of str
        Full coordinates of the reference point.
    heading : str or None
        Full coordinate of the heading, if any.
    stride : int
        From :func:`display_stride`.

    Returns
    -------
    dict of str to numpy.ndarray
        ``t``, ``x``, ``y``, ``ox``, ``oy`` and, with a heading, ``heading``.
    """
    pick = slice(None, None, stride)
    columns = {
        "t": result.time,
        "x": result.component("q_full_desired", position[0]),
        "y": result.component("q_full_desired", position[1]),
        "ox": result["y_desired"][:, 0],
        "oy": result["y_desired"][:, 1],
    }
    if heading and _has(result, "q_full_desired", "full_coordinate", heading):
        columns["heading"] = result.component("q_full_desired", heading)
    return {key: np.asarray(value[pick], dtype=np.float32) for key, value in columns.items()}
