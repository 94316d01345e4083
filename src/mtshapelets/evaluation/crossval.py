"""Running a detector over evaluation splits (k-fold or one train fraction).

Every fold builds a fresh detector from the same parameters, fits it on the
training episodes only (so an estimated ``sigma_min`` never sees the test
data; with ``supervision="timestamps"`` ``fit`` also gets the training
episodes' event times), times the fit, and scores detection on the test
episodes as always.  The counts of all folds are summed per class before
precision and recall are taken, as in Eq. 8-9 over the whole data set.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtshapelets._params import PARAMS
from mtshapelets.errors import MtsError
from mtshapelets.evaluation.metrics import (
    ClassMetrics,
    EvaluationResult,
    _score,
    check_event_times,
)
from mtshapelets.evaluation.splits import (
    SharedSamplesWarning,
    group_kfold_indices,
    kfold_indices,
    split_leaks,
    train_test_indices,
)
from mtshapelets.learning.tuning import needs_dataset

__all__ = [
    "CrossValidationResult",
    "FoldResult",
    "FoldRunner",
    "cross_validate",
    "keep_stamps",
]

#: detector parameters that change how fast, not what, a model learns
_EXECUTION_PARAMS = frozenset({"n_jobs"})


@dataclass(frozen=True)
class FoldResult:
    """One fold: what was trained on, how long it took, how it scored.

    Parameters
    ----------
    index : int
        Fold number, from 0.
    train, test : tuple of int
        Indices of the training and test episodes in the data set.
    fit_seconds : float
        Wall time of ``fit`` alone.
    n_candidates : int
        Candidates that reached Alg. 2 (``det.n_candidates_``).
    sigma_min : float, tuple of float or None
        The ``sigma_min`` the fitted detector used (``det.sigma_min_``; a
        tuple: one floor per channel).
    evaluation : EvaluationResult
        Detection metrics on the test episodes.
    tuned : dict or None
        With ``tune``: the grid values the fold's inner cross-validation chose
        (``det.tuned_params_``), else ``None``.
    """

    index: int
    train: tuple[int, ...]
    test: tuple[int, ...]
    fit_seconds: float
    n_candidates: int
    sigma_min: float | tuple[float, ...] | None
    evaluation: EvaluationResult
    tuned: dict[str, Any] | None = None


@dataclass(frozen=True)
class CrossValidationResult:
    """Metrics of a detector over all folds of a split.

    Parameters
    ----------
    params : dict
        The detector's parameters (without execution-only ones like ``n_jobs``).
    split : dict
        ``{"folds": K, "seed": S}`` or ``{"train_fraction": F, "seed": S}``.
    folds : tuple of FoldResult
        The folds, in order.
    """

    params: dict[str, Any]
    split: dict[str, Any]
    folds: tuple[FoldResult, ...]

    @property
    def fit_seconds(self) -> list[float]:
        """Wall time of ``fit`` per fold."""
        return [f.fit_seconds for f in self.folds]

    @property
    def mean_fit_seconds(self) -> float:
        """Mean wall time of ``fit`` over folds."""
        return float(np.mean(self.fit_seconds))

    @property
    def candidates(self) -> float:
        """Mean number of candidates that reached Alg. 2, over folds."""
        return float(np.mean([f.n_candidates for f in self.folds]))

    @property
    def evaluation(self) -> EvaluationResult:
        """The counts of all folds' test episodes summed per class."""
        return EvaluationResult.sum([f.evaluation for f in self.folds])

    @property
    def classes(self) -> dict[str, ClassMetrics]:
        """Per-class metrics summed over folds, sorted by label."""
        return self.evaluation.classes

    @property
    def average(self) -> dict[str, float]:
        """Unweighted means over classes (the "average" row of Table I)."""
        return self.evaluation.average

    def to_json_dict(self) -> dict[str, Any]:
        """Return the ``evaluate --json`` document (docs/formats.md).

        Keys: ``params``, ``split``, ``fit_seconds`` (one per fold),
        ``candidates`` (mean per fold, a float), ``classes`` (label ->
        ``events``, ``tp``, ``fp``, ``fn``, ``precision``, ``recall``,
        ``delta_time_s``) and ``average`` (``precision``, ``recall``,
        ``delta_time_s``).  Undefined values are ``None`` (JSON ``null``).
        With ``tune``, also ``tuned``: the grid values each fold chose.
        """
        ev = self.evaluation.to_dict()
        out = {
            "params": dict(self.params),
            "split": dict(self.split),
            "fit_seconds": [float(s) for s in self.fit_seconds],
            "candidates": self.candidates,
            "classes": ev["classes"],
            "average": ev["average"],
        }
        if any(f.tuned is not None for f in self.folds):
            out["tuned"] = [f.tuned for f in self.folds]
        return out

    @property
    def split_text(self) -> str:
        """The split in words: ``"10-fold cross-validation"`` or ``"train fraction 0.9"``."""
        if "folds" in self.split:
            return f"{self.split['folds']}-fold cross-validation"
        return f"train fraction {self.split['train_fraction']:g}"

    def describe(self) -> str:
        """One line saying what was run: split, fit time, candidates, parameters."""
        what = self.split_text
        params = ", ".join(f"{k}={v}" for k, v in self.params.items() if _shown(k, v))
        used = [f.sigma_min for f in self.folds if f.sigma_min is not None]
        sigma = ""
        if used and self.params.get("sigma_min") in (None, "per-channel"):
            sigma = ", sigma_min estimated " + _estimated_range(used)
        return (
            f"{what} (seed {self.split['seed']}): fit {self.mean_fit_seconds:.3g} s and "
            f"{self.candidates:,.0f} candidates per fold{sigma}; {params}"
        )

    def table(self, fmt: str = "text", caption: bool = True) -> str:
        """Table I of the summed counts, with :meth:`describe` as caption."""
        from mtshapelets.evaluation.tables import metrics_table

        ev = self.evaluation
        return metrics_table(
            ev.classes.values(), ev.average, fmt=fmt, caption=self.describe() if caption else None
        )


