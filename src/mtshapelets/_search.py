"""The shapelet search of ``fit`` (Alg. 1-3, 5-6): candidates, pruning, thresholds, selection.

Private: :class:`~mtshapelets.ShapeletEventDetector` validates its input and
parameters and hands them to :func:`search`, which returns the learned
shapelets.  Everything the search knows while it runs lives in one
:class:`SearchState`: the series bank, the class labels, the probe cascade,
the best candidate per class and the gain floors that prune the rest.

The search is exhaustive over every non-empty dimension subset and candidate
length.  With 30 or more series, BMDs are computed stage by stage over a probe
cascade of the series and completed only for candidates that can still win
(exact: the model is the same as without the cascade).
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from mtshapelets import _discrimination, _supervision
from mtshapelets._bank import SeriesBank, SigmaMin, check_sigma_min, pad_block, znorm_candidates
from mtshapelets._kernels import matches as _km
from mtshapelets._kernels import stats as _ks
from mtshapelets._kernels import sweep as _ksw
from mtshapelets._kernels import threshold as _kt
from mtshapelets._kernels import windows as _kw
from mtshapelets.candidates import (
    MAX_SHARED_DIMS,
    PRUNING,
    bank_extrema,
    class_candidates,
    cluster_sets,
    cluster_subsets,
)
from mtshapelets.detection import merge_gap, minima_order
from mtshapelets.errors import DataError
from mtshapelets.shapelet import Shapelet, by_shape

__all__ = [
    "PER_CHANNEL",
    "SearchParams",
    "SearchResult",
    "SearchState",
    "candidate_lengths",
    "dimension_subsets",
    "fit_lengths",
    "match_counts",
    "merge_results",
    "per_channel_estimate",
    "probe_stages",
    "resolve_sigma_min",
    "search",
    "search_tasks",
    "task_groups",
]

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

#: the selections that keep the near-ties of the best gain (the pool)
POOLED = ("count", "nearest")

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


def fit_lengths(sl_max: int, n_lengths: int, series: list[np.ndarray]) -> tuple[int, ...]:
    """Return :func:`candidate_lengths`; raise ``DataError`` if every series is shorter.

    Examples
    --------
    >>> fit_lengths(50, 3, [np.zeros((20, 1))])
    (16, 33, 50)
    """
    lengths = candidate_lengths(int(sl_max), int(n_lengths))
    longest = max(s.shape[0] for s in series)
    if longest < lengths[0]:
        raise DataError(
            f"every episode is shorter than the shortest shapelet: longest episode has "
            f"{longest} samples, shortest candidate length is {lengths[0]}"
        )
    return lengths


#: without ``max_subset_size``, more dimensions than this are refused: 2^D - 1
#: subsets (4,095 at 12) would make the search grow without bound
MAX_DIMS_UNLIMITED = 12


def dimension_subsets(n_dims: int, max_size: int | None = None) -> list[tuple[int, ...]]:
    """Every non-empty subset of ``range(n_dims)``, by size then lexicographically.

    ``max_size`` keeps the subsets of at most that many dimensions.  Without
    it, ``n_dims`` above :data:`MAX_DIMS_UNLIMITED` raises ``ValueError``
    (the count grows as ``2^n_dims``); nothing is generated before the check.

    Examples
    --------
    >>> dimension_subsets(3)
    [(0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2)]
    >>> dimension_subsets(3, max_size=1)
    [(0,), (1,), (2,)]
    >>> len(dimension_subsets(40, max_size=2))
    820
    """
    if max_size is None:
        if n_dims > MAX_DIMS_UNLIMITED:
            raise ValueError(
                f"{n_dims} dimensions give 2^{n_dims} - 1 dimension subsets; pass "
                f"max_subset_size (e.g. 3) to search only subsets of up to that many dimensions"
            )
        max_size = n_dims
    top = min(int(max_size), n_dims)
    return [c for r in range(1, top + 1) for c in itertools.combinations(range(n_dims), r)]


def probe_stages(n: int) -> list[np.ndarray]:
    """Split ``range(n)`` into the stages of the probe cascade of the search.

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


#: ``sigma_min`` value that asks for one robust estimate per channel
PER_CHANNEL = "per-channel"


