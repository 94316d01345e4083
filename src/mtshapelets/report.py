"""A report of what was learned on a data set: summary, Tables I-II, Fig. 3-6.

:func:`build_report` writes into one directory

* ``index.html`` -- self-contained (CSS inline, every figure embedded as a
  base64 ``data:image/png`` URI), so it opens offline and can be mailed;
* ``report.md`` -- the same content in Markdown, referencing the PNG files;
* ``figures/*.png`` -- every figure;
* ``results.json`` -- the numbers behind the tables (data-set summary, the
  cross-validation in the ``evaluate --json`` schema, Table II rows);
* ``model.json`` -- the model fitted on the whole data set, which the
  figures show (usable with ``mtshapelets detect``).

Table I is the k-fold cross-validation of :func:`mtshapelets.evaluation.cross_validate`.
Table II (:func:`pruning_comparison`) fits the four pruning combinations on
one 10 % and one 90 % training split (the same split for every row, as in
the paper) and reports the candidates left (count, and share of all windows
= the candidates without pruning), fit time and average precision/recall.
The figures use a model fitted on all episodes, like the paper's Fig. 5.

This module needs matplotlib (``mtshapelets[plot]``) for the figures.
"""

from __future__ import annotations

import base64
import html
import json
import math
import os
import re
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

__all__ = [
    "FIGURE_GROUPS",
    "PRUNING_ORDER",
    "PruningRow",
    "Report",
    "build_report",
    "count_windows",
    "dataset_summary",
    "format_pruning_table",
    "pruning_comparison",
    "pruning_table_rows",
    "summary_table",
]

#: Rows of Table II in the paper's order: (extrema, cluster) off/on.
PRUNING_ORDER: tuple[str, ...] = ("none", "extrema", "cluster", "both")

#: The paper's Table II parameters (its caption).
TABLE2_PARAMS: dict[str, Any] = {
    "d_max": 0.5,
    "sigma_min": 0.4,
    "n_lengths": 3,
    "w_ext": 25,
    "sl_max": 50,
}

_Progress = Callable[[str], None] | None


# --------------------------------------------------------------- data summary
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
    from mtshapelets.evaluation.tables import format_table

    smp = summary["samples"]
    head = (
        f"{summary['episodes']} episodes ({summary['empty_episodes']} without events), "
        f"dims {', '.join(summary['dims'])} at {summary['rate_hz']:g} Hz, "
        f"{summary['duration_s'] / 60:.1f} min in all; {smp['min']}..{smp['max']} samples "
        f"(median {smp['median']:g})"
    )
    rows = [[c, str(v["events"]), str(v["episodes"])] for c, v in summary["classes"].items()]
    return head + "\n\n" + format_table(["label", "events", "episodes"], rows, fmt)


# ----------------------------------------------------------------- Table II
def count_windows(series: Sequence[np.ndarray], labels: Sequence[Any], params: Mapping[str, Any]):
    """Candidates there are without any pruning: every window of every positive episode.

    Summed over classes, dimension subsets and candidate lengths -- the same
    count as :attr:`ShapeletEventDetector.n_windows_` after ``fit`` on these
    episodes, and the 100 % of Table II's "S left".

    Examples
    --------
    >>> import numpy as np
    >>> series = [np.zeros((20, 2)), np.zeros((30, 2))]
    >>> # lengths 5 and 10 in the positive episode: 16 + 11 windows, 3 dimension subsets
    >>> count_windows(series, [{"a"}, set()], {"sl_max": 10, "n_lengths": 2})
    81
    """
    from mtshapelets.detector import ShapeletEventDetector, candidate_lengths

    defaults = ShapeletEventDetector().get_params()
    sl_max = int(params.get("sl_max", defaults["sl_max"]))
    n_lengths = int(params.get("n_lengths", defaults["n_lengths"]))
    lengths = candidate_lengths(sl_max, n_lengths)
    n = np.array([s.shape[0] for s in series], dtype=np.int64)
    n_dims = int(series[0].shape[1]) if len(series) else 0
    subsets = 2**n_dims - 1
    sets = [frozenset(lab) for lab in labels]
    total = 0
    for c in sorted(set().union(*sets)) if sets else []:
        pos = n[[c in s for s in sets]]
        for length in lengths:
            total += int(np.maximum(pos - length + 1, 0).sum())
    return total * subsets


