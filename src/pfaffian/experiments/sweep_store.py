"""The files of a sweep folder, written atomically.

::

    DIR/sweep.json        the specification, its fingerprint and the last run's timings
    DIR/parts/*.parquet   finished batches, one file per flush (while the sweep runs)
    DIR/cases.parquet     the table: one row per case, sorted by case index
    DIR/summary.parquet   quantiles per grid point
    DIR/summary.md        the same, readable
    DIR/figures/          the report's figures (PNG and SVG)

Every file is written to a temporary file in its folder and renamed into place with
:func:`os.replace`, so an interrupted sweep never leaves a half-written table. A case whose
row is stored (in ``cases.parquet`` or a part file, matched by its content key) is done: a
re-run skips it. At the end of a run the parts are consolidated into ``cases.parquet`` and
removed.
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from pfaffian.errors import ValidationError
from pfaffian.files import atomic_write
from pfaffian.folders import MANIFEST

SWEEP_FILE = "sweep.json"
CASES_FILE = "cases.parquet"
PARTS_DIR = "parts"
FORMAT_VERSION = 1


def write_parquet(frame: pd.DataFrame, path: str | os.PathLike[str]) -> Path:
    """Write a table as Parquet atomically.

    Parameters
    ----------
    frame : pandas.DataFrame
        The table.
    path : path-like
        The file.

    Returns
    -------
    pathlib.Path
        The file.
    """
    return atomic_write(path, lambda tmp: frame.to_parquet(tmp, index=False))


def write_text(text: str, path: str | os.PathLike[str]) -> Path:
    """Write a text file atomically.

    Parameters
    ----------
    text : str
        The content.
    path : path-like
        The file.

    Returns
    -------
    pathlib.Path
        The file.
    """
    return atomic_write(path, lambda tmp: Path(tmp).write_text(text))


def prepare_folder(out_dir: str | os.PathLike[str], fingerprint: str) -> Path:
    """Create the sweep folder, or check that an existing one holds the same sweep.

    Parameters
    ----------
    out_dir : path-like
        The folder.
    fingerprint : str
        The sweep's fingerprint (:attr:`SweepSpec.fingerprint`).

    Returns
    -------
    pathlib.Path
        The folder.

    Raises
    ------
    ValidationError
        Naming ``out`` if the path is a file, a non-empty folder that is not a sweep, or the
        folder of a different sweep.
    """
    folder = Path(out_dir)
    if folder.exists() and not folder.is_dir():
        raise ValidationError("out", f"{folder} exists and is not a folder", "a folder path")
    if folder.is_dir():
        meta = folder / SWEEP_FILE
        if meta.exists():
            stored = read_sweep_file(folder)
            if stored.get("fingerprint") != fingerprint:
                raise ValidationError(
                    "out",
                    f"{folder} holds a different sweep ({stored.get('name')!r}, "
                    f"{stored.get('cases')} cases)",
                    "a new folder, or the same specification to resume",
                )
        elif any(not p.name.startswith(".") and p.name != MANIFEST for p in folder.iterdir()):
            raise ValidationError(
                "out", f"{folder} is not empty and holds no {SWEEP_FILE}", "an empty or new folder"
            )
    folder.mkdir(parents=True, exist_ok=True)  # parts/ is created by the first part
    return folder


def read_sweep_file(out_dir: str | os.PathLike[str]) -> dict[str, Any]:
    """Read ``sweep.json``.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.

    Returns
    -------
    dict
        Its content.

    Raises
    ------
    ValidationError
        If the folder holds no readable ``sweep.json``.
    """
    path = Path(out_dir) / SWEEP_FILE
    try:
        return json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ValidationError(
            "out", f"{path} is missing or unreadable ({error})", "a sweep folder"
        ) from None


def write_sweep_file(out_dir: str | os.PathLike[str], content: dict[str, Any]) -> Path:
    """Write ``sweep.json`` atomically.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.
    content : dict
        JSON-compatible content.

    Returns
    -------
    pathlib.Path
        The file.
    """
    record = {"format": FORMAT_VERSION, **content}
    return write_text(json.dumps(record, indent=2) + "\n", Path(out_dir) / SWEEP_FILE)


def part_files(out_dir: str | os.PathLike[str]) -> list[Path]:
    """The finished part files (temporary files are ignored).

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.

    Returns
    -------
    list of pathlib.Path
        Sorted paths.
    """
    folder = Path(out_dir) / PARTS_DIR
    if not folder.is_dir():
        return []
    return sorted(p for p in folder.glob("*.parquet") if not p.name.startswith("."))


def write_part(out_dir: str | os.PathLike[str], rows: Sequence[dict[str, Any]], name: str) -> Path:
    """Store the rows of a finished batch as one part file.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.
    rows : sequence of dict
        The rows.
    name : str
        File stem (unique per batch).

    Returns
    -------
    pathlib.Path
        The part file.
    """
    return write_parquet(rows_frame(rows), Path(out_dir) / PARTS_DIR / f"{name}.parquet")


def rows_frame(rows: Iterable[dict[str, Any]]) -> pd.DataFrame:
    """A table of rows with stable types (missing numbers are NaN, not None).

    Parameters
    ----------
    rows : iterable of dict
        The rows.

    Returns
    -------
    pandas.DataFrame
        Numeric columns as float or int, text columns as strings.
    """
    frame = pd.DataFrame(list(rows))
    for column in frame.columns:
        if column in ("case", "point", "sample"):
            frame[column] = frame[column].astype("int64")
        elif column in ("controller", "status", "error", "warning", "key"):
            frame[column] = frame[column].astype("string")
        else:
            frame[column] = pd.to_numeric(frame[column], errors="coerce").astype("float64")
    return frame


def _stored_frames(folder: Path, columns: list[str] | None = None) -> Iterator[pd.DataFrame]:
    """The readable, non-empty stored tables (``cases.parquet``, then the part files)."""
    for path in [folder / CASES_FILE, *part_files(folder)]:
        if not path.exists():
            continue
        try:
            frame = pd.read_parquet(path, columns=columns)
        except Exception:  # a broken part is re-run, never trusted
            continue
        if not frame.empty:
            yield frame


def stored_rows(out_dir: str | os.PathLike[str]) -> pd.DataFrame:
    """Every stored row (``cases.parquet`` and the part files), one per key (the newest).

    Unreadable part files are ignored (their cases run again).

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.

    Returns
    -------
    pandas.DataFrame
        The rows (empty if nothing is stored).
    """
    frames = list(_stored_frames(Path(out_dir)))
    if not frames:
        return pd.DataFrame()
    rows = pd.concat(frames, ignore_index=True)
    return rows.drop_duplicates("key", keep="last").reset_index(drop=True)


def stored_cases(out_dir: str | os.PathLike[str]) -> np.ndarray:
    """The indices of the stored cases (``cases.parquet`` and the part files).

    Only the ``case`` column is read. A folder holds one sweep (its fingerprint, the hash of
    the ordered case keys, is checked by :func:`prepare_folder`), so an index names a case.
    Unreadable part files are ignored (their cases run again).

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.

    Returns
    -------
    numpy.ndarray
        Sorted unique case indices (int64).
    """
    found = [f["case"].to_numpy(np.int64) for f in _stored_frames(Path(out_dir), ["case"])]
    return np.unique(np.concatenate([np.empty(0, dtype=np.int64), *found]))


def consolidate(out_dir: str | os.PathLike[str], order: Iterable[str]) -> pd.DataFrame:
    """Write ``cases.parquet`` from the stored rows of the given keys, then remove the parts.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.
    order : iterable of str
        Case keys in index order (rows of other keys are dropped).

    Returns
    -------
    pandas.DataFrame
        The table, sorted by case index.
    """
    folder = Path(out_dir)
    parts = part_files(folder)
    rows = stored_rows(folder)
    if rows.empty:
        table = rows
    else:
        position = {key: index for index, key in enumerate(order)}
        rows = rows[rows["key"].isin(position)].copy()
        rows["case"] = rows["key"].map(position).astype("int64")
        table = rows.sort_values("case", kind="stable").reset_index(drop=True)
    write_parquet(table, folder / CASES_FILE)
    for path in parts:
        path.unlink(missing_ok=True)
    return table


def load_cases(out_dir: str | os.PathLike[str]) -> pd.DataFrame:
    """Read the table of a sweep folder.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.

    Returns
    -------
    pandas.DataFrame
        One row per case, sorted by case index.

    Raises
    ------
    ValidationError
        Naming ``out`` if there is no table.
    """
    path = Path(out_dir) / CASES_FILE
    if not path.exists():
        raise ValidationError("out", f"{path} does not exist", "a folder written by run_sweep")
    return pd.read_parquet(path)
