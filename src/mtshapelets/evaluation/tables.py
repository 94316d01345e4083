"""Result tables in the paper's layouts, as aligned text or Markdown.

* :func:`metrics_table`: Table I (label, number, prec, recall, Δ time [s] and
  an "average" row).
* :func:`pruning_table`: Table II (pruning technique, candidates left, fit
  runtime, average precision and recall).

Undefined values (``nan``) print as ``n/a``.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = ["format_table", "metrics_table", "pruning_table"]

_FORMATS = ("text", "markdown")


def _check_fmt(fmt: str) -> None:
    if fmt not in _FORMATS:
        raise ValueError(f"fmt must be one of {_FORMATS}, got {fmt!r}")


def _num(x: float, digits: int = 3) -> str:
    return "n/a" if x is None or math.isnan(x) else f"{x:.{digits}f}"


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
    for r in body:
        if len(r) != ncol:
            raise ValueError(f"row {r} has {len(r)} cells, the header has {ncol}")
    align = align or "l" + "r" * (ncol - 1)
    if len(align) != ncol or set(align) - {"l", "r"}:
        raise ValueError(f"align must be {ncol} letters 'l' or 'r', got {align!r}")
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


def metrics_table(
    classes: Iterable[Any],
    average: Mapping[str, float],
    fmt: str = "text",
    caption: str | None = None,
) -> str:
    """Table I: one row per class and an "average" row.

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
        rows.append([label, str(m.events), _num(m.precision), _num(m.recall), _num(m.delta_time_s)])
    rows.append(
        [
            "average",
            "-",
            _num(average["precision"]),
            _num(average["recall"]),
            _num(average["delta_time_s"]),
        ]
    )
    text = format_table(["label", "number", "prec", "recall", "Δ time [s]"], rows, fmt)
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
    if notes:
        sep = "\n\n" if fmt == "markdown" else "\n"
        text += sep + sep.join(notes)
    return text


def pruning_table(
    results: Mapping[str, Any],
    fmt: str = "text",
    caption: str | None = None,
) -> str:
    """Table II: candidates, runtime and average metrics per pruning setting.

    Parameters
    ----------
    results : mapping of str to CrossValidationResult
        One result per pruning setting (``"none"``, ``"extrema"``,
        ``"cluster"``, ``"both"`` or any name), all on the same split.
    fmt : {"text", "markdown"}
        Output format.
    caption : str, optional
        A line printed under the table.

    Returns
    -------
    str
        Columns: pruning, S left (mean candidates per fold, and as a share of
        the ``"none"`` row when there is one), runtime [s] (mean fit time per
        fold), avg prec, avg recall.

    Examples
    --------
    >>> class R:  # stand-in with the attributes the table reads
    ...     def __init__(self, c, s, p, r):
    ...         self.candidates, self.mean_fit_seconds = c, s
    ...         self.average = {"precision": p, "recall": r}
    >>> print(pruning_table({"none": R(1000, 9.0, .9, .95), "both": R(5, .5, .99, .97)}))
    pruning  S left  runtime [s]  avg prec  avg recall
    none       100%        9.000     0.900       0.950
              1,000
    both       0.5%        0.500     0.990       0.970
                  5
    """
    _check_fmt(fmt)
    base = results["none"].candidates if "none" in results else None
    rows = []
    for name, r in results.items():
        cand = f"{r.candidates:,.0f}"
        share = None
        if base:
            pct = 100.0 * r.candidates / base
            share = f"{pct:.3g}%" if pct < 100 else f"{pct:.0f}%"
        metrics = [
            _num(r.mean_fit_seconds),
            _num(r.average["precision"]),
            _num(r.average["recall"]),
        ]
        if share is None:
            rows.append([name, cand, *metrics])
        elif fmt == "markdown":
            rows.append([name, f"{share} ({cand})", *metrics])
        else:  # two lines per setting, like the paper
            rows.append([name, share, *metrics])
            rows.append(["", cand, "", "", ""])
    text = format_table(["pruning", "S left", "runtime [s]", "avg prec", "avg recall"], rows, fmt)
    if caption:
        text += ("\n\n" if fmt == "markdown" else "\n") + caption
    return text
