"""Reading a result folder back: which kind it is, its runs, metrics and scenario.

Three kinds are recognised by their files: a **sweep** (``cases.parquet``, from
``pfaffian sweep``), a **comparison** (``opid.nc`` and ``ors.nc`` with ``metrics.json``, from
``pfaffian compare``) and a **run** (one ``LABEL.nc`` with ``LABEL_metrics.json``, from
``pfaffian simulate --out``). Nothing here simulates: the runs come from the netCDF files,
the scenario from the attribute ``scenario_values`` the run stored.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pfaffian.errors import ValidationError
from pfaffian.sim.metrics import Metrics
from pfaffian.sim.result import SimulationResult

if TYPE_CHECKING:
    from pfaffian.models.outline import Outline
    from pfaffian.models.vehicle import Vehicle

#: Folder kinds, in the order they are recognised.
KINDS = ("sweep", "compare", "simulate")


@dataclass
class RunFolder:
    """The runs of a ``simulate`` or ``compare`` folder.

    Parameters
    ----------
    folder : pathlib.Path
        The folder.
    kind : str
        ``"compare"`` or ``"simulate"``.
    results : dict of str to SimulationResult
        Label (``"OPID"``, ``"ORS"``) → run, in file order.
    metrics : dict of str to Metrics
        Label → its metrics.
    scenario : dict
        The scenario as the run read it (``model``, ``name``, ``description`` and the
        sections).
    files : list of pathlib.Path
        The folder's result files, for links.
    """

    folder: Path
    kind: str
    results: dict[str, SimulationResult]
    metrics: dict[str, Metrics]
    scenario: dict[str, Any]
    files: list[Path]

    def vehicle_and_outline(self) -> tuple[Vehicle, Outline | None]:
        """The vehicle the runs drove and its top view at the runs' parameters.

        Returns
        -------
        vehicle : Vehicle
            By the scenario's ``model`` name.
        outline : Outline or None
            ``vehicle.outline`` of the scenario's ``[vehicle]`` values; ``None`` for a
            vehicle without one (drawn as a point).
        """
        from pfaffian.models.vehicle import vehicle_by_name

        vehicle = vehicle_by_name(self.scenario["model"])
        outline = vehicle.outline(self.scenario["vehicle"]) if vehicle.outline else None
        return vehicle, outline


def folder_kind(folder: str | Path) -> str:
    """Which kind of result folder this is.

    Parameters
    ----------
    folder : str or pathlib.Path
        A folder written by ``pfaffian simulate --out``, ``compare`` or ``sweep``.

    Returns
    -------
    str
        One of :data:`KINDS`.

    Raises
    ------
    ValidationError
        Naming ``directory`` if it is no folder or holds none of the three kinds' files.
    """
    path = Path(folder)
    if not path.is_dir():
        raise ValidationError("directory", f"{folder} is not a folder", "a result folder")
    if (path / "cases.parquet").exists():
        return "sweep"
    if (path / "opid.nc").exists() and (path / "ors.nc").exists():
        return "compare"
    if _run_labels(path):
        return "simulate"
    raise ValidationError(
        "directory",
        f"{folder} holds no cases.parquet, opid.nc + ors.nc, or LABEL.nc + LABEL_metrics.json",
        "a folder written by pfaffian simulate --out, compare or sweep",
    )


def _run_labels(path: Path) -> list[str]:
    return sorted(p.stem for p in path.glob("*.nc") if (path / f"{p.stem}_metrics.json").exists())


def load_run_folder(folder: str | Path) -> RunFolder:
    """The runs, metrics and scenario of a ``simulate`` or ``compare`` folder.

    Parameters
    ----------
    folder : str or pathlib.Path
        The folder.

    Returns
    -------
    RunFolder
        What it holds.

    Raises
    ------
    ValidationError
        If it is not such a folder, a file in it cannot be read, or its runs did not store
        their scenario (written by an older version).
    """
    path = Path(folder)
    kind = folder_kind(path)
    if kind == "sweep":
        raise ValidationError("directory", f"{folder} is a sweep folder", "a run or comparison")
    labels = ["opid", "ors"] if kind == "compare" else _run_labels(path)
    results, metrics = {}, {}
    for label in labels:
        results[label.upper()] = read_result(path / f"{label}.nc")
        metrics[label.upper()] = _read_metrics(path, label)
    scenario_text = next(iter(results.values())).attributes.get("scenario_values")
    if not scenario_text:
        raise ValidationError(
            "directory",
            f"{folder} was written before runs stored their scenario (no scenario_values)",
            "a folder written by this version: run the command again",
        )
    scenario = json.loads(scenario_text)
    files = sorted(
        p for p in path.rglob("*") if p.is_file() and p.name != "report.html" and "." in p.name
    )
    return RunFolder(path, kind, results, metrics, scenario, files)


def _read_metrics(path: Path, label: str) -> Metrics:
    file = path / f"{label}_metrics.json"
    try:
        return Metrics.from_report(json.loads(file.read_text()))
    except (OSError, ValueError, TypeError) as error:
        raise ValidationError("directory", f"cannot read {file} ({error})") from None


def read_result(path: Path) -> SimulationResult:
    """A :class:`SimulationResult` back from its netCDF file.

    Parameters
    ----------
    path : pathlib.Path
        A file written by :meth:`SimulationResult.to_netcdf`.

    Returns
    -------
    SimulationResult
        Time, series, component names and attributes.

    Raises
    ------
    ValidationError
        If the file cannot be read.
    """
    import xarray as xr

    try:
        with xr.open_dataset(path) as data:
            data.load()
    except (OSError, ValueError) as error:
        raise ValidationError("directory", f"cannot read {path} ({error})") from None
    dims = {str(name) for name in data.coords if name not in ("time", "input_unit")}
    names = {dim: [str(v) for v in data[dim].values] for dim in dims}
    series = {str(key): np.asarray(data[key].values) for key in data.data_vars}
    units = None  # the files spell N·m as "N m" (as SimulationResult.to_netcdf writes it)
    if "input_unit" in data.coords:
        units = [str(v).replace(" ", "·") for v in data["input_unit"].values]
    time = np.asarray(data["time"].values)
    return SimulationResult(time, series, names, dict(data.attrs), input_units=units)
