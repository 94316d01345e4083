"""The estimator: learns one shapelet per event class (Alg. 1-3) and detects (Alg. 4)."""

from __future__ import annotations

import itertools
import time
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from os import PathLike
from typing import Any

import numpy as np

from mtshapelets._bank import SeriesBank, check_metric, check_sigma_min
from mtshapelets._estimator import ParamsMixin, check_is_fitted, numba_threads
from mtshapelets._kernels import stats as _ks
from mtshapelets._kernels import threshold as _kt
from mtshapelets._kernels import windows as _kw
from mtshapelets.candidates import PRUNING, bank_extrema, class_candidates, cluster_sets
from mtshapelets.dataset import Dataset
from mtshapelets.detection import detect_shapelet, minima_order
from mtshapelets.errors import DataError
from mtshapelets.shapelet import Event, Shapelet

__all__ = ["ShapeletEventDetector", "candidate_lengths", "dimension_subsets", "probe_stages"]

#: candidates per call of the BMD kernel: bounds memory whatever the pruning.
_CHUNK = 4096

#: from this many training series on, BMDs are computed stage by stage and
#: completed only for candidates that can still win (see ``_features``).
_PROBE_MIN = 30

#: the probe cascade: the series fall into 16 residue classes (index modulo
#: 16), taken in bit-reversed order so that every prefix is spread evenly;
#: stage ``j`` holds the next ``_PROBE_STAGES[j]`` classes (see :func:`probe_stages`)
_PROBE_STAGES = (1, 1, 1, 1, 2, 2, 4, 4)

#: candidates per class scored on all series before the rest (``_scout``)
_SCOUTS = 3

#: a gain bound must fall this far below the floor to prune: a margin over
#: rounding, so a candidate that reaches the floor exactly is never dropped
_GAIN_TOL = 1e-12

_THRESHOLD_KINDS = {
    _kt.KIND_KDE: "kde",
    _kt.KIND_NO_CROSSING: "no-crossing",
    _kt.KIND_DEGENERATE: "degenerate",
    _kt.KIND_PRUNED: "pruned",
}