def resolve_sigma_min(
    sigma_min: SigmaMin | str | None,
    series: list[np.ndarray],
    label_sets: list[frozenset[str]],
    length: int,
) -> SigmaMin:
    """``sigma_min`` as given, or estimated from the episodes with an empty label set.

    ``None``: the largest std of any window of ``length`` samples, in any
    dimension, in the training episodes whose label set is empty
    (free-space recordings).  ``"per-channel"``: one floor per channel, the
    median over those episodes of the largest window std of that channel
    in the episode (:func:`per_channel_estimate`), so that a minority of
    unlabelled episodes that are not free space does not move it.

    Examples
    --------
    >>> import numpy as np
    >>> flat = np.zeros((20, 1)); flat[::2] = 1.0
    >>> resolve_sigma_min(None, [flat], [frozenset()], 4)
    0.5
    >>> resolve_sigma_min("per-channel", [flat], [frozenset()], 4)
    (0.5,)
    """
    if sigma_min is not None and not isinstance(sigma_min, str):
        return check_sigma_min(sigma_min, series[0].shape[1])
    empty = [s for s, lab in zip(series, label_sets, strict=True) if not lab]
    what = f"sigma_min={sigma_min!r}"
    if not empty:
        raise DataError(
            f"{what} needs training episodes with an empty label set (free-space "
            "recordings) to estimate it from; there are none: pass sigma_min explicitly"
        )
    if sigma_min == PER_CHANNEL:
        return per_channel_estimate(empty, length)
    bank = SeriesBank(empty, 0.0)
    value = _ks.max_window_std(bank.data, bank.offsets, bank.lengths, length)
    if value < 0:
        raise DataError(
            f"{what}: every episode with an empty label set is shorter than "
            f"{length} samples, so no window std can be measured; pass sigma_min explicitly"
        )
    if value == 0:
        raise DataError(
            f"{what}: every window of {length} samples in the episodes with an empty "
            "label set is constant, so the estimate is 0; pass sigma_min > 0 explicitly"
        )
    return float(value)


def per_channel_estimate(episodes: list[np.ndarray], length: int) -> tuple[float, ...]:
    """One floor per channel: the median over episodes of the episode's largest window std.

    For every episode of at least ``length`` samples and every channel, the
    largest population std of a window of ``length`` samples; the floor of
    a channel is the median of those maxima over the episodes (the largest
    one where the median is 0).  Half the episodes may be anything without
    moving the median past the other half.

    Examples
    --------
    >>> import numpy as np
    >>> quiet = [np.c_[np.tile([0.0, 1.0], 10), np.tile([0.0, 0.1], 10)] for _ in range(3)]
    >>> loud = np.c_[np.tile([0.0, 9.0], 10), np.tile([0.0, 9.0], 10)]
    >>> per_channel_estimate(quiet + [loud], 4)
    (0.5, 0.05)
    """
    tops = [
        sliding_window_view(e, length, axis=0).std(axis=-1).max(axis=0)
        for e in episodes
        if e.shape[0] >= length
    ]
    if not tops:
        raise DataError(
            f"sigma_min='per-channel': every episode with an empty label set is shorter than "
            f"{length} samples, so no window std can be measured; pass sigma_min explicitly"
        )
    m = np.array(tops)
    out = []
    for d in range(m.shape[1]):
        value = float(np.median(m[:, d]))
        if value <= 0:
            value = float(m[:, d].max())
        if value <= 0:
            raise DataError(
                f"sigma_min='per-channel': channel {d} is constant in every window of "
                f"{length} samples of the episodes with an empty label set; pass sigma_min "
                "explicitly"
            )
        out.append(value)
    return tuple(out)


@dataclass(frozen=True)
class MatchRule:
    """How a shapelet's matches in a series are found (the detection rule of Alg. 4)."""

    rule: str = "minima"
    minima_window: float = 0.5
    merge_window: float = 0.5

    def kernel_rule(self, length: int, euclid: bool) -> tuple[int, int, bool]:
        """``(RULE_*, order or gap, euclid)`` for ``count_bank``."""
        if self.rule == "excursion":
            return (_km.RULE_EXCURSION, merge_gap(length, self.merge_window), euclid)
        return (_km.RULE_MINIMA, minima_order(length, self.minima_window), euclid)


