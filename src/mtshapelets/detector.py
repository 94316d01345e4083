"""The estimator: learns one shapelet per event class (Alg. 1-3) and detects (Alg. 4).

:class:`ShapeletEventDetector` holds the hyperparameters and delegates:
learning to :func:`mtshapelets.learning.pipeline.fit` (the learner's stages,
in order), detection to :mod:`mtshapelets.detection`, online detection to
:mod:`mtshapelets.streaming`, persistence to :mod:`mtshapelets.model_io`.
The functions at the end of this module apply the fitted model's rules
(count caps, unions of a class's shapelets) to new series.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from os import PathLike
from typing import Any

import numpy as np

from mtshapelets import model_io
from mtshapelets._bank import SeriesBank
from mtshapelets._estimator import ParamsMixin, check_is_fitted, numba_threads
from mtshapelets._params import validate_params
from mtshapelets.dataset import Dataset
from mtshapelets.detection import (
    apply_cap,
    class_shapelets,
    detect_how,
    detect_shapelet,
    union_events,
    union_gap,
    unions,
)
from mtshapelets.errors import DataError
from mtshapelets.learning import pipeline
from mtshapelets.learning.checks import check_series, refuse_ndarray_3d
from mtshapelets.learning.distances import probe_stages
from mtshapelets.learning.lengths import candidate_lengths, dimension_subsets
from mtshapelets.learning.rules import rules
from mtshapelets.shapelet import Event
from mtshapelets.streaming import StreamingDetector, StreamRules

__all__ = ["ShapeletEventDetector", "candidate_lengths", "dimension_subsets", "probe_stages"]


class ShapeletEventDetector(ParamsMixin):
    """Learn one multidimensional shapelet and threshold per event class.

    Binary relevance (one classifier per class), exhaustive over every
    non-empty dimension subset and the candidate lengths, with the candidate
    pruning of Alg. 5-6 (Stelter, Bartels and Beetz, RA-L 2017).

    The parameters come in four groups (``docs/formats.md`` lists them alike):

    * **the paper's**: ``sl_max``, ``n_lengths``, ``d_max``, ``sigma_min``,
      ``w_ext``, ``pruning``, ``metric``, ``minima_window``, ``tie_density``,
      and ``max_subset_size``, a limit on its exhaustive subset search;
    * **the default learner's rules**, overrides of the method's: ``method``,
      ``selection``, ``detection``, ``count_cap``, ``merge_window``,
      ``gain_slack``, ``pool_size``, ``max_shapelets``;
    * **supervision and tuning**: ``supervision``, ``tune``, ``tune_folds``;
    * **execution**: ``n_jobs``.

    Parameters
    ----------
    sl_max : int or str, default 50
        Longest candidate length in samples, or in seconds (``"2.0s"``: times
        the data's rate, rounded).
    n_lengths : int, default 3
        ``N_max``: lengths ``floor(sl_max * i / n_lengths)``, ``i = 1..n_lengths``.
    d_max : float or None, default None
        Cluster radius of Alg. 6 (BMD units); None: the method's (paper 0.5, default 0.3).
    sigma_min : float, sequence of float, "per-channel" or None, default None
        Smallest std divided out by the z-normalisation (Eq. 2).  ``None``: the
        largest window std (shortest length) in the training episodes without
        labels.  A sequence: one floor ``s_d`` per channel, ``(x - mean) /
        max(std, s_d)`` (N and N·m).  ``"per-channel"``: per channel, the median
        over those episodes of each one's largest window std.
    w_ext : int or str, default 25
        Order (samples on each side, or seconds ``"1s"``) of the extrema of Alg. 5.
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
    max_subset_size : int or None, default None
        Search only dimension subsets of at most this many dimensions.
        ``None``: every non-empty subset, refused above 12 dimensions (the
        count grows as ``2^D``).
    method : {"default", "paper"}, default "default"
        The paper's learner exactly, or the rules kept by measurement (:meth:`rules`).
    selection : {"gain", "count", "nearest"} or None, default None
        Override the method's selection (count / nearest: near-ties by counts / nearest class).
    detection : {"minima", "excursion"} or None, default None
        Override the method's detection (excursion: one event per below-``delta`` run).
    count_cap : bool or None, default None
        Override the method's per-series cap (the most matches of a training episode).
    merge_window : float, default 0.5
        Gap the excursion rule bridges, as a fraction of ``len(s)``.
    gain_slack : float, default 0.05
        Near-tie margin (bits of information gain) of the count and nearest selections.
    pool_size : int, default 64
        Most near-ties per class that the count and nearest selections compare.
    max_shapelets : int or None, default None
        Override the method's most shapelets per class (further ones cover what the first misses).
    supervision : {"presence", "timestamps", "auto"}, default "presence"
        Learn from label sets (and the counts of label multisets), from the
        event times too, or from what each episode carries: its times where it
        has them, presence elsewhere (:mod:`mtshapelets.learning.timestamps`).
    tune : True, "auto", dict or None, default None
        Pick pruning/length parameters by inner CV on the training Dataset (event
        F1), then refit; ``"auto"``: d_max 0.5/0.3 x w_ext 1s/0.6s; a dict:
        ``{param: [values]}`` (``README.md``, ``docs/decisions/tuning.md``).
    tune_folds : int, default 3
        Inner folds of ``tune``.
    n_jobs : int or None, default None
        Threads for the kernels (``None``/``-1``: all).  Results do not depend
        on it.

    Attributes
    ----------
    shapelets_ : dict of str to Shapelet
        The learned (first) shapelet of every class.
    classes_ : tuple of str
        Classes in the order of :meth:`transform`'s columns.
    sigma_min_ : float or tuple of float
        The ``sigma_min`` used (given or estimated; a tuple: one per channel).
    n_dims_ : int
        Number of dimensions of the training series.
    rate_, dim_names_ : float or None, tuple of str or None
        Sampling rate (Hz) and dimension names given to :meth:`fit`, if any.
    lengths_ : tuple of int
        Candidate lengths.
    n_candidates_, n_windows_ : int
        Candidates that reached Alg. 2 (BMD features), and there would be unpruned.
    fit_seconds_ : float
        Wall time of the last :meth:`fit`.
    tuned_params_, tune_scores_ : dict, list of dict, or None
        With ``tune``: the chosen grid values, and each point's F1/precision/recall.
    count_caps_ : dict of str to int
        Per class, the most events one series may give (empty: no cap).
    more_shapelets_ : dict of str to tuple of Shapelet
        Per class with several (``max_shapelets``), its further shapelets; events: the union.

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

    # scikit-learn: every hyperparameter is an explicit keyword of __init__
    def __init__(  # noqa: PLR0913
        self,
        *,
        sl_max: int = 50,
        n_lengths: int = 3,
        d_max: float | None = None,
        sigma_min: float | Sequence[float] | str | None = None,
        w_ext: int = 25,
        pruning: str = "both",
        metric: str = "manhattan",
        minima_window: float = 0.5,
        tie_density: str = "positive",
        n_jobs: int | None = None,
        max_subset_size: int | None = None,
        tune: bool | str | dict | None = None,
        tune_folds: int = 3,
        method: str = "default",
        selection: str | None = None,
        detection: str | None = None,
        count_cap: bool | None = None,
        merge_window: float = 0.5,
        gain_slack: float = 0.05,
        pool_size: int = 64,
        supervision: str = "presence",
        max_shapelets: int | None = None,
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
        self.max_subset_size = max_subset_size
        self.tune = tune
        self.tune_folds = tune_folds
        self.method = method
        self.selection = selection
        self.detection = detection
        self.count_cap = count_cap
        self.merge_window = merge_window
        self.gain_slack = gain_slack
        self.pool_size = pool_size
        self.supervision = supervision
        self.max_shapelets = max_shapelets

    # ------------------------------------------------------------------ checks
    def _validate_params(self) -> None:
        validate_params(self.get_params())

    def rules(self) -> dict[str, Any]:
        """Return the rules in force: selection, detection, count cap, shapelets, d_max.

        >>> ShapeletEventDetector(method="paper", count_cap=True).rules()["count_cap"]
        True
        """
        self._validate_params()
        return rules(self.get_params())

    # -------------------------------------------------------------------- fit
    def fit(
        self,
        series_list: Sequence[np.ndarray],
        labels: Sequence[Iterable[str]] | None = None,
        *,
        rate: float | None = None,
        dim_names: Sequence[str] | None = None,
        progress: Callable[[str], None] | None = None,
        events: Sequence[Mapping[str, Iterable[int]]] | None = None,
    ) -> ShapeletEventDetector:
        """Learn a shapelet for every class that occurs in ``labels``.

        Parameters
        ----------
        series_list : sequence of arrays of shape (n_i, D), or Dataset
            Training episodes (a :class:`~mtshapelets.Dataset` brings labels, rate, names).
        labels : sequence of iterables of str
            The classes of each episode (no times needed); optional for a Dataset.
            A mapping ``{label: count}`` or a list with repeats also says how
            often each class occurred (a label multiset: sets the count cap).
        rate : float, optional
            Sampling rate in Hz, stored (``rate_``) to turn sample indices into seconds.
        dim_names : sequence of str, optional
            Names of the dimensions, stored as ``dim_names_``.
        progress : callable, optional
            Called with a short message after each (dimensions, length) step
            (with clustering and 30 or more series: once when its candidates are
            ready, ``step k/n``, and once when they are scored, ``scored k/n``).
        events : sequence of mappings label -> sample indices, optional
            Per episode, its event times; read only with ``supervision="timestamps"``
            or ``"auto"`` (default: a Dataset's own events).

        Returns
        -------
        self
        """
        self._validate_params()
        return pipeline.fit(self, series_list, labels, rate, dim_names, progress, events)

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
        check_is_fitted(self, "shapelets_")
        refuse_ndarray_3d(series, "detect")
        return _detect_events(self, self._check_input(series))

    def transform(self, series_list: Sequence[np.ndarray]) -> np.ndarray:
        """BMD of every class's shapelet to every series: shape ``(N, n_classes)``.

        Columns follow :attr:`classes_`.  A series shorter than a shapelet
        gets ``+inf`` in that column.
        """
        check_is_fitted(self, "shapelets_")
        if isinstance(series_list, Dataset):
            series_list = series_list.series
        refuse_ndarray_3d(series_list, "transform")
        series = [self._check_input(s, f"series {i}") for i, s in enumerate(series_list)]
        with numba_threads(self.n_jobs):
            return _transform(self, series)

    def predict(self, series_list: Sequence[np.ndarray]) -> list[frozenset[str]]:
        """Label set of each series: the classes whose BMD is below their ``delta``."""
        refuse_ndarray_3d(series_list, "predict")
        feats = self.transform(series_list)
        deltas = np.array([self.shapelets_[c].delta for c in self.classes_])
        return [
            frozenset(c for c, hit in zip(self.classes_, row < deltas, strict=True) if hit)
            for row in feats
        ]

    def stream(self):
        """Return a :class:`~mtshapelets.StreamingDetector` running this model (cap: causal)."""
        check_is_fitted(self, "shapelets_")
        return _streaming_detector(self)

    # ------------------------------------------------------------ persistence
    def to_dict(self) -> dict[str, Any]:
        """Return the fitted model as a JSON-ready dict (see :mod:`mtshapelets.model_io`)."""
        check_is_fitted(self, "shapelets_")
        return model_io.model_to_dict(self)

    def save(self, path: str | PathLike[str]) -> None:
        """Write the fitted model as one JSON file (atomically)."""
        check_is_fitted(self, "shapelets_")
        model_io.save_model(self, path)

    @classmethod
    def load(cls, path: str | PathLike[str]) -> ShapeletEventDetector:
        """Read a model written by :meth:`save`; malformed files raise ModelError."""
        return model_io.load_model(path, cls)


def _caps_in_force(det: Any, rules_: Mapping[str, Any]) -> dict[str, int]:
    """Return the fitted caps of ``det`` when the count cap is on (else none)."""
    return getattr(det, "count_caps_", {}) if rules_["count_cap"] else {}


def _detect_events(det: Any, t: np.ndarray) -> list[Event]:
    """Return every event of every class of fitted ``det`` in series ``t``, by index then label."""
    params = det.get_params()
    rules_ = rules(params)
    caps = _caps_in_force(det, rules_)
    events: list[Event] = []
    how = detect_how(det, rules_)
    for c in det.classes_:
        shps = class_shapelets(det, c)
        if len(shps) == 1:
            found = detect_shapelet(shps[0], t, **how)
        else:  # the union of the class's shapelets, near-coincident events merged
            found = union_events([detect_shapelet(s, t, **how) for s in shps], union_gap(shps))
        events.extend(apply_cap(found, caps.get(c)))
    events.sort(key=lambda e: (e.index, e.label))
    return events


def _streaming_detector(det: Any) -> StreamingDetector:
    """Return the online detector of fitted ``det`` (the cap's causal counterpart included)."""
    rules_ = rules(det.get_params())
    caps = _caps_in_force(det, rules_)
    shps = [s for c in det.classes_ for s in class_shapelets(det, c)]
    return StreamingDetector(
        shps,
        sigma_min=det.sigma_min_,
        metric=det.metric,
        minima_window=float(det.minima_window),
        n_dims=det.n_dims_,
        rules=StreamRules(
            rules_["detection"],
            float(det.merge_window),
            [caps.get(s.label) for s in shps],
            unions(det) or None,
        ),
    )


def _transform(det: Any, series: list[np.ndarray]) -> np.ndarray:
    """BMD ``(N, n_classes)`` of every class's shapelet of fitted ``det`` to checked ``series``.

    A class with several shapelets gets ``delta_1 * min_i(BMD_i / delta_i)``: below
    its first shapelet's ``delta`` exactly when one of its shapelets matches.
    """
    out = np.empty((len(series), len(det.classes_)))
    if not series:
        return out
    euclid = det.metric == "euclidean"
    bank = SeriesBank(series, det.sigma_min_)
    for k, c in enumerate(det.classes_):
        shps = class_shapelets(det, c)
        for i, s in enumerate(shps):
            q = np.ascontiguousarray(s.values.T[None])
            bmd = bank.bmd(q, np.array(s.dims, dtype=np.int64), euclid)[0]
            if i == 0:
                out[:, k] = bmd
                continue
            scale = shps[0].delta / s.delta if s.delta > 0 else np.inf
            out[:, k] = np.minimum(out[:, k], bmd * scale)
    return out
