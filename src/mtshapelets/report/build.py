"""Build a report: run Tables I-II, fit the figures' model, draw, assemble, render, write."""

from __future__ import annotations

import dataclasses
import json
import os
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from mtshapelets._bank import sigma_json
from mtshapelets._params import param
from mtshapelets.evaluation.table2 import PRUNING_ORDER, TABLE2_PARAMS, Table2Row, table2_rows
from mtshapelets.evaluation.tables import COMPARED
from mtshapelets.report.collect import (
    FIGURE_GROUPS,
    data_sections,
    dataset_sha256,
    dataset_summary,
    figure_sections,
    file_sha256,
    model_line,
)
from mtshapelets.report.figures import FigureJob, make_figures
from mtshapelets.report.model import Provenance, ReportDocument
from mtshapelets.report.render import render_html, render_markdown

__all__ = ["Report", "ReportConfig", "build_report", "publish"]

_Progress = Callable[[str], None] | None


@dataclass(frozen=True)
class ReportConfig:
    """What a report contains and how it is labelled (the options of :func:`build_report`).

    Parameters
    ----------
    params : mapping, optional
        Detector parameters for Table I and the figures' model (missing ones:
        the detector's defaults).
    folds : int, default 10
        k of the cross-validation of Table I.
    seed : int, default 0
        Seed of every split.
    table2 : bool, default False
        Add Table II (:func:`~mtshapelets.evaluation.table2_rows`).
    compare : bool, default False
        Add a table of the paper's method and the default learner side by
        side, cross-validated on the folds of Table I with the other
        parameters of ``params`` (the learner Table I already ran is not run
        again).
    full : bool, default False
        Table II also runs the no-pruning row at 90 % training.
    table2_params : mapping, optional
        Parameters of Table II (default: ``params`` if given, else the
        paper's Table II values :data:`~mtshapelets.evaluation.TABLE2_PARAMS`).
    table2_fractions, table2_modes : sequence
        Splits and pruning combinations of Table II (a reduced table for a
        quick report; say so in ``table2_note``).
    table2_note : str
        A line printed under Table II.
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
    command : str
        The command line that made the report (provenance; empty for a
        library call).
    data_path : path-like, optional
        The file the data set was read from (provenance: its name and
        SHA-256).
    label_curve : bool, default False
        Add the figure and table of quality against the share of training
        episodes with time stamps (:func:`~mtshapelets.evaluation.label_curve`
        on the folds of Table I; one cross-validation per share).

    Examples
    --------
    >>> ReportConfig(folds=3).folds
    3
    >>> ReportConfig(figures=("fig9",))
    Traceback (most recent call last):
    ...
    ValueError: unknown figures ['fig9']; choose from ['shapelets', 'thresholds', \
'detections', 'sweep', 'labels', 'episodes']
    """

    params: Mapping[str, Any] | None = None
    folds: int = 10
    seed: int = 0
    table2: bool = False
    compare: bool = False
    full: bool = False
    table2_params: Mapping[str, Any] | None = None
    table2_fractions: Sequence[float] = (0.1, 0.9)
    table2_modes: Sequence[str] = PRUNING_ORDER
    table2_note: str = ""
    figures: Sequence[str] | None = None
    title: str = "mtshapelets report"
    intro: Sequence[str] = ()
    dpi: int = 110
    command: str = ""
    data_path: str | os.PathLike[str] | None = None
    label_curve: bool = False

    def __post_init__(self) -> None:
        unknown = sorted(self.groups - set(FIGURE_GROUPS))
        if unknown:
            raise ValueError(f"unknown figures {unknown}; choose from {list(FIGURE_GROUPS)}")

    @property
    def groups(self) -> frozenset[str]:
        """The figure groups to draw."""
        return frozenset(FIGURE_GROUPS if self.figures is None else self.figures)

    @property
    def detector_params(self) -> dict[str, Any]:
        """The parameters of Table I and the figures' model."""
        return dict(self.params or {})

    @property
    def pruning_params(self) -> dict[str, Any]:
        """The parameters of Table II."""
        if self.table2_params is not None:
            return dict(self.table2_params)
        return dict(self.params) if self.params is not None else dict(TABLE2_PARAMS)

    @property
    def table2_options(self) -> dict[str, Any]:
        """The options of :func:`~mtshapelets.evaluation.table2_rows` but its parameters."""
        return {
            "fractions": tuple(self.table2_fractions),
            "modes": tuple(self.table2_modes),
            "full": self.full,
            "seed": self.seed,
        }

    def with_options(self, options: Mapping[str, Any]) -> ReportConfig:
        """Return a copy with ``options`` replaced; ``TypeError`` names an unknown one."""
        names = {f.name for f in dataclasses.fields(self)}
        unknown = sorted(set(options) - names)
        if unknown:
            raise TypeError(
                f"build_report() got unknown options {unknown}; the options are {sorted(names)}"
            )
        return dataclasses.replace(self, **options) if options else self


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
        :func:`~mtshapelets.report.dataset_summary`.
    cv : CrossValidationResult
        Table I.
    table2 : list of Table2Row
        Table II (empty if not requested).
    model : ShapeletEventDetector
        The model fitted on all episodes (shown by the figures).
    comparison : list of (str, CrossValidationResult)
        The paper's method and the default learner (empty if not requested).
    seconds : dict
        Wall time of each stage.
    document : ReportDocument or None
        The report as data, as rendered to both files.
    """

    out_dir: Path
    html: Path
    markdown: Path
    results_json: Path
    model_json: Path
    figures: list[Path]
    summary: dict[str, Any]
    cv: Any
    table2: list[Table2Row]
    model: Any
    comparison: list[tuple[str, Any]] = field(default_factory=list)
    seconds: dict[str, float] = field(default_factory=dict)
    document: ReportDocument | None = None


def publish(path: str | os.PathLike[str]) -> None:
    """Make an output file readable by everyone (``atomic_open`` creates it as 0600)."""
    os.chmod(path, 0o644)


def _json_default(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple | set | frozenset):
        return list(v)
    raise TypeError(f"not JSON serialisable: {type(v).__name__}")


def _write_text(path: Path, text: str) -> Path:
    from mtshapelets._atomic import atomic_open

    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(text)
    return path


def _timed(
    seconds: dict[str, float], key: str, fn: Callable[..., Any], *args: Any, **kw: Any
) -> Any:
    """Call ``fn(*args, **kw)``; put its wall time into ``seconds[key]``."""
    t0 = time.perf_counter()
    out = fn(*args, **kw)
    seconds[key] = time.perf_counter() - t0
    return out


def _run_tables(
    dataset: Any, config: ReportConfig, cv: Any, progress: _Progress, seconds: dict[str, float]
) -> tuple[Any, list[Table2Row]]:
    """Table I (unless given) and Table II (if asked for)."""
    from mtshapelets.evaluation import cross_validate

    if cv is None:
        if progress is not None:
            progress(f"Table I: {config.folds}-fold cross-validation of {len(dataset)} episodes")
        split = {"folds": config.folds, "seed": config.seed, "progress": progress}
        cv = _timed(seconds, "table1", cross_validate, dataset, config.detector_params, **split)
    rows: list[Table2Row] = []
    if config.table2:
        options = {**config.table2_options, "progress": progress}
        rows = _timed(seconds, "table2", table2_rows, dataset, config.pruning_params, **options)
    return cv, rows


def _run_comparison(
    dataset: Any, config: ReportConfig, cv: Any, progress: _Progress, seconds: dict[str, float]
) -> list[tuple[str, Any]]:
    """Cross-validate the paper's method and the default learner on Table I's split.

    The split is read from ``cv`` (``cv.split``), so a Table I passed in
    is compared on its own folds.
    """
    from mtshapelets.evaluation import cross_validate

    if not config.compare:
        return []
    t0 = time.perf_counter()
    # a result leaves out the method where a model file does: the paper's
    shown = cv.params.get("method", param("method").absent)
    out = []
    for method in COMPARED:
        if method == shown:
            out.append((method, cv))
            continue
        if progress is not None:
            progress(f"comparison: {cv.split_text}, method={method}")
        params = {**config.detector_params, "method": method}
        out.append((method, cross_validate(dataset, params, **cv.split, progress=progress)))
    seconds["comparison"] = time.perf_counter() - t0
    return out


def _run_label_curve(
    dataset: Any, config: ReportConfig, cv: Any, progress: _Progress, seconds: dict[str, float]
) -> Any:
    """Return the label curve on Table I's folds (``config.label_curve``), else ``None``."""
    if not config.label_curve:
        return None
    from mtshapelets.evaluation import label_curve

    params = {k: v for k, v in config.detector_params.items() if k != "supervision"}
    split = {"folds": cv.split.get("folds", config.folds), "seed": cv.split["seed"]}
    return _timed(seconds, "label_curve", label_curve, dataset, params, **split, progress=progress)


