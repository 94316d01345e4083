"""Per-class detection metrics: counts, precision, recall and Δtime (§IV-A).

Counts are summed over all test episodes before precision and recall are
taken (Eq. 8-9).  Δtime is the mean ``|p - e|`` over the true positives,
converted to seconds with the data set's sampling rate.  The ``average`` row
is the unweighted mean over classes (Table I).

Undefined values are ``nan`` (``null`` in JSON, ``n/a`` in tables) and are
left out of the average: precision without any prediction, recall without any
true event, Δtime without any true positive.  A class the model has no
shapelet for still counts its true events as false negatives, so its recall
of 0 pulls the average recall down.

An episode whose label set has a class but no event times for it (a
``db.csv`` label with an empty time-stamp list) cannot be scored for that
class: it is left out of the class's counts and counted in ``unscored``.  A
data set with labels but no event times at all is an error.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from mtshapelets.detection import match_windows
from mtshapelets.errors import DataError
from mtshapelets.learning.matching import EventCounts, match_events

__all__ = [
    "ClassMetrics",
    "EvaluationResult",
    "average_metrics",
    "check_event_times",
    "evaluate_detections",
    "evaluate_detector",
]

_NAN = float("nan")


@dataclass(frozen=True)
class ClassMetrics(EventCounts):
    """Summed counts of one event class over a set of test episodes.

    Parameters
    ----------
    label : str
        The event class.
    tp, fp, fn, tn : int
        True/false positives, false negatives and true negatives (Eq. 5-7),
        summed over episodes.
    abs_delta : int
        Sum of ``|p - e|`` over the true positives, in samples.
    rate : float
        Sampling rate in Hz, to convert samples to seconds.
    evaluations : int
        How many evaluations (folds) were summed into these counts.
    no_shapelet : int
        In how many of them the model had no shapelet for the class (its true
        events then all count as false negatives).
    unscored : int
        Test episodes labelled with the class but without event times for
        it; they are not in the counts.

    Examples
    --------
    >>> m = ClassMetrics("wipe_start", tp=370, fp=13, fn=0, tn=0, abs_delta=2405, rate=25.0)
    >>> m.events, round(m.precision, 3), m.recall, m.delta_time_s
    (370, 0.966, 1.0, 0.26)
    """

    label: str
    tp: int
    fp: int
    fn: int
    tn: int
    abs_delta: int
    rate: float
    evaluations: int = 1
    no_shapelet: int = 0
    unscored: int = 0

    #: number of true events (``TP + FN``)
    events = EventCounts.n_true
    #: number of predicted events (``TP + FP``)
    predictions = EventCounts.n_predicted

    @property
    def delta_time_s(self) -> float:
        """Mean ``|p - e|`` over the true positives in seconds; ``nan`` if TP = 0."""
        return self.abs_delta / self.tp / self.rate if self.tp > 0 else _NAN

    @property
    def has_shapelet(self) -> bool:
        """Whether the model had a shapelet for the class in every evaluation."""
        return self.no_shapelet == 0

    def __add__(self, other: ClassMetrics) -> ClassMetrics:
        """Sum the counts of two evaluations of the same class."""
        if not isinstance(other, ClassMetrics):
            return NotImplemented
        if other.label != self.label:
            raise ValueError(f"cannot add metrics of {other.label!r} to {self.label!r}")
        if other.rate != self.rate:
            raise ValueError(
                f"cannot add metrics at {other.rate:g} Hz to metrics at {self.rate:g} Hz"
            )
        return ClassMetrics(
            self.label,
            tp=self.tp + other.tp,
            fp=self.fp + other.fp,
            fn=self.fn + other.fn,
            tn=self.tn + other.tn,
            abs_delta=self.abs_delta + other.abs_delta,
            rate=self.rate,
            evaluations=self.evaluations + other.evaluations,
            no_shapelet=self.no_shapelet + other.no_shapelet,
            unscored=self.unscored + other.unscored,
        )

    def to_dict(self) -> dict[str, Any]:
        """Return the class entry of the ``evaluate --json`` schema (docs/formats.md).

        Undefined values (``nan``) become ``None``.
        """
        return {
            "events": self.events,
            "tp": self.tp,
            "fp": self.fp,
            "fn": self.fn,
            "precision": _json_float(self.precision),
            "recall": _json_float(self.recall),
            "delta_time_s": _json_float(self.delta_time_s),
        }


def _json_float(x: float) -> float | None:
    return None if math.isnan(x) else float(x)


def _nanmean(values: Iterable[float]) -> float:
    vals = [v for v in values if not math.isnan(v)]
    return math.fsum(vals) / len(vals) if vals else _NAN


def average_metrics(classes: Iterable[ClassMetrics]) -> dict[str, float]:
    """Compute the "average" row of Table I: unweighted means over classes.

    Classes where a value is undefined (``nan``) are left out of that mean.

    Examples
    --------
    The per-class values of the paper's Table I give its average row:

    >>> rows = [(370, 13, 0, 0.26), (360, 2, 0, 0.122), (30, 0, 0, 0.696),
    ...         (30, 0, 0, 0.452), (29, 2, 1, 0.132), (30, 5, 0, 0.103),
    ...         (30, 0, 0, 0.0653), (30, 0, 0, 0.247), (69, 0, 1, 0.0603),
    ...         (157, 0, 3, 0.0555)]
    >>> ms = [ClassMetrics(str(i), tp, fp, fn, 0, round(dt * tp * 25), 25.0)
    ...       for i, (tp, fp, fn, dt) in enumerate(rows)]
    >>> {k: round(v, 3) for k, v in average_metrics(ms).items()}
    {'precision': 0.975, 'recall': 0.993, 'delta_time_s': 0.219}
    """
    ms = list(classes)
    return {
        "precision": _nanmean(m.precision for m in ms),
        "recall": _nanmean(m.recall for m in ms),
        "delta_time_s": _nanmean(m.delta_time_s for m in ms),
    }


@dataclass(frozen=True)
class EvaluationResult:
    """Detection metrics of one model on one test set, per class.

    Parameters
    ----------
    classes : dict of str to ClassMetrics
        Per-class metrics, sorted by label.
    rate : float
        Sampling rate of the test data in Hz.
    n_episodes : int
        Number of test episodes.

    Examples
    --------
    >>> from mtshapelets.evaluation.metrics import ClassMetrics
    >>> r = EvaluationResult({"push": ClassMetrics("push", 3, 1, 0, 96, 6, 25.0)}, 25.0, 2)
    >>> r.average["precision"], r.to_dict()["classes"]["push"]["recall"]
    (0.75, 1.0)
    """

    classes: dict[str, ClassMetrics] = field(default_factory=dict)
    rate: float = 25.0
    n_episodes: int = 0

    @property
    def average(self) -> dict[str, float]:
        """Unweighted means over classes of precision, recall and Δtime."""
        return average_metrics(self.classes.values())

    def __add__(self, other: EvaluationResult) -> EvaluationResult:
        """Sum the counts of two evaluations (e.g. two folds), class by class.

        A class missing from one side is counted there as one evaluation
        without a shapelet and without events.
        """
        if not isinstance(other, EvaluationResult):
            return NotImplemented
        if other.rate != self.rate:
            raise ValueError(
                f"cannot add results at {other.rate:g} Hz to results at {self.rate:g} Hz"
            )
        out: dict[str, ClassMetrics] = {}
        for label in sorted(set(self.classes) | set(other.classes)):
            a = self.classes.get(label) or _empty(label, self.rate)
            b = other.classes.get(label) or _empty(label, self.rate)
            out[label] = a + b
        return EvaluationResult(out, self.rate, self.n_episodes + other.n_episodes)

    @classmethod
    def sum(cls, results: Sequence[EvaluationResult]) -> EvaluationResult:
        """Sum several results (folds) into one; at least one is needed."""
        if not results:
            raise ValueError("need at least one result to sum")
        total = results[0]
        for r in results[1:]:
            total = total + r
        return total

    def to_dict(self) -> dict[str, Any]:
        """``{"classes": {label: {...}}, "average": {...}}`` as in ``evaluate --json``."""
        return {
            "classes": {label: m.to_dict() for label, m in self.classes.items()},
            "average": {k: _json_float(v) for k, v in self.average.items()},
        }

    def table(self, fmt: str = "text") -> str:
        """Format as Table I: label, number, prec, recall, Δ time [s], average row.

        Parameters
        ----------
        fmt : {"text", "markdown"}
            Aligned plain text or a Markdown pipe table.
        """
        from mtshapelets.evaluation.tables import metrics_table

        return metrics_table(self.classes.values(), self.average, fmt=fmt)


def _empty(label: str, rate: float) -> ClassMetrics:
    """Return an evaluation in which the class had no shapelet and no events."""
    return ClassMetrics(label, 0, 0, 0, 0, 0, rate, evaluations=1, no_shapelet=1)


def _episode_name(ep: Any, i: int) -> str:
    return f"episode {i}" + (f" ({ep.name})" if getattr(ep, "name", "") else "")


def check_event_times(dataset: Any) -> None:
    """Raise :class:`DataError` if ``dataset`` has labels but no event times at all.

    Evaluation scores detections against the sample index of each labelled
    event, so a data set without any (labels only) cannot be evaluated.
    Single episodes without event times for a label are left out of that
    label's counts instead (see ``ClassMetrics.unscored``).

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> check_event_times(Dataset([Episode(np.zeros((5, 3)), events={"a": [2]})]))
    >>> check_event_times(Dataset([Episode(np.zeros((5, 3)), labels={"a"})]))
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: the data set has labels but no event times ...
    """
    labelled = [i for i, ep in enumerate(dataset) if ep.labels]
    if labelled and not any(dataset[i].events for i in labelled):
        ep = dataset[labelled[0]]
        raise DataError(
            "the data set has labels but no event times (e.g. "
            f"{_episode_name(ep, labelled[0])}: {sorted(ep.labels)[0]!r}); evaluation "
            "needs the sample index of every labelled event (time_stamps in db.csv)"
        )


def evaluate_detections(
    predictions: Sequence[Iterable[Any]],
    dataset: Any,
    windows: Mapping[str, int],
) -> EvaluationResult:
    """Score detected events against the labelled events of ``dataset``.

    Parameters
    ----------
    predictions : sequence of iterables of Event
        For each episode of ``dataset``, the detected events (anything with
        ``.label`` and ``.index``).
    dataset : Dataset
        The test episodes, with event times.
    windows : mapping of str to int
        For each class the model knows, its shapelet length ``len(s)``, the
        matching window of Alg. 7.  True events of any other class count as
        false negatives and the class is marked as having no shapelet.

    Returns
    -------
    EvaluationResult
        Per-class counts summed over episodes, sorted by label.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> from mtshapelets.shapelet import Event
    >>> ds = Dataset([Episode(np.zeros((100, 3)), events={"push": [40]})], rate=25.0)
    >>> r = evaluate_detections([[Event("push", 45, 0.1)]], ds, {"push": 16})
    >>> c = r.classes["push"]
    >>> c.tp, c.fp, c.fn, c.tn, c.delta_time_s
    (1, 0, 0, 99, 0.2)
    """
    check_event_times(dataset)
    return _evaluate(predictions, dataset, windows)


def _evaluate(
    predictions: Sequence[Iterable[Any]], dataset: Any, windows: Mapping[str, int]
) -> EvaluationResult:
    """:func:`evaluate_detections` without the data-set check (for folds)."""
    if len(predictions) != len(dataset):
        raise ValueError(
            f"got predictions for {len(predictions)} episodes, the data set has {len(dataset)}"
        )
    windows = {str(k): int(v) for k, v in windows.items()}
    for label, w in windows.items():
        if w < 1:
            raise ValueError(f"window of {label!r} must be a positive length, got {w}")
    rate = float(dataset.rate)
    per_ep: list[dict[str, list[int]]] = []
    for i, events in enumerate(predictions):
        by_label: dict[str, list[int]] = {}
        for ev in events:
            if ev.label not in windows:
                raise ValueError(
                    f"episode {i}: detected event of class {ev.label!r}, which has no "
                    f"shapelet (known: {sorted(windows)})"
                )
            by_label.setdefault(ev.label, []).append(ev.index)
        per_ep.append(by_label)
    labels = set(windows)
    for ep in dataset:
        labels |= {lab for lab, idx in ep.events.items() if idx}
        labels |= set(ep.labels) - set(ep.events)
    classes: dict[str, ClassMetrics] = {}
    for label in sorted(labels):
        tp = fp = fn = tn = delta = unscored = 0
        window = windows.get(label)
        for ep, by_label in zip(dataset, per_ep, strict=True):
            if label in ep.labels and not ep.complete(label):
                unscored += 1  # labelled, but when is unknown: cannot score
                continue
            true = ep.events.get(label, [])
            if window is None:
                fn += len(true)
                tn += ep.n_samples - len(true)
                continue
            m = match_events(by_label.get(label, []), true, window)
            tp += m.tp
            fp += m.fp
            fn += m.fn
            tn += m.tn(ep.n_samples)
            delta += m.abs_delta
        classes[label] = ClassMetrics(
            label,
            tp,
            fp,
            fn,
            tn,
            delta,
            rate,
            evaluations=1,
            no_shapelet=int(window is None),
            unscored=unscored,
        )
    return EvaluationResult(classes, rate, len(dataset))


def evaluate_detector(det: Any, dataset: Any) -> EvaluationResult:
    """Detect events in every episode of ``dataset`` with ``det`` and score them.

    Parameters
    ----------
    det : ShapeletEventDetector
        A fitted detector (``shapelets_`` and ``detect``).
    dataset : Dataset
        Test episodes with event times; its ``rate`` converts Δtime to seconds.

    Returns
    -------
    EvaluationResult
        Per-class metrics for every class of the model and every class with
        labelled events in ``dataset``.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> from mtshapelets.shapelet import Event
    >>> class Fixed:  # a stand-in that always detects "push" at sample 50
    ...     shapelets_ = {"push": type("S", (), {"length": 16})()}
    ...     def detect(self, series):
    ...         return [Event("push", 50, 0.0)]
    >>> ds = Dataset([Episode(np.zeros((100, 3)), events={"push": [60]})], rate=100.0)
    >>> evaluate_detector(Fixed(), ds).classes["push"].delta_time_s
    0.1
    """
    check_event_times(dataset)
    return _score(det, dataset)


def _score(det: Any, dataset: Any) -> EvaluationResult:
    """:func:`evaluate_detector` without the data-set check (for folds)."""
    predictions = [det.detect(series) for series in dataset.series]
    return _evaluate(predictions, dataset, match_windows(det))