@dataclass(frozen=True)
class PruningRow:
    """One row of Table II.

    Parameters
    ----------
    train_fraction : float
        Share of the episodes used for training.
    pruning : str
        ``"none"``, ``"extrema"``, ``"cluster"`` or ``"both"``.
    windows : int
        Candidates without pruning on this training set (the 100 %).
    result : CrossValidationResult or None
        The run; ``None`` if the row was skipped.
    skipped : str
        Why the row was not run (empty if it was).
    """

    train_fraction: float
    pruning: str
    windows: int
    result: Any = None
    skipped: str = ""

    @property
    def candidates(self) -> float:
        """Candidates that reached Alg. 2 (``nan`` if skipped)."""
        return float("nan") if self.result is None else float(self.result.candidates)

    @property
    def share(self) -> float:
        """Candidates as a fraction of :attr:`windows`."""
        return self.candidates / self.windows if self.windows else float("nan")

    @property
    def fit_seconds(self) -> float:
        """Wall time of the fit (``nan`` if skipped)."""
        return float("nan") if self.result is None else float(self.result.mean_fit_seconds)

    @property
    def precision(self) -> float:
        """Average precision on the test part."""
        return float("nan") if self.result is None else float(self.result.average["precision"])

    @property
    def recall(self) -> float:
        """Average recall on the test part."""
        return float("nan") if self.result is None else float(self.result.average["recall"])

    def to_json_dict(self) -> dict[str, Any]:
        """Return the row as JSON-ready dict (``null`` for undefined values)."""

        def f(x: float) -> float | None:
            return None if math.isnan(x) else float(x)

        return {
            "train_fraction": self.train_fraction,
            "pruning": self.pruning,
            "windows": int(self.windows),
            "candidates": f(self.candidates),
            "share": f(self.share),
            "fit_seconds": f(self.fit_seconds),
            "precision": f(self.precision),
            "recall": f(self.recall),
            "skipped": self.skipped or None,
            "split": None if self.result is None else dict(self.result.split),
        }


def pruning_comparison(
    dataset: Any,
    params: Mapping[str, Any] | None = None,
    *,
    fractions: Sequence[float] = (0.1, 0.9),
    modes: Sequence[str] = PRUNING_ORDER,
    full: bool = False,
    seed: int = 0,
    min_class_episodes: int = 3,
    progress: _Progress = None,
) -> list[PruningRow]:
    """Table II: every pruning combination on one 10 % and one 90 % training split.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times.
    params : mapping, optional
        Detector parameters except ``pruning`` (default: the paper's Table II
        caption, :data:`TABLE2_PARAMS`).
    fractions : sequence of float, default (0.1, 0.9)
        Training fractions; each gives one split, shared by all its rows.
    modes : sequence of str, default ("none", "extrema", "cluster", "both")
        Pruning combinations, in row order.
    full : bool, default False
        Also run ``pruning="none"`` for fractions above 0.5 (every window of
        90 % of the episodes is a candidate: hours, and the paper's run ran
        out of memory); otherwise that row is listed as skipped.
    seed : int, default 0
        Seed of the splits.
    min_class_episodes : int, default 3
        Each class is in at least this many training episodes (as the paper
        ensured for its 10 % split).
    progress : callable, optional
        Called with one line before and after each row.

    Returns
    -------
    list of PruningRow
        In order fraction-major, then ``modes``.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> rng = np.random.default_rng(0)
    >>> def episode(i):
    ...     x = rng.normal(0, 0.05, size=(60, 2))
    ...     if i % 2:
    ...         x[20:32, 1] += 5 * np.hanning(12)
    ...     return Episode(x, events={"bump": [26]} if i % 2 else {})
    >>> ds = Dataset([episode(i) for i in range(20)], dim_names=("x", "z"))
    >>> rows = pruning_comparison(ds, {"sl_max": 12, "n_lengths": 1, "w_ext": 5,
    ...                                "sigma_min": 0.1}, fractions=(0.5,))
    >>> [r.pruning for r in rows]
    ['none', 'extrema', 'cluster', 'both']
    >>> rows[0].candidates == rows[0].windows  # no pruning: every window is a candidate
    True
    >>> all(r.windows == rows[0].windows for r in rows)  # one split for all rows
    True
    >>> bool(rows[3].candidates < rows[0].candidates)
    True
    """
    from mtshapelets.evaluation import cross_validate
    from mtshapelets.evaluation.splits import train_test_indices

    base = dict(TABLE2_PARAMS if params is None else params)
    base.pop("pruning", None)
    out: list[PruningRow] = []
    total = len(fractions) * len(modes)
    k = 0
    for frac in fractions:
        train, _ = train_test_indices(
            dataset.labels, frac, seed, min_class_episodes=min_class_episodes
        )
        sub = dataset.subset(train)
        windows = count_windows(sub.series, sub.labels, base)
        for mode in modes:
            k += 1
            where = f"Table II row {k}/{total} (train {frac:.0%}, pruning {mode})"
            if mode == "none" and frac > 0.5 and not full:
                out.append(PruningRow(frac, mode, windows, None, "only with --full"))
                if progress is not None:
                    progress(f"{where}: skipped (every window is a candidate; needs --full)")
                continue
            if progress is not None:
                progress(f"{where}: fitting ({windows:,} windows)")
            res = cross_validate(
                dataset,
                {**base, "pruning": mode},
                train_fraction=frac,
                seed=seed,
                min_class_episodes=min_class_episodes,
            )
            row = PruningRow(frac, mode, windows, res)
            out.append(row)
            if progress is not None:
                progress(
                    f"{where}: {row.candidates:,.0f} candidates ({_pct(row.share)}), "
                    f"fit {row.fit_seconds:.1f} s, avg prec {_num(row.precision)} "
                    f"recall {_num(row.recall)}"
                )
    return out


