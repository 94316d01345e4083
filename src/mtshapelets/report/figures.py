"""The report's figures: draw each PNG, return what it is as :class:`Figure` data.

Needs matplotlib (``mtshapelets[plot]``).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Collection
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mtshapelets.report.model import Figure

_Progress = Callable[[str], None] | None

__all__ = ["FigureJob", "make_figures"]


@dataclass(frozen=True)
class FigureJob:
    """What the figures are drawn from and where they go.

    Parameters
    ----------
    dataset : Dataset
        The episodes (detections and thresholds are shown on them).
    model : ShapeletEventDetector
        The fitted model the figures show.
    out_dir : Path
        The report's directory; the PNG files go to ``out_dir / "figures"``.
    sweep : SweepResult or dict or None
        A parameter sweep for Fig. 6.
    dpi : int
        Resolution.
    groups : collection of str
        The figure groups to draw.
    """

    dataset: Any
    model: Any
    out_dir: Path
    sweep: Any
    dpi: int
    groups: Collection[str]
    #: a label curve (:func:`mtshapelets.evaluation.label_curve`) to draw, or None
    label_curve: Any = None

    def path(self, name: str) -> tuple[Path, str]:
        """Return the file of figure ``name`` and its path relative to the report."""
        rel = f"figures/{name}.png"
        return self.out_dir / rel, rel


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


def _shapelets(job: FigureJob, progress: _Progress) -> list[Figure]:
    from mtshapelets.plotting import plot_shapelets

    p, rel = job.path("shapelets")
    ds = job.dataset
    plot_shapelets(job.model, dim_names=ds.dim_names, rate=ds.rate, path=p, dpi=job.dpi)
    caption = (
        "The shapelet of every class, fitted on all episodes; z-normalised values of "
        "the channels it uses (x red, y green, z blue)."
    )
    several = sorted(c for c in job.model.classes_ if _n_further(job, c))
    if several:
        caption += f" Classes with several shapelets ({', '.join(several)}) show their first."
    return [Figure("shapelets", "shapelets", rel, "Learned shapelets (Fig. 5)", caption)]


def _n_further(job: FigureJob, c: str) -> int:
    """How many shapelets class ``c`` has beyond its first (``max_shapelets > 1``)."""
    return len(getattr(job.model, "more_shapelets_", {}).get(c, ()))


def _episodes(job: FigureJob, progress: _Progress) -> list[Figure]:
    try:
        from mtshapelets.plotting import plot_episode_gallery
    except (ImportError, AttributeError):
        return []
    p, rel = job.path("episodes")
    try:
        plot_episode_gallery(job.dataset, p, dpi=job.dpi)
    except ValueError as exc:  # nothing to show: leave the figure out
        if progress is not None:
            progress(f"episode gallery left out: {exc}")
        return []
    caption = "One episode per event class with its labelled times."
    return [Figure("episodes", "episodes", rel, "Episodes", caption)]


def _classes(job: FigureJob) -> list[str]:
    from mtshapelets.plotting.shapelets import class_order

    return class_order(list(job.model.classes_))


def _thresholds(job: FigureJob, progress: _Progress) -> list[Figure]:
    from mtshapelets.plotting import plot_threshold

    out = []
    ds = job.dataset
    for c in _classes(job):
        p, rel = job.path(f"threshold_{_slug(c)}")
        plot_threshold(job.model, ds.series, ds.labels, c, path=p, dpi=job.dpi)
        caption = (
            f"BMDs of the training episodes with and without {c}, their KDEs, P_c and the chosen δ."
        )
        out.append(Figure(f"threshold_{c}", "thresholds", rel, c, caption))
    return out


def _detections(job: FigureJob, progress: _Progress) -> list[Figure]:
    from mtshapelets.plotting import plot_detection

    out = []
    ds = job.dataset
    for c in _classes(job):
        i = _pick_episode(ds, c)
        if i is None or ds[i].n_samples < job.model.shapelets_[c].length:
            continue
        ep = ds[i]
        name = ep.name or f"episode {i}"
        p, rel = job.path(f"detection_{_slug(c)}")
        fig = plot_detection(
            job.model,
            ep.series,
            c,
            events=ep.events,
            dim_names=ds.dim_names,
            rate=ds.rate,
            title=f"Detection of {c} in {name}",
        )
        fig.savefig(p, dpi=job.dpi, format="png")
        caption = (
            f"{name}: the shapelet at each match, the clipped distance profile, δ, "
            "detected (solid) and labelled (dashed) times."
        )
        further = _n_further(job, c)
        if further:
            caption += (
                f" The first of the class's {further + 1} shapelets alone;"
                " the model detects their union."
            )
        out.append(Figure(f"detection_{c}", "detections", rel, c, caption))
    return out


def _sweep(job: FigureJob, progress: _Progress) -> list[Figure]:
    if job.sweep is None:
        return []
    from mtshapelets.plotting import plot_parameter_influence

    p, rel = job.path("sweep")
    plot_parameter_influence(job.sweep, path=p, dpi=job.dpi)
    caption = "Average precision, recall and training time per fold against each parameter."
    return [Figure("sweep", "sweep", rel, "Parameter influence (Fig. 6)", caption)]


def _labels(job: FigureJob, progress: _Progress) -> list[Figure]:
    if job.label_curve is None:
        return []
    from mtshapelets.plotting import plot_label_curve

    p, rel = job.path("label_curve")
    plot_label_curve(job.label_curve, path=p, dpi=job.dpi)
    caption = (
        "Class-averaged precision and recall of supervision=auto against the share of "
        "training episodes whose time stamps fit reads (the others: labels alone)."
    )
    return [Figure("label_curve", "labels", rel, "What time stamps buy", caption)]


#: Drawing order of the groups (the report orders its sections itself).
_DRAW = (
    ("shapelets", _shapelets),
    ("episodes", _episodes),
    ("thresholds", _thresholds),
    ("detections", _detections),
    ("sweep", _sweep),
    ("labels", _labels),
)


def make_figures(job: FigureJob, progress: _Progress = None) -> list[Figure]:
    """Draw every figure of ``job.groups``; return them in drawing order.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> from mtshapelets.report.figures import FigureJob, make_figures
    >>> with tempfile.TemporaryDirectory() as d:  # no groups: an empty figures/
    ...     make_figures(FigureJob(None, None, Path(d), None, 100, ())), Path(d, "figures").is_dir()
    ([], True)
    """
    figs: list[Figure] = []
    (job.out_dir / "figures").mkdir(parents=True, exist_ok=True)
    for group, draw in _DRAW:
        if group in job.groups:
            figs.extend(draw(job, progress))
    if progress is not None:
        progress(f"{len(figs)} figures written to {job.out_dir / 'figures'}")
    return figs
