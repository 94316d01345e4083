"""Choosing pruning and length parameters by inner cross-validation (``tune``).

:meth:`ShapeletEventDetector.fit <mtshapelets.ShapeletEventDetector.fit>`
with ``tune`` set hands over to :func:`fit_tuned`: every point of the grid
(:func:`mtshapelets._params.tune_points`) is fitted on the training part of
each of ``tune_folds`` stratified inner folds of the *training data only* and
scored on the inner test part by the class-averaged event F1 of its
detections (Alg. 7 matching, :mod:`mtshapelets.learning.matching`; counts pooled over
the inner folds, one F1 per class, the unweighted mean over classes).  The
best point (the earlier one on a tie) is refitted on all training data, and
its learned state becomes the estimator's, together with ``tuned_params_``
(the chosen grid values) and ``tune_scores_`` (every point's scores).

Because the choice sees the training data only, an outer evaluation
(``evaluate --tune``, :func:`mtshapelets.evaluation.cross_validate`) that fits
one detector per outer fold reports nested, honest numbers.

The (grid point, inner fold) fits are independent tasks.  They run in
``n_jobs`` local processes (joblib's loky, ``None``/``-1``: one per core),
each fit on one numba thread -- on a loaded 2-core machine two single-thread
fits waste far less than one fit on two spinning threads -- or on the
backend of a ``joblib.parallel_config`` the caller chose (Dask), or here, one
after another, inside a worker of an outer parallel loop.  Results do not
depend on where they ran; the refit runs here on ``n_jobs`` threads.

The inner folds are drawn with ``numpy.random.default_rng(INNER_SEED)``; a
training Dataset with ``groups`` keeps each group in one inner fold
(:func:`group_folds`);
event times are used to score the grid points, never to learn a shapelet.
This module is core: it imports nothing above the estimator.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._params import tune_grid, tune_points
from mtshapelets.dataset import Dataset
from mtshapelets.detection import match_windows
from mtshapelets.errors import DataError, MtsError
from mtshapelets.learning.checks import TrainingData
from mtshapelets.learning.matching import match_events

__all__ = [
    "INNER_SEED",
    "best_point",
    "class_scores",
    "event_counts",
    "fit_tuned",
    "group_folds",
    "needs_dataset",
    "stratified_folds",
    "tuning_to_dict",
]

#: seed of the inner folds' shuffle
INNER_SEED = 0

_SECONDS_PARAMS = ("sl_max", "w_ext")


def needs_dataset(params: Mapping[str, Any]) -> bool:
    """Whether ``fit`` with ``params`` needs the whole Dataset, not only series and labels.

    Tuning scores by event times and lengths in seconds need the rate; an
    evaluation that fits one detector per fold gives such a detector its
    fold's :class:`~mtshapelets.Dataset` (others keep getting series and
    label sets, so their models are unchanged).

    Examples
    --------
    >>> needs_dataset({"d_max": 0.3}), needs_dataset({"sl_max": "2s"})
    (False, True)
    >>> needs_dataset({"tune": "auto"})
    True
    """
    if params.get("tune") is not None:
        return True
    return any(isinstance(params.get(name), str) for name in _SECONDS_PARAMS)


def stratified_folds(label_sets: Sequence[Iterable[str]], k: int, seed: int) -> list[np.ndarray]:
    """Split episodes into ``k`` test folds, each class spread over the folds.

    The episodes are shuffled with ``numpy.random.default_rng(seed)``; each
    episode belongs to the stratum of its rarest class (episodes without a
    label form one more stratum), and the strata, rarest first, are dealt
    round robin over the folds, so fold sizes differ by at most one and a
    class with at least ``k`` episodes is in every inner training part.

    Parameters
    ----------
    label_sets : sequence of iterables of str
        The label set of each episode.
    k : int
        Number of folds, ``2 <= k <= len(label_sets)``.
    seed : int
        Seed of the shuffle.

    Returns
    -------
    list of ndarray
        Sorted test indices of each fold; every episode is in exactly one.

    Examples
    --------
    >>> labels = [{"a"}, {"a"}, {"b"}, {"b"}, set(), set()]
    >>> folds = stratified_folds(labels, 2, seed=0)
    >>> [sorted(min(labels[i], default="-") for i in f) for f in folds]
    [['-', 'a', 'b'], ['-', 'a', 'b']]
    """
    sets = [frozenset(s) for s in label_sets]
    n = len(sets)
    if not 2 <= k <= n:
        raise DataError(f"tune: cannot split {n} training episodes into {k} inner folds")
    count: dict[str, int] = {}
    for s in sets:
        for c in s:
            count[c] = count.get(c, 0) + 1
    perm = np.random.default_rng(seed).permutation(n)

    def stratum(i: int) -> tuple[int, str]:
        s = sets[i]
        if not s:
            return (n + 1, "")
        return min((count[c], c) for c in s)

    order = sorted(perm.tolist(), key=stratum)  # stable: shuffled within a stratum
    folds: list[list[int]] = [[] for _ in range(k)]
    for j, i in enumerate(order):
        folds[j % k].append(int(i))
    return [np.array(sorted(f), dtype=np.int64) for f in folds]


def group_folds(
    label_sets: Sequence[Iterable[str]], groups: Sequence[Any], k: int, seed: int
) -> list[np.ndarray]:
    """Split episodes into ``k`` test folds, every group in one, classes spread as groups allow.

    The groups (the recordings the episodes were cut from) are shuffled with
    ``numpy.random.default_rng(seed)``; each belongs to the stratum of the
    rarest class among its episodes (groups without a label form one more
    stratum), and the groups, rarest stratum first and the larger first
    within one, go one by one to the fold holding the fewest episodes of
    their stratum so far (then the fewest episodes, then the first).

    Parameters
    ----------
    label_sets : sequence of iterables of str
        The label set of each episode.
    groups : sequence of hashable
        The group of each episode.
    k : int
        Number of folds, ``2 <= k <=`` the number of groups.
    seed : int
        Seed of the shuffle.

    Returns
    -------
    list of ndarray
        Sorted test indices of each fold; every episode is in exactly one,
        and the episodes of one group in the same.

    Examples
    --------
    >>> labels = [{"a"}, {"a"}, {"a"}, set(), set(), {"a"}]
    >>> folds = group_folds(labels, ["r1", "r1", "r2", "r2", "r3", "r4"], 2, seed=0)
    >>> [f.tolist() for f in folds]
    [[0, 1, 4], [2, 3, 5]]
    """
    sets = [frozenset(s) for s in label_sets]
    if len(groups) != len(sets):
        raise DataError(
            f"groups has {len(groups)} entries for {len(sets)} episodes; give one group per episode"
        )
    members: dict[Any, list[int]] = {}
    for i, g in enumerate(groups):
        members.setdefault(g, []).append(i)
    keys = list(members)
    if not 2 <= k <= len(keys):
        raise DataError(
            f"cannot split {len(keys)} groups into {k} folds with every group in one "
            f"fold; use at most {len(keys)} folds"
        )
    count: dict[str, int] = {}
    for s in sets:
        for c in s:
            count[c] = count.get(c, 0) + 1
    n = len(sets)

    def stratum(key: Any) -> tuple[int, str]:
        labs = set().union(*(sets[i] for i in members[key]))
        return min(((count[c], c) for c in labs), default=(n + 1, ""))

    perm = np.random.default_rng(seed).permutation(len(keys)).tolist()
    order = sorted(perm, key=lambda j: (stratum(keys[j]), -len(members[keys[j]])))
    held: list[dict[str, int]] = [{} for _ in range(k)]
    size = [0] * k
    folds: list[list[int]] = [[] for _ in range(k)]
    for j in order:
        rows = members[keys[j]]
        c = stratum(keys[j])[1]
        f = min(range(k), key=lambda f: (held[f].get(c, 0), size[f], f))
        folds[f].extend(rows)
        size[f] += len(rows)
        held[f][c] = held[f].get(c, 0) + sum(1 for i in rows if c in sets[i] or not c)
    return [np.array(sorted(f), dtype=np.int64) for f in folds]


def event_counts(det: Any, dataset: Dataset) -> dict[str, list[int]]:
    """``label -> [tp, fp, fn]`` of a fitted detector's events on ``dataset`` (Alg. 7).

    As in :mod:`mtshapelets.evaluation`: the matching window is the class's
    shapelet length, a class without a shapelet counts its events as false
    negatives, and an episode labelled with a class but without event times
    for it is not scored for that class.

    Examples
    --------
    >>> from mtshapelets.dataset import Episode
    >>> from mtshapelets.shapelet import Event
    >>> class Fixed:  # a stand-in that always detects "push" at sample 50
    ...     shapelets_ = {"push": type("S", (), {"length": 16})()}
    ...     def detect(self, series):
    ...         return [Event("push", 50, 0.0)]
    >>> ds = Dataset([Episode(np.zeros((100, 3)), events={"push": [55]}),
    ...               Episode(np.zeros((100, 3)))])
    >>> event_counts(Fixed(), ds)
    {'push': [1, 1, 0]}
    """
    windows = match_windows(det)
    labels = set(windows)
    for ep in dataset:
        labels |= set(ep.labels)
    out = {label: [0, 0, 0] for label in sorted(labels)}
    for ep in dataset:
        found: dict[str, list[int]] = {}
        for ev in det.detect(ep.series):
            found.setdefault(ev.label, []).append(ev.index)
        for label, c in out.items():
            if label in ep.labels and not ep.complete(label):
                continue  # labelled, but when is unknown
            true = ep.events.get(label, [])
            if label not in windows:
                c[2] += len(true)
                continue
            m = match_events(found.get(label, []), true, windows[label])
            c[0] += m.tp
            c[1] += m.fp
            c[2] += m.fn
    return out


def _mean(values: list[float]) -> float:
    vals = [v for v in values if not math.isnan(v)]
    return math.fsum(vals) / len(vals) if vals else math.nan


def class_scores(counts: Mapping[str, Sequence[int]]) -> dict[str, float]:
    """Class-averaged F1, precision and recall of ``label -> (tp, fp, fn)`` counts.

    Per class ``F1 = 2 TP / (2 TP + FP + FN)``; a class without events and
    without predictions has no F1 and is left out of the means, as are
    undefined precisions (no prediction) and recalls (no event).

    Examples
    --------
    >>> class_scores({"a": (9, 1, 0), "b": (1, 0, 1)})
    {'f1': 0.8070175438596491, 'precision': 0.95, 'recall': 0.75}
    """
    f1, prec, rec = [], [], []
    for tp, fp, fn in counts.values():
        f1.append(2 * tp / (2 * tp + fp + fn) if tp + fp + fn else math.nan)
        prec.append(tp / (tp + fp) if tp + fp else math.nan)
        rec.append(tp / (tp + fn) if tp + fn else math.nan)
    return {"f1": _mean(f1), "precision": _mean(prec), "recall": _mean(rec)}


def _training_dataset(series_list: object, data: TrainingData) -> Dataset:
    """Return the training episodes as a Dataset with event times (what tuning scores by)."""
    if not isinstance(series_list, Dataset):
        raise DataError(
            "tune scores every grid point by the events it detects: fit needs a Dataset "
            "whose episodes carry event times (mts.Dataset, mts.load_db_csv), not a list "
            "of series and label sets"
        )
    if series_list.labels != data.label_sets:
        raise DataError("tune: labels given beside a Dataset must equal the Dataset's labels")
    if not any(ep.events for ep in series_list):
        raise DataError(
            "tune scores every grid point by the events it detects, but no training episode "
            "has event times (time_stamps in db.csv)"
        )
    return series_list


def _inner_fit(
    cls: type, params: dict[str, Any], train: Dataset, test: Dataset, data: TrainingData
) -> tuple[dict[str, list[int]] | str, float]:
    """One task: fit on ``train``, count events on ``test``; (counts or the error, seconds)."""
    t0 = time.perf_counter()
    try:
        inner = cls(**params)
        inner.fit(train, rate=data.rate, dim_names=data.dim_names)
        counts: dict[str, list[int]] | str = event_counts(inner, test)
    except (MtsError, ValueError) as exc:
        counts = str(exc)
    return counts, time.perf_counter() - t0


def _workers(n_jobs: int | None, n_tasks: int) -> tuple[Any, int]:
    """Where the inner fits run: ``(None, 1)`` here, else a joblib backend and its workers.

    Inside a joblib worker (an outer fold or sweep task run in parallel):
    here, one after another.  Under a ``joblib.parallel_config`` the caller
    chose (Dask, threads): its backend.  Otherwise ``n_jobs`` local processes
    (``None``/``-1``: one per core), each fit on one thread.
    """
    from joblib.parallel import get_active_backend

    backend, configured = get_active_backend()
    if backend.nesting_level or n_tasks < 2:
        return None, 1
    if type(backend).__name__ != "LokyBackend" or configured is not None:
        return "active", int(backend.effective_n_jobs(configured))
    import numba

    top = int(numba.config.NUMBA_NUM_THREADS)
    n = top if n_jobs is None else (max(1, top + 1 + n_jobs) if n_jobs < 0 else n_jobs)
    n = min(n, n_tasks)
    return ("loky", n) if n > 1 else (None, 1)


def _run_inner(
    det: Any, points: list[dict[str, Any]], ds: Dataset, folds: list[np.ndarray], data: TrainingData
) -> list[list[tuple[dict[str, list[int]] | str, float]]]:
    """Every (point, inner fold) task, in parallel where it pays; results per point."""
    base = {**det.get_params(), "tune": None}
    splits = [(np.setdiff1d(np.arange(len(ds)), test), test) for test in folds]
    where, n = _workers(det.n_jobs, len(points) * len(folds))
    tasks = []
    for point in points:
        params = {**base, **point}
        if where is not None:
            params["n_jobs"] = 1  # the parallelism is the tasks'
        for train, test in splits:
            tasks.append((type(det), params, ds.subset(train), ds.subset(test), data))
    if where is None:
        results = [_inner_fit(*t) for t in tasks]
    else:
        from joblib import Parallel, delayed

        kwargs = {"n_jobs": n, "backend": "loky"} if where == "loky" else {}
        results = list(Parallel(**kwargs)(delayed(_inner_fit)(*t) for t in tasks))
    k = len(folds)
    return [results[i * k : (i + 1) * k] for i in range(len(points))]


def _point_scores(
    point: dict[str, Any], results: list[tuple[dict[str, list[int]] | str, float]]
) -> dict[str, Any]:
    """Pool one point's inner-fold counts into its scores (or its first error)."""
    out: dict[str, Any] = {"params": point}
    counts: dict[str, list[int]] = {}
    for c, _ in results:
        if isinstance(c, str):
            out.update({"f1": None, "precision": None, "recall": None, "error": c})
            return out
        for label, v in c.items():
            total = counts.setdefault(label, [0, 0, 0])
            for j in range(3):
                total[j] += v[j]
    scores = class_scores(counts)
    out.update({k: None if math.isnan(v) else float(v) for k, v in scores.items()})
    out["seconds"] = math.fsum(t for _, t in results)
    return out