def _table2_caption(rows: Sequence[PruningRow]) -> str:
    """Say how Table II was made: split, parameters, what the columns mean."""
    ran = [r for r in rows if r.result is not None]
    if not ran:
        return ""
    params = {k: v for k, v in ran[0].result.params.items() if k != "pruning"}
    seed = ran[0].result.split.get("seed")
    return (
        f"All rows of one training fraction use the same split (seed {seed}, every class in "
        "at least 3 training episodes) and are tested on the rest. S left: candidates that "
        "reached the BMD computation, as a share of all windows of the positive training "
        "episodes (= no pruning); runtime: wall time of fit. Parameters: "
        + ", ".join(f"{k}={v}" for k, v in params.items())
        + "."
    )


def _pct(share: float) -> str:
    if math.isnan(share):
        return "n/a"
    pct = 100 * share
    return "100%" if pct >= 99.995 else f"{pct:.3g}%"


def _num(x: float, digits: int = 3) -> str:
    return "n/a" if x is None or math.isnan(x) else f"{x:.{digits}f}"


def pruning_table_rows(rows: Sequence[PruningRow]) -> tuple[list[str], list[list[str]]]:
    """Header and cells of Table II: train, extrema, cluster, S left, runtime, prec, recall.

    Examples
    --------
    >>> row = PruningRow(0.9, "none", 1000, None, "only with --full")
    >>> header, cells = pruning_table_rows([row])
    >>> cells[0]
    ['90%', '', '', 'n/a (1,000 windows)', 'n/a (only with --full)', 'n/a', 'n/a']
    """
    header = ["train", "extrema", "cluster", "S left", "runtime [s]", "avg prec", "avg recall"]
    from mtshapelets.candidates import PRUNING

    cells = []
    for r in rows:
        ext, clu = PRUNING[r.pruning]
        if r.result is None:
            s_left = f"n/a ({r.windows:,} windows)"
            runtime = f"n/a ({r.skipped})" if r.skipped else "n/a"
        else:
            s_left = f"{_pct(r.share)} ({r.candidates:,.0f})"
            runtime = f"{r.fit_seconds:.1f}"
        cells.append(
            [
                f"{r.train_fraction:.0%}",
                "x" if ext else "",
                "x" if clu else "",
                s_left,
                runtime,
                _num(r.precision),
                _num(r.recall),
            ]
        )
    return header, cells


def format_pruning_table(rows: Sequence[PruningRow], fmt: str = "text") -> str:
    """Table II as aligned text or Markdown (see :func:`pruning_table_rows`)."""
    from mtshapelets.evaluation.tables import format_table

    header, cells = pruning_table_rows(rows)
    return format_table(header, cells, fmt, align="lllrrrr")


# ------------------------------------------------------------------ figures
@dataclass(frozen=True)
class _Figure:
    key: str
    title: str
    caption: str
    path: Path
    group: str