def _shown(name: str, value: Any) -> bool:
    """Return whether a parameter goes into the caption and the results.

    Not an execution parameter, and not one the model JSON leaves out at this
    value (``Param.omit_default``): the paper's runs read as before the later
    parameters existed.
    """
    if name in _EXECUTION_PARAMS:
        return False
    rows = {p.name: p for p in PARAMS}
    return name not in rows or rows[name].written(value)


def _json_value(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple):
        return list(v)
    return v


def _with_context(exc: BaseException, where: str) -> BaseException:
    """Return the same kind of error with ``where`` in front of its message."""
    try:
        new = type(exc)(f"{where}: {exc}")
    except Exception:  # an exception type with an unusual constructor
        return exc
    return new


def _default_factory() -> Callable[..., Any]:
    from mtshapelets.detector import ShapeletEventDetector

    return ShapeletEventDetector


def keep_stamps(dataset: Any, share: float, seed: Any) -> Any:
    """Return ``dataset`` with the event times of a random ``share`` of its episodes only.

    ``round(share * n)`` episodes, drawn with ``numpy.random.default_rng(seed)``,
    keep their times; the others keep their labels (and counts) alone: what a
    user who stamped only some episodes gives ``supervision="auto"``.

    Examples
    --------
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> ds = Dataset([Episode(np.zeros((9, 1)), events={"a": [4]}) for _ in range(4)])
    >>> kept = keep_stamps(ds, 0.5, seed=0)
    >>> sum(bool(ev) for ev in kept.events), kept.labels == ds.labels
    (2, True)
    """
    from mtshapelets.dataset import Episode

    share = float(share)
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"the share of stamped episodes must be in 0..1, got {share!r}")
    n = len(dataset)
    chosen = np.zeros(n, dtype=bool)
    chosen[np.random.default_rng(seed).permutation(n)[: int(np.floor(share * n + 0.5))]] = True
    episodes = [
        ep
        if keep or not ep.events
        else Episode(ep.series, labels=ep.labels, times=ep.times, name=ep.name, counts=ep.counts)
        for ep, keep in zip(dataset, chosen, strict=True)
    ]
    return type(dataset)(
        episodes, dim_names=dataset.dim_names, rate=dataset.rate, groups=dataset.groups
    )


