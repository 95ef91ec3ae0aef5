"""pfaffian.report: one self-contained interactive HTML page per result folder.

:func:`write_report` reads a ``simulate``, ``compare`` or ``sweep`` folder (its netCDF,
JSON and Parquet files; it never simulates) and writes ``report.html`` into it: a page that
works offline (Bokeh with its JavaScript embedded). :func:`write_animation` writes the top
view as a GIF or MP4.
"""

from pfaffian.report.writer import REPORT_NAME, report_html, write_report

__all__ = ["REPORT_NAME", "report_html", "write_report"]
