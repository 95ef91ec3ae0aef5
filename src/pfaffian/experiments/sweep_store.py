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
removed (:func:`consolidate`: block by block of case indices, so the table is never held in
memory whole).

The process that runs a sweep uses only pyarrow here (no pandas: :func:`write_part`,
:func:`stored_cases`, :func:`consolidate`); the readers of a finished table
(:func:`load_cases`, :func:`rows_frame`) import pandas when called.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq

from pfaffian.errors import ValidationError
from pfaffian.files import atomic_write
from pfaffian.folders import MANIFEST
from pfaffian.metric_names import current_name

if TYPE_CHECKING:
    import pandas as pd

SWEEP_FILE = "sweep.json"
CASES_FILE = "cases.parquet"
PARTS_DIR = "parts"
FORMAT_VERSION = 1
#: Integer and text columns of a row; every other column is a float.
INTEGER_COLUMNS = ("case", "point", "sample")
TEXT_COLUMNS = ("controller", "status", "error", "warning", "key")
#: Cases per block of :func:`consolidate` (and per row group of ``cases.parquet``).
CONSOLIDATE_BLOCK = 16384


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


#: What a sweep folder of pfaffian holds, as patterns of relative paths (figures as of the
#: versions before result folders had a manifest, and since).
SWEEP_LAYOUT = (
    SWEEP_FILE,
    CASES_FILE,
    "summary.parquet",
    "summary.md",
    f"{PARTS_DIR}",
    f"{PARTS_DIR}/*.parquet",
    "figures",
    "figures/sweep_*.png",
    "figures/sweep_*.svg",
)


def is_earlier_sweep_folder(out_dir: str | os.PathLike[str]) -> bool:
    """Whether a folder without a manifest is exactly a sweep folder pfaffian wrote.

    Folders written before result folders carried a manifest (:mod:`pfaffian.folders`) hold
    only the sweep layout (:data:`SWEEP_LAYOUT`) and a ``sweep.json`` of this format with a
    fingerprint; such a folder may be adopted (given a manifest) and resumed. Anything else
    in it – one file of a user's – makes it not one.

    Parameters
    ----------
    out_dir : path-like
        The folder.

    Returns
    -------
    bool
        True for a manifest-less folder of exactly that layout.
    """
    folder = Path(out_dir)
    if not folder.is_dir() or (folder / MANIFEST).exists():
        return False
    try:
        record = json.loads((folder / SWEEP_FILE).read_text())
    except (OSError, ValueError):
        return False
    if not isinstance(record, dict) or record.get("format") != FORMAT_VERSION:
        return False
    if not isinstance(record.get("fingerprint"), str):
        return False
    entries = [p.relative_to(folder) for p in folder.rglob("*")]
    return all(any(entry.match(pattern) for pattern in SWEEP_LAYOUT) for entry in entries)


def read_sweep_file(out_dir: str | os.PathLike[str]) -> dict[str, Any]:
    """Read ``sweep.json``.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.

    Returns
    -------
    dict
        Its content; the axes of an earlier version (in ``grid``, ``distributions``,
        ``given_axes``, ``varying_axes``) under their names now
        (:func:`~pfaffian.metric_names.current_name`), as the columns of its table.

    Raises
    ------
    ValidationError
        If the folder holds no readable ``sweep.json``.
    """
    path = Path(out_dir) / SWEEP_FILE
    try:
        meta: dict[str, Any] = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as error:
        raise ValidationError(
            "out", f"{path} is missing or unreadable ({error})", "a sweep folder"
        ) from None
    for key in ("grid", "distributions"):
        if isinstance(meta.get(key), dict):
            meta[key] = {current_name(axis): value for axis, value in meta[key].items()}
    for key in ("given_axes", "varying_axes"):
        if isinstance(meta.get(key), list):
            meta[key] = [current_name(axis) for axis in meta[key]]
    return meta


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