@dataclass(frozen=True)
class SearchParams:
    """The hyperparameters the search reads (validated by the estimator).

    ``selection="gain"`` is the paper's (highest information gain).  With
    ``"count"``, every candidate within ``gain_slack`` bits of its class's
    best gain (at most ``pool_size`` of them, by gain) is kept and the one
    whose matches (``match_rule``) in the training episodes best fit one
    match per positive episode and none elsewhere wins (:func:`_count_score`).
    With ``"nearest"``, the same near-ties compete on how well they also
    separate the class from its nearest other class
    (:mod:`mtshapelets._discrimination`).
    """

    lengths: tuple[int, ...]
    d_max: float
    w_ext: int
    pruning: str
    euclid: bool
    dens_neg: bool
    max_subset_size: int | None = None
    selection: str = "gain"
    gain_slack: float = 0.0
    pool_size: int = 0
    match_rule: MatchRule = field(default_factory=MatchRule)
    #: the labelled times (``supervision="timestamps"``, :mod:`mtshapelets._supervision`)
    stamps: Any = None


@dataclass
class _Entry:
    """A candidate kept for the count-based selection."""

    ig: float
    dens: float
    rank: tuple[int, int, int]
    shapelet: Shapelet


@dataclass
class _Best:
    ig: float
    dens: float
    rank: tuple[int, int, int]
    shapelet: Shapelet


@dataclass
class SearchState:
    """Everything the search knows while it runs.

    ``best`` holds the best candidate per class found so far and ``floors``
    the gain each class has reached: a candidate whose gain bound stays below
    its class's floor cannot win and is pruned (exact).
    """

    params: SearchParams
    bank: SeriesBank
    y: dict[str, np.ndarray]
    probe: list[tuple[np.ndarray, SeriesBank]] | None
    best: dict[str, _Best] = field(default_factory=dict)
    floors: dict[str, float] = field(default_factory=dict)
    n_candidates: int = 0
    n_windows: int = 0
    pool: dict[str, list[_Entry]] = field(default_factory=dict)

    def floor(self, c: str) -> float:
        """Return the gain a candidate of ``c`` must reach not to be pruned (``-inf``: none yet).

        The best gain so far, less ``gain_slack`` when the count-based
        selection keeps the near-ties.
        """
        f = self.floors.get(c, -np.inf)
        slack = self.params.gain_slack
        return f - slack if slack > 0 else f


@dataclass(frozen=True)
class SearchResult:
    """What :func:`search` learned.

    ``keys`` holds, per learned class, the selection key of its shapelet:
    ``(gain, -log density, negated rank)``, the larger the better; results of
    searches over disjoint dimension subsets merge exactly by it
    (:func:`merge_results`).
    """

    shapelets: dict[str, Shapelet]
    missing: tuple[str, ...]
    n_candidates: int
    n_windows: int
    class_counts: dict[str, int]
    #: per class, the matches of its shapelet in every training episode
    #: (``match_rule``); only with ``selection="count"``
    counts: dict[str, np.ndarray] = field(default_factory=dict)
    #: per class, the count score of the chosen shapelet (``selection="count"``)
    scores: dict[str, float] = field(default_factory=dict)
    keys: dict[str, tuple] = field(default_factory=dict)