def _run_fold(
    factory: Callable[..., Any],
    params: Mapping[str, Any],
    dataset: Any,
    train: np.ndarray,
    test: np.ndarray,
    index: int,
    n_folds: int,
    stamped: tuple[float, int] | None = None,
) -> tuple[FoldResult, dict[str, Any]]:
    """Fit on ``train``, time it, score on ``test`` (runs in a worker too).

    ``stamped``: the share of the training episodes whose event times ``fit``
    gets and the seed of their draw (:func:`keep_stamps`); the others train
    on their labels alone.
    """
    where = f"fold {index + 1}/{n_folds}"
    train_ds = dataset.subset(train)
    test_ds = dataset.subset(test)
    det = factory(**params)
    used = det.get_params() if hasattr(det, "get_params") else dict(params)
    if stamped is not None:  # a share of the training episodes keeps its times
        train_ds = keep_stamps(train_ds, stamped[0], (stamped[1], index))
    t0 = time.perf_counter()
    # the training folds' event times go to fit only where it learns from them
    reads = params.get("supervision") in ("timestamps", "auto")
    times = {"events": train_ds.events} if reads else {}
    try:
        if needs_dataset(used):  # tuning scores by event times; seconds need the rate
            det.fit(train_ds)
        else:
            det.fit(train_ds.series, train_ds.label_counts, **times)
    except (MtsError, ValueError) as exc:
        raise _with_context(exc, where) from exc
    fit_seconds = time.perf_counter() - t0
    evaluation = _score(det, test_ds)  # the whole data set was checked once
    sigma = getattr(det, "sigma_min_", None)
    if sigma is not None:
        sigma = tuple(float(v) for v in sigma) if isinstance(sigma, tuple) else float(sigma)
    fold = FoldResult(
        index=index,
        train=tuple(int(i) for i in train),
        test=tuple(int(i) for i in test),
        fit_seconds=float(fit_seconds),
        n_candidates=int(det.n_candidates_),
        sigma_min=sigma,
        evaluation=evaluation,
        tuned=getattr(det, "tuned_params_", None),
    )
    return fold, used


@dataclass(frozen=True)
class FoldRunner:
    """How :func:`cross_validate` fits its folds: which detector, in how many processes.

    Attributes
    ----------
    detector_factory : callable, optional
        Builds a detector from ``**params``; default
        :class:`~mtshapelets.ShapeletEventDetector`.  Must be picklable for
        ``n_jobs > 1``.
    n_jobs : int, optional
        Folds run in parallel in this many worker processes (joblib, ``-1``:
        one per core); ``None`` or 1 runs them here, one after another.
        Results are the same for any value; only ``fit_seconds`` reflect the
        load.

    Raises
    ------
    ValueError
        If ``n_jobs`` is not None, -1 or a positive integer.

    Examples
    --------
    >>> FoldRunner(n_jobs=2).n_jobs
    2
    """

    detector_factory: Callable[..., Any] | None = None
    n_jobs: int | None = None

    def __post_init__(self) -> None:
        n_jobs = self.n_jobs
        if n_jobs is not None and (
            isinstance(n_jobs, bool) or not isinstance(n_jobs, int) or n_jobs == 0 or n_jobs < -1
        ):
            raise ValueError(f"n_jobs must be None, -1 or a positive integer, got {n_jobs!r}")


