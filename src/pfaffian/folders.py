"""Result folders that never destroy a user's files.

Every folder a command writes carries :data:`MANIFEST` (``pfaffian-manifest.json``): which
command wrote it, with which arguments, and the list of files it wrote.
:func:`check_output_folder` decides before any work whether a folder may be written:

* the current folder, the project root (the nearest parent holding ``.git`` or
  ``pyproject.toml``), ``$HOME``, ``/`` and every folder above one of them are refused;
* a non-empty folder without a manifest is refused (it holds someone else's files);
* a pfaffian folder that also holds files the manifest does not list is refused;
* a pfaffian folder of a *different* command is refused unless ``overwrite`` is given;
* the parent must be writable (probed by creating and removing a temporary folder).

:func:`atomic_directory` writes a result into a temporary sibling folder and renames it into
place, so a crash (or Ctrl-C, or a full disk) never leaves a half-written folder under the
requested name, and the previous result stays intact until the new one is complete.
Replacing takes two renames (old folder aside, new folder in); a crash in the microseconds
between them leaves the old folder under a hidden ``.NAME.*.old`` name next to the target.
Complete folders also contain :data:`MARKER` (written last, before the rename).

Resumable folders (sweeps) are checked with ``resume=True`` and record themselves with
:func:`write_manifest`.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from pfaffian.errors import PfaffianError, ValidationError
from pfaffian.files import atomic_write, publish

#: File naming the command that wrote a folder and the files it wrote.
MANIFEST = "pfaffian-manifest.json"
#: File written last into a complete result folder.
MARKER = "COMPLETE"
#: Version of the manifest's layout.
MANIFEST_FORMAT = 1


def project_root(start: Path) -> Path | None:
    """The nearest folder at or above ``start`` holding ``.git`` or ``pyproject.toml``.

    Parameters
    ----------
    start : pathlib.Path
        An absolute folder.

    Returns
    -------
    pathlib.Path or None
        The project root, or ``None`` outside any project.
    """
    for folder in (start, *start.parents):
        if (folder / ".git").exists() or (folder / "pyproject.toml").exists():
            return folder
    return None


def protected_folders() -> dict[Path, str]:
    """Folders that a result may never replace, nor any folder above them.

    Returns
    -------
    dict of pathlib.Path to str
        Folder → what it is (``"the current folder"``, ``"the project root"``,
        ``"$HOME"``, ``"/"``).
    """
    cwd = Path.cwd().resolve()
    found = {Path(cwd.anchor): "/", Path.home().resolve(): "$HOME"}
    root = project_root(cwd)
    if root is not None:
        found[root] = "the project root"
    found[cwd] = "the current folder"
    return found


def read_manifest(folder: str | os.PathLike[str]) -> dict[str, Any] | None:
    """The manifest of a folder pfaffian wrote.

    Parameters
    ----------
    folder : path-like
        The folder.

    Returns
    -------
    dict or None
        The manifest, or ``None`` if the folder has none or an unreadable one.
    """
    try:
        record = json.loads((Path(folder) / MANIFEST).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(record, dict) or not isinstance(record.get("command"), str):
        return None
    return record


def written_files(folder: Path) -> list[str]:
    """Every file below ``folder`` (relative POSIX paths, sorted), the manifest excepted.

    Parameters
    ----------
    folder : pathlib.Path
        The folder.

    Returns
    -------
    list of str
        The files.
    """
    return sorted(
        p.relative_to(folder).as_posix()
        for p in folder.rglob("*")
        if not p.is_dir() and p.name != MANIFEST
    )


def write_manifest(
    folder: str | os.PathLike[str],
    command: str,
    files: Sequence[str],
    arguments: Sequence[str] | None = None,
) -> Path:
    """Write (atomically) the manifest of a folder.

    Parameters
    ----------
    folder : path-like
        The folder (must exist).
    command : str
        The command that wrote it (``"simulate"``, ``"compare"``, ``"sweep"``).
    files : sequence of str
        The files it wrote, relative to the folder.
    arguments : sequence of str, optional
        The command line (without the program name).

    Returns
    -------
    pathlib.Path
        The manifest file.
    """
    from pfaffian import __version__

    record = {
        "format": MANIFEST_FORMAT,
        "written_by": f"pfaffian {__version__}",
        "command": command,
        "arguments": list(arguments) if arguments is not None else None,
        "written_utc": datetime.now(UTC).isoformat(timespec="seconds"),
        "files": sorted(files),
    }
    text = json.dumps(record, indent=2) + "\n"
    return atomic_write(
        Path(folder) / MANIFEST, lambda tmp: Path(tmp).write_text(text, encoding="utf-8")
    )


def check_new_files(folder: str | os.PathLike[str], names: Sequence[str], field: str) -> None:
    """Refuse to write ``names`` into a result folder where they would replace a user's files.

    Parameters
    ----------
    folder : path-like
        A folder pfaffian wrote.
    names : sequence of str
        Files (relative to the folder) about to be written.
    field : str
        What names the folder in an error.

    Raises
    ------
    ValidationError
        If the folder has no manifest, or one of the files exists and is not in it.
    """
    manifest = read_manifest(folder)
    if manifest is None:
        raise ValidationError(field, f"{folder} has no {MANIFEST}", "a folder pfaffian wrote")
    listed = {str(name) for name in manifest.get("files") or ()}
    for name in names:
        if (Path(folder) / name).exists() and name not in listed:
            raise ValidationError(
                field, f"{Path(folder) / name} exists and was not written by pfaffian",
                "a result folder without that file",
            )  # fmt: skip


def record_written(folder: str | os.PathLike[str], paths: Sequence[Path], field: str) -> None:
    """Add files that pfaffian has just written into a result folder to its manifest.

    Parameters
    ----------
    folder : path-like
        A folder pfaffian wrote (it has a manifest).
    paths : sequence of pathlib.Path
        The new files, inside ``folder``.
    field : str
        What names the folder in an error (``"directory"``, ``"--out"``).

    Raises
    ------
    ValidationError
        If the folder has no manifest (pfaffian did not write it).
    """
    manifest = read_manifest(folder)
    if manifest is None:
        raise ValidationError(field, f"{folder} has no {MANIFEST}", "a folder pfaffian wrote")
    root = Path(folder).resolve()
    files = {*map(str, manifest.get("files") or ()), *(
        Path(p).resolve().relative_to(root).as_posix() for p in paths
    )}
    write_manifest(folder, manifest["command"], sorted(files), manifest.get("arguments"))


def write_result_file(
    folder: str | os.PathLike[str],
    name: str,
    write: Callable[[str], object],
    field: str = "directory",
) -> Path:
    """Add one file to a result folder pfaffian wrote: checked, atomic, recorded.

    Parameters
    ----------
    folder : path-like
        A folder pfaffian wrote (it has a manifest).
    name : str
        The file's name in the folder.
    write : callable
        ``write(temporary_path)`` writes the content (see :func:`pfaffian.files.atomic_write`).
    field : str, optional
        What names the folder in an error.

    Returns
    -------
    pathlib.Path
        The file.

    Raises
    ------
    ValidationError
        If the folder has no manifest, or ``name`` exists there and pfaffian did not write it.
    """
    check_new_files(folder, [name], field)
    path = atomic_write(Path(folder) / name, write)
    record_written(folder, [path], field)
    return path


def remove_manifest(folder: str | os.PathLike[str]) -> None:
    """Remove the manifest of a folder, if it has one.

    Parameters
    ----------
    folder : path-like
        The folder.
    """
    (Path(folder) / MANIFEST).unlink(missing_ok=True)


def _foreign_entries(folder: Path, manifest: dict[str, Any]) -> list[str]:
    """Entries of ``folder`` that its manifest does not list (files or folders)."""
    listed = {str(name) for name in manifest.get("files") or ()}
    allowed = listed | {MANIFEST, MARKER}
    for name in listed:
        allowed.update(parent.as_posix() for parent in Path(name).parents)
    return sorted(
        entry
        for entry in (p.relative_to(folder).as_posix() for p in folder.rglob("*"))
        if entry not in allowed
    )


def _probe_writable(folder: Path, field: str) -> None:
    """Create and remove a temporary folder in ``folder``: the only reliable test."""
    try:
        os.rmdir(tempfile.mkdtemp(prefix=".pfaffian-probe.", dir=folder))
    except OSError as error:
        raise ValidationError(
            field, f"cannot write in {folder} ({error.strerror})", "a writable location"
        ) from None


def check_output_folder(
    value: str | os.PathLike[str],
    command: str,
    *,
    overwrite: bool = False,
    resume: bool = False,
    field: str = "out",
) -> Path:
    """Check, before any work, that a command may write its result folder ``value``.

    Creates the missing parent folders (to probe that they are writable), never the folder.

    Parameters
    ----------
    value : path-like
        The requested folder.
    command : str
        The command about to write it.
    overwrite : bool, optional
        Allow replacing a result of a *different* pfaffian command.
    resume : bool, optional
        The command adds to an existing folder of its own (a sweep) instead of replacing it:
        files it did not list are then allowed, and the folder itself must be writable.
    field : str, optional
        Name of the input in error messages (``"--out"`` on the command line).

    Returns
    -------
    pathlib.Path
        The absolute folder.

    Raises
    ------
    ValidationError
        Naming ``field``, for each refusal listed in the module docstring.
    """
    if not str(value).strip():
        raise ValidationError(field, "is empty", "a folder path")
    path = Path(value).expanduser().resolve()
    for folder, what in protected_folders().items():
        if path == folder or path in folder.parents:
            where = what if path == folder else f"above {what}"
            raise ValidationError(
                field, f"{path} is {where} ({folder})", "a sub-folder for the results"
            )
    if path.exists() and not path.is_dir():
        raise ValidationError(field, f"{path} exists and is not a folder", "a folder path")
    if path.is_dir():
        _check_existing(path, command, overwrite=overwrite, resume=resume, field=field)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise ValidationError(
            field, f"cannot create {path.parent} ({error.strerror})", "a writable location"
        ) from None
    _probe_writable(path if resume and path.is_dir() else path.parent, field)
    return path


def _check_existing(path: Path, command: str, *, overwrite: bool, resume: bool, field: str) -> None:
    """The refusals of :func:`check_output_folder` for an existing folder."""
    if not any(path.iterdir()):
        return
    manifest = read_manifest(path)
    if manifest is None:
        raise ValidationError(
            field,
            f"{path} is not empty and holds no {MANIFEST} (pfaffian did not write it)",
            "a new or empty folder, or an earlier result of this command",
        )
    if manifest["command"] != command and (resume or not overwrite):
        hint = "" if resume else f"; pass --overwrite to replace it with this {command} result"
        raise ValidationError(
            field,
            f"{path} holds a {manifest['command']} result{hint}",
            f"a new folder or a {command} result",
        )
    if resume:
        return
    foreign = _foreign_entries(path, manifest)
    if foreign:
        shown = ", ".join(foreign[:3]) + (", …" if len(foreign) > 3 else "")
        raise ValidationError(
            field,
            f"{path} holds {len(foreign)} file(s) pfaffian did not write ({shown})",
            "move them out first, or a new folder",
        )


@contextmanager
def atomic_directory(
    target: str | os.PathLike[str],
    command: str,
    *,
    overwrite: bool = False,
    arguments: Sequence[str] | None = None,
    field: str = "out",
) -> Iterator[Path]:
    """Yield a temporary folder that replaces ``target`` when the block succeeds.

    ``target`` is checked with :func:`check_output_folder` on entry and once more just
    before the swap (a user may have added a file meanwhile). The new folder gets its
    manifest and :data:`MARKER`; on any failure the temporary folder is removed and
    ``target`` is left as it was.

    Parameters
    ----------
    target : path-like
        The final folder.
    command : str
        The command writing it (recorded in the manifest).
    overwrite : bool, optional
        Allow replacing a result of a different command.
    arguments : sequence of str, optional
        The command line, recorded in the manifest.
    field : str, optional
        Name of the input in error messages.

    Yields
    ------
    pathlib.Path
        The temporary folder to write into (same parent, so the rename is atomic).

    Raises
    ------
    ValidationError
        If ``target`` may not be written (see :func:`check_output_folder`).
    PfaffianError
        If writing failed (a full disk): names ``target``; ``target`` is left as it was.
    """
    target = check_output_folder(target, command, overwrite=overwrite, field=field)
    work = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial", dir=target.parent))
    publish(work)
    try:
        yield work
        write_manifest(work, command, [*written_files(work), MARKER], arguments)
        (work / MARKER).write_text("complete\n")
        check_output_folder(target, command, overwrite=overwrite, field=field)
        if target.exists():
            old = Path(
                tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old", dir=target.parent)
            )
            os.replace(target, old / target.name)
            os.replace(work, target)
            shutil.rmtree(old, ignore_errors=True)
        else:
            os.replace(work, target)
    except OSError as error:  # a full disk, a lost mount: say which result, not the temp file
        shutil.rmtree(work, ignore_errors=True)
        detail = error.strerror or str(error)
        raise PfaffianError(f"writing {target} failed ({detail}); nothing was replaced") from error
    except BaseException:
        shutil.rmtree(work, ignore_errors=True)
        raise
