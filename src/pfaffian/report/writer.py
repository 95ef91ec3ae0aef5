"""Write a folder's ``report.html`` (atomically: a temporary file, then a rename)."""

from __future__ import annotations

from pathlib import Path

from pfaffian.folders import write_result_file
from pfaffian.report.folders import folder_kind, load_run_folder

#: File name of the page in the result folder.
REPORT_NAME = "report.html"


def report_html(folder: str | Path) -> str:
    """The page of a result folder.

    Parameters
    ----------
    folder : str or pathlib.Path
        A ``simulate --out``, ``compare`` or ``sweep`` folder.

    Returns
    -------
    str
        The HTML document.

    Raises
    ------
    ValidationError
        Naming ``directory`` for a folder that is none of the three kinds.
    """
    if folder_kind(folder) == "sweep":
        from pfaffian.report.sweep_page import sweep_page

        return sweep_page(Path(folder))
    from pfaffian.report.run_page import run_page

    return run_page(load_run_folder(folder))


def write_report(folder: str | Path) -> Path:
    """Write ``report.html`` into a result folder.

    Parameters
    ----------
    folder : str or pathlib.Path
        A ``simulate --out``, ``compare`` or ``sweep`` folder.

    Returns
    -------
    pathlib.Path
        The page's path.

    Raises
    ------
    ValidationError
        Naming ``directory`` for a folder that is none of the three kinds, or one that
        pfaffian did not write or whose ``report.html`` pfaffian did not write.
    """
    text = report_html(folder)
    return write_result_file(
        folder, REPORT_NAME, lambda tmp: Path(tmp).write_text(text, encoding="utf-8")
    )