def best_point(scores: Sequence[Mapping[str, Any]]) -> int:
    """Index of the highest F1 (the earlier point on a tie; points without F1 lose).

    Examples
    --------
    >>> best_point([{"f1": 0.9}, {"f1": None}, {"f1": 0.95}, {"f1": 0.95}])
    2
    """
    best, best_f1 = -1, -math.inf
    for i, s in enumerate(scores):
        f1 = s.get("f1")
        if f1 is not None and f1 > best_f1:
            best, best_f1 = i, f1
    if best < 0:
        errors = "; ".join(str(s.get("error")) for s in scores if s.get("error"))
        raise DataError(f"tune: no grid point could be scored ({errors or 'no events'})")
    return best


def fit_tuned(
    det: Any,
    series_list: object,
    labels: Sequence[Iterable[str]] | None,
    rate: float | None,
    dim_names: Sequence[str] | None,
    progress: Callable[[str], None] | None = None,
) -> Any:
    """Fit ``det`` with the grid point that scores best in inner cross-validation.

    Parameters
    ----------
    det : ShapeletEventDetector
        The estimator, with ``tune`` set; its hyperparameters are not changed.
    series_list, labels, rate, dim_names
        As given to ``fit``; tuning needs a Dataset with event times.
    progress : callable, optional
        Called with one line per grid point, then as in ``fit`` for the refit.

    Returns
    -------
    det
        Fitted on all training data with the chosen point; ``tuned_params_``
        holds the chosen grid values, ``tune_scores_`` every point's scores.
    """
    t0 = time.perf_counter()
    data = TrainingData.check(series_list, labels, rate, dim_names)
    ds = _training_dataset(series_list, data)
    points = tune_points(det.tune)
    if ds.groups is None:
        folds = stratified_folds(data.label_sets, int(det.tune_folds), INNER_SEED)
    else:  # the episodes of one recording in one inner fold
        folds = group_folds(data.label_sets, ds.groups, int(det.tune_folds), INNER_SEED)
    results = _run_inner(det, points, ds, folds, data)
    scores = [_point_scores(p, r) for p, r in zip(points, results, strict=True)]
    for i, (point, score) in enumerate(zip(points, scores, strict=True)):
        if progress is not None:
            f1 = score["f1"]
            shown = ", ".join(f"{k}={v}" for k, v in point.items())
            progress(
                f"tune {i + 1}/{len(points)}: {shown}: event F1 "
                + ("failed" if f1 is None else f"{f1:.3f}")
            )
    chosen = dict(points[best_point(scores)])
    final = type(det)(**{**det.get_params(), "tune": None, **chosen})
    final.fit(ds, rate=data.rate, dim_names=data.dim_names, progress=progress)
    for key, value in vars(final).items():
        if key.endswith("_") and not key.startswith("_"):
            setattr(det, key, value)
    det.tuned_params_ = chosen
    det.tune_scores_ = scores
    det.tune_grid_ = tune_grid(det.tune)
    det.fit_seconds_ = time.perf_counter() - t0
    return det


def tuning_to_dict(det: Any) -> dict[str, Any] | None:
    """Return the model JSON's ``tuning`` object of a tuned detector (``None``: not tuned).

    Examples
    --------
    >>> class Untuned:
    ...     tuned_params_ = None
    >>> tuning_to_dict(Untuned()) is None
    True
    """
    chosen = getattr(det, "tuned_params_", None)
    if chosen is None:
        return None
    return {
        "grid": {k: list(v) for k, v in det.tune_grid_.items()},
        "folds": int(det.tune_folds),
        "seed": INNER_SEED,
        "score": "class-averaged event F1",
        "chosen": dict(chosen),
        "scores": [dict(s) for s in det.tune_scores_],
    }
