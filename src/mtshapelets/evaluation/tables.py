"""Result tables in the paper's layouts, as cells or as aligned text or Markdown.

A :class:`Table` holds the cells, the column alignment and the notes printed
under it; :meth:`Table.format` lays it out as text or Markdown and the
report renders the same object to HTML.

* :func:`table1_data` / :func:`metrics_table`: Table I (label, number, prec,
  recall, Δ time [s] and an "average" row).
* :func:`comparison_data`: several learners on the same folds side by side
  (label, number, then precision and recall of each).
* :func:`table2_data` / :func:`pruning_table`: Table II (train fraction,
  extrema, cluster, candidates left, fit runtime, average precision and
  recall) from the rows of :func:`~mtshapelets.evaluation.table2.table2_rows`.

Undefined values (``nan``) print as ``n/a``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = [
    "Table",
    "comparison_data",
    "format_number",
    "format_share",
    "format_table",
    "metrics_table",
    "pruning_table",
    "table1_data",
    "table2_caption",
    "table2_data",
]

_FORMATS = ("text", "markdown")


def _check_fmt(fmt: str) -> None:
    if fmt not in _FORMATS:
        raise ValueError(f"fmt must be one of {_FORMATS}, got {fmt!r}")


def format_number(x: float | None, digits: int = 3) -> str:
    """Format a metric with ``digits`` decimals; ``None`` or ``nan`` as ``n/a``.

    Examples
    --------
    >>> format_number(0.98765), format_number(float("nan")), format_number(2.5, 1)
    ('0.988', 'n/a', '2.5')
    """
    return "n/a" if x is None or math.isnan(x) else f"{x:.{digits}f}"


_num = format_number


def format_share(share: float) -> str:
    """Format a share of 1 as a percentage with three significant digits.

    Examples
    --------
    >>> format_share(0.00264), format_share(0.99999), format_share(float("nan"))
    ('0.264%', '100%', 'n/a')
    """
    if math.isnan(share):
        return "n/a"
    pct = 100 * share
    return "100%" if pct >= 99.995 else f"{pct:.3g}%"


def _check_cells(header: Sequence[str], rows: Sequence[Sequence[str]], align: str | None) -> str:
    """Check that every row has one cell per column; return the alignment letters."""
    ncol = len(header)
    for r in rows:
        if len(r) != ncol:
            raise ValueError(f"row {list(r)} has {len(r)} cells, the header has {ncol}")
    align = align or "l" + "r" * (ncol - 1)
    if len(align) != ncol or set(align) - {"l", "r"}:
        raise ValueError(f"align must be {ncol} letters 'l' or 'r', got {align!r}")
    return align


@dataclass(frozen=True)
class Table:
    """A table as data: string cells, the alignment of each column, notes under it.

    Parameters
    ----------
    header : tuple of str
        Column titles.
    rows : tuple of tuple of str
        The cells, one tuple per row, as many as ``header``.
    align : str, optional
        One letter per column, ``"l"`` or ``"r"``; default: first column
        left, the others right.
    notes : tuple of str
        Lines printed under the table (footnotes, caption).

    Examples
    --------
    >>> t = Table(("a", "bb"), (("x", "1"),), notes=("one note",))
    >>> print(t.format())
    a  bb
    x   1
    one note
    >>> print(t.format("markdown"))
    | a | bb |
    |:--|--:|
    | x | 1 |
    <BLANKLINE>
    one note
    """

    header: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    align: str = ""
    notes: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        header = tuple(str(h) for h in self.header)
        rows = tuple(tuple(str(c) for c in r) for r in self.rows)
        object.__setattr__(self, "header", header)
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "align", _check_cells(header, rows, self.align or None))
        object.__setattr__(self, "notes", tuple(str(n) for n in self.notes if n))

    def format(self, fmt: str = "text") -> str:
        """Lay the table out as aligned text or Markdown, the notes under it."""
        text = format_table(self.header, self.rows, fmt, self.align)
        if self.notes:
            sep = "\n\n" if fmt == "markdown" else "\n"
            text += sep + sep.join(self.notes)
        return text


def format_table(
    header: Sequence[str],
    rows: Iterable[Sequence[str]],
    fmt: str = "text",
    align: str | None = None,
) -> str:
    """Lay out string cells as an aligned text table or a Markdown table.

    Parameters
    ----------
    header : sequence of str
        Column titles.
    rows : iterable of sequences of str
        The cells, one sequence per row.
    fmt : {"text", "markdown"}
        Output format.
    align : str, optional
        One letter per column, ``"l"`` or ``"r"``; default: first column
        left, the others right.

    Examples
    --------
    >>> print(format_table(["a", "bb"], [["x", "1"], ["yy", "22"]]))
    a   bb
    x    1
    yy  22
    >>> print(format_table(["a", "bb"], [["x", "1"]], fmt="markdown"))
    | a | bb |
    |:--|--:|
    | x | 1 |
    """
    _check_fmt(fmt)
    header = [str(h) for h in header]
    body = [[str(c) for c in r] for r in rows]
    ncol = len(header)
    align = _check_cells(header, body, align)
    if fmt == "markdown":
        esc = [[c.replace("|", r"\|") for c in r] for r in [header, *body]]
        rule = "|" + "|".join(":--" if a == "l" else "--:" for a in align) + "|"
        lines = ["| " + " | ".join(esc[0]) + " |", rule]
        lines += ["| " + " | ".join(r) + " |" for r in esc[1:]]
        return "\n".join(lines)
    widths = [max(len(r[j]) for r in [header, *body]) for j in range(ncol)]

    def line(r: Sequence[str]) -> str:
        cells = [
            c.ljust(w) if a == "l" else c.rjust(w) for c, w, a in zip(r, widths, align, strict=True)
        ]
        return "  ".join(cells).rstrip()

    return "\n".join(line(r) for r in [header, *body])


def table1_data(
    classes: Iterable[Any],
    average: Mapping[str, float],
    caption: str | None = None,
) -> Table:
    """Table I as data: one row per class and an "average" row.

    Parameters
    ----------
    classes : iterable of ClassMetrics
        The per-class metrics, in the order to print.
    average : mapping
        ``precision``, ``recall`` and ``delta_time_s`` of the average row.
    caption : str, optional
        A line printed under the table.

    Returns
    -------
    Table
        Classes the model had no shapelet for are marked ``*``, classes with
        test episodes that could not be scored (no event times) ``†``, both
        explained in the notes.

    Examples
    --------
    >>> from mtshapelets.evaluation.metrics import ClassMetrics, average_metrics
    >>> ms = [ClassMetrics("push", 9, 1, 1, 0, 45, 25.0)]
    >>> t = table1_data(ms, average_metrics(ms), caption="seed 0")
    >>> t.rows[0], t.notes
    (('push', '10', '0.900', '0.900', '0.200'), ('seed 0',))
    """
    ms = list(classes)
    rows = []
    partial = False
    for m in ms:
        label = m.label
        if not m.has_shapelet:
            label += " *"
            partial = partial or m.no_shapelet < m.evaluations
        if m.unscored:
            label += " †"
        rows.append((label, str(m.events), _num(m.precision), _num(m.recall), _num(m.delta_time_s)))
    rows.append(
        (
            "average",
            "-",
            _num(average["precision"]),
            _num(average["recall"]),
            _num(average["delta_time_s"]),
        )
    )
    notes = []
    if any(not m.has_shapelet for m in ms):
        if partial:
            counts = ", ".join(
                f"{m.label} in {m.no_shapelet} of {m.evaluations}" for m in ms if not m.has_shapelet
            )
            notes.append(
                f"* no shapelet learned ({counts} folds): its true events there count "
                "as false negatives"
            )
        else:
            notes.append("* no shapelet learned: its true events count as false negatives")
    unscored = [m for m in ms if m.unscored]
    if unscored:
        counts = ", ".join(f"{m.label} in {m.unscored}" for m in unscored)
        notes.append(f"† test episodes labelled without event times were not scored ({counts})")
    if caption:
        notes.append(caption)
    header = ("label", "number", "prec", "recall", "Δ time [s]")
    return Table(header, tuple(rows), notes=tuple(notes))


#: the learners compared side by side (``evaluate --compare``, ``report --compare``)
COMPARED = ("paper", "default")


def comparison_data(results: Sequence[tuple[str, Any]]) -> Table:
    """One table of several cross-validations of the same data: precision and recall of each.

    Parameters
    ----------
    results : sequence of (str, CrossValidationResult)
        A name (``"paper"``, ``"default"``) and the result of each learner,
        all on the same data set and split.

    Returns
    -------
    Table
        Columns ``label``, ``number``, then ``prec`` and ``recall`` of each
        learner; an "average" row; one note per learner (its
        :meth:`~mtshapelets.evaluation.CrossValidationResult.describe`).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> from mtshapelets.evaluation.metrics import ClassMetrics, average_metrics
    >>> def cv(tp):
    ...     ms = {"push": ClassMetrics("push", tp, 10 - tp, 10 - tp, 0, 45, 25.0)}
    ...     avg = average_metrics(list(ms.values()))
    ...     return SimpleNamespace(classes=ms, average=avg, describe=lambda: f"tp {tp}")
    >>> t = comparison_data([("paper", cv(8)), ("default", cv(10))])
    >>> t.header
    ('label', 'number', 'prec paper', 'recall paper', 'prec default', 'recall default')
    >>> t.rows[0]
    ('push', '10', '0.800', '0.800', '1.000', '1.000')
    """
    if not results:
        raise ValueError("comparison_data needs at least one result")
    labels: dict[str, int] = {}
    for _, res in results:
        for label, m in res.classes.items():
            labels.setdefault(label, m.events)
    rows = []
    for label in sorted(labels):
        row = [label, str(labels[label])]
        for _, res in results:
            m = res.classes.get(label)
            row += [_num(m.precision), _num(m.recall)] if m is not None else ["n/a", "n/a"]
        rows.append(tuple(row))
    avg = ["average", "-"]
    for _, res in results:
        avg += [_num(res.average["precision"]), _num(res.average["recall"])]
    rows.append(tuple(avg))
    header = ["label", "number"]
    for name, _ in results:
        header += [f"prec {name}", f"recall {name}"]
    notes = tuple(f"{name}: {res.describe()}" for name, res in results)
    return Table(tuple(header), tuple(rows), notes=notes)


def metrics_table(
    classes: Iterable[Any],
    average: Mapping[str, float],
    fmt: str = "text",
    caption: str | None = None,
) -> str:
    """Table I: one row per class and an "average" row (:func:`table1_data`, laid out).

    Parameters
    ----------
    classes : iterable of ClassMetrics
        The per-class metrics, in the order to print.
    average : mapping
        ``precision``, ``recall`` and ``delta_time_s`` of the average row.
    fmt : {"text", "markdown"}
        Output format.
    caption : str, optional
        A line printed under the table.

    Returns
    -------
    str
        The table.  Classes the model had no shapelet for are marked ``*``,
        classes with test episodes that could not be scored (no event times)
        ``†``, both explained in notes under the table.

    Examples
    --------
    >>> from mtshapelets.evaluation.metrics import ClassMetrics, average_metrics
    >>> ms = [ClassMetrics("push", 9, 1, 1, 0, 45, 25.0),
    ...       ClassMetrics("slide", 0, 0, 4, 0, 0, 25.0, no_shapelet=1)]
    >>> print(metrics_table(ms, average_metrics(ms)))
    label    number   prec  recall  Δ time [s]
    push         10  0.900   0.900       0.200
    slide *       4    n/a   0.000         n/a
    average       -  0.900   0.450       0.200
    * no shapelet learned: its true events count as false negatives
    """
    _check_fmt(fmt)
    return table1_data(classes, average, caption).format(fmt)


#: Columns of Table II and their alignment.
TABLE2_HEADER = ("train", "extrema", "cluster", "S left", "runtime [s]", "avg prec", "avg recall")
TABLE2_ALIGN = "lllrrrr"


def _table2_cells(row: Any) -> tuple[str, ...]:
    from mtshapelets.learning.candidates import PRUNING

    ext, clu = PRUNING[row.pruning]
    if row.result is None:
        s_left = "n/a" if row.windows is None else f"n/a ({row.windows:,} windows)"
        if row.failed:
            runtime = "not run"
        else:
            runtime = f"n/a ({row.skipped})" if row.skipped else "n/a"
    else:
        s_left = f"{format_share(row.share)} ({row.candidates:,.0f})"
        runtime = f"{row.fit_seconds:.1f}"
    return (
        f"{row.train_fraction:.0%}",
        "x" if ext else "",
        "x" if clu else "",
        s_left,
        runtime,
        _num(row.precision),
        _num(row.recall),
    )


def _not_run_notes(rows: Sequence[Any]) -> list[str]:
    """One note per training fraction and reason for the rows that could not run."""
    groups: dict[tuple[float, str], list[str]] = {}
    for r in rows:
        if r.result is None and r.failed:
            groups.setdefault((r.train_fraction, r.skipped), []).append(r.pruning)
    return [
        f"Not run at {frac:.0%} training (pruning {', '.join(modes)}): {reason}"
        for (frac, reason), modes in groups.items()
    ]


def table2_caption(rows: Sequence[Any]) -> str:
    """Say how Table II was made: split, parameters, what the columns mean.

    Empty when no row ran (there is nothing to describe).

    Examples
    --------
    >>> table2_caption([])
    ''
    """
    ran = [r for r in rows if r.result is not None]
    if not ran:
        return ""
    params = {k: v for k, v in ran[0].result.params.items() if k != "pruning"}
    seed = ran[0].result.split.get("seed")
    return (
        f"All rows of one training fraction use the same split (seed {seed}, every class in "
        f"at least {ran[0].min_class_episodes} training episodes) and are tested on the rest. "
        "S left: candidates that reached the BMD computation, as a share of all windows of "
        "the positive training episodes (= no pruning); runtime: wall time of fit. "
        "Parameters: " + ", ".join(f"{k}={v}" for k, v in params.items()) + "."
    )


def table2_data(rows: Sequence[Any], notes: Sequence[str] = ()) -> Table:
    """Table II as data, from the rows of :func:`~mtshapelets.evaluation.table2.table2_rows`.

    Parameters
    ----------
    rows : sequence of Table2Row
        The rows, in the order to print.
    notes : sequence of str
        Lines under the table, after the reasons of the rows that could not
        run (one note per training fraction and reason).

    Returns
    -------
    Table
        Columns train, extrema, cluster (``x`` where on), S left (share of
        all windows and count of the candidates that reached Alg. 2),
        runtime [s] (fit), avg prec, avg recall.

    Examples
    --------
    >>> from mtshapelets.evaluation.table2 import Table2Row
    >>> t = table2_data([Table2Row(0.1, "both", None, None, "too few episodes", failed=True)])
    >>> t.rows[0][3:5], t.notes
    (('n/a', 'not run'), ('Not run at 10% training (pruning both): too few episodes',))
    """
    cells = tuple(_table2_cells(r) for r in rows)
    return Table(TABLE2_HEADER, cells, TABLE2_ALIGN, (*_not_run_notes(rows), *notes))


def pruning_table(rows: Sequence[Any], fmt: str = "text", caption: str | None = None) -> str:
    """Table II as aligned text or Markdown (:func:`table2_data`, laid out).

    Parameters
    ----------
    rows : sequence of Table2Row
        The rows of :func:`~mtshapelets.evaluation.table2.table2_rows`.
    fmt, caption
        As for :func:`metrics_table`.

    Returns
    -------
    str
        The table; rows that could not run show ``not run``, their reason
        is printed under the table.

    Examples
    --------
    >>> from mtshapelets.evaluation.table2 import Table2Row
    >>> print(pruning_table([Table2Row(0.9, "none", 1000, None, "only with --full")]))
    train  extrema  cluster               S left             runtime [s]  avg prec  avg recall
    90%                      n/a (1,000 windows)  n/a (only with --full)       n/a         n/a
    """
    _check_fmt(fmt)
    return table2_data(rows, [caption] if caption else []).format(fmt)