def _slug(label: str) -> str:
    s = re.sub(r"[^A-Za-z0-9_.-]+", "_", label).strip("._")
    return s or "class"


def _pick_episode(dataset: Any, label: str) -> int | None:
    """Pick an episode with labelled times of ``label``: fewest labels, then first."""
    best, key = None, None
    for i, ep in enumerate(dataset):
        if not ep.events.get(label):
            continue
        k = (len(ep.labels), i)
        if key is None or k < key:
            best, key = i, k
    return best


def _make_figures(
    dataset: Any,
    model: Any,
    fig_dir: Path,
    sweep: Any,
    dpi: int,
    progress: _Progress,
    groups: frozenset[str],
) -> list[_Figure]:
    from mtshapelets.plotting import plot_detection, plot_shapelets, plot_threshold
    from mtshapelets.plotting.shapelets import class_order

    figs: list[_Figure] = []
    names = dataset.dim_names
    rate = dataset.rate
    if "shapelets" in groups:
        p = fig_dir / "shapelets.png"
        plot_shapelets(model, dim_names=names, rate=rate, path=p, dpi=dpi)
        figs.append(
            _Figure(
                "shapelets",
                "Learned shapelets (Fig. 5)",
                "The shapelet of every class, fitted on all episodes; z-normalised values of "
                "the channels it uses (x red, y green, z blue).",
                p,
                "shapelets",
            )
        )
    plot_episode_gallery = None
    if "episodes" in groups:
        try:
            from mtshapelets.plotting import plot_episode_gallery
        except (ImportError, AttributeError):
            plot_episode_gallery = None
    if plot_episode_gallery is not None:
        p = fig_dir / "episodes.png"
        try:
            plot_episode_gallery(dataset, p, dpi=dpi)
        except ValueError as exc:  # nothing to show: leave the figure out
            if progress is not None:
                progress(f"episode gallery left out: {exc}")
        else:
            figs.append(
                _Figure(
                    "episodes",
                    "Episodes",
                    "One episode per event class with its labelled times.",
                    p,
                    "episodes",
                )
            )
    classes = class_order(list(model.classes_))
    for c in classes if "thresholds" in groups else ():
        p = fig_dir / f"threshold_{_slug(c)}.png"
        plot_threshold(model, dataset.series, dataset.labels, c, path=p, dpi=dpi)
        figs.append(
            _Figure(
                f"threshold_{c}",
                c,
                f"BMDs of the training episodes with and without {c}, their KDEs, "
                "P_c and the chosen δ.",
                p,
                "thresholds",
            )
        )
    for c in classes if "detections" in groups else ():
        i = _pick_episode(dataset, c)
        if i is None or dataset[i].n_samples < model.shapelets_[c].length:
            continue
        ep = dataset[i]
        p = fig_dir / f"detection_{_slug(c)}.png"
        plot_detection(
            model,
            ep.series,
            c,
            events=ep.events,
            dim_names=names,
            rate=rate,
            title=f"Detection of {c} in {ep.name or f'episode {i}'}",
            path=p,
            dpi=dpi,
        )
        figs.append(
            _Figure(
                f"detection_{c}",
                c,
                f"{ep.name or f'episode {i}'}: the shapelet at each match, the clipped "
                "distance profile, δ, detected (solid) and labelled (dashed) times.",
                p,
                "detections",
            )
        )
    if sweep is not None and "sweep" in groups:
        from mtshapelets.plotting import plot_parameter_influence

        p = fig_dir / "sweep.png"
        plot_parameter_influence(sweep, path=p, dpi=dpi)
        figs.append(
            _Figure(
                "sweep",
                "Parameter influence (Fig. 6)",
                "Average precision, recall and training time per fold against each parameter.",
                p,
                "sweep",
            )
        )
    if progress is not None:
        progress(f"{len(figs)} figures written to {fig_dir}")
    return figs


# --------------------------------------------------------------- rendering
_CSS = """
body{font-family:system-ui,-apple-system,'Segoe UI',sans-serif;max-width:1180px;margin:2em auto;
padding:0 1em;color:#222;line-height:1.45}
h1{font-size:1.6em}h2{margin-top:1.8em;border-bottom:1px solid #ddd;padding-bottom:.2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.92em}
th,td{border:1px solid #ccc;padding:.25em .6em}th{background:#f3f3f3}
td.r,th.r{text-align:right}td.l,th.l{text-align:left}
figure{margin:1em 0}figure img{max-width:100%;height:auto;border:1px solid #eee}
figcaption{font-size:.88em;color:#555}
.grid{display:grid;grid-template-columns:repeat(auto-fill,minmax(520px,1fr));gap:1em}
.note{font-size:.9em;color:#555}code{background:#f5f5f5;padding:0 .2em}
"""


