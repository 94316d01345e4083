"""Matches of candidates in series: the detection rules of Alg. 4 and its variants (private).

Two rules turn a distance profile into matches (events):

* ``minima`` (the paper): strict relative minima of order ``k`` of the
  profile clipped at ``delta`` (``argrelmin(mode="clip")``: the first and
  last offsets never qualify);
* ``excursion``: every maximal run of offsets with a distance below
  ``delta``, runs separated by at most ``gap`` offsets at or above ``delta``
  merged, gives one match at the run's smallest distance (the first on ties).

:func:`count_bank` counts the matches of many candidates in every series of a
bank with the arithmetic of :func:`mtshapelets._kernels.distance.bmd_bank`,
so the counts are those :func:`mtshapelets.detection.detect_shapelet` finds.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS
from mtshapelets._kernels.distance import BLOCK, _block_profiles, balanced_groups, fill_windows

RULE_MINIMA = 0
RULE_EXCURSION = 1


@njit(**NJIT_FLAGS)
def excursion_offsets(prof: np.ndarray, delta: float, gap: int) -> np.ndarray:
    """Offset of the smallest distance of every below-``delta`` run (runs ``gap`` apart merged)."""
    m = prof.shape[0]
    out = np.empty(m, dtype=np.int64)
    n_out = 0
    open_ = False
    best = 0.0
    arg = 0
    last = 0
    for i in range(m):
        v = prof[i]
        if v < delta:
            if open_ and i - last - 1 <= gap:
                if v < best:
                    best = v
                    arg = i
            else:
                if open_:
                    out[n_out] = arg
                    n_out += 1
                open_ = True
                best = v
                arg = i
            last = i
    if open_:
        out[n_out] = arg
        n_out += 1
    return out[:n_out]


@njit(**NJIT_FLAGS)
def _count_minima(acc: np.ndarray, nw: int, scale: float, euclid: bool, delta: float, order: int):
    """Strict relative minima of order ``order`` of the clipped profile in ``acc[:nw]``."""
    clipped = np.empty(nw)
    for i in range(nw):
        v = acc[i] / scale
        if euclid:
            v = np.sqrt(v)
        clipped[i] = v if v < delta else delta
    n = 0
    for i in range(1, nw - 1):
        v = clipped[i]
        ok = True
        for j in range(max(0, i - order), min(nw - 1, i + order) + 1):
            if j != i and not v < clipped[j]:
                ok = False
                break
        if ok:
            n += 1
    return n


@njit(**NJIT_FLAGS)
def _count_excursions(acc: np.ndarray, nw: int, scale: float, euclid: bool, delta: float, gap: int):
    """Below-``delta`` runs (merged across ``gap``) of the profile in ``acc[:nw]``."""
    n = 0
    last = -gap - 2
    for i in range(nw):
        v = acc[i] / scale
        if euclid:
            v = np.sqrt(v)
        if v < delta:
            if i - last - 1 > gap:
                n += 1
            last = i
    return n


@njit(**NJIT_PARALLEL_FLAGS)
def count_bank(
    q: np.ndarray,
    dims: np.ndarray,
    data: np.ndarray,
    stats: tuple[np.ndarray, np.ndarray],
    bank: tuple[np.ndarray, np.ndarray],
    deltas: np.ndarray,
    rule: tuple[int, int, bool],
    n_groups: int,
) -> np.ndarray:
    """Count the matches ``(C, N)`` of every candidate (threshold ``deltas[c]``) in every series.

    ``q``, ``dims``, ``data`` as in ``bmd_bank`` (``q.shape[0]`` a multiple
    of :data:`BLOCK`); ``stats = (mean, inv)``, ``bank = (offsets, lengths)``;
    ``rule = (RULE_*, order or gap, euclid)``.  A series shorter than the
    candidate has no match.
    """
    mean, inv = stats
    offsets, lengths = bank
    kind, param, euclid = rule
    n_cand = q.shape[0]
    k = q.shape[1]
    length = q.shape[2]
    scale = float(length * k)
    n_series = offsets.shape[0]
    out = np.zeros((n_cand, n_series), dtype=np.int64)
    n_windows = np.maximum(lengths - length + 1, 0).astype(np.float64)
    ptr, items = balanced_groups(n_windows, max(1, min(n_groups, n_series)))
    max_nw = max(1, int(n_windows.max())) if n_series > 0 else 1
    for g in prange(ptr.shape[0] - 1):
        z_buf = np.empty(k * length * max_nw)
        acc_buf = np.empty(BLOCK * max_nw)
        for t in range(ptr[g], ptr[g + 1]):
            e = items[t]
            nw = lengths[e] - length + 1
            if nw <= 0:
                continue
            z = z_buf[: k * length * nw].reshape((k, length, nw))
            fill_windows(data, mean, inv, dims, offsets[e], nw, length, z)
            acc = acc_buf[: BLOCK * nw].reshape((BLOCK, nw))
            for c0 in range(0, n_cand, BLOCK):
                _block_profiles(q, c0, z, nw, euclid, acc)
                for b in range(BLOCK):
                    if kind == RULE_MINIMA:
                        n = _count_minima(acc[b], nw, scale, euclid, deltas[c0 + b], param)
                    else:
                        n = _count_excursions(acc[b], nw, scale, euclid, deltas[c0 + b], param)
                    out[c0 + b, e] = n
    return out


@njit(**NJIT_FLAGS)
def _profile_offsets(
    acc: np.ndarray, nw: int, scale: float, euclid: bool, delta: float, rule: tuple[int, int, int]
) -> np.ndarray:
    """Offsets of the matches of the profile in ``acc[:nw]``, ``rule = (RULE_*, param, cap)``."""
    kind, param, cap = rule
    prof = np.empty(nw)
    for i in range(nw):
        v = acc[i] / scale
        if euclid:
            v = np.sqrt(v)
        prof[i] = v
    if kind == RULE_EXCURSION:
        return _capped(excursion_offsets(prof, delta, param), prof, cap)
    out = np.empty(nw, dtype=np.int64)
    n = 0
    for i in range(nw):
        if not prof[i] < delta:
            prof[i] = delta
    for i in range(1, nw - 1):
        v = prof[i]
        ok = True
        for j in range(max(0, i - param), min(nw - 1, i + param) + 1):
            if j != i and not v < prof[j]:
                ok = False
                break
        if ok:
            out[n] = i
            n += 1
    return _capped(out[:n], prof, cap)


@njit(**NJIT_FLAGS)
def _capped(found: np.ndarray, prof: np.ndarray, cap: int) -> np.ndarray:
    """Keep the ``cap`` matches of smallest distance (earlier on ties); ``cap <= 0``: all."""
    if cap <= 0 or found.shape[0] <= cap:
        return found
    d = prof[found]
    keep = np.sort(np.argsort(d, kind="mergesort")[:cap])
    return found[keep]


@njit(**NJIT_FLAGS)
def matched_count(preds: np.ndarray, trues: np.ndarray, window: float) -> int:
    """Count the true positives of Alg. 7 (``match_events``) for sorted unique indices.

    Each true event claims its nearest prediction (the earlier on a tie) if
    nearer than ``window``; a prediction claimed several times counts once.
    """
    n_p = preds.shape[0]
    if n_p == 0:
        return 0
    claimed = np.zeros(n_p, dtype=np.bool_)
    k = 0
    for j in range(trues.shape[0]):
        e = trues[j]
        while k < n_p and preds[k] < e:
            k += 1
        # preds[k-1] < e <= preds[k]
        best = k if k < n_p else k - 1
        if k > 0 and e - preds[k - 1] <= abs(preds[best] - e):
            best = k - 1
        if abs(preds[best] - e) < window:
            claimed[best] = True
    return int(claimed.sum())


@njit(**NJIT_PARALLEL_FLAGS)
def place_bank(
    q: np.ndarray,
    dims: np.ndarray,
    data: np.ndarray,
    stats: tuple[np.ndarray, np.ndarray],
    bank: tuple[np.ndarray, np.ndarray],
    deltas: np.ndarray,
    rule: tuple[int, int, bool],
    events: tuple[np.ndarray, np.ndarray],
    cap: int,
    n_groups: int,
) -> np.ndarray:
    """Count matches and matched true events ``(C, N, 2)`` of every candidate per series.

    As :func:`count_bank`, and ``events = (ptr, idx)``: the CSR of the
    sorted true event indices of each series; ``cap > 0`` keeps the ``cap``
    matches of smallest distance per series (``detection.apply_cap``).  ``out[c, e, 0]`` holds the
    matches (events at ``offset + l // 2``), ``out[c, e, 1]`` how many of
    them Alg. 7 pairs with a true event within ``l`` samples.
    """
    mean, inv = stats
    offsets, lengths = bank
    kind, param, euclid = rule
    ev_ptr, ev_idx = events
    n_cand = q.shape[0]
    k = q.shape[1]
    length = q.shape[2]
    half = length // 2
    scale = float(length * k)
    n_series = offsets.shape[0]
    out = np.zeros((n_cand, n_series, 2), dtype=np.int64)
    n_windows = np.maximum(lengths - length + 1, 0).astype(np.float64)
    ptr, items = balanced_groups(n_windows, max(1, min(n_groups, n_series)))
    max_nw = max(1, int(n_windows.max())) if n_series > 0 else 1
    for g in prange(ptr.shape[0] - 1):
        z_buf = np.empty(k * length * max_nw)
        acc_buf = np.empty(BLOCK * max_nw)
        for t in range(ptr[g], ptr[g + 1]):
            e = items[t]
            nw = lengths[e] - length + 1
            if nw <= 0:
                continue
            trues = ev_idx[ev_ptr[e] : ev_ptr[e + 1]]
            z = z_buf[: k * length * nw].reshape((k, length, nw))
            fill_windows(data, mean, inv, dims, offsets[e], nw, length, z)
            acc = acc_buf[: BLOCK * nw].reshape((BLOCK, nw))
            for c0 in range(0, n_cand, BLOCK):
                _block_profiles(q, c0, z, nw, euclid, acc)
                for b in range(BLOCK):
                    found = _profile_offsets(
                        acc[b], nw, scale, euclid, deltas[c0 + b], (kind, param, cap)
                    )
                    out[c0 + b, e, 0] = found.shape[0]
                    out[c0 + b, e, 1] = matched_count(found + half, trues, float(length))
    return out