def candidate_lengths(sl_max: int, n_lengths: int) -> tuple[int, ...]:
    """``SL = {floor(sl_max * i / n_lengths) : i = 1..n_lengths}``, zeros dropped.

    Examples
    --------
    >>> candidate_lengths(50, 3)
    (16, 33, 50)
    >>> candidate_lengths(4, 8)
    (1, 2, 3, 4)
    """
    out = sorted({(sl_max * i) // n_lengths for i in range(1, n_lengths + 1)} - {0})
    if not out:
        raise ValueError(f"sl_max={sl_max} and n_lengths={n_lengths} give no length >= 1")
    return tuple(out)


def dimension_subsets(n_dims: int) -> list[tuple[int, ...]]:
    """Every non-empty subset of ``range(n_dims)``, by size then lexicographically.

    Examples
    --------
    >>> dimension_subsets(3)
    [(0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2)]
    """
    return [c for r in range(1, n_dims + 1) for c in itertools.combinations(range(n_dims), r)]


def probe_stages(n: int) -> list[np.ndarray]:
    """Split ``range(n)`` into the stages of the probe cascade of ``fit``.

    Indices fall into 16 classes by their value modulo 16, taken in the
    bit-reversed order 0, 8, 4, 12, 2, 10, 6, 14, 1, 9, ... so that the
    series known after any stage are spread evenly over the episodes.  The
    stages take 1, 1, 1, 1, 2, 2, 4 and 4 classes: a sixteenth of the series
    at a time up to a quarter, then eighths up to a half, then quarters.
    Empty stages are dropped.

    Examples
    --------
    >>> [s.tolist() for s in probe_stages(20)]
    [[0, 16], [8], [4], [12], [2, 10, 18], [6, 14], [1, 5, 9, 13, 17], [3, 7, 11, 15, 19]]
    """
    i = np.arange(n)
    classes = sum(_PROBE_STAGES)  # a power of two
    bits = classes.bit_length() - 1
    residues = [int(f"{r:0{bits}b}"[::-1], 2) for r in range(classes)]
    out = []
    k = 0
    for size in _PROBE_STAGES:
        take = np.isin(i % classes, residues[k : k + size])
        out.append(i[take])
        k += size
    return [s for s in out if s.shape[0] > 0]


def _check_int(name: str, value: object, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _as_series_list(series_list: object, what: str = "series") -> list[np.ndarray]:
    if isinstance(series_list, Dataset):
        series_list = series_list.series
    if isinstance(series_list, np.ndarray) and series_list.ndim == 2:
        raise DataError(
            f"{what} must be a list of (n, D) arrays; got one array of {series_list.shape}"
        )
    out = []
    for i, s in enumerate(series_list):  # type: ignore[union-attr]
        out.append(_check_series(s, f"{what} {i}"))
    return out


def _check_series(s: object, where: str) -> np.ndarray:
    try:
        arr = np.asarray(s, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{where}: not a numeric array ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise DataError(f"{where}: expected shape (n, D), got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise DataError(f"{where}: non-finite value at sample {i}, dimension {j}")
    return np.ascontiguousarray(arr)


@dataclass
class _Best:
    ig: float
    dens: float
    rank: tuple[int, int, int]
    shapelet: Shapelet


def _flatten(sets: dict) -> tuple | None:
    """Candidates of all classes of one step laid end to end.

    Returns ``(order, owner, local, episodes, starts)``: the classes with
    candidates, each candidate's index into ``order`` and into its own set,
    and its episode and start; ``None`` when no class has a candidate.
    """
    order = [c for c in sets if len(sets[c]) > 0]
    if not order:
        return None
    owner = np.concatenate([np.full(len(sets[c]), k, dtype=np.int64) for k, c in enumerate(order)])
    local = np.concatenate([np.arange(len(sets[c])) for c in order])
    eps = np.concatenate([sets[c].episodes for c in order])
    starts = np.concatenate([sets[c].starts for c in order])
    return order, owner, local, eps, starts


def _gather(
    bank: SeriesBank, eps: np.ndarray, starts: np.ndarray, dims: np.ndarray, length: int
) -> np.ndarray:
    """z-normalised candidates ``(C, k, l)`` at ``starts`` of episodes ``eps``."""
    mean, inv = bank.stats(length)
    pos = bank.offsets[eps] + starts
    return _kw.gather_znorm(bank.data, mean, inv, dims, pos, length)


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

    # ------------------------------------------------------------------ checks
    def _validate_params(self) -> None:
        _check_int("sl_max", self.sl_max, 1)
        _check_int("n_lengths", self.n_lengths, 1)
        _check_int("w_ext", self.w_ext, 1)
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
        if isinstance(series_list, Dataset):
            ds = series_list
            series_list = ds.series
            labels = ds.labels if labels is None else labels
            rate = ds.rate if rate is None else rate
            dim_names = ds.dim_names if dim_names is None else dim_names
        if labels is None:
            raise DataError("fit needs labels: one set of class names per episode")
        series = _as_series_list(series_list)
        label_sets = [frozenset(_check_labels(lab, i)) for i, lab in enumerate(labels)]
        if len(series) != len(label_sets):
            raise DataError(
                f"got {len(series)} series but {len(label_sets)} label sets; they must pair up"
            )
        if not series:
            raise DataError("no training episodes given")
        n_dims = series[0].shape[1]
        for i, s in enumerate(series):
            if s.shape[1] != n_dims:
                raise DataError(f"series {i} has {s.shape[1]} dimensions, series 0 has {n_dims}")
        if rate is not None and not (np.isfinite(float(rate)) and float(rate) > 0):
            raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
        if dim_names is not None and len(tuple(dim_names)) != n_dims:
            raise ValueError(f"dim_names has {len(tuple(dim_names))} names for {n_dims} dimensions")
        classes = tuple(sorted(set().union(*label_sets)))
        if not classes:
            raise DataError("no episode has a label: nothing to learn")
        lengths = candidate_lengths(int(self.sl_max), int(self.n_lengths))
        longest = max(s.shape[0] for s in series)
        if longest < lengths[0]:
            raise DataError(
                f"every episode is shorter than the shortest shapelet: longest episode has "
                f"{longest} samples, shortest candidate length is {lengths[0]}"
            )
        sigma_min = self._resolve_sigma_min(series, label_sets, lengths[0])
        use_extrema, use_cluster = PRUNING[self.pruning]
        euclid = self.metric == "euclidean"
        dens_neg = self.tie_density == "negative"

        with numba_threads(self.n_jobs):
            bank = SeriesBank(series, sigma_min)
            probe = None
            if len(series) >= _PROBE_MIN:
                probe = [(idx, bank.subset(idx)) for idx in probe_stages(len(series))]
            y = {c: np.array([c in lab for lab in label_sets]) for c in classes}
            positives = {c: np.flatnonzero(y[c]) for c in classes}
            extrema = bank_extrema(bank, int(self.w_ext)) if use_extrema else None
            best: dict[str, _Best] = {}
            # gains reached so far per class: candidates that cannot reach
            # them are pruned (exact, see _features)
            floors: dict[str, float] = {}
            # with clustering the candidates are few: collect them all, scout
            # a first floor per class, then score (_scout); without, stream
            scout = probe is not None and use_cluster
            plan = []
            n_candidates = 0
            n_windows = 0
            subsets = dimension_subsets(n_dims)
            steps = len(subsets) * len(lengths)
            step = 0
            for di, dims_t in enumerate(subsets):
                dims = np.array(dims_t, dtype=np.int64)
                for li, length in enumerate(lengths):
                    step += 1
                    sets = {}
                    for c in classes:
                        n_windows += int(
                            np.maximum(bank.lengths[positives[c]] - length + 1, 0).sum()
                        )
                        sets[c] = class_candidates(
                            bank, positives[c], dims, length, extrema, None, euclid
                        )
                    if use_cluster:
                        clustered = cluster_sets(
                            bank, list(sets.values()), float(self.d_max), euclid
                        )
                        sets = dict(zip(sets, clustered, strict=True))
                    n_candidates += sum(len(cs) for cs in sets.values())
                    if scout:
                        plan.append((di, li, dims_t, sets))
                    else:
                        self._score(
                            bank, sets, y, dims_t, di, li, euclid, dens_neg, best, floors, probe
                        )
                    if progress is not None:
                        progress(
                            f"step {step}/{steps}: dims {dims_t} length {length}, "
                            f"{n_candidates} candidates so far"
                        )
            if scout:
                d0s = self._scout(bank, plan, y, euclid, dens_neg, floors, probe)
                for k, ((di, li, dims_t, sets), d0) in enumerate(zip(plan, d0s, strict=True)):
                    self._score(
                        bank, sets, y, dims_t, di, li, euclid, dens_neg, best, floors, probe, d0
                    )
                    if progress is not None:
                        progress(f"scored {k + 1}/{len(plan)}: dims {dims_t} length {lengths[li]}")
        missing = [c for c in classes if c not in best]
        if len(missing) == len(classes):
            raise DataError(
                "no class could be learned: every episode with a label is shorter than "
                f"the shortest candidate length {lengths[0]}"
            )
        self.classes_ = tuple(c for c in classes if c in best)
        self.unlearned_classes_ = tuple(missing)
        self.shapelets_ = {c: best[c].shapelet for c in self.classes_}
        self.sigma_min_ = float(sigma_min)
        self.n_dims_ = int(n_dims)
        self.rate_ = None if rate is None else float(rate)
        self.dim_names_ = None if dim_names is None else tuple(str(d) for d in dim_names)
        self.lengths_ = lengths
        self.n_candidates_ = int(n_candidates)
        self.n_windows_ = int(n_windows)
        self.n_train_ = len(series)
        self.class_counts_ = {c: int(y[c].sum()) for c in classes}
        self.fit_seconds_ = time.perf_counter() - t0
        return self

    def _resolve_sigma_min(
        self, series: list[np.ndarray], label_sets: list[frozenset[str]], length: int
    ) -> float:
        if self.sigma_min is not None:
            return check_sigma_min(self.sigma_min)
        empty = [s for s, lab in zip(series, label_sets, strict=True) if not lab]
        if not empty:
            raise DataError(
                "sigma_min=None needs training episodes with an empty label set (free-space "
                "recordings) to estimate it from; there are none: pass sigma_min explicitly"
            )
        bank = SeriesBank(empty, 0.0)
        value = _ks.max_window_std(bank.data, bank.offsets, bank.lengths, length)
        if value < 0:
            raise DataError(
                f"sigma_min=None: every episode with an empty label set is shorter than "
                f"{length} samples, so no window std can be measured; pass sigma_min explicitly"
            )
        return float(value)

    def _scout(self, bank, plan, y, euclid, dens_neg, floors, probe) -> list:
        """Find a first floor per class before any candidate is scored.

        Every candidate's BMDs to the first probe stage are computed (and
        returned, one matrix per step of ``plan``, for :meth:`_score` to
        reuse); per class the ``_SCOUTS`` candidates that split that stage
        best are scored on all series, and the best gain among them becomes
        the class's floor.  It is a gain a real candidate reaches, so pruning
        against it is exact; it only makes the early steps prune as hard as
        the late ones.
        """
        idx0, sub0 = probe[0]
        picks: dict[str, list[tuple[float, int, int]]] = {}
        d0s = []
        for si, (_, _, dims_t, sets) in enumerate(plan):
            flat = _flatten(sets)
            if flat is None:
                d0s.append(None)
                continue
            order, owner, _, eps, starts = flat
            dims = np.array(dims_t, dtype=np.int64)
            length = sets[order[0]].length
            d0 = np.empty((owner.shape[0], idx0.shape[0]))
            for a in range(0, owner.shape[0], _CHUNK):
                b = min(a + _CHUNK, owner.shape[0])
                q = _gather(bank, eps[a:b], starts[a:b], dims, length)
                d0[a:b] = sub0.bmd(q, dims, euclid)
            d0s.append(d0)
            # nothing left unknown: the gain of each candidate's best split of stage 0
            none_rest = np.zeros(len(order))
            g0 = _kt.gain_upper_bounds_owned(
                d0,
                owner,
                np.array([y[c][idx0] for c in order]),
                none_rest,
                none_rest,
                np.full(len(order), np.inf),  # exact: the gains rank the scouts
            )
            for k, c in enumerate(order):
                rows = np.flatnonzero(owner == k)
                top = rows[np.argsort(-g0[rows], kind="stable")[:_SCOUTS]]
                picks.setdefault(c, []).extend((float(g0[t]), si, int(t)) for t in top)
        chosen: dict[int, list[tuple[str, int]]] = {}  # step -> (class, row)
        for c, got in picks.items():
            got.sort(key=lambda t: (-t[0], t[1], t[2]))
            for _, si, row in got[:_SCOUTS]:
                chosen.setdefault(si, []).append((c, row))
        for si, pairs in sorted(chosen.items()):
            # one BMD call per step for the scouts of every class
            _, _, dims_t, sets = plan[si]
            order, _, _, eps, starts = _flatten(sets)
            rows = np.array([row for _, row in pairs], dtype=np.int64)
            dims = np.array(dims_t, dtype=np.int64)
            q = _gather(bank, eps[rows], starts[rows], dims, sets[order[0]].length)
            dmat = bank.bmd(q, dims, euclid)
            for c in dict.fromkeys(c for c, _ in pairs):
                mine = np.array([k for k, (cc, _) in enumerate(pairs) if cc == c])
                _, gain, _, _ = _kt.train_many(
                    np.ascontiguousarray(dmat[mine]), y[c], dens_neg, -np.inf
                )
                floors[c] = max(floors.get(c, -np.inf), float(gain.max()))
        return d0s

    def _score(
        self, bank, sets, y, dims_t, di, li, euclid, dens_neg, best, floors, probe, d0=None
    ) -> None:
        """Alg. 2 + Alg. 3 for the candidates of one (dims, length), all classes at once.

        Candidates of every class are scored in chunks of at most ``_CHUNK``
        (one BMD kernel call each), so memory does not grow with their number.
        ``d0`` holds their BMDs to the first probe stage when already known.
        """
        flat = _flatten(sets)
        if flat is None:
            return
        order, owner, local, eps, starts = flat
        dims = np.array(dims_t, dtype=np.int64)
        length = sets[order[0]].length
        for start in range(0, owner.shape[0], _CHUNK):
            stop = min(start + _CHUNK, owner.shape[0])
            q = _gather(bank, eps[start:stop], starts[start:stop], dims, length)
            dmat = self._features(
                bank,
                q,
                dims,
                euclid,
                owner[start:stop],
                order,
                y,
                floors,
                probe,
                None if d0 is None else d0[start:stop],
            )
            for k, c in enumerate(order):
                rows = np.flatnonzero(owner[start:stop] == k)
                rows = rows[~np.isnan(dmat[rows, 0])]  # NaN: pruned on the probe set
                if rows.shape[0] == 0:
                    continue
                # candidates whose best split cannot reach the gain already
                # found are not given a threshold (exact: they cannot win)
                floor = floors.get(c, -np.inf)
                delta, gain, dens, kind = _kt.train_many(
                    np.ascontiguousarray(dmat[rows]), y[c], dens_neg, floor
                )
                # best of this chunk: higher gain, then lower (log) density, then
                # earlier in Alg. 1's order (dims, length, candidate)
                r = int(np.lexsort((local[start + rows], dens, -gain))[0])
                if kind[r] == _kt.KIND_PRUNED:
                    continue  # every candidate of this chunk was below the floor
                g, e = float(gain[r]), float(dens[r])
                rank = (di, li, int(local[start + rows[r]]))
                cur = best.get(c)
                if cur is not None and (g, -e, _neg(rank)) <= (cur.ig, -cur.dens, _neg(cur.rank)):
                    continue
                cs = sets[c]
                cand = rank[2]
                shp = Shapelet(
                    label=c,
                    values=q[rows[r]].T,
                    dims=dims_t,
                    delta=float(delta[r]),
                    info_gain=g,
                    density=float(np.exp(e)),
                    provenance={
                        "episode": int(cs.episodes[cand]),
                        "start": int(cs.starts[cand]),
                        "threshold": _THRESHOLD_KINDS[int(kind[r])],
                        "candidates": len(cs),
                        "candidates_before_clustering": int(cs.n_before_clustering),
                    },
                )
                best[c] = _Best(g, e, rank, shp)
                floors[c] = max(floors.get(c, -np.inf), g)

    @staticmethod
    def _features(bank, q, dims, euclid, owner, order, y, floors, probe, d0=None) -> np.ndarray:
        """Alg. 2: BMD ``(C, N)`` of the candidates ``q`` to every training series.

        With enough series the BMDs are computed stage by stage over the
        :func:`probe_stages` of the series (a sixteenth at a time up to a
        quarter, then eighths up to a half, then quarters).  Before each stage,
        a candidate whose gain bound over every possible placement of the
        series still unknown
        (:func:`~mtshapelets._kernels.threshold.gain_upper_bound`) stays below
        the gain its class already reached cannot win; it is dropped and its
        row left NaN.  Exact: the model is the same as without the cascade.
        ``d0``: the BMDs to the first stage, when already known.
        """
        if probe is None or not floors:
            return bank.bmd(q, dims, euclid)
        n_cand = q.shape[0]
        dmat = np.full((n_cand, len(bank)), np.nan)
        need = np.arange(n_cand)
        known = np.zeros(0, dtype=np.int64)
        # labels per class of ``order``; classes without a floor never prune
        has_floor = np.array([c in floors for c in order])
        floor_of = np.array([floors.get(c, -np.inf) for c in order])
        y_all = np.array([y[c] for c in order])
        for s, (idx, sub) in enumerate(probe):
            if s > 0:
                unknown = np.ones(len(bank), dtype=bool)
                unknown[known] = False
                yu = y_all[:, unknown]
                cand = need[has_floor[owner[need]]]
                ub = _kt.gain_upper_bounds_owned(
                    np.ascontiguousarray(dmat[np.ix_(cand, known)]),
                    owner[cand],
                    np.ascontiguousarray(y_all[:, known]),
                    yu.sum(axis=1).astype(np.float64),
                    (~yu).sum(axis=1).astype(np.float64),
                    # only whether a bound reaches the floor matters: stop there
                    floor_of - _GAIN_TOL,
                )
                drop = np.zeros(n_cand, dtype=bool)
                drop[cand[ub < floor_of[owner[cand]] - _GAIN_TOL]] = True
                need = need[~drop[need]]
                if need.shape[0] == 0:
                    break
            if s == 0 and d0 is not None:
                d = d0
            else:
                d = sub.bmd(np.ascontiguousarray(q[need]), dims, euclid)
            dmat[np.ix_(need, idx)] = d
            known = np.concatenate([known, idx])
        done = np.zeros(n_cand, dtype=bool)
        if known.shape[0] == len(bank):
            done[need] = True
        dmat[~done] = np.nan
        return dmat

    # -------------------------------------------------------------- inference
    def _check_input(self, series: object, where: str = "series") -> np.ndarray:
        arr = _check_series(series, where)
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
        for c in self.classes_:
            events.extend(
                detect_shapelet(
                    self.shapelets_[c], t, self.sigma_min_, self.metric, float(self.minima_window)
                )
            )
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
        from mtshapelets.streaming import StreamingDetector

        return StreamingDetector(
            [self.shapelets_[c] for c in self.classes_],
            sigma_min=self.sigma_min_,
            metric=self.metric,
            minima_window=float(self.minima_window),
            n_dims=self.n_dims_,
        )

    # ------------------------------------------------------------ persistence
    def to_dict(self) -> dict[str, Any]:
        """Return the fitted model as a JSON-ready dict (see :mod:`mtshapelets.model_io`)."""
        self._check_fitted()
        from mtshapelets.model_io import model_to_dict

        return model_to_dict(self)

    def save(self, path: str | PathLike[str]) -> None:
        """Write the fitted model as one JSON file (atomically)."""
        self._check_fitted()
        from mtshapelets.model_io import save_model

        save_model(self, path)

    @classmethod
    def load(cls, path: str | PathLike[str]) -> ShapeletEventDetector:
        """Read a model written by :meth:`save`; malformed files raise ModelError."""
        from mtshapelets.model_io import load_model

        return load_model(path, cls)


def _neg(rank: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(-v for v in rank)


def _check_labels(lab: object, i: int) -> Iterable[str]:
    if isinstance(lab, str):
        raise DataError(f"labels of episode {i}: expected a set of strings, got the string {lab!r}")
    try:
        items = list(lab)  # type: ignore[call-overload]
    except TypeError:
        raise DataError(f"labels of episode {i}: expected a set of strings, got {lab!r}") from None
    for v in items:
        if not isinstance(v, str):
            raise DataError(f"labels of episode {i}: label {v!r} is not a string")
    return items