def _inline(text: str) -> str:
    """Escape ``text`` for HTML, turning Markdown `code` spans into ``<code>``."""
    return re.sub(r"`([^`]+)`", r"<code>\1</code>", html.escape(text))


def _md_table_to_html(text: str) -> str:
    """Turn the Markdown tables of ``format_table`` (and note lines) into HTML."""
    out: list[str] = []
    rows: list[list[str]] = []
    align: list[str] = []

    def split(line: str) -> list[str]:
        cells = re.split(r"(?<!\\)\|", line.strip()[1:-1])
        return [c.strip().replace("\\|", "|") for c in cells]

    def flush() -> None:
        if not rows:
            return
        head, body = rows[0], rows[1:]
        a = align or ["l"] * len(head)
        out.append("<table><thead><tr>")
        out.extend(f'<th class="{x}">{html.escape(c)}</th>' for c, x in zip(head, a, strict=False))
        out.append("</tr></thead><tbody>")
        for r in body:
            out.append("<tr>")
            out.extend(f'<td class="{x}">{html.escape(c)}</td>' for c, x in zip(r, a, strict=False))
            out.append("</tr>")
        out.append("</tbody></table>")
        rows.clear()
        align.clear()

    for line in text.splitlines():
        s = line.strip()
        if s.startswith("|") and s.endswith("|"):
            cells = split(s)
            if rows and not align and all(re.fullmatch(r":?-+:?", c) for c in cells):
                align.extend(
                    "r" if c.endswith(":") and not c.startswith(":") else "l" for c in cells
                )
                continue
            rows.append(cells)
        else:
            flush()
            if s:
                out.append(f'<p class="note">{_inline(s)}</p>')
    flush()
    return "\n".join(out)


def _img_tag(path: Path, alt: str) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    return f'<img alt="{html.escape(alt)}" src="data:image/png;base64,{data}">'


@dataclass
class Report:
    """What :func:`build_report` wrote, and the results behind it.

    Attributes
    ----------
    out_dir, html, markdown, results_json, model_json : Path
        Output directory and files.
    figures : list of Path
        The PNG files, in report order.
    summary : dict
        :func:`dataset_summary`.
    cv : CrossValidationResult
        Table I.
    table2 : list of PruningRow
        Table II (empty if not requested).
    model : ShapeletEventDetector
        The model fitted on all episodes (shown by the figures).
    seconds : dict
        Wall time of each stage.
    """

    out_dir: Path
    html: Path
    markdown: Path
    results_json: Path
    model_json: Path
    figures: list[Path]
    summary: dict[str, Any]
    cv: Any
    table2: list[PruningRow]
    model: Any
    seconds: dict[str, float] = field(default_factory=dict)


_GROUPS = (
    ("shapelets", "Learned shapelets (Fig. 5)"),
    ("thresholds", "Threshold selection per class (Fig. 3)"),
    ("detections", "Detection in one episode per class (Fig. 4)"),
    ("sweep", "Parameter influence (Fig. 6)"),
    ("episodes", "Episodes of the data set"),
)

#: The figure groups of a report, in report order.
FIGURE_GROUPS: tuple[str, ...] = tuple(g for g, _ in _GROUPS)


