"""The shapelet search of ``fit`` (Alg. 1): every (dimension subset, length) step in turn.

For each step the stages run in order: the candidates of every class
(:mod:`~mtshapelets.learning.candidates`, Alg. 5-6; with time stamps, the
windows at the labelled times too, :mod:`~mtshapelets.learning.timestamps`),
their BMD features (:mod:`~mtshapelets.learning.distances`, Alg. 2), their
thresholds and the class's best so far (:mod:`~mtshapelets.learning.selection`,
Alg. 3 and Alg. 1's choice).  After the last step the selections among
near-ties run (:func:`~mtshapelets.learning.selection.select_pooled`).
Everything the search knows while it runs lives in one
:class:`~mtshapelets.learning.state.SearchState`.

The search is exhaustive over every non-empty dimension subset and candidate
length.  With 30 or more series, BMDs are computed stage by stage over a probe
cascade of the series and completed only for candidates that can still win
(exact: the model is the same as without the cascade).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets.learning import timestamps
from mtshapelets.learning.candidates import (
    MAX_SHARED_DIMS,
    PRUNING,
    bank_extrema,
    class_candidates,
    cluster_sets,
    cluster_subsets,
)
from mtshapelets.learning.distances import (
    CHUNK,
    PROBE_MIN,
    features,
    flatten,
    gather,
    probe_stages,
    scout_floors,
)
from mtshapelets.learning.lengths import dimension_subsets
from mtshapelets.learning.selection import choose, select_pooled
from mtshapelets.learning.state import POOLED, SearchParams, SearchResult, SearchState, _neg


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
    if n >= PROBE_MIN:
        probe = [(idx, bank.subset(idx)) for idx in probe_stages(n)]
    y = {c: np.array([c in lab for lab in label_sets]) for c in classes}
    state = SearchState(params, bank, y, probe)
    use_extrema, use_cluster = PRUNING[params.pruning]
    extrema = bank_extrema(bank, int(params.w_ext)) if use_extrema else None
    # with clustering the candidates are few: collect them all, scout a first
    # floor per class, then score (scout); without, stream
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
        d0s = scout_floors(state, plan)
        for k, ((di, li, dims_t, sets), d0) in enumerate(zip(plan, d0s, strict=True)):
            _score(state, sets, dims_t, di, li, d0)
            if progress is not None:
                progress(f"scored {k + 1}/{len(plan)}: dims {dims_t} length {params.lengths[li]}")
    best = state.best
    shapelets, counts, scores = select_pooled(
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
            sets[c] = timestamps.add_stamp_candidates(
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


def _score(state: SearchState, sets: dict, dims_t, di: int, li: int, d0=None) -> None:
    """Alg. 2 + Alg. 3 for the candidates of one (dims, length), all classes at once.

    Candidates of every class are scored in chunks of at most ``CHUNK``
    (one BMD kernel call each), so memory does not grow with their number.
    ``d0`` holds their BMDs to the first probe stage when already known.
    """
    flat = flatten(sets)
    if flat is None:
        return
    order, owner, local, eps, starts = flat
    dims = np.array(dims_t, dtype=np.int64)
    length = sets[order[0]].length
    for start in range(0, owner.shape[0], CHUNK):
        stop = min(start + CHUNK, owner.shape[0])
        q = gather(state.bank, eps[start:stop], starts[start:stop], dims, length)
        dmat = features(
            state, q, dims, owner[start:stop], order, None if d0 is None else d0[start:stop]
        )
        for k, c in enumerate(order):
            rows = np.flatnonzero(owner[start:stop] == k)
            rows = rows[~np.isnan(dmat[rows, 0])]  # NaN: pruned on the probe set
            if rows.shape[0] == 0:
                continue
            choose(state, c, sets[c], q, dmat, rows, local[start:stop], (di, li, dims_t))
