"""Selection (Alg. 1): the best candidate per class, and the selections among near-ties.

:func:`choose` thresholds a chunk of candidates of one class (Alg. 3,
:mod:`~mtshapelets.learning.thresholds`) and keeps the best if it beats the
class's best so far: highest information gain, then lower density at the
threshold, then Alg. 1's order.  With ``selection="count"`` or
``"nearest"`` (and with time stamps) the near-ties of the best gain are kept
in a pool, and :func:`select_pooled` picks among them by match counts, by
the nearest other class (:mod:`~mtshapelets.learning.nearest`) or by the
labelled times (:mod:`~mtshapelets.learning.timestamps`).
"""

from __future__ import annotations

import numba
import numpy as np

from mtshapelets._bank import SeriesBank, pad_block, znorm_candidates
from mtshapelets._kernels import sweep as _ksw
from mtshapelets._kernels import threshold as _kt
from mtshapelets.learning import nearest, timestamps
from mtshapelets.learning.state import POOLED, MatchRule, SearchState, _Best, _Entry, _neg
from mtshapelets.learning.thresholds import THRESHOLD_KINDS
from mtshapelets.shapelet import Shapelet, by_shape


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

    Per episode the expected count is 1 if it holds the class, else 0 (``y``
    of ints: the labelled counts of label multisets);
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


def select_pooled(state: SearchState, shapelets: dict[str, Shapelet]) -> tuple[dict, dict, dict]:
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
        per = _per_class(pools, nearest.pool_distances(state.bank, flat, params.euclid))
        for c in shapelets:
            shapelets[c] = nearest.select_nearest(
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
    stamps = state.params.stamps
    if stamps is not None:
        if stamps.known is not None and stamps.n_timed(c) < stamps.min_timed:
            return state.best[c].shapelet, None, float("nan")  # too few times to place by
        return _select_by_place(state, c, entries, by_shape([e.shapelet for e in entries]))
    want = state.y[c] if state.params.counts is None else state.params.counts[c]
    score = _count_score(counts, want)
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
        found = timestamps.place_matches(
            state.bank, [entries[k].shapelet for k in rows], rule, events, cap
        )
        score[rows] = stamps.score(found, c)
    order = sorted(
        range(len(entries)),
        key=lambda k: (-score[k], -entries[k].ig, entries[k].dens, entries[k].rank),
    )
    shp = entries[order[0]].shapelet
    prov = dict(shp.provenance)
    prov["near_ties"] = len(entries)
    shp = Shapelet(shp.label, shp.values, shp.dims, shp.delta, shp.info_gain, shp.density, prov)
    rule = state.params.match_rule.kernel_rule(shp.length, euclid)
    mixed = None if stamps.known is None else (lambda found: stamps.score(found, c))
    return timestamps.tune_delta(state.bank, shp, rule, events, n_true, cap, mixed)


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


def choose(state: SearchState, c: str, cs, q, dmat, rows, local, where) -> None:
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
            "threshold": THRESHOLD_KINDS[int(kind[r])],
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
            "threshold": THRESHOLD_KINDS[int(kind)],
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