def _render(
    out_dir: Path,
    title: str,
    intro: Sequence[str],
    summary: Mapping[str, Any],
    cv: Any,
    table2_rows: Sequence[PruningRow],
    table2_note: str,
    figs: Sequence[_Figure],
    model_params: Mapping[str, Any],
    model: Any,
) -> tuple[Path, Path]:
    from mtshapelets import __version__

    stamp = time.strftime("%Y-%m-%d %H:%M:%S")
    md: list[str] = [f"# {title}", ""]
    ht: list[str] = [
        "<!doctype html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{html.escape(title)}</title><style>{_CSS}</style></head><body>",
        f"<h1>{html.escape(title)}</h1>",
    ]
    meta = f"Generated {stamp} by mtshapelets {__version__}."
    for line in [*intro, meta]:
        md += [line, ""]
        ht.append(f"<p>{_inline(line)}</p>")

    def section(name: str) -> None:
        md.extend([f"## {name}", ""])
        ht.append(f"<h2>{html.escape(name)}</h2>")

    def table(markdown_text: str) -> None:
        md.extend([markdown_text, ""])
        ht.append(_md_table_to_html(markdown_text))

    section("Data set")
    table(summary_table(summary, fmt="markdown"))

    section(f"Table I: {cv.split.get('folds', '')}-fold cross-validation")
    table(cv.table(fmt="markdown"))

    if table2_rows:
        section("Table II: candidate pruning")
        table(format_pruning_table(table2_rows, "markdown"))
        for note in (_table2_caption(table2_rows), table2_note):
            if note:
                md.extend([note, ""])
                ht.append(f'<p class="note">{_inline(note)}</p>')

    params = ", ".join(f"{k}={v}" for k, v in model_params.items())
    for group, heading in _GROUPS:
        members = [f for f in figs if f.group == group]
        if not members:
            continue
        section(heading)
        if group == "shapelets":
            line = (
                f"Model fitted on all {summary['episodes']} episodes in "
                f"{model.fit_seconds_:.1f} s from {model.n_candidates_:,} candidates "
                f"(sigma_min {model.sigma_min_:.4g}); {params}. Saved as `model.json`."
            )
            md.extend([line, ""])
            ht.append(f"<p>{_inline(line)}</p>")
        if len(members) > 1:
            ht.append('<div class="grid">')
        for f in members:
            rel = f.path.relative_to(out_dir).as_posix()
            md.extend([f"![{f.title}]({rel})", "", f"*{f.title}:* {f.caption}", ""])
            ht.append(
                f"<figure>{_img_tag(f.path, f.title)}<figcaption><b>{html.escape(f.title)}"
                f"</b>: {html.escape(f.caption)}</figcaption></figure>"
            )
        if len(members) > 1:
            ht.append("</div>")
    ht.append("</body></html>")

    from mtshapelets._atomic import atomic_open

    html_path = out_dir / "index.html"
    md_path = out_dir / "report.md"
    with atomic_open(md_path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(md).rstrip() + "\n")
    with atomic_open(html_path, "w", encoding="utf-8") as fh:
        fh.write("\n".join(ht) + "\n")
    return html_path, md_path