def column_type(name: str) -> pa.DataType:
    """The Arrow type of a column of the table (:data:`INTEGER_COLUMNS`, :data:`TEXT_COLUMNS`).

    Parameters
    ----------
    name : str
        The column.

    Returns
    -------
    pyarrow.DataType
        int64, string or float64.
    """
    if name in INTEGER_COLUMNS:
        return pa.int64()
    return pa.string() if name in TEXT_COLUMNS else pa.float64()


def _float(value: Any) -> float | None:
    try:
        number = float(value)
    except (TypeError, ValueError):  # None, pandas.NA, text: missing (as pandas.to_numeric)
        return None
    return None if math.isnan(number) else number


def rows_table(rows: Sequence[dict[str, Any]]) -> pa.Table:
    """The rows as an Arrow table with stable types (missing numbers are null).

    Parameters
    ----------
    rows : sequence of dict
        The rows (the columns of the first row, in its order).

    Returns
    -------
    pyarrow.Table
        Integer, text and float columns (:func:`column_type`).
    """
    names = list(rows[0]) if rows else []
    columns = []
    for name in names:
        values: list[Any] = [row.get(name) for row in rows]
        kind = column_type(name)
        if kind == pa.int64():
            cleaned: list[Any] = [int(v) for v in values]
        elif kind == pa.string():
            cleaned = [v if isinstance(v, str) else None for v in values]
        else:
            cleaned = [_float(v) for v in values]
        columns.append(pa.array(cleaned, type=kind))
    return pa.Table.from_arrays(columns, names=names)


def _write_table(table: pa.Table, path: str | os.PathLike[str]) -> Path:
    return atomic_write(path, lambda tmp: pq.write_table(table, tmp))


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
    return _write_table(rows_table(rows), Path(out_dir) / PARTS_DIR / f"{name}.parquet")


def _as_frame(table: pa.Table) -> pd.DataFrame:
    """A table as pandas, text columns as the ``string`` dtype."""
    frame = table.to_pandas()
    for column in frame.columns:
        if column in TEXT_COLUMNS:
            frame[column] = frame[column].astype("string")
    return frame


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
    return _as_frame(rows_table(list(rows)))


def _sources(folder: Path) -> list[pq.ParquetFile]:
    """The readable stored tables (``cases.parquet``, then the part files), opened."""
    opened = []
    for path in [folder / CASES_FILE, *part_files(folder)]:
        if not path.exists():
            continue
        try:
            source = pq.ParquetFile(path)
            if "case" not in source.schema_arrow.names:
                continue
        except Exception:  # a broken part is re-run, never trusted
            continue
        opened.append(source)
    return opened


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
    found = [np.empty(0, dtype=np.int64)]
    for source in _sources(Path(out_dir)):
        try:
            found.append(source.read(columns=["case"])["case"].to_numpy().astype(np.int64))
        except Exception:  # a part broken after its footer: its cases run again
            continue
    return np.unique(np.concatenate(found))


def _row_groups(source: pq.ParquetFile) -> list[tuple[int, float, float]]:
    """``(row group, lowest case, highest case)`` of a stored table (±inf if unknown)."""
    column = source.schema_arrow.get_field_index("case")
    groups = []
    for group in range(source.metadata.num_row_groups):
        meta = source.metadata.row_group(group)
        if meta.num_rows == 0:
            continue
        stats = meta.column(column).statistics
        if stats is not None and stats.has_min_max:
            groups.append((group, float(stats.min), float(stats.max)))
        else:
            groups.append((group, -math.inf, math.inf))
    return groups


def _current(table: pa.Table) -> pa.Table:
    """A stored table with the current metric names (an earlier version's renamed)."""
    return table.rename_columns([current_name(name) for name in table.column_names])