def _fit_model(
    dataset: Any, config: ReportConfig, progress: _Progress, seconds: dict[str, float]
) -> Any:
    from mtshapelets.detector import ShapeletEventDetector
    from mtshapelets.learning.tuning import needs_dataset

    if progress is not None:
        progress(f"fitting the model for the figures on all {len(dataset)} episodes")
    det = ShapeletEventDetector(**config.detector_params)
    if needs_dataset(det.get_params()):  # tune scores by event times; seconds need the rate
        return _timed(seconds, "model", det.fit, dataset)
    return _timed(seconds, "model", det.fit, dataset.series, dataset.labels)


def _provenance(
    dataset: Any, config: ReportConfig, cv: Any, model_params: Mapping[str, Any]
) -> Provenance:
    parameters: dict[str, Any] = {
        "table1": {**cv.params, **cv.split},
        "model": dict(model_params),
    }
    if config.table2:
        parameters["table2"] = {
            **config.pruning_params,
            "fractions": list(config.table2_fractions),
            "pruning": list(config.table2_modes),
            "full": config.full,
        }
    parameters["seed"] = config.seed
    path = config.data_path
    return Provenance.now(
        command=config.command,
        data_file=None if path is None else os.fspath(path),
        data_sha256=None if path is None else file_sha256(path),
        dataset_sha256=dataset_sha256(dataset),
        parameters=parameters,
    )


