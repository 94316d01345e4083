"""A report of what was learned on a data set: summary, Tables I-II, Fig. 3-6.

:func:`build_report` writes into one directory

* ``index.html`` -- self-contained (CSS inline, every figure embedded as a
  base64 ``data:image/png`` URI), so it opens offline and can be mailed;
* ``report.md`` -- the same content in Markdown, referencing the PNG files;
* ``figures/*.png`` -- every figure;
* ``results.json`` -- the numbers behind the tables (data-set summary, the
  cross-validation in the ``evaluate --json`` schema, Table II rows,
  provenance);
* ``model.json`` -- the model fitted on the whole data set, which the
  figures show (usable with ``mtshapelets detect``).

The report is built once as data, a :class:`ReportDocument`
(:mod:`mtshapelets.report.model`: sections of paragraphs, tables and
figures, and the provenance -- versions, command, data file and its
SHA-256, parameters, date), and rendered through the Jinja2 templates in
``mtshapelets/report/templates`` to HTML (:func:`render_html`, autoescaped)
and Markdown (:func:`render_markdown`).

Table I is the k-fold cross-validation of
:func:`mtshapelets.evaluation.cross_validate`.  Table II comes from
:func:`mtshapelets.evaluation.table2_rows`, the one Table II builder (the
demo and the benchmarks use it too): the four pruning combinations on one
10 % and one 90 % training split; a row that cannot run (a split too small
for every class) is shown as *not run* with the reason.  The figures use a
model fitted on all episodes, like the paper's Fig. 5.  With
``--label-curve`` (``ReportConfig.label_curve``) the report also shows
quality against the share of stamped training episodes (``labels``).

This package needs matplotlib (``mtshapelets[plot]``) for the figures.

Examples
--------
>>> from mtshapelets.report import FIGURE_GROUPS, ReportConfig
>>> FIGURE_GROUPS
('shapelets', 'thresholds', 'detections', 'sweep', 'labels', 'episodes')
>>> ReportConfig(table2=True).pruning_params["sigma_min"]  # the paper's Table II
0.4
"""

from collections.abc import Sequence

from mtshapelets.evaluation.table2 import (
    PRUNING_ORDER,
    TABLE2_PARAMS,
    count_windows,
)
from mtshapelets.evaluation.table2 import Table2Row as PruningRow
from mtshapelets.evaluation.table2 import table2_rows as pruning_comparison
from mtshapelets.evaluation.tables import Table, table2_data
from mtshapelets.evaluation.tables import pruning_table as format_pruning_table
from mtshapelets.report.build import Report, ReportConfig, build_report, publish
from mtshapelets.report.collect import (
    FIGURE_GROUPS,
    dataset_sha256,
    dataset_summary,
    summary_data,
    summary_table,
)
from mtshapelets.report.model import Figure, Provenance, ReportDocument, Section
from mtshapelets.report.render import render_html, render_markdown

__all__ = [
    "FIGURE_GROUPS",
    "PRUNING_ORDER",
    "TABLE2_PARAMS",
    "Figure",
    "Provenance",
    "PruningRow",
    "Report",
    "ReportConfig",
    "ReportDocument",
    "Section",
    "Table",
    "build_report",
    "count_windows",
    "dataset_sha256",
    "dataset_summary",
    "format_pruning_table",
    "pruning_comparison",
    "pruning_table_rows",
    "publish",
    "render_html",
    "render_markdown",
    "summary_data",
    "summary_table",
]


def pruning_table_rows(rows: Sequence[PruningRow]) -> tuple[list[str], list[list[str]]]:
    """Header and cells of Table II (:func:`mtshapelets.evaluation.table2_data`).

    Examples
    --------
    >>> row = PruningRow(0.9, "none", 1000, None, "only with --full")
    >>> header, cells = pruning_table_rows([row])
    >>> cells[0]
    ['90%', '', '', 'n/a (1,000 windows)', 'n/a (only with --full)', 'n/a', 'n/a']
    """
    table = table2_data(rows)
    return list(table.header), [list(r) for r in table.rows]