def search(
    bank: SeriesBank,
    label_sets: list[frozenset[str]],
    classes: tuple[str, ...],
    params: SearchParams,
    progress: Callable[[str], None] | None = None,
    subsets: Sequence[int] | None = None,
) -> SearchResult:
    """Learn the best shapelet of every class (Alg. 1) from the series in ``bank``.

    Candidates of every (dimension subset, length) step are generated per
    class (Alg. 5), clustered (Alg. 6), given their BMD features (Alg. 2) and
    a threshold (Alg. 3); the highest information gain wins, ties broken by
    the lower density at the threshold, then by Alg. 1's order.  ``subsets``
    restricts the search to those indices of :func:`dimension_subsets`
    (default: all).
    """
    n = len(bank)
    probe = None
    if n >= _PROBE_MIN:
        probe = [(idx, bank.subset(idx)) for idx in probe_stages(n)]
    y = {c: np.array([c in lab for lab in label_sets]) for c in classes}
    state = SearchState(params, bank, y, probe)
    use_extrema, use_cluster = PRUNING[params.pruning]
    extrema = bank_extrema(bank, int(params.w_ext)) if use_extrema else None
    # with clustering the candidates are few: collect them all, scout a first
    # floor per class, then score (_scout); without, stream
    scout = probe is not None and use_cluster
    plan = []
    every = dimension_subsets(bank.n_dims, params.max_subset_size)
    chosen = range(len(every)) if subsets is None else sorted(subsets)
    steps = len(chosen) * len(params.lengths)
    step = 0
    shared = {}
    if use_cluster and params.stamps is None and bank.n_dims <= MAX_SHARED_DIMS:
        shared = _shared_candidates(state, [every[di] for di in chosen], extrema)
    # length by length: the bank may hold one length's window statistics at a
    # time (``max_lengths``); the order of the steps does not change the model
    for li, length in reversed(list(enumerate(params.lengths))):
        for k, di in enumerate(chosen):
            dims_t = every[di]
            step += 1
            if shared:
                sets = _count_step(state, shared.pop((k, li)), length)
            else:
                sets = _step_candidates(state, dims_t, length, extrema, use_cluster)
            if scout:
                plan.append((di, li, dims_t, sets))
            else:
                _score(state, sets, dims_t, di, li)
            if progress is not None:
                progress(
                    f"step {step}/{steps}: dims {dims_t} length {length}, "
                    f"{state.n_candidates} candidates so far"
                )
    if scout:
        d0s = _scout(state, plan)
        for k, ((di, li, dims_t, sets), d0) in enumerate(zip(plan, d0s, strict=True)):
            _score(state, sets, dims_t, di, li, d0)
            if progress is not None:
                progress(f"scored {k + 1}/{len(plan)}: dims {dims_t} length {params.lengths[li]}")
    best = state.best
    shapelets, counts, scores = _select_pooled(
        state, {c: best[c].shapelet for c in classes if c in best}
    )
    return SearchResult(
        shapelets=shapelets,
        missing=tuple(c for c in classes if c not in best),
        n_candidates=int(state.n_candidates),
        n_windows=int(state.n_windows),
        class_counts={c: int(y[c].sum()) for c in classes},
        counts=counts,
        scores=scores,
        keys={c: (b.ig, -b.dens, _neg(b.rank)) for c, b in best.items()},
    )


def merge_results(results: Sequence[SearchResult], classes: tuple[str, ...]) -> SearchResult:
    """Merge searches over disjoint dimension subsets: per class the best key wins.

    Exact: the key orders candidates as one search over all subsets does
    (pruning never drops a candidate that could win), so the merged result
    equals that search's.
    """
    shapelets, keys = {}, {}
    for c in classes:
        got = [(r.keys[c], k) for k, r in enumerate(results) if c in r.shapelets]
        if got:
            key, k = max(got)
            shapelets[c], keys[c] = results[k].shapelets[c], key
    return SearchResult(
        shapelets=shapelets,
        missing=tuple(c for c in classes if c not in shapelets),
        n_candidates=sum(r.n_candidates for r in results),
        n_windows=sum(r.n_windows for r in results),
        class_counts=dict(results[0].class_counts),
        keys=keys,
    )


def task_groups(n_subsets: int, n_tasks: int) -> list[list[int]]:
    """Deal the dimension-subset indices to at most ``n_tasks`` tasks of similar cost.

    Subsets come by size (the larger, the costlier), so dealing them round
    robin spreads every size over the tasks.

    Examples
    --------
    >>> task_groups(7, 3)
    [[0, 3, 6], [1, 4], [2, 5]]
    """
    n = max(1, min(n_tasks, n_subsets))
    return [list(range(k, n_subsets, n)) for k in range(n)]


def search_tasks(
    bank: SeriesBank,
    label_sets: list[frozenset[str]],
    classes: tuple[str, ...],
    params: SearchParams,
    n_tasks: int,
    progress: Callable[[str], None] | None = None,
) -> SearchResult:
    """:func:`search` split into ``n_tasks`` joblib tasks over the dimension subsets.

    The tasks go to joblib's active backend (``joblib.parallel_config``: a
    dask.distributed cluster with ``backend="dask"``); each task searches a
    group of dimension subsets (:func:`task_groups`) and the results merge
    exactly (:func:`merge_results`), so the model is the one the single
    search finds.  One task, or a selection that compares near-ties
    (:data:`POOLED`: across every subset), runs as one :func:`search`.
    """
    from joblib import Parallel, delayed

    if n_tasks <= 1 or params.selection in POOLED:
        # one task; or the near-ties of a class span every subset: one search compares them
        return search(bank, label_sets, classes, params, progress)
    groups = task_groups(len(dimension_subsets(bank.n_dims, params.max_subset_size)), n_tasks)
    jobs = (delayed(search)(bank, label_sets, classes, params, None, g) for g in groups)
    results = []
    for k, res in enumerate(Parallel(return_as="generator")(jobs)):
        results.append(res)
        if progress is not None:
            progress(f"task {k + 1}/{len(groups)} done: {res.n_candidates} candidates")
    return merge_results(results, classes)


