"""Simulation results: named time series, with xarray, netCDF and CSV conversion.

:class:`SimulationResult` stores what a run logged (every ``log_every``-th step) as arrays
with named components. ``to_dataset()`` gives an :class:`xarray.Dataset` with dimensions
``time`` and one component dimension per signal family; ``to_time_response()`` a
python-control ``TimeResponseData``; ``to_netcdf`` and ``to_csv`` write files atomically
(temporary file, then rename).

:class:`ResultWriter` writes the same two files chunk by chunk while a run goes on (the
netCDF file's ``time`` dimension is unlimited, so it grows by appending and can be read
while the run is long); ``to_netcdf`` and ``to_csv`` are one chunk of it, so a streamed
run's files hold what the in-memory result's would.
"""

from __future__ import annotations

import os
import queue
import threading
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pfaffian.files import atomic_write

if TYPE_CHECKING:
    import control

    from pfaffian.control.tracker import ControlSample
    from pfaffian.mechanics.numeric import NumericModel
    from pfaffian.sim.reference import ReferenceTable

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

    def input_unit(self, name: str) -> str:
        """Unit of one input (from :attr:`input_units`; N·m when the run gave none).

        Parameters
        ----------
        name : str
            Input name (an entry of ``names["input"]``).

        Returns
        -------
        str
            E.g. ``"N·m"`` for a torque, ``"N"`` for a force.
        """
        if self.input_units is None:
            return "N·m"
        return self.input_units[self.names["input"].index(name)]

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
        attrs = dataset_attributes(self.attributes)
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
        """Write a netCDF file atomically (the variables of :meth:`to_dataset`).

        Parameters
        ----------
        path : path-like
            Destination.

        Returns
        -------
        pathlib.Path
            The written path.
        """
        return atomic_write(path, lambda tmp: self._write(netcdf=Path(tmp)))

    def _write(self, netcdf: Path | None = None, csv: Path | None = None) -> None:
        names, units = self.names, self.input_units
        with ResultWriter(names, units, netcdf=netcdf, csv=csv, background=False) as writer:
            writer.append(self.time, self.series)
            writer.attributes.update(self.attributes)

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
        return atomic_write(path, lambda tmp: self._write(csv=Path(tmp)))


def run_files(directory: Path, label: str) -> tuple[Path, Path, Path]:
    """The files of one run in a result folder.

    Parameters
    ----------
    directory : pathlib.Path
        The folder.
    label : str
        File stem (the controller).

    Returns
    -------
    tuple of pathlib.Path
        ``label.nc``, ``label.csv`` and ``label_metrics.json``.
    """
    return (
        directory / f"{label}.nc",
        directory / f"{label}.csv",
        directory / f"{label}_metrics.json",
    )


def dataset_attributes(attributes: dict[str, Any]) -> dict[str, int | float | str]:
    """Run attributes as a netCDF file stores them (numbers and text; the rest as text).

    Parameters
    ----------
    attributes : dict
        Run description.

    Returns
    -------
    dict
        The same keys.
    """
    return {k: (v if isinstance(v, int | float | str) else str(v)) for k, v in attributes.items()}


#: Rows of one netCDF chunk along the (unlimited) time dimension.
NETCDF_CHUNK_ROWS = 1024