def cross_validate(  # noqa: PLR0913 - the keyword options of one evaluation
    dataset: Any,
    params: Mapping[str, Any] | None = None,
    *,
    folds: int | None = None,
    train_fraction: float | None = None,
    seed: int = 0,
    min_class_episodes: int = 3,
    progress: Callable[[str], None] | None = None,
    runner: FoldRunner | None = None,
    groups: Sequence[Hashable] | None = None,
    stamped: float | None = None,
    stamped_seed: int = 0,
) -> CrossValidationResult:
    """Evaluate event detection with k-fold cross-validation or one train fraction.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times.
    params : mapping, optional
        Parameters of the detector (``sl_max``, ``d_max``, ...); missing ones
        take the detector's defaults.
    folds : int, optional
        Number of folds ``K >= 2`` over shuffled episodes (default 10 when
        ``train_fraction`` is not given).
    train_fraction : float, optional
        Instead of folds, one split with this share of episodes for training
        (Table II uses 0.1 and 0.9), see :func:`train_test_indices`.
    seed : int, default 0
        Seed of the shuffle.
    min_class_episodes : int, default 3
        With ``train_fraction``: each class is in at least this many training
        episodes (or all of its episodes, if it has fewer).
    progress : callable, optional
        Called with one line of text after each fold (the CLI prints it on
        stderr); the library never prints.
    runner : FoldRunner, optional
        The detector factory and the number of worker processes (default:
        :class:`~mtshapelets.ShapeletEventDetector`, folds one after another).
    groups : sequence of hashable, optional
        The group (recording) of each episode: every group lands in one fold,
        each class spread over the folds as far as the groups allow
        (:func:`~mtshapelets.evaluation.group_kfold_indices`); ``tune``'s inner
        folds keep them together too.  ``None``: ``dataset.groups``.  Without
        any, a :class:`~mtshapelets.evaluation.splits.SharedSamplesWarning`
        says when episodes of different folds share a run of identical
        samples (:func:`~mtshapelets.evaluation.splits.shared_runs`).
    stamped : float, optional
        Train on the event times of this share of each training fold only
        (drawn per fold with ``default_rng((stamped_seed, fold))``,
        :func:`keep_stamps`); the other training episodes keep their labels.
        For ``supervision="auto"``: what a few time stamps buy.
    stamped_seed : int, default 0
        Seed of the draw of ``stamped``.

    Returns
    -------
    CrossValidationResult
        Fold-wise fit times and candidate counts, and per-class counts summed
        over all folds' test episodes.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> rng = np.random.default_rng(0)
    >>> def episode(i):
    ...     x = rng.normal(0, 0.05, size=(80, 2))
    ...     if i % 2:
    ...         x[30:42, 1] += 5 * np.hanning(12)
    ...     return Episode(x, events={"bump": [36]} if i % 2 else {})
    >>> ds = Dataset([episode(i) for i in range(12)], dim_names=("x", "z"))
    >>> cv = cross_validate(ds, {"sl_max": 12, "n_lengths": 1, "w_ext": 5}, folds=2)
    >>> len(cv.fit_seconds), cv.split, cv.classes["bump"].recall
    (2, {'folds': 2, 'seed': 0}, 1.0)
    >>> cv.classes["bump"].delta_time_s <= 3 / ds.rate  # within 3 samples
    True
    >>> print(cv.table(caption=False).splitlines()[0])
    label    number   prec  recall  Δ time [s]
    """
    if folds is not None and train_fraction is not None:
        raise ValueError("give either folds or train_fraction, not both")
    check_event_times(dataset)
    n = len(dataset)
    if groups is not None:
        dataset = dataset.with_groups(groups)  # checked: one group per episode
    groups = dataset.groups
    if train_fraction is not None:
        if groups is not None:
            raise ValueError(
                "train_fraction with groups: a grouped split is k-fold only; give folds "
                "(or leave the groups out)"
            )
        train, test = train_test_indices(
            dataset.labels, train_fraction, seed, min_class_episodes=min_class_episodes
        )
        splits = [(train, test)]
        split: dict[str, Any] = {"train_fraction": float(train_fraction), "seed": int(seed)}
    else:
        k = 10 if folds is None else folds
        if groups is None:
            splits = kfold_indices(n, k, seed)
        else:
            splits = group_kfold_indices(dataset.labels, groups, k, seed)
        split = {"folds": int(k), "seed": int(seed)}
        if groups is not None:
            split["groups"] = len(set(groups))
    share = None if stamped is None else (float(stamped), int(stamped_seed))
    if share is not None:
        split["stamped"] = share[0]
    if groups is None:
        _warn_leaks(dataset, splits)
    runner = FoldRunner() if runner is None else runner
    n_jobs = runner.n_jobs
    factory = runner.detector_factory
    if factory is None:
        factory = _default_factory()
    params = dict(params or {})
    n_folds = len(splits)
    tasks = [
        (factory, params, dataset, tr, te, i, n_folds, share) for i, (tr, te) in enumerate(splits)
    ]
    if n_jobs is None or n_jobs == 1 or n_folds == 1:
        outputs: Any = (_run_fold(*t) for t in tasks)
    else:
        try:
            from joblib import Parallel, delayed
        except ImportError:  # pragma: no cover - joblib ships with the sweep extra
            raise ImportError(
                f"n_jobs={n_jobs} runs folds in parallel and needs joblib: "
                "pip install 'mtshapelets[sweep]' (or use n_jobs=None)"
            ) from None
        outputs = Parallel(n_jobs=n_jobs, backend="loky", return_as="generator")(
            delayed(_run_fold)(*t) for t in tasks
        )
    results: list[FoldResult] = []
    used: dict[str, Any] | None = None
    for fold, fold_params in outputs:
        results.append(fold)
        used = used or fold_params
        if progress is not None:
            ev = fold.evaluation
            progress(
                f"fold {fold.index + 1}/{n_folds}: fit {fold.fit_seconds:.2f} s, "
                f"{fold.n_candidates} candidates, {len(fold.train)} train / "
                f"{len(fold.test)} test episodes, avg prec {_fmt(ev.average['precision'])} "
                f"recall {_fmt(ev.average['recall'])}"
                + (f", tuned {_tuned_text(fold.tuned)}" if fold.tuned else "")
            )
    assert used is not None  # there is always at least one fold
    clean = {k: _json_value(v) for k, v in used.items() if _shown(k, v)}
    return CrossValidationResult(params=clean, split=split, folds=tuple(results))


