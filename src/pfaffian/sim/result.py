"""Simulation results: named time series, with xarray, netCDF and CSV conversion.

:class:`SimulationResult` stores what a run logged (every ``log_every``-th step) as arrays
with named components. ``to_dataset()`` gives an :class:`xarray.Dataset` with dimensions
``time`` and one component dimension per signal family; ``to_time_response()`` a
python-control ``TimeResponseData``; ``to_netcdf`` and ``to_csv`` write files atomically
(temporary file, then rename).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pfaffian.files import atomic_write

if TYPE_CHECKING:
    import control

#: Signal families: array name → (component-dimension name, unit).
SIGNALS: dict[str, tuple[str, str]] = {
    "q": ("coordinate", "m or rad"),
    "eta": ("quasi_velocity", "rad/s (model units)"),
    "q_full": ("full_coordinate", "m or rad"),
    "q_desired": ("coordinate", "m or rad"),
    "q_full_desired": ("full_coordinate", "m or rad"),
    "q_full_dot": ("full_coordinate", "m/s or rad/s"),
    "y": ("output", "m"),
    "y_desired": ("output", "m"),
    "e": ("output", "m"),
    "e_dot": ("output", "m/s"),
    "s": ("output", "m/s"),
    "v_eq": ("output", "m/s^2"),
    "v_s": ("output", "m/s^2"),
    "tau": ("input", "N m"),
    "payload": ("body_axis", "m"),  # payload position in the body frame (x forward, y left)
    "slip_ratio": ("wheel", "1"),  # slip plant only (pfaffian.sim.slip_plant)
    "slip_angle": ("wheel", "rad"),
    "traction_utilisation": ("wheel", "1"),
    "normal_load": ("wheel", "N"),
}
SCALARS: dict[str, str] = {
    "beta": "m/s^2",
    "uncertainty_ratio": "1",
    "sigma_e_norm": "m/s^2",
    "contact_dissipation": "W",
}


@dataclass
class SimulationResult:
    """Logged time series of one closed-loop run.

    Parameters
    ----------
    time : numpy.ndarray
        Log times, s (length T).
    series : dict of str to numpy.ndarray
        Arrays named in :data:`SIGNALS` (shape ``(T, k)``) and :data:`SCALARS` (shape ``(T,)``).
    names : dict of str to list of str
        Component names per component dimension (``coordinate``, ``full_coordinate``,
        ``quasi_velocity``, ``output``, ``input``).
    attributes : dict
        Run description (controller, integrator, dt_s, scenario name, ...).
    input_units : list of str, optional
        Unit of each input (default: N·m for all), in the order of ``names["input"]``.
    """

    time: np.ndarray
    series: dict[str, np.ndarray]
    names: dict[str, list[str]]
    attributes: dict[str, Any] = field(default_factory=dict)
    input_units: list[str] | None = None

    def __getitem__(self, key: str) -> np.ndarray:
        if key == "time":
            return self.time
        return self.series[key]

    def component(self, signal: str, name: str) -> np.ndarray:
        """One component of a signal family, e.g. ``component("q_full", "theta")``.

        Parameters
        ----------
        signal : str
            Signal family (key of :data:`SIGNALS`).
        name : str
            Component name.

        Returns
        -------
        numpy.ndarray
            The time series.
        """
        dimension = SIGNALS[signal][0]
        return self.series[signal][:, self.names[dimension].index(name)]

    def to_dataset(self) -> Any:
        """The result as an :class:`xarray.Dataset`.

        Returns
        -------
        xarray.Dataset
            Variables per signal with ``units`` attributes; run attributes on the dataset.
        """
        import xarray as xr

        variables: dict[str, tuple[tuple[str, ...], np.ndarray, dict[str, str]]] = {}
        for key, values in self.series.items():
            if key in SIGNALS:
                dimension, unit = SIGNALS[key]
                variables[key] = (("time", dimension), values, {"units": unit})
            else:
                variables[key] = (("time",), values, {"units": SCALARS.get(key, "")})
        coords: dict[str, tuple[Any, ...]] = {"time": ("time", self.time, {"units": "s"})}
        coords.update({dim: (dim, list(names)) for dim, names in self.names.items()})
        if self.input_units is not None and "tau" in variables:
            units = [unit.replace("·", " ") for unit in self.input_units]
            coords["input_unit"] = ("input", units)
            common = units[0] if len(set(units)) == 1 else "per input: see input_unit"
            dims, values, _ = variables["tau"]
            variables["tau"] = (dims, values, {"units": common})
        attrs = {
            k: (v if isinstance(v, int | float | str) else str(v))
            for k, v in self.attributes.items()
        }
        return xr.Dataset(variables, coords=coords, attrs=attrs)

    def to_time_response(self) -> control.TimeResponseData:
        """The result as python-control's time response: outputs y, states [q, η], inputs τ.

        Returns
        -------
        control.TimeResponseData
            Signals with the component names as labels, ``sysname`` the scenario (or model)
            name; plot it with ``response.plot()``, index it with ``response.outputs``.

        Examples
        --------
        >>> import numpy as np
        >>> names = {"output": ["y_1"], "coordinate": ["x"], "quasi_velocity": ["v"],
        ...          "input": ["f"]}
        >>> series = {"y": np.zeros((3, 1)), "q": np.zeros((3, 1)), "eta": np.ones((3, 1)),
        ...           "tau": np.zeros((3, 1))}
        >>> response = SimulationResult(np.arange(3.0), series, names).to_time_response()
        >>> response.state_labels, response.states.shape
        (['x', 'v'], (2, 3))
        """
        import control

        names = self.names
        return control.TimeResponseData(
            self.time,
            self.series["y"].T,
            np.hstack([self.series["q"], self.series["eta"]]).T,
            self.series["tau"].T,
            output_labels=list(names["output"]),
            state_labels=[*names["coordinate"], *names["quasi_velocity"]],
            input_labels=list(names["input"]),
            sysname=str(self.attributes.get("scenario") or self.attributes.get("model", "")),
        )

    def to_netcdf(self, path: str | os.PathLike[str]) -> Path:
        """Write a netCDF file atomically.

        Parameters
        ----------
        path : path-like
            Destination.

        Returns
        -------
        pathlib.Path
            The written path.
        """
        return atomic_write(path, lambda tmp: self.to_dataset().to_netcdf(tmp))

    def to_csv(self, path: str | os.PathLike[str]) -> Path:
        """Write a CSV file (one column per component, ``signal[component]``) atomically.

        Parameters
        ----------
        path : path-like
            Destination.

        Returns
        -------
        pathlib.Path
            The written path.
        """
        columns = ["time"]
        data = [self.time[:, None]]
        for key, values in self.series.items():
            if values.ndim == 1:
                columns.append(key)
                data.append(values[:, None])
            else:
                components = self.names[SIGNALS[key][0]]
                columns += [f"{key}[{c}]" for c in components]
                data.append(values)
        table = np.hstack(data)
        header = ",".join(columns)
        return atomic_write(
            path, lambda tmp: np.savetxt(tmp, table, delimiter=",", header=header, comments="")
        )


def stack_logs(rows: Sequence[dict[str, np.ndarray]]) -> dict[str, np.ndarray]:
    """Stack per-step log dictionaries into arrays.

    Parameters
    ----------
    rows : sequence of dict
        One dict per logged step with the same keys.

    Returns
    -------
    dict of str to numpy.ndarray
        Arrays with time as the first axis.
    """
    return {key: np.array([row[key] for row in rows]) for key in rows[0]}