def match_counts(
    bank: SeriesBank, shapelets: list[Shapelet], rule: MatchRule, euclid: bool
) -> np.ndarray:
    """Count the matches ``(len(shapelets), N)`` of each shapelet in every series of ``bank``.

    The shapelets must share their dims and length.  Their values are
    z-normalised again, as :func:`~mtshapelets.detection.detect_shapelet`
    does, so the counts are exactly the events detection finds.
    """
    first = shapelets[0]
    length = first.length
    values = np.stack([s.values for s in shapelets])
    q = pad_block(znorm_candidates(values, bank.sigma_min))
    deltas = np.array([s.delta for s in shapelets])
    deltas = np.concatenate([deltas, np.full(q.shape[0] - deltas.shape[0], deltas[-1])])
    out = _ksw.count_bank(
        q,
        np.array(first.dims, dtype=np.int64),
        bank.data,
        bank.stats(length),
        (bank.offsets, bank.lengths),
        deltas,
        rule.kernel_rule(length, euclid),
        numba.get_num_threads(),
    )
    return out[: len(shapelets)]


def _count_score(counts: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Event F1 of match counts ``(C, N)``: one match per positive episode, none elsewhere.

    Per episode the expected count is 1 if it holds the class, else 0;
    ``tp = min(m, expected)``, ``fp = max(m - expected, 0)``, ``fn =
    max(expected - m, 0)``.  A positive episode with three matches earns one
    true and two false positives: extra matches inside an episode are not free.
    """
    want = y.astype(np.int64)[None, :]
    tp = np.minimum(counts, want).sum(axis=1)
    fp = np.maximum(counts - want, 0).sum(axis=1)
    fn = np.maximum(want - counts, 0).sum(axis=1)
    denom = 2 * tp + fp + fn
    return np.where(denom > 0, 2 * tp / np.maximum(denom, 1), 0.0)


def _select_pooled(state: SearchState, shapelets: dict[str, Shapelet]) -> tuple[dict, dict, dict]:
    """Return ``(shapelets, counts, scores)`` after the selection among near-ties, if any.

    ``shapelets``: the gain-best of every class.  With ``selection="count"``
    or ``"nearest"`` (:data:`POOLED`) every class's near-ties are scored in
    one call, length by length; ``counts`` and ``scores`` are the count
    selection's (empty otherwise).
    """
    params, shapelets = state.params, dict(shapelets)
    counts: dict[str, np.ndarray] = {}
    scores: dict[str, float] = {}
    if params.selection not in POOLED:
        return shapelets, counts, scores
    pools = {c: _pool_with_best(state, c) for c in shapelets}
    flat = [e.shapelet for entries in pools.values() for e in entries]
    if params.selection == "count":
        per = {} if params.stamps is not None else _per_class(pools, _pool_counts(state, flat))
        for c in shapelets:
            shapelets[c], counts[c], scores[c] = _select_by_count(state, c, pools[c], per.get(c))
    else:
        per = _per_class(pools, _discrimination.pool_distances(state.bank, flat, params.euclid))
        for c in shapelets:
            shapelets[c] = _discrimination.select_nearest(
                state.bank, state.y, c, pools[c], params.euclid, per[c]
            )
    return shapelets, counts, scores


def _pool_counts(state: SearchState, shapelets: list[Shapelet]) -> np.ndarray:
    """Return the matches ``(len(shapelets), N)`` of each near-tie in every training series.

    Length by length (:func:`~mtshapelets.shapelet.by_shape`), so a bank
    that holds one length's window statistics computes each length's once.
    """
    rule, euclid = state.params.match_rule, state.params.euclid
    out = np.empty((len(shapelets), len(state.bank)), dtype=np.int64)
    for rows in by_shape(shapelets).values():
        out[rows] = match_counts(state.bank, [shapelets[k] for k in rows], rule, euclid)
    return out


def _per_class(pools: dict[str, list[_Entry]], rows: np.ndarray) -> dict[str, np.ndarray]:
    """Split ``rows`` of every class's near-ties laid end to end (in ``pools``' order) by class."""
    ends = np.cumsum([len(entries) for entries in pools.values()])
    return dict(zip(pools, np.split(rows, ends[:-1]), strict=True))


def _select_by_count(
    state: SearchState, c: str, entries: list[_Entry], counts: np.ndarray | None
) -> tuple[Shapelet, np.ndarray, float]:
    """Pick the near-tie of ``c`` of best :func:`_count_score` (then gain, density, order).

    ``entries``: the near-ties (:func:`_pool_with_best`), ``counts`` their
    matches (:func:`_pool_counts`; None with labelled times, which score by place).
    """
    if state.params.stamps is not None:
        return _select_by_place(state, c, entries, by_shape([e.shapelet for e in entries]))
    score = _count_score(counts, state.y[c])
    order = sorted(
        range(len(entries)),
        key=lambda k: (-score[k], -entries[k].ig, entries[k].dens, entries[k].rank),
    )
    k = order[0]
    shp = entries[k].shapelet
    prov = dict(shp.provenance)
    prov["selection"] = "count"
    prov["count_score"] = float(score[k])
    prov["near_ties"] = len(entries)
    shp = Shapelet(shp.label, shp.values, shp.dims, shp.delta, shp.info_gain, shp.density, prov)
    return shp, counts[k], float(score[k])


def _select_by_place(
    state: SearchState, c: str, entries: list[_Entry], groups: dict
) -> tuple[Shapelet, np.ndarray, float]:
    """Pick the near-tie of ``c`` whose matches best hit its labelled times, then tune ``delta``."""
    stamps, euclid = state.params.stamps, state.params.euclid
    events, n_true = stamps.csr[c], stamps.n_true(c)
    cap = stamps.cap(c) if stamps.capped else 0
    score = np.empty(len(entries))
    for (_, length), rows in groups.items():
        rule = state.params.match_rule.kernel_rule(length, euclid)
        found = _supervision.place_matches(
            state.bank, [entries[k].shapelet for k in rows], rule, events, cap
        )
        score[rows] = _supervision.place_f1(found, n_true)
    order = sorted(
        range(len(entries)),
        key=lambda k: (-score[k], -entries[k].ig, entries[k].dens, entries[k].rank),
    )
    shp = entries[order[0]].shapelet
    prov = dict(shp.provenance)
    prov["near_ties"] = len(entries)
    shp = Shapelet(shp.label, shp.values, shp.dims, shp.delta, shp.info_gain, shp.density, prov)
    rule = state.params.match_rule.kernel_rule(shp.length, euclid)
    return _supervision.tune_delta(state.bank, shp, rule, events, n_true, cap)


def _pool_with_best(state: SearchState, c: str) -> list[_Entry]:
    """Return the near-ties of ``c`` (:func:`_trim_pool`), the gain-best one among them."""
    entries = _trim_pool(state, c)
    best = state.best[c]
    if not any(e.rank == best.rank for e in entries):
        entries.append(_Entry(best.ig, best.dens, best.rank, best.shapelet))
    return entries


def _trim_pool(state: SearchState, c: str) -> list[_Entry]:
    """Cut the pool of ``c`` to the near-ties of the best gain, at most ``pool_size``."""
    pool = state.pool.get(c, [])
    top = state.best[c].ig if c in state.best else max((e.ig for e in pool), default=-np.inf)
    keep = [e for e in pool if e.ig >= top - state.params.gain_slack]
    keep.sort(key=lambda e: (-e.ig, e.dens, e.rank))
    keep = keep[: state.params.pool_size]
    state.pool[c] = keep
    return list(keep)


def _step_candidates(state: SearchState, dims_t, length, extrema, use_cluster) -> dict:
    """Candidates of every class for one (dimension subset, length) step (Alg. 5-6)."""
    bank = state.bank
    euclid = state.params.euclid
    dims = np.array(dims_t, dtype=np.int64)
    sets = {}
    for c, yc in state.y.items():
        positives = np.flatnonzero(yc)
        state.n_windows += int(np.maximum(bank.lengths[positives] - length + 1, 0).sum())
        sets[c] = class_candidates(bank, positives, dims, length, extrema, None, euclid)
        if state.params.stamps is not None:
            sets[c] = _supervision.add_stamp_candidates(
                sets[c], state.params.stamps, c, positives, bank.lengths
            )
    if use_cluster:
        clustered = cluster_sets(bank, list(sets.values()), float(state.params.d_max), euclid)
        sets = dict(zip(sets, clustered, strict=True))
    state.n_candidates += sum(len(cs) for cs in sets.values())
    return sets


def _shared_candidates(state: SearchState, subsets: list, extrema) -> dict:
    """Clustered candidates of every class for every (subset, length), lengths at a time.

    ``out[(k, li)]``: the sets :func:`_step_candidates` gives for
    ``subsets[k]`` and length ``li``, computed by :func:`cluster_subsets`
    (the first round of the clustering shared between the subsets).
    """
    bank, euclid, d_max = state.bank, state.params.euclid, float(state.params.d_max)
    positives = [np.flatnonzero(yc) for yc in state.y.values()]
    out = {}
    for li, length in enumerate(state.params.lengths):
        got = cluster_subsets(bank, positives, subsets, length, extrema, d_max, euclid)
        for k, per_class in enumerate(got):
            out[(k, li)] = dict(zip(state.y, per_class, strict=True))
    return out


def _count_step(state: SearchState, sets: dict, length: int) -> dict:
    """Add one step's windows and candidates to the counts of ``state``; return ``sets``."""
    lengths = state.bank.lengths
    for yc in state.y.values():
        state.n_windows += int(np.maximum(lengths[np.flatnonzero(yc)] - length + 1, 0).sum())
    state.n_candidates += sum(len(cs) for cs in sets.values())
    return sets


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