def _results(
    doc: ReportDocument, summary: Any, cv: Any, rows: Sequence[Table2Row], model: Any
) -> dict[str, Any]:
    return {
        "summary": summary,
        "table1": cv.to_json_dict(),
        "table2": [r.to_json_dict() for r in rows],
        "model": {
            "params": doc.provenance.parameters["model"],
            "sigma_min": sigma_json(model.sigma_min_),
            "fit_seconds": float(model.fit_seconds_),
            "candidates": int(model.n_candidates_),
        },
        "provenance": doc.provenance.to_json_dict(),
    }


def build_report(
    dataset: Any,
    out_dir: str | os.PathLike[str],
    config: ReportConfig | None = None,
    *,
    cv: Any = None,
    model: Any = None,
    sweep: Any = None,
    progress: _Progress = None,
    **options: Any,
) -> Report:
    """Cross-validate, fit, plot, and write ``index.html`` and ``report.md`` to ``out_dir``.

    The report is built once as data (a
    :class:`~mtshapelets.report.model.ReportDocument`: sections of
    paragraphs, tables and figures, and the provenance) and rendered to both
    formats through the package's Jinja2 templates.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times.
    out_dir : path-like
        Output directory (created if missing; files in it are replaced).
    config : ReportConfig, optional
        What the report contains (Table I parameters and folds, Table II,
        figures, title, provenance).
    cv : CrossValidationResult, optional
        An already computed Table I (then ``params``/``folds`` only label it).
    model : ShapeletEventDetector, optional
        An already fitted model for the figures (default: fit ``params`` on
        all episodes).
    sweep : SweepResult or dict, optional
        A parameter sweep to plot as Fig. 6.
    progress : callable, optional
        Called with one line per long step (folds, Table II rows, figures).
    **options
        Fields of :class:`ReportConfig` (``params``, ``folds``, ``seed``,
        ``table2``, ``compare``, ``full``, ``table2_params``, ``table2_fractions``,
        ``table2_modes``, ``table2_note``, ``figures``, ``title``,
        ``intro``, ``dpi``, ``command``, ``data_path``), replacing those of
        ``config``.

    Returns
    -------
    Report
        Paths written, results, and the report as data (``document``).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> x = np.random.default_rng(0).normal(0, 0.05, size=(12, 80, 2))
    >>> x[1::2, 30:42, 1] += 5 * np.hanning(12)  # a bump in every odd episode
    >>> ds = Dataset([Episode(x[i], events={"bump": [36]} if i % 2 else {}) for i in range(12)],
    ...              dim_names=("x", "z"))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     rep = build_report(ds, d, params={"sl_max": 12, "n_lengths": 1, "w_ext": 5},
    ...                        folds=2)
    ...     sorted(os.listdir(d))
    ['figures', 'index.html', 'model.json', 'report.md', 'results.json']
    >>> [s.heading for s in rep.document.sections][:2]
    ['Data set', 'Table I: 2-fold cross-validation']
    """
    config = (config or ReportConfig()).with_options(options)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    seconds: dict[str, float] = {}
    summary = dataset_summary(dataset)
    cv, rows = _run_tables(dataset, config, cv, progress, seconds)
    compared = _run_comparison(dataset, config, cv, progress, seconds)
    if model is None:
        model = _fit_model(dataset, config, progress, seconds)
    model_json = out / "model.json"
    model.save(model_json)

    curve = _run_label_curve(dataset, config, cv, progress, seconds)
    job = FigureJob(dataset, model, out, sweep, config.dpi, config.groups, curve)
    figs = _timed(seconds, "figures", make_figures, job, progress)

    model_params = {k: v for k, v in model.get_params().items() if k != "n_jobs"}
    doc = ReportDocument(
        title=config.title,
        intro=tuple(config.intro),
        sections=(
            *data_sections(summary, cv, rows, config.table2_note, compared, curve),
            *figure_sections(figs, model_line(model, summary["episodes"], model_params)),
        ),
        provenance=_provenance(dataset, config, cv, model_params),
    )
    md_path = _write_text(out / "report.md", render_markdown(doc))
    html_path = _write_text(out / "index.html", render_html(doc, out))
    results = {**_results(doc, summary, cv, rows, model), "seconds": seconds}
    if compared:
        results["comparison"] = {name: res.to_json_dict() for name, res in compared}
    if curve is not None:
        results["label_curve"] = curve.to_json_dict()
    text = json.dumps(results, indent=1, allow_nan=False, default=_json_default) + "\n"
    results_json = _write_text(out / "results.json", text)
    for p in (html_path, md_path, results_json, model_json):
        publish(p)
    figures = [out / f.file for f in doc.figures]
    paths = (html_path, md_path, results_json, model_json)
    return Report(out, *paths, figures, summary, cv, rows, model, compared, seconds, doc)
