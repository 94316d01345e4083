"""What goes into a report: the data-set summary, the tables, the sections, the provenance.

Everything here returns data (dicts, :class:`~mtshapelets.evaluation.tables.Table`,
:class:`~mtshapelets.report.model.Section`); rendering is elsewhere.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._bank import sigma_text
from mtshapelets.evaluation.tables import (
    Table,
    comparison_data,
    table1_data,
    table2_caption,
    table2_data,
)
from mtshapelets.report.model import Figure, Section

__all__ = [
    "FIGURE_GROUPS",
    "dataset_sha256",
    "dataset_summary",
    "file_sha256",
    "summary_data",
    "summary_table",
]

#: Figure groups in report order, with the heading of their section.
GROUP_HEADINGS: tuple[tuple[str, str], ...] = (
    ("shapelets", "Learned shapelets (Fig. 5)"),
    ("thresholds", "Threshold selection per class (Fig. 3)"),
    ("detections", "Detection in one episode per class (Fig. 4)"),
    ("sweep", "Parameter influence (Fig. 6)"),
    ("labels", "What time stamps buy"),
    ("episodes", "Episodes of the data set"),
)

#: The figure groups of a report, in report order.
FIGURE_GROUPS: tuple[str, ...] = tuple(g for g, _ in GROUP_HEADINGS)


def dataset_summary(dataset: Any) -> dict[str, Any]:
    """Facts about a data set: size, dimensions, rate, durations, class counts.

    Returns
    -------
    dict
        ``episodes``, ``dims`` (names), ``rate_hz``, ``duration_s`` (total),
        ``samples`` (``min``/``median``/``max`` per episode), ``empty_episodes``
        (no label), and ``classes``: label -> ``{"events": labelled
        occurrences, "episodes": episodes with the label}``.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> ds = Dataset([Episode(np.zeros((50, 3)), events={"push": [10, 30]}),
    ...               Episode(np.zeros((100, 3)))])
    >>> s = dataset_summary(ds)
    >>> s["episodes"], s["empty_episodes"], s["classes"]["push"], s["duration_s"]
    (2, 1, {'events': 2, 'episodes': 1}, 6.0)
    """
    lengths = np.array([ep.n_samples for ep in dataset], dtype=np.int64)
    counts = dataset.event_counts()
    classes = {
        c: {
            "events": int(counts.get(c, 0)),
            "episodes": sum(1 for lab in dataset.labels if c in lab),
        }
        for c in dataset.classes
    }
    return {
        "episodes": len(dataset),
        "dims": list(dataset.dim_names),
        "rate_hz": float(dataset.rate),
        "duration_s": float(dataset.duration_s),
        "samples": {
            "min": int(lengths.min()) if lengths.size else 0,
            "median": float(np.median(lengths)) if lengths.size else 0.0,
            "max": int(lengths.max()) if lengths.size else 0,
        },
        "empty_episodes": sum(1 for lab in dataset.labels if not lab),
        "classes": classes,
    }


def summary_data(summary: Mapping[str, Any]) -> tuple[str, Table]:
    """:func:`dataset_summary` as a header line and a table of class counts.

    Examples
    --------
    >>> s = {"episodes": 2, "dims": ["x"], "rate_hz": 25.0, "duration_s": 6.0,
    ...      "samples": {"min": 50, "median": 75.0, "max": 100}, "empty_episodes": 1,
    ...      "classes": {"push": {"events": 2, "episodes": 1}}}
    >>> head, table = summary_data(s)
    >>> table.header, table.rows
    (('label', 'events', 'episodes'), (('push', '2', '1'),))
    """
    smp = summary["samples"]
    head = (
        f"{summary['episodes']} episodes ({summary['empty_episodes']} without events), "
        f"dims {', '.join(summary['dims'])} at {summary['rate_hz']:g} Hz, "
        f"{summary['duration_s'] / 60:.1f} min in all; {smp['min']}..{smp['max']} samples "
        f"(median {smp['median']:g})"
    )
    rows = tuple((c, str(v["events"]), str(v["episodes"])) for c, v in summary["classes"].items())
    return head, Table(("label", "events", "episodes"), rows)


def summary_table(summary: Mapping[str, Any], fmt: str = "text") -> str:
    """Format :func:`dataset_summary` as a header line and a table of class counts.

    Examples
    --------
    >>> s = {"episodes": 2, "dims": ["x"], "rate_hz": 25.0, "duration_s": 6.0,
    ...      "samples": {"min": 50, "median": 75.0, "max": 100}, "empty_episodes": 1,
    ...      "classes": {"push": {"events": 2, "episodes": 1}}}
    >>> print(summary_table(s))
    2 episodes (1 without events), dims x at 25 Hz, 0.1 min in all; 50..100 samples (median 75)
    <BLANKLINE>
    label  events  episodes
    push        2         1
    """
    head, table = summary_data(summary)
    return head + "\n\n" + table.format(fmt)


def dataset_sha256(dataset: Any) -> str:
    """SHA-256 of a data set's contents, independent of the file it came from.

    Covers the dimension names, the rate and, per episode, the series (as
    float64), the labels and the event times; not names or time stamps.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> a = Dataset([Episode(np.zeros((5, 3)), events={"push": [2]}, name="one")])
    >>> b = Dataset([Episode(np.zeros((5, 3)), events={"push": [2]}, name="two")])
    >>> c = Dataset([Episode(np.zeros((5, 3)), events={"push": [3]})])
    >>> dataset_sha256(a) == dataset_sha256(b) != dataset_sha256(c)
    True
    """
    h = hashlib.sha256()
    h.update(json.dumps([list(dataset.dim_names), float(dataset.rate)]).encode())
    for ep in dataset:
        x = np.ascontiguousarray(ep.series, dtype=np.float64)
        events = sorted((k, list(v)) for k, v in ep.events.items())
        meta = [list(x.shape), sorted(ep.labels), events]
        h.update(json.dumps(meta).encode())
        h.update(x.tobytes())
    return h.hexdigest()


def file_sha256(path: str | os.PathLike[str]) -> str:
    """SHA-256 of a file's bytes, read in blocks.

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "f")
    ...     _ = open(p, "wb").write(b"abc")
    ...     file_sha256(p)[:16]
    'ba7816bf8f01cfea'
    """
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def table1_heading(cv: Any) -> str:
    """Heading of Table I: the split it was made with."""
    return f"Table I: {cv.split_text}"


def data_sections(
    summary: Mapping[str, Any],
    cv: Any,
    table2_rows: Sequence[Any],
    table2_note: str,
    compared: Sequence[tuple[str, Any]] = (),
    curve: Any = None,
) -> list[Section]:
    """Return the sections of the numbers: data set, Table I, comparison, Table II, labels.

    The comparison of the learners is there if ``compared`` holds results,
    Table II if it has rows, the label curve's table if ``curve`` is given.
    """
    head, counts = summary_data(summary)
    ev = cv.evaluation
    out = [
        Section("summary", "Data set", (head,), (counts,)),
        Section(
            "table1",
            table1_heading(cv),
            tables=(table1_data(ev.classes.values(), ev.average, cv.describe()),),
        ),
    ]
    if compared:
        names = " and ".join(f"`method={name}`" for name, _ in compared)
        text = (
            f"{names} cross-validated on the folds of Table I, the other parameters the same; "
            "precision and recall per class."
        )
        table = comparison_data(compared)
        out.append(Section("comparison", "The learners side by side", (text,), (table,)))
    if table2_rows:
        notes = (table2_caption(table2_rows), table2_note)
        table = table2_data(table2_rows, [n for n in notes if n])
        out.append(Section("table2", "Table II: candidate pruning", tables=(table,)))
    if curve is not None:
        text = (
            "supervision=auto cross-validated on the folds of Table I once per share of the "
            "training episodes that keep their time stamps; class-averaged precision and recall."
        )
        out.append(Section("label_table", "Time stamps against their share", (text,),
                           (curve.table_data(),)))  # fmt: skip
    return out


def model_line(model: Any, n_episodes: int, params: Mapping[str, Any]) -> str:
    """One paragraph on the figures' model: data, fit time, candidates, parameters."""
    text = ", ".join(f"{k}={v}" for k, v in params.items())
    return (
        f"Model fitted on all {n_episodes} episodes in {model.fit_seconds_:.1f} s from "
        f"{model.n_candidates_:,} candidates (sigma_min {sigma_text(model.sigma_min_)}); {text}. "
        "Saved as `model.json`."
    )


def figure_sections(figures: Sequence[Figure], model_paragraph: str) -> list[Section]:
    """One section per figure group that has figures, in :data:`FIGURE_GROUPS` order."""
    out = []
    for group, heading in GROUP_HEADINGS:
        members = tuple(f for f in figures if f.group == group)
        if members:
            paragraphs = (model_paragraph,) if group == "shapelets" else ()
            out.append(Section(group, heading, paragraphs, figures=members))
    return out