def _scout(state: SearchState, plan: list) -> list:
    """Find a first floor per class before any candidate is scored.

    Every candidate's BMDs to the first probe stage are computed (and
    returned, one matrix per step of ``plan``, for :func:`_score` to reuse);
    per class the ``_SCOUTS`` candidates that split that stage best are
    scored on all series, and the best gain among them becomes the class's
    floor.  It is a gain a real candidate reaches, so pruning against it is
    exact; it only makes the early steps prune as hard as the late ones.
    """
    bank, y, euclid = state.bank, state.y, state.params.euclid
    idx0, sub0 = state.probe[0]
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
        g0 = _kt.gain_upper_bounds(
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
    # last step first: the d0 loop above ended on the last step's length
    for si, pairs in sorted(chosen.items(), reverse=True):
        # one BMD call per step for the scouts of every class
        _, _, dims_t, sets = plan[si]
        order, _, _, eps, starts = _flatten(sets)
        rows = np.array([row for _, row in pairs], dtype=np.int64)
        dims = np.array(dims_t, dtype=np.int64)
        q = _gather(bank, eps[rows], starts[rows], dims, sets[order[0]].length)
        dmat = bank.bmd(q, dims, euclid)
        for c in dict.fromkeys(c for c, _ in pairs):
            mine = np.array([k for k, (cc, _) in enumerate(pairs) if cc == c])
            _, gain, _, _ = _kt.train_rows(
                np.ascontiguousarray(dmat[mine]), y[c], state.params.dens_neg, -np.inf
            )
            state.floors[c] = max(state.floors.get(c, -np.inf), float(gain.max()))
    return d0s


def _score(state: SearchState, sets: dict, dims_t, di: int, li: int, d0=None) -> None:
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
        q = _gather(state.bank, eps[start:stop], starts[start:stop], dims, length)
        dmat = _features(
            state, q, dims, owner[start:stop], order, None if d0 is None else d0[start:stop]
        )
        for k, c in enumerate(order):
            rows = np.flatnonzero(owner[start:stop] == k)
            rows = rows[~np.isnan(dmat[rows, 0])]  # NaN: pruned on the probe set
            if rows.shape[0] == 0:
                continue
            _choose(state, c, sets[c], q, dmat, rows, local[start:stop], (di, li, dims_t))


def _choose(state: SearchState, c: str, cs, q, dmat, rows, local, where) -> None:
    """Threshold the candidates ``rows`` of class ``c`` and keep the best if it wins."""
    di, li, dims_t = where
    # candidates whose best split cannot reach the gain already found are not
    # given a threshold (exact: they cannot win)
    floor = state.floor(c)
    delta, gain, dens, kind = _kt.train_rows(
        np.ascontiguousarray(dmat[rows]), state.y[c], state.params.dens_neg, floor
    )
    # best of this chunk: higher gain, then lower (log) density, then earlier
    # in Alg. 1's order (dims, length, candidate)
    r = int(np.lexsort((local[rows], dens, -gain))[0])
    if kind[r] == _kt.KIND_PRUNED:
        return  # every candidate of this chunk was below the floor
    if state.params.selection in POOLED:
        _keep_near_ties(state, c, cs, q, (delta, gain, dens, kind), rows, local, where)
    g, e = float(gain[r]), float(dens[r])
    rank = (di, li, int(local[rows[r]]))
    cur = state.best.get(c)
    if cur is not None and (g, -e, _neg(rank)) <= (cur.ig, -cur.dens, _neg(cur.rank)):
        return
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
    state.best[c] = _Best(g, e, rank, shp)
    state.floors[c] = max(state.floors.get(c, -np.inf), g)


def _make_shapelet(c: str, cs, values, dims_t, trained: tuple, cand: int) -> Shapelet:
    """Build the shapelet of candidate ``cand`` of ``cs`` with its threshold ``trained``."""
    delta, gain, dens, kind = trained
    return Shapelet(
        label=c,
        values=values,
        dims=dims_t,
        delta=float(delta),
        info_gain=float(gain),
        density=float(np.exp(dens)),
        provenance={
            "episode": int(cs.episodes[cand]),
            "start": int(cs.starts[cand]),
            "threshold": _THRESHOLD_KINDS[int(kind)],
            "candidates": len(cs),
            "candidates_before_clustering": int(cs.n_before_clustering),
        },
    )


def _keep_near_ties(state: SearchState, c: str, cs, q, trained, rows, local, where) -> None:
    """Add the candidates of ``rows`` within ``gain_slack`` of the best gain to the pool."""
    delta, gain, dens, kind = trained
    di, li, dims_t = where
    top = max(float(gain.max()), state.floors.get(c, -np.inf))
    ok = np.flatnonzero((kind != _kt.KIND_PRUNED) & (gain >= top - state.params.gain_slack))
    if ok.shape[0] == 0:
        return
    ok = ok[np.lexsort((local[rows[ok]], dens[ok], -gain[ok]))][: state.params.pool_size]
    pool = state.pool.setdefault(c, [])
    for r in ok:
        cand = int(local[rows[r]])
        shp = _make_shapelet(
            c, cs, q[rows[r]].T, dims_t, (delta[r], gain[r], dens[r], kind[r]), cand
        )
        pool.append(_Entry(float(gain[r]), float(dens[r]), (di, li, cand), shp))
    if len(pool) > 4 * state.params.pool_size:
        _trim_pool(state, c)


def _features(state: SearchState, q, dims, owner, order, d0=None) -> np.ndarray:
    """Alg. 2: BMD ``(C, N)`` of the candidates ``q`` to every training series.

    With enough series the BMDs are computed stage by stage over the
    :func:`probe_stages` of the series (a sixteenth at a time up to a
    quarter, then eighths up to a half, then quarters).  Before each stage, a
    candidate whose gain bound over every possible placement of the series
    still unknown (:func:`~mtshapelets._kernels.threshold.gain_upper_bound`)
    stays below the gain its class already reached cannot win; it is dropped
    and its row left NaN.  Exact: the model is the same as without the
    cascade.  ``d0``: the BMDs to the first stage, when already known.
    """
    bank, euclid, floors = state.bank, state.params.euclid, state.floors
    if state.probe is None or not floors:
        return bank.bmd(q, dims, euclid)
    n_cand = q.shape[0]
    dmat = np.full((n_cand, len(bank)), np.nan)
    need = np.arange(n_cand)
    known = np.zeros(0, dtype=np.int64)
    # labels per class of ``order``; classes without a floor never prune
    has_floor = np.array([c in floors for c in order])
    floor_of = np.array([state.floor(c) for c in order])
    y_all = np.array([state.y[c] for c in order])
    for s, (idx, sub) in enumerate(state.probe):
        if s > 0:
            need = _prune(dmat, need, known, owner, y_all, has_floor, floor_of)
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


def _prune(dmat, need, known, owner, y_all, has_floor, floor_of) -> np.ndarray:
    """Keep the candidates of ``need`` whose gain bound can still reach their floor."""
    unknown = np.ones(dmat.shape[1], dtype=bool)
    unknown[known] = False
    yu = y_all[:, unknown]
    cand = need[has_floor[owner[need]]]
    ub = _kt.gain_upper_bounds(
        np.ascontiguousarray(dmat[np.ix_(cand, known)]),
        owner[cand],
        np.ascontiguousarray(y_all[:, known]),
        yu.sum(axis=1).astype(np.float64),
        (~yu).sum(axis=1).astype(np.float64),
        # only whether a bound reaches the floor matters: stop there
        floor_of - _GAIN_TOL,
    )
    drop = np.zeros(dmat.shape[0], dtype=bool)
    drop[cand[ub < floor_of[owner[cand]] - _GAIN_TOL]] = True
    return need[~drop[need]]


def _neg(rank: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(-v for v in rank)
