"""The page around the plots: one self-contained HTML file with the JavaScript inline.

:func:`page` puts a title, text sections (tables, lists) and a Bokeh layout into one file
that works offline: the parts of Bokeh's JavaScript it uses are embedded
(:data:`BOKEH_COMPONENTS`) and nothing is fetched. The scripts come last in the body, so
the text paints before the plots are built.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from typing import Any

#: Bokeh's JavaScript bundles the pages use (the plots and the slider, not tables or maths).
BOKEH_COMPONENTS = ("bokeh", "bokeh-widgets")

STYLE = """
:root { --ink: #1d2733; --muted: #5b6877; --line: #dde3ea; --card: #ffffff; --bg: #f4f6f9;
        --accent: #0b6e99; }
* { box-sizing: border-box; }
body { margin: 0; background: var(--bg); color: var(--ink);
       font: 14px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif; }
header { background: #16222f; color: #f1f5f9; padding: 18px 28px 14px; }
header h1 { margin: 0 0 4px; font-size: 21px; font-weight: 600; }
header p { margin: 0; color: #b7c3d0; }
main { padding: 18px 28px 40px; max-width: 1500px; margin: 0 auto; }
section { background: var(--card); border: 1px solid var(--line); border-radius: 8px;
          padding: 14px 18px; margin: 0 0 16px; }
section h2 { font-size: 15px; margin: 0 0 10px; font-weight: 600; }
.note { color: var(--muted); font-size: 12.5px; margin: 6px 0 0; }
.grid { display: grid; grid-template-columns: repeat(auto-fit, minmax(380px, 1fr)); gap: 16px; }
table { border-collapse: collapse; font-size: 13px; width: 100%; }
th, td { padding: 4px 8px; border-bottom: 1px solid var(--line); text-align: right;
         font-variant-numeric: tabular-nums; }
th:first-child, td:first-child, th.left, td.left { text-align: left; }
thead th { background: #eef2f6; font-weight: 600; }
td.paper { color: var(--muted); font-style: italic; }
a { color: var(--accent); }
ul.files { columns: 3 220px; margin: 0; padding-left: 18px; }
code { font-size: 12.5px; }
"""


def page(title: str, subtitle: str, sections: Sequence[str], plots: Any | None) -> str:
    """A complete HTML document.

    Parameters
    ----------
    title : str
        Page title (escaped).
    subtitle : str
        One line under it (escaped).
    sections : sequence of str
        HTML of the sections after the plots (from :func:`section`).
    plots : bokeh layout or None
        The interactive part, placed first.

    Returns
    -------
    str
        The document.
    """
    from bokeh.embed import components
    from bokeh.resources import Resources

    scripts = Resources(mode="inline", components=list(BOKEH_COMPONENTS)).render_js()
    script, div = components(plots) if plots is not None else ("", "")
    body = "\n".join([f'<section class="plots">{div}</section>' if div else "", *sections])
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
        f"<title>{html.escape(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
        f"<header><h1>{html.escape(title)}</h1><p>{html.escape(subtitle)}</p></header>\n"
        f"<main>\n{body}\n</main>\n{scripts}\n{script}\n</body>\n</html>\n"
    )


def section(heading: str, content: str, note: str = "") -> str:
    """One titled box.

    Parameters
    ----------
    heading : str
        Title (escaped).
    content : str
        Inner HTML.
    note : str
        A line of small print under it (escaped).

    Returns
    -------
    str
        HTML.
    """
    small = f'<p class="note">{html.escape(note)}</p>' if note else ""
    return f"<section><h2>{html.escape(heading)}</h2>{content}{small}</section>"


def table(header: Sequence[str], rows: Sequence[Sequence[Any]], left: int = 1) -> str:
    """An HTML table; cells are escaped.

    Parameters
    ----------
    header : sequence of str
        Column titles.
    rows : sequence of sequence
        Cells (converted with ``str``).
    left : int
        How many leading columns are left-aligned (text).

    Returns
    -------
    str
        HTML.
    """

    def cells(values: Sequence[Any], tag: str) -> str:
        return "".join(
            f"<{tag}{' class=left' if i < left else ''}>{html.escape(str(v))}</{tag}>"
            for i, v in enumerate(values)
        )

    head = f"<thead><tr>{cells(header, 'th')}</tr></thead>"
    body = "".join(f"<tr>{cells(row, 'td')}</tr>" for row in rows)
    return f"<table>{head}<tbody>{body}</tbody></table>"


def markdown_table(text: str) -> str:
    """A pipe table (as :func:`pfaffian.plotting.tables.metrics_table` writes) as HTML.

    Parameters
    ----------
    text : str
        Header row, separator row, body rows.

    Returns
    -------
    str
        HTML; columns titled ``… (paper)`` are set in italics.
    """
    lines = [line.strip().strip("|") for line in text.strip().splitlines()]
    rows = [[cell.strip() for cell in line.split("|")] for line in lines]
    header, body = rows[0], rows[2:]
    paper = {i for i, name in enumerate(header) if name.endswith("(paper)")}

    def cell(i: int, value: str, tag: str) -> str:
        kind = " class=left" if i < 2 else (" class=paper" if i in paper and tag == "td" else "")
        return f"<{tag}{kind}>{html.escape(value)}</{tag}>"

    head = "".join(cell(i, v, "th") for i, v in enumerate(header))
    rows_html = "".join(
        "<tr>" + "".join(cell(i, v, "td") for i, v in enumerate(row)) + "</tr>" for row in body
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{rows_html}</tbody></table>"


def file_list(names: Sequence[str]) -> str:
    """Links to files next to the page (relative paths).

    Parameters
    ----------
    names : sequence of str
        Paths relative to the page's folder.

    Returns
    -------
    str
        An HTML list.
    """
    items = "".join(
        f'<li><a href="{html.escape(name, quote=True)}">{html.escape(name)}</a></li>'
        for name in names
    )
    return f'<ul class="files">{items}</ul>'
