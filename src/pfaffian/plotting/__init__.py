"""pfaffian.plotting: the figures of a run or a controller comparison, and a metrics table.

One function per figure, each returning a detached :class:`matplotlib.figure.Figure` (no
pyplot state, safe with the Agg backend): :func:`reference_figure` (paper Fig. 3),
:func:`error_figure` (Fig. 4), :func:`torque_figure` (Fig. 5), :func:`path_figure`,
:func:`sliding_figure`, :func:`monitor_figure`; :func:`comparison_figures` builds them all.
:func:`save_figure` writes PNG and SVG atomically; :func:`metrics_table` is markdown;
:func:`write_comparison` and :func:`write_comparisons` write a comparison's files.

The names are imported when first read (PEP 562, :func:`pfaffian._lazy.lazy_exports`):
``from pfaffian.plotting.tables import metrics_table`` (what ``pfaffian simulate`` prints)
does not import matplotlib.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from pfaffian._lazy import lazy_exports

if TYPE_CHECKING:
    from pfaffian.plotting.comparison import (
        STEMS,
        comparison_figures,
        write_comparison,
        write_comparisons,
    )
    from pfaffian.plotting.diagnostics import monitor_figure, path_figure, sliding_figure
    from pfaffian.plotting.files import save_figure
    from pfaffian.plotting.paper import error_figure, reference_figure, torque_figure
    from pfaffian.plotting.tables import metrics_table

_EXPORTS = {
    "STEMS": "pfaffian.plotting.comparison",
    "comparison_figures": "pfaffian.plotting.comparison",
    "error_figure": "pfaffian.plotting.paper",
    "metrics_table": "pfaffian.plotting.tables",
    "monitor_figure": "pfaffian.plotting.diagnostics",
    "path_figure": "pfaffian.plotting.diagnostics",
    "reference_figure": "pfaffian.plotting.paper",
    "save_figure": "pfaffian.plotting.files",
    "sliding_figure": "pfaffian.plotting.diagnostics",
    "torque_figure": "pfaffian.plotting.paper",
    "write_comparison": "pfaffian.plotting.comparison",
    "write_comparisons": "pfaffian.plotting.comparison",
}

__getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

__all__ = [
    "STEMS",
    "comparison_figures",
    "error_figure",
    "metrics_table",
    "monitor_figure",
    "path_figure",
    "reference_figure",
    "save_figure",
    "sliding_figure",
    "torque_figure",
    "write_comparison",
    "write_comparisons",
]