# --------------------------------------------------------------- top level
def build_report(
    dataset: Any,
    out_dir: str | os.PathLike[str],
    *,
    params: Mapping[str, Any] | None = None,
    folds: int = 10,
    seed: int = 0,
    cv: Any = None,
    model: Any = None,
    table2: bool = False,
    full: bool = False,
    table2_params: Mapping[str, Any] | None = None,
    table2_fractions: Sequence[float] = (0.1, 0.9),
    table2_modes: Sequence[str] = PRUNING_ORDER,
    table2_note: str = "",
    sweep: Any = None,
    figures: Sequence[str] | None = None,
    title: str = "mtshapelets report",
    intro: Sequence[str] = (),
    dpi: int = 110,
    progress: _Progress = None,
) -> Report:
    """Cross-validate, fit, plot, and write ``index.html`` and ``report.md`` to ``out_dir``.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times.
    out_dir : path-like
        Output directory (created if missing; files in it are replaced).
    params : mapping, optional
        Detector parameters for Table I and the figures' model (missing ones:
        the detector's defaults).
    folds : int, default 10
        k of the cross-validation of Table I.
    seed : int, default 0
        Seed of every split.
    cv : CrossValidationResult, optional
        An already computed Table I (then ``params``/``folds`` only label it).
    model : ShapeletEventDetector, optional
        An already fitted model for the figures (default: fit ``params`` on
        all episodes).
    table2 : bool, default False
        Add Table II (:func:`pruning_comparison`).
    full : bool, default False
        Table II also runs the no-pruning row at 90 % training.
    table2_params : mapping, optional
        Parameters of Table II (default: ``params`` if given, else the
        paper's Table II values :data:`TABLE2_PARAMS`).
    table2_fractions, table2_modes : sequence
        Splits and pruning combinations of Table II (a reduced table for a
        quick report; say so in ``table2_note``).
    table2_note : str, optional
        A line printed under Table II.
    sweep : SweepResult or dict, optional
        A parameter sweep to plot as Fig. 6.
    figures : sequence of str, optional
        Which figures to draw, any of :data:`FIGURE_GROUPS` (``"shapelets"``,
        ``"thresholds"``, ``"detections"``, ``"sweep"``, ``"episodes"``);
        default all.
    title : str
        Title of the report.
    intro : sequence of str
        Paragraphs under the title.
    dpi : int, default 110
        Resolution of the figures.
    progress : callable, optional
        Called with one line per long step (folds, Table II rows, figures).

    Returns
    -------
    Report
        Paths written and results.

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> rng = np.random.default_rng(0)
    >>> def episode(i):
    ...     x = rng.normal(0, 0.05, size=(80, 2))
    ...     if i % 2:
    ...         x[30:42, 1] += 5 * np.hanning(12)
    ...     return Episode(x, events={"bump": [36]} if i % 2 else {})
    >>> ds = Dataset([episode(i) for i in range(12)], dim_names=("x", "z"))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     rep = build_report(ds, d, params={"sl_max": 12, "n_lengths": 1, "w_ext": 5},
    ...                        folds=2)
    ...     sorted(os.listdir(d))
    ['figures', 'index.html', 'model.json', 'report.md', 'results.json']
    """
    from mtshapelets.detector import ShapeletEventDetector
    from mtshapelets.evaluation import cross_validate

    groups = frozenset(FIGURE_GROUPS if figures is None else figures)
    unknown = sorted(groups - set(FIGURE_GROUPS))
    if unknown:
        raise ValueError(f"unknown figures {unknown}; choose from {list(FIGURE_GROUPS)}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    fig_dir = out / "figures"
    fig_dir.mkdir(exist_ok=True)
    seconds: dict[str, float] = {}
    user_params = dict(params or {})
    summary = dataset_summary(dataset)

    t0 = time.perf_counter()
    if cv is None:
        if progress is not None:
            progress(f"Table I: {folds}-fold cross-validation of {len(dataset)} episodes")
        cv = cross_validate(dataset, user_params, folds=folds, seed=seed, progress=progress)
        seconds["table1"] = time.perf_counter() - t0

    rows: list[PruningRow] = []
    if table2:
        t0 = time.perf_counter()
        t2p = (
            dict(table2_params)
            if table2_params is not None
            else (dict(user_params) if params is not None else dict(TABLE2_PARAMS))
        )
        rows = pruning_comparison(
            dataset,
            t2p,
            fractions=table2_fractions,
            modes=table2_modes,
            full=full,
            seed=seed,
            progress=progress,
        )
        seconds["table2"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    if model is None:
        if progress is not None:
            progress(f"fitting the model for the figures on all {len(dataset)} episodes")
        model = ShapeletEventDetector(**user_params).fit(dataset.series, dataset.labels)
        seconds["model"] = time.perf_counter() - t0
    model_json = out / "model.json"
    model.save(model_json)

    t0 = time.perf_counter()
    figs = _make_figures(dataset, model, fig_dir, sweep, dpi, progress, groups)
    seconds["figures"] = time.perf_counter() - t0

    model_params = {k: v for k, v in model.get_params().items() if k != "n_jobs"}
    html_path, md_path = _render(
        out, title, intro, summary, cv, rows, table2_note, figs, model_params, model
    )
    results = {
        "summary": summary,
        "table1": cv.to_json_dict(),
        "table2": [r.to_json_dict() for r in rows],
        "model": {
            "params": model_params,
            "sigma_min": float(model.sigma_min_),
            "fit_seconds": float(model.fit_seconds_),
            "candidates": int(model.n_candidates_),
        },
        "seconds": seconds,
    }
    from mtshapelets._atomic import atomic_open

    results_json = out / "results.json"
    with atomic_open(results_json, "w", encoding="utf-8") as fh:
        fh.write(json.dumps(results, indent=1, allow_nan=False, default=_json_default) + "\n")
    for p in (html_path, md_path, results_json, model_json):
        publish(p)
    return Report(
        out_dir=out,
        html=html_path,
        markdown=md_path,
        results_json=results_json,
        model_json=model_json,
        figures=[f.path for f in figs],
        summary=summary,
        cv=cv,
        table2=rows,
        model=model,
        seconds=seconds,
    )


def publish(path: str | os.PathLike[str]) -> None:
    """Make an output file readable by everyone (``atomic_open`` creates it as 0600)."""
    os.chmod(path, 0o644)


def _json_default(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple | set | frozenset):
        return list(v)
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")
