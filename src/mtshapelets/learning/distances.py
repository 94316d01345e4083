"""Alg. 2 in the search: BMD features of the candidates, over a probe cascade.

With 30 or more training series the BMDs of a chunk of candidates are
computed stage by stage over a probe cascade of the series
(:func:`probe_stages`), and completed only for the candidates whose gain
bound can still reach their class's floor (exact: the model is the same as
without the cascade).  :func:`scout_floors` finds a first floor per class before
any candidate is scored.
"""

from __future__ import annotations

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets._kernels import threshold as _kt
from mtshapelets._kernels import windows as _kw
from mtshapelets.learning.state import SearchState

#: candidates per call of the BMD kernel: bounds memory whatever the pruning.
CHUNK = 4096


#: from this many training series on, BMDs are computed stage by stage and
#: completed only for candidates that can still win (see ``features``).
PROBE_MIN = 30


#: the probe cascade: the series fall into 16 residue classes (index modulo
#: 16), taken in bit-reversed order so that every prefix is spread evenly;
#: stage ``j`` holds the next ``_PROBE_STAGES[j]`` classes (see :func:`probe_stages`)
_PROBE_STAGES = (1, 1, 1, 1, 2, 2, 4, 4)


#: candidates per class scored on all series before the rest (:func:`scout_floors`)
_SCOUTS = 3


#: a gain bound must fall this far below the floor to prune: a margin over
#: rounding, so a candidate that reaches the floor exactly is never dropped
_GAIN_TOL = 1e-12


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


def flatten(sets: dict) -> tuple | None:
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


def gather(
    bank: SeriesBank, eps: np.ndarray, starts: np.ndarray, dims: np.ndarray, length: int
) -> np.ndarray:
    """z-normalised candidates ``(C, k, l)`` at ``starts`` of episodes ``eps``."""
    mean, inv = bank.stats(length)
    pos = bank.offsets[eps] + starts
    return _kw.gather_znorm(bank.data, mean, inv, dims, pos, length)


def scout_floors(state: SearchState, plan: list) -> list:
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
        flat = flatten(sets)
        if flat is None:
            d0s.append(None)
            continue
        order, owner, _, eps, starts = flat
        dims = np.array(dims_t, dtype=np.int64)
        length = sets[order[0]].length
        d0 = np.empty((owner.shape[0], idx0.shape[0]))
        for a in range(0, owner.shape[0], CHUNK):
            b = min(a + CHUNK, owner.shape[0])
            q = gather(bank, eps[a:b], starts[a:b], dims, length)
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
        order, _, _, eps, starts = flatten(sets)
        rows = np.array([row for _, row in pairs], dtype=np.int64)
        dims = np.array(dims_t, dtype=np.int64)
        q = gather(bank, eps[rows], starts[rows], dims, sets[order[0]].length)
        dmat = bank.bmd(q, dims, euclid)
        for c in dict.fromkeys(c for c, _ in pairs):
            mine = np.array([k for k, (cc, _) in enumerate(pairs) if cc == c])
            _, gain, _, _ = _kt.train_rows(
                np.ascontiguousarray(dmat[mine]), y[c], state.params.dens_neg, -np.inf
            )
            state.floors[c] = max(state.floors.get(c, -np.inf), float(gain.max()))
    return d0s


def features(state: SearchState, q, dims, owner, order, d0=None) -> np.ndarray:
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