class ResultWriter:
    """Write a result's netCDF and CSV files chunk by chunk, as the run produces it.

    The files are those of :meth:`SimulationResult.to_netcdf` (read with xarray: the
    dataset of :meth:`SimulationResult.to_dataset`) and :meth:`SimulationResult.to_csv`
    (the CSV text of :mod:`pfaffian.sim.csv_text`: numbers that read back to the same
    doubles), written in place: give paths inside a folder that is published as a whole
    (:func:`pfaffian.folders.atomic_directory`) or temporary files. The netCDF file's
    ``time`` dimension is unlimited; the run attributes (``attributes``, filled in until
    :meth:`close`) are written when it closes.

    With ``background`` (the default) a thread writes the chunks while the caller computes
    the next (the CSV formatting and netCDF's writes run without the GIL, so a run's files
    cost little beyond the loop on a second core). :meth:`append` copies the chunk and
    returns once at most :data:`QUEUED_CHUNKS` chunks wait; the thread's first error
    (a full disk, say) is raised by the next :meth:`append` or by :meth:`close`, which waits
    for the thread to finish: the thread never outlives the writer and never blocks it.

    Parameters
    ----------
    names : dict of str to list of str
        Component names per component dimension (see :class:`SimulationResult`).
    input_units : list of str, optional
        Unit of each input (default: N·m for all).
    netcdf : pathlib.Path, optional
        The netCDF file to write.
    csv : pathlib.Path, optional
        The CSV file to write.
    background : bool, optional
        Write in a thread (default) or in the calling one.
    """

    def __init__(
        self,
        names: dict[str, list[str]],
        input_units: list[str] | None = None,
        *,
        netcdf: Path | None = None,
        csv: Path | None = None,
        background: bool = True,
    ) -> None:
        self.names = {dim: list(components) for dim, components in names.items()}
        self.input_units = input_units
        self.netcdf_path, self.csv_path = netcdf, csv
        self.attributes: dict[str, Any] = {}
        self.rows = 0
        self._files = _ResultFiles(self.names, input_units, netcdf, csv)
        self._queue: queue.Queue[Any] | None = None
        self._thread: threading.Thread | None = None
        self._failure: BaseException | None = None
        self._closed = False
        if background and (netcdf is not None or csv is not None):
            self._queue = queue.Queue(maxsize=QUEUED_CHUNKS)
            self._thread = threading.Thread(target=self._work, name="ResultWriter", daemon=True)
            self._thread.start()

    def __enter__(self) -> ResultWriter:
        return self

    def __exit__(self, kind: object, error: object, trace: object) -> None:
        self.close(raise_failure=kind is None)  # an error of the body is the one to report

    def append(self, time: np.ndarray, series: dict[str, np.ndarray]) -> None:
        """Append the rows of one chunk (the same series, in the same order, every time).

        Parameters
        ----------
        time : numpy.ndarray
            Log times of the chunk, s.
        series : dict of str to numpy.ndarray
            Rows per series (:data:`SIGNALS` with ``(rows, k)``, :data:`SCALARS` ``(rows,)``).

        Raises
        ------
        OSError
            Or any error of the writing thread (of this chunk when written here, of an
            earlier one in the background).
        """
        self._raise_failure()
        if self._queue is None:
            self._files.append(time, series)
        else:  # the caller reuses its arrays: the thread gets copies
            self._put((np.array(time), {key: np.array(v) for key, v in series.items()}))
        self.rows += time.size

    def _put(self, item: object) -> None:
        assert self._queue is not None and self._thread is not None
        while True:
            try:
                self._queue.put(item, timeout=0.05)
                return
            except queue.Full:
                self._raise_failure()
                if not self._thread.is_alive():  # pragma: no cover - the thread records why
                    raise RuntimeError("the result writer's thread stopped") from None

    def _work(self) -> None:
        assert self._queue is not None
        while (item := self._queue.get()) is not _CLOSE:
            if self._failure is None:  # after a failure: take the chunks, write nothing
                try:
                    self._files.append(*item)
                except BaseException as failure:  # handed to the caller
                    self._failure = failure

    def _raise_failure(self) -> None:
        if self._failure is not None:
            raise self._failure

    def close(self, raise_failure: bool = True) -> None:
        """Wait for the queued chunks, write the run attributes and close the files.

        A second call does nothing.

        Parameters
        ----------
        raise_failure : bool, optional
            Raise the writing thread's error, if any (after closing the files).

        Raises
        ------
        OSError
            Or any error of the writing thread.
        """
        if self._closed:
            return
        self._closed = True
        if self._thread is not None:
            self._put(_CLOSE)
            self._thread.join()
        try:
            self._files.close(self.attributes if self._failure is None else None)
        finally:
            if raise_failure:
                self._raise_failure()


#: Chunks a background :class:`ResultWriter` holds at most, waiting to be written.
QUEUED_CHUNKS = 2
#: The item that ends a writer thread.
_CLOSE = object()