def _conform(table: pa.Table, schema: pa.Schema) -> pa.Table:
    """A stored table's columns in the schema's order and types (missing ones null)."""
    table = _current(table)
    columns = []
    for field in schema:
        if field.name in table.column_names:
            columns.append(table[field.name].cast(field.type))
        else:
            columns.append(pa.nulls(len(table), type=field.type))
    return pa.Table.from_arrays(columns, schema=schema)


def consolidate(
    out_dir: str | os.PathLike[str], total: int, block: int = CONSOLIDATE_BLOCK
) -> dict[str, int]:
    """Write ``cases.parquet`` from the stored rows, block by block, then remove the parts.

    For each block of ``block`` case indices only the row groups whose ``case`` range meets
    it are read, so memory holds one block. A case stored twice keeps its row of the later
    file (``cases.parquet`` first, then the parts in name order); rows outside
    ``0 … total - 1`` are dropped.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.
    total : int
        Cases of the sweep.
    block : int, optional
        Cases per block and per row group of the table.

    Returns
    -------
    dict of str to int
        Cases of the table per ``status``.
    """
    folder = Path(out_dir)
    parts = part_files(folder)
    sources = _sources(folder)
    names: dict[str, None] = {}
    for source in sources:
        names.update(dict.fromkeys(current_name(name) for name in source.schema_arrow.names))
    schema = pa.schema([(name, column_type(name)) for name in names])
    groups = [(s, *g) for s, source in enumerate(sources) for g in _row_groups(source)]
    counts: dict[str, int] = {}

    def write(tmp: str) -> None:
        with pq.ParquetWriter(tmp, schema) as writer:
            for low in range(0, total, block):
                high = min(low + block, total) - 1
                pieces = []
                for s, group, first, last in groups:
                    if last < low or first > high:
                        continue
                    piece = _conform(sources[s].read_row_group(group), schema)
                    cases = piece["case"].to_numpy()
                    piece = piece.filter(pa.array((cases >= low) & (cases <= high)))
                    pieces.append(piece.append_column("_source", pa.repeat(s, len(piece))))
                if not pieces:
                    continue
                rows = pa.concat_tables(pieces).sort_by(
                    [("case", "ascending"), ("_source", "descending")]
                )
                cases = rows["case"].to_numpy()
                keep = np.ones(len(cases), dtype=bool)
                keep[1:] = cases[1:] != cases[:-1]
                rows = rows.filter(pa.array(keep)).drop_columns(["_source"])
                if "status" in rows.column_names:
                    for entry in rows["status"].value_counts().to_pylist():
                        status = str(entry["values"])
                        counts[status] = counts.get(status, 0) + int(entry["counts"])
                writer.write_table(rows, row_group_size=block)

    atomic_write(folder / CASES_FILE, write)
    for path in parts:
        path.unlink(missing_ok=True)
    return counts


def load_cases(
    out_dir: str | os.PathLike[str],
    columns: Sequence[str] | None = None,
    exclude: Sequence[str] = (),
) -> pd.DataFrame:
    """Read the table of a sweep folder.

    Parameters
    ----------
    out_dir : path-like
        The sweep folder.
    columns : sequence of str, optional
        Only these columns (those the table has; default: all).
    exclude : sequence of str, optional
        Columns not read.

    Returns
    -------
    pandas.DataFrame
        One row per case, sorted by case index; text columns as the ``string`` dtype;
        metric columns under their current names (:mod:`pfaffian.metric_names`: a table an
        earlier version wrote reads the same).

    Raises
    ------
    ValidationError
        Naming ``out`` if there is no table.
    """
    path = Path(out_dir) / CASES_FILE
    if not path.exists():
        raise ValidationError("out", f"{path} does not exist", "a folder written by run_sweep")
    source = pq.ParquetFile(path)
    stored = {current_name(name): name for name in source.schema_arrow.names}
    names = list(stored) if columns is None else columns
    chosen = [stored[c] for c in names if c in stored and c not in exclude]
    return _as_frame(_current(source.read(columns=chosen)))