def _warn_leaks(dataset: Any, splits: Sequence[tuple[np.ndarray, np.ndarray]]) -> None:
    """Warn if episodes tested in different folds share a run of identical samples."""
    leaks = split_leaks(dataset.series, splits)
    if not leaks:
        return
    a, b = leaks[0]
    more = f" (and {len(leaks) - 1} more pairs)" if len(leaks) > 1 else ""
    warnings.warn(
        f"{_episode_label(dataset, a)} and {_episode_label(dataset, b)}{more} share a run of "
        "identical samples but are in different folds: they look cut from one recording, "
        "so test samples were trained on; give each episode its recording as groups "
        "(cross_validate(groups=...), db.csv column group, evaluate --group-by group)",
        SharedSamplesWarning,
        stacklevel=3,
    )


def _episode_label(dataset: Any, i: int) -> str:
    name = dataset[i].name
    return f"episode {i}" + (f" ({name})" if name else "")


def _tuned_text(values: Mapping[str, Any]) -> str:
    return " ".join(f"{k}={v}" for k, v in values.items())


def _fmt(x: float) -> str:
    return "n/a" if np.isnan(x) else f"{x:.3f}"


def _estimated_range(used: Sequence[float | tuple[float, ...]]) -> str:
    """``0.31..0.35`` over folds; one floor per channel: ``per channel 0.3..0.31, 0.02``."""

    def span(values: Sequence[float]) -> str:
        lo, hi = f"{min(values):.3g}", f"{max(values):.3g}"
        return lo + (f"..{hi}" if hi != lo else "")

    if isinstance(used[0], tuple):
        per = [span([u[d] for u in used]) for d in range(len(used[0]))]  # type: ignore[index]
        return "per channel " + ", ".join(per)
    return span(used)  # type: ignore[arg-type]