class _ResultFiles:
    """The netCDF and CSV files of a :class:`ResultWriter`, written in the calling thread."""

    def __init__(
        self,
        names: dict[str, list[str]],
        input_units: list[str] | None,
        netcdf: Path | None,
        csv: Path | None,
    ) -> None:
        self.names, self.input_units = names, input_units
        self.netcdf_path, self.csv_path = netcdf, csv
        self.rows = 0
        self._netcdf: Any = None
        self._csv: Any = None
        self._text: Any = None

    def append(self, time: np.ndarray, series: dict[str, np.ndarray]) -> None:
        """Append one chunk's rows (``time``, ``series``: as :meth:`ResultWriter.append`)."""
        if self.netcdf_path is not None:
            if self._netcdf is None:
                self._netcdf = self._create_netcdf(series)
            rows = slice(self.rows, self.rows + time.size)
            self._netcdf["time"][rows] = time
            for key, values in series.items():
                self._netcdf[key][rows] = values
        if self.csv_path is not None:
            if self._csv is None:
                from pfaffian.sim.csv_text import CsvText

                self._text = CsvText()
                self._csv = self.csv_path.open("wb")
                self._csv.write((",".join(self._csv_columns(series)) + "\n").encode())
            table = np.hstack(
                [time[:, None]] + [v.reshape(v.shape[0], -1) for v in series.values()]
            )
            self._csv.write(self._text.rows(table))
        self.rows += time.size

    def _csv_columns(self, series: dict[str, np.ndarray]) -> list[str]:
        columns = ["time"]
        for key, values in series.items():
            if values.ndim == 1:
                columns.append(key)
            else:
                columns += [f"{key}[{c}]" for c in self.names[SIGNALS[key][0]]]
        return columns

    def _create_netcdf(self, series: dict[str, np.ndarray]) -> Any:
        import netCDF4

        assert self.netcdf_path is not None
        data = netCDF4.Dataset(self.netcdf_path, "w", format="NETCDF4")
        data.set_fill_off()  # every row is written: no prefill (the _FillValue stays)
        data.createDimension("time", None)
        dimensions = {"time"}
        for key, values in series.items():
            if key in SIGNALS:
                dimension, unit = SIGNALS[key]
                if dimension not in dimensions:
                    data.createDimension(dimension, len(self.names[dimension]))
                    dimensions.add(dimension)
                shape: tuple[str, ...] = ("time", dimension)
                chunks = [NETCDF_CHUNK_ROWS, values.shape[1]]
            else:
                shape, unit, chunks = ("time",), SCALARS.get(key, ""), [NETCDF_CHUNK_ROWS]
            variable = data.createVariable(key, "f8", shape, fill_value=np.nan, chunksizes=chunks)
            variable.units = unit
            # netCDF's default chunk cache (16 MB a variable) keeps the written chunks: the
            # memory of a long run would grow with it; chunks are written whole, once
            variable.set_var_chunk_cache(size=2 * 8 * int(np.prod(chunks)), preemption=1.0)
        if self.input_units is not None and "tau" in series:
            units = [unit.replace("·", " ") for unit in self.input_units]
            data["tau"].units = units[0] if len(set(units)) == 1 else "per input: see input_unit"
            data["tau"].coordinates = "input_unit"
        time = data.createVariable(
            "time", "f8", ("time",), fill_value=np.nan, chunksizes=[NETCDF_CHUNK_ROWS]
        )
        time.units = "s"
        time.set_var_chunk_cache(size=2 * 8 * NETCDF_CHUNK_ROWS, preemption=1.0)
        for dimension, components in self.names.items():
            if dimension not in dimensions:
                data.createDimension(dimension, len(components))
            data.createVariable(dimension, str, (dimension,))[:] = np.array(
                components, dtype=object
            )
        if self.input_units is not None and "tau" in series:
            data.createVariable("input_unit", str, ("input",))[:] = np.array(units, dtype=object)
        return data

    def close(self, attributes: dict[str, Any] | None) -> None:
        """Write the run attributes (unless ``None``) and close the files.

        Parameters
        ----------
        attributes : dict or None
            The run attributes of the netCDF file.
        """
        try:
            if self._netcdf is not None:
                if attributes is not None:
                    self._netcdf.setncatts(dataset_attributes(attributes))
                self._netcdf.close()
        finally:
            self._netcdf = None
            if self._csv is not None:
                self._csv.close()
                self._csv = None


def tracking_row(
    model: NumericModel,
    reference: ReferenceTable,
    index: int,
    state: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray],
    sample: ControlSample,
) -> dict[str, np.ndarray]:
    """The tracking part of one log row, as every engine logs it (see :data:`SIGNALS`).

    The state, the desired state of the reference at ``index``, the output and the
    controller's signals; an engine adds what it alone knows (the monitors of Assumptions 9
    and 11, the contact of the slip plant).

    Parameters
    ----------
    model : NumericModel
        The controller's model (full coordinates of the desired state, the output).
    reference : ReferenceTable
        The reference (``q`` and ``y`` at row ``index``).
    index : int
        The reference row of the step.
    state : tuple of numpy.ndarray
        q, η, the full coordinates q̂ and their rates q̂̇ of the plant.
    sample : ControlSample
        The control update of the step.

    Returns
    -------
    dict of str to numpy.ndarray
        ``q``, ``eta``, ``q_full``, ``q_desired``, ``q_full_desired``, ``q_full_dot``, ``y``,
        ``y_desired``, ``e``, ``e_dot``, ``s``, ``v_eq``, ``v_s``, ``tau`` and ``beta``.
    """
    q, eta, q_full, q_full_dot = state
    q_d = reference.q[index]
    return {
        "q": q,
        "eta": eta,
        "q_full": q_full,
        "q_desired": q_d,
        "q_full_desired": model.full_coordinates(q_d),
        "q_full_dot": q_full_dot,
        "y": model.output(q),
        "y_desired": reference.y[index],
        "e": sample.e,
        "e_dot": sample.e_dot,
        "s": sample.s,
        "v_eq": sample.v_eq,
        "v_s": sample.v_s,
        "tau": sample.tau,
        "beta": np.asarray(sample.beta, dtype=float),
    }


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
