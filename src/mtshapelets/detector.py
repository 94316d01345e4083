"""The estimator: learns one shapelet per event class (Alg. 1-3) and detects (Alg. 4).

:class:`ShapeletEventDetector` holds the hyperparameters, checks its input
and delegates: the search to :mod:`mtshapelets._search`, detection to
:mod:`mtshapelets.detection`, persistence to :mod:`mtshapelets.model_io`.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterable, Sequence
from os import PathLike
from typing import Any

import numpy as np

from mtshapelets import model_io
from mtshapelets._bank import SeriesBank, check_metric, check_sigma_min
from mtshapelets._estimator import ParamsMixin, check_is_fitted, numba_threads
from mtshapelets._search import (
    MatchRule,
    SearchParams,
    candidate_lengths,
    dimension_subsets,
    match_counts,
    probe_stages,
    resolve_sigma_min,
    search,
)
from mtshapelets._validation import TrainingData, check_int, check_series
from mtshapelets.candidates import PRUNING
from mtshapelets.dataset import Dataset
from mtshapelets.detection import RULES, apply_cap, detect_shapelet, merge_gap, minima_order
from mtshapelets.errors import DataError
from mtshapelets.shapelet import Event
from mtshapelets.streaming import StreamingDetector

__all__ = ["ShapeletEventDetector", "candidate_lengths", "dimension_subsets", "probe_stages"]

#: the learners: their selection, detection rule and count cap
METHODS = {
    "paper": {"selection": "gain", "detection": "minima", "count_cap": False},
    "default": {"selection": "count", "detection": "excursion", "count_cap": True},
}
SELECTIONS = ("gain", "count")


class ShapeletEventDetector(ParamsMixin):
    """Learn one multidimensional shapelet and threshold per event class.

    Binary relevance (one classifier per class), exhaustive over every
    non-empty dimension subset and the candidate lengths, with the candidate
    pruning of Alg. 5-6 (Stelter, Bartels and Beetz, RA-L 2017).

    Parameters
    ----------
    sl_max : int, default 50
        Longest candidate length in samples.
    n_lengths : int, default 3
        ``N_max``: lengths ``floor(sl_max * i / n_lengths)``, ``i = 1..n_lengths``.
    d_max : float, default 0.5
        Cluster radius of Alg. 6 (BMD units).
    sigma_min : float or None, default None
        Smallest std divided out by the z-normalisation (Eq. 2).  ``None``
        estimates it in :meth:`fit` as the largest std of any window of the
        shortest candidate length in the training episodes whose label set is
        empty.
    w_ext : int, default 25
        Order (samples on each side) of the relative extrema of Alg. 5.
    pruning : {"both", "extrema", "cluster", "none"}, default "both"
        Which candidate pruning steps run.
    metric : {"manhattan", "euclidean"}, default "manhattan"
        Distance of Eq. 1.
    minima_window : float, default 0.5
        Relative-minimum order in detection as a fraction of the shapelet
        length: ``order = max(1, floor(minima_window * len(s)))`` (0.5: the
        original code's ``len(s) // 2``; 1.0: ``len(s)``).
    tie_density : {"positive", "negative"}, default "positive"
        Density at ``delta`` that breaks ties of information gain: ``f_c``
        (the paper) or ``f̄_c`` (the original code).
    n_jobs : int or None, default None
        Threads for the kernels (``None``/``-1``: all).  Results do not depend
        on it.
    method : {"default", "paper"}, default "default"
        ``"paper"``: the paper's learner exactly (highest information gain,
        relative-minimum detection, no cap).  ``"default"``: the rules below
        chosen by measurement (``docs/decisions/learner-rules.md``).  The
        next three parameters override the method's choice when not ``None``.
    selection : {"gain", "count"} or None, default None
        ``"gain"``: the candidate of highest information gain.  ``"count"``:
        among the candidates within ``gain_slack`` bits of the highest gain
        (at most ``pool_size``), the one whose matches in the training
        episodes best fit one per episode with the class and none elsewhere
        (event F1 over the training episodes).
    detection : {"minima", "excursion"} or None, default None
        ``"minima"``: Alg. 4's relative minima.  ``"excursion"``: one event
        per excursion of the distance profile below ``delta``, excursions
        closer than ``merge_window`` shapelet lengths merged, at the
        excursion's smallest distance.
    count_cap : bool or None, default None
        Keep at most as many events of a class per series as its shapelet
        matched in any training episode of the class (``count_caps_``).
    merge_window : float, default 0.5
        Gap bridged by the excursion rule as a fraction of the shapelet
        length (0: every raw run is its own event).
    gain_slack : float, default 0.05
        Near-tie margin (bits of information gain) of ``selection="count"``.
    pool_size : int, default 64
        Most near-ties per class that ``selection="count"`` compares.

    Attributes
    ----------
    shapelets_ : dict of str to Shapelet
        The learned shapelet of every class.
    classes_ : tuple of str
        Classes in the order of :meth:`transform`'s columns.
    sigma_min_ : float
        The ``sigma_min`` used (given or estimated).
    n_dims_ : int
        Number of dimensions of the training series.
    rate_ : float or None
        Sampling rate given to :meth:`fit` (Hz), if any.
    dim_names_ : tuple of str or None
        Dimension names given to :meth:`fit`, if any.
    lengths_ : tuple of int
        Candidate lengths.
    n_candidates_ : int
        Candidates that reached Alg. 2 (BMD features), over all classes.
    n_windows_ : int
        Candidates there would be without any pruning.
    fit_seconds_ : float
        Wall time of the last :meth:`fit`.
    count_caps_ : dict of str to int
        Per class, the most events one series may give (empty without
        ``count_cap``).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> bump = np.hanning(12) * 5
    >>> def episode(with_bump):
    ...     x = rng.normal(0, 0.05, size=(80, 2))
    ...     if with_bump:
    ...         x[30:42, 1] += bump
    ...     return x
    >>> series = [episode(i % 2 == 0) for i in range(12)]
    >>> labels = [{"bump"} if i % 2 == 0 else set() for i in range(12)]
    >>> det = ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5).fit(series, labels)
    >>> [(e.label, abs(e.index - 36) <= 6) for e in det.detect(series[0])]  # bump centre: 36
    [('bump', True)]
    >>> det.predict(series[:2])
    [frozenset({'bump'}), frozenset()]
    """

    def __init__(
        self,
        sl_max: int = 50,
        n_lengths: int = 3,
        d_max: float = 0.5,
        sigma_min: float | None = None,
        w_ext: int = 25,
        pruning: str = "both",
        metric: str = "manhattan",
        minima_window: float = 0.5,
        tie_density: str = "positive",
        n_jobs: int | None = None,
        method: str = "default",
        selection: str | None = None,
        detection: str | None = None,
        count_cap: bool | None = None,
        merge_window: float = 0.5,
        gain_slack: float = 0.05,
        pool_size: int = 64,
    ) -> None:
        self.sl_max = sl_max
        self.n_lengths = n_lengths
        self.d_max = d_max
        self.sigma_min = sigma_min
        self.w_ext = w_ext
        self.pruning = pruning
        self.metric = metric
        self.minima_window = minima_window
        self.tie_density = tie_density
        self.n_jobs = n_jobs
        self.method = method
        self.selection = selection
        self.detection = detection
        self.count_cap = count_cap
        self.merge_window = merge_window
        self.gain_slack = gain_slack
        self.pool_size = pool_size

    # ------------------------------------------------------------------ checks
    def _validate_params(self) -> None:
        check_int("sl_max", self.sl_max, 1)
        check_int("n_lengths", self.n_lengths, 1)
        check_int("w_ext", self.w_ext, 1)
        try:
            d_max = float(self.d_max)
        except (TypeError, ValueError):
            d_max = float("nan")
        if not np.isfinite(d_max) or d_max < 0:
            raise ValueError(f"d_max must be a finite number >= 0, got {self.d_max!r}")
        if self.sigma_min is not None:
            check_sigma_min(self.sigma_min)
        if self.pruning not in PRUNING:
            raise ValueError(f"pruning must be one of {tuple(PRUNING)}, got {self.pruning!r}")
        check_metric(self.metric)
        try:
            minima_order(1, float(self.minima_window))
        except (TypeError, ValueError):
            raise ValueError(
                f"minima_window must be a positive number, got {self.minima_window!r}"
            ) from None
        if self.tie_density not in ("positive", "negative"):
            raise ValueError(
                f"tie_density must be 'positive' or 'negative', got {self.tie_density!r}"
            )
        if self.n_jobs is not None and (
            isinstance(self.n_jobs, bool) or not isinstance(self.n_jobs, int) or self.n_jobs == 0
        ):
            raise ValueError(f"n_jobs must be None or a non-zero integer, got {self.n_jobs!r}")
        self._validate_rules()

    def _validate_rules(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {tuple(METHODS)}, got {self.method!r}")
        if self.selection is not None and self.selection not in SELECTIONS:
            raise ValueError(
                f"selection must be None or one of {SELECTIONS}, got {self.selection!r}"
            )
        if self.detection is not None and self.detection not in RULES:
            raise ValueError(f"detection must be None or one of {RULES}, got {self.detection!r}")
        if self.count_cap is not None and not isinstance(self.count_cap, bool):
            raise ValueError(f"count_cap must be None, True or False, got {self.count_cap!r}")
        try:
            merge_gap(1, float(self.merge_window))
        except (TypeError, ValueError):
            raise ValueError(
                f"merge_window must be a number >= 0, got {self.merge_window!r}"
            ) from None
        slack = self.gain_slack
        if isinstance(slack, bool) or not isinstance(slack, int | float) or not slack >= 0:
            raise ValueError(f"gain_slack must be a number >= 0 (bits), got {slack!r}")
        if not np.isfinite(slack):
            raise ValueError(f"gain_slack must be finite, got {slack!r}")
        check_int("pool_size", self.pool_size, 1)

    def rules(self) -> dict[str, Any]:
        """Return the selection, detection rule and count cap in force (method, then overrides).

        Examples
        --------
        >>> ShapeletEventDetector(method="paper").rules()
        {'selection': 'gain', 'detection': 'minima', 'count_cap': False}
        >>> ShapeletEventDetector(method="paper", count_cap=True).rules()["count_cap"]
        True
        """
        self._validate_rules()
        out = dict(METHODS[self.method])
        for key in out:
            value = getattr(self, key)
            if value is not None:
                out[key] = value
        return out

    def _match_rule(self, rules: dict[str, Any]) -> MatchRule:
        return MatchRule(rules["detection"], float(self.minima_window), float(self.merge_window))

    def _check_fitted(self) -> None:
        check_is_fitted(self, "shapelets_")

    # -------------------------------------------------------------------- fit
    def fit(
        self,
        series_list: Sequence[np.ndarray],
        labels: Sequence[Iterable[str]] | None = None,
        *,
        rate: float | None = None,
        dim_names: Sequence[str] | None = None,
        progress: Callable[[str], None] | None = None,
    ) -> ShapeletEventDetector:
        """Learn a shapelet for every class that occurs in ``labels``.

        Parameters
        ----------
        series_list : sequence of arrays of shape (n_i, D), or Dataset
            Training episodes.  A :class:`~mtshapelets.Dataset` brings its
            own labels, rate and dimension names.
        labels : sequence of iterables of str
            The classes that occurred in each episode (no times needed);
            optional only when ``series_list`` is a Dataset.
        rate : float, optional
            Sampling rate of the series in Hz; stored (``rate_``) so that
            tools can turn sample indices into seconds.
        dim_names : sequence of str, optional
            Names of the dimensions, stored as ``dim_names_``.
        progress : callable, optional
            Called with a short message after each (dimensions, length) step
            (with clustering and 30 or more series: once when its candidates are
            ready, ``step k/n``, and once when they are scored, ``scored k/n``).

        Returns
        -------
        self
        """
        t0 = time.perf_counter()
        self._validate_params()
        data = TrainingData.check(series_list, labels, rate, dim_names)
        lengths = candidate_lengths(int(self.sl_max), int(self.n_lengths))
        longest = max(s.shape[0] for s in data.series)
        if longest < lengths[0]:
            raise DataError(
                f"every episode is shorter than the shortest shapelet: longest episode has "
                f"{longest} samples, shortest candidate length is {lengths[0]}"
            )
        given = None if self.sigma_min is None else check_sigma_min(self.sigma_min)
        sigma_min = resolve_sigma_min(given, data.series, data.label_sets, lengths[0])
        rules = self.rules()
        params = SearchParams(
            lengths=lengths,
            d_max=float(self.d_max),
            w_ext=int(self.w_ext),
            pruning=self.pruning,
            euclid=self.metric == "euclidean",
            dens_neg=self.tie_density == "negative",
        )
        if rules["selection"] == "count":
            params = dataclasses.replace(
                params,
                selection="count",
                gain_slack=float(self.gain_slack),
                pool_size=int(self.pool_size),
                match_rule=self._match_rule(rules),
            )
        with numba_threads(self.n_jobs):
            bank = SeriesBank(data.series, sigma_min)
            found = search(bank, data.label_sets, data.classes, params, progress)
            caps = {}
            if rules["count_cap"]:
                caps = self._caps(bank, data.label_sets, found, rules)
        if not found.shapelets:
            raise DataError(
                "no class could be learned: every episode with a label is shorter than "
                f"the shortest candidate length {lengths[0]}"
            )
        self.classes_ = tuple(found.shapelets)
        self.unlearned_classes_ = found.missing
        self.shapelets_ = dict(found.shapelets)
        self.sigma_min_ = float(sigma_min)
        self.n_dims_ = int(data.n_dims)
        self.rate_ = data.rate
        self.dim_names_ = data.dim_names
        self.lengths_ = lengths
        self.n_candidates_ = found.n_candidates
        self.n_windows_ = found.n_windows
        self.n_train_ = len(data.series)
        self.class_counts_ = found.class_counts
        self.count_caps_ = caps
        self.fit_seconds_ = time.perf_counter() - t0
        return self

    def _caps(self, bank, label_sets, found, rules) -> dict[str, int]:
        """Return the most matches of each class's shapelet in one training episode of the class."""
        caps = {}
        euclid = self.metric == "euclidean"
        for c, shp in found.shapelets.items():
            counts = found.counts.get(c)
            if counts is None:
                counts = match_counts(bank, [shp], self._match_rule(rules), euclid)[0]
            pos = np.array([c in lab for lab in label_sets])
            caps[c] = max(1, int(counts[pos].max()))
        return caps

    def _caps_in_force(self, rules: dict[str, Any]) -> dict[str, int]:
        """Return the fitted caps when the count cap is on (else none)."""
        return getattr(self, "count_caps_", {}) if rules["count_cap"] else {}

    # -------------------------------------------------------------- inference
    def _check_input(self, series: object, where: str = "series") -> np.ndarray:
        arr = check_series(series, where)
        if arr.shape[1] != self.n_dims_:
            raise DataError(
                f"{where}: has {arr.shape[1]} dimensions, the model was fitted on {self.n_dims_}"
            )
        return arr

    def detect(self, series: np.ndarray) -> list[Event]:
        """Every event of every class in one series (Alg. 4), sorted by index then label.

        Parameters
        ----------
        series : array of shape (n, D)

        Returns
        -------
        list of Event
        """
        self._check_fitted()
        t = self._check_input(series)
        events: list[Event] = []
        rules = self.rules()
        rule = rules["detection"]
        caps = self._caps_in_force(rules)
        for c in self.classes_:
            found = detect_shapelet(
                self.shapelets_[c],
                t,
                self.sigma_min_,
                self.metric,
                float(self.minima_window),
                rule=rule,
                merge_window=float(self.merge_window),
            )
            events.extend(apply_cap(found, caps.get(c)))
        events.sort(key=lambda e: (e.index, e.label))
        return events

    def transform(self, series_list: Sequence[np.ndarray]) -> np.ndarray:
        """BMD of every class's shapelet to every series: shape ``(N, n_classes)``.

        Columns follow :attr:`classes_`.  A series shorter than a shapelet
        gets ``+inf`` in that column.
        """
        self._check_fitted()
        if isinstance(series_list, Dataset):
            series_list = series_list.series
        series = [self._check_input(s, f"series {i}") for i, s in enumerate(series_list)]
        out = np.empty((len(series), len(self.classes_)))
        if not series:
            return out
        euclid = self.metric == "euclidean"
        with numba_threads(self.n_jobs):
            bank = SeriesBank(series, self.sigma_min_)
            for k, c in enumerate(self.classes_):
                s = self.shapelets_[c]
                q = np.ascontiguousarray(s.values.T[None])
                out[:, k] = bank.bmd(q, np.array(s.dims, dtype=np.int64), euclid)[0]
        return out

    def predict(self, series_list: Sequence[np.ndarray]) -> list[frozenset[str]]:
        """Label set of each series: the classes whose BMD is below their ``delta``."""
        feats = self.transform(series_list)
        deltas = np.array([self.shapelets_[c].delta for c in self.classes_])
        return [
            frozenset(c for c, hit in zip(self.classes_, row < deltas, strict=True) if hit)
            for row in feats
        ]

    def stream(self):
        """Return a :class:`~mtshapelets.StreamingDetector` running this model online."""
        self._check_fitted()
        rules = self.rules()
        caps = self._caps_in_force(rules)
        return StreamingDetector(
            [self.shapelets_[c] for c in self.classes_],
            sigma_min=self.sigma_min_,
            metric=self.metric,
            minima_window=float(self.minima_window),
            n_dims=self.n_dims_,
            rule=rules["detection"],
            merge_window=float(self.merge_window),
            count_caps=[caps.get(c) for c in self.classes_],
        )

    # ------------------------------------------------------------ persistence
    def to_dict(self) -> dict[str, Any]:
        """Return the fitted model as a JSON-ready dict (see :mod:`mtshapelets.model_io`)."""
        self._check_fitted()
        return model_io.model_to_dict(self)

    def save(self, path: str | PathLike[str]) -> None:
        """Write the fitted model as one JSON file (atomically)."""
        self._check_fitted()
        model_io.save_model(self, path)

    @classmethod
    def load(cls, path: str | PathLike[str]) -> ShapeletEventDetector:
        """Read a model written by :meth:`save`; malformed files raise ModelError."""
        return model_io.load_model(path, cls)
