"""Sweeps of candidates over a bank of series: BMD, match counts, placed matches (private).

:func:`sweep_bank` is the one loop over a bank: the series are dealt to one
group per thread (:func:`~mtshapelets._kernels.distance.balanced_groups`),
each series's z-normalised windows are built once into the group's buffers
(:func:`~mtshapelets._kernels.distance.fill_windows`) and every block of
:data:`~mtshapelets._kernels.distance.BLOCK` candidates is swept over them
(:func:`~mtshapelets._kernels.distance._block_profiles`).  What it keeps of
each distance profile is the task's:

* :data:`KEEP_BEST`: the best match distance (Eq. 1), :func:`bmd_bank`;
* :data:`KEEP_COUNT`: the number of matches under a detection rule of
  :mod:`~mtshapelets._kernels.matches`, :func:`count_bank`;
* :data:`KEEP_PLACED`: the matches and how many of them Alg. 7 pairs with a
  true event, :func:`place_bank`.

Every output cell is computed by exactly one task in a fixed order, so the
results do not depend on the grouping or the number of threads, and the three
kernels share the arithmetic of the profiles to the last bit: the counts are
those :func:`mtshapelets.detection.detect_shapelet` finds with the distances
:func:`bmd_bank` gives.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS
from mtshapelets._kernels.distance import BLOCK, _block_profiles, balanced_groups, fill_windows
from mtshapelets._kernels.matches import (
    RULE_MINIMA,
    _count_matches,
    _profile_offsets,
    matched_count,
)

#: what :func:`sweep_bank` keeps of each profile
KEEP_BEST = 0
KEEP_COUNT = 1
KEEP_PLACED = 2


@njit(**NJIT_FLAGS)
def _best(acc: np.ndarray, nw: int, scale: float, euclid: bool) -> float:
    """Smallest distance of the (un-normalised) profile in ``acc[:nw]``."""
    best = acc[0]
    for i in range(1, nw):
        if acc[i] < best:
            best = acc[i]
    return np.sqrt(best / scale) if euclid else best / scale


@njit(**NJIT_PARALLEL_FLAGS)
def sweep_bank(q, dims, data, stats, bank, euclid, n_groups, task):
    """Sweep every candidate over every series; keep what ``task`` asks of each profile.

    ``q`` ``(C, k, l)`` z-normalised candidates (``C`` a multiple of
    :data:`BLOCK`), ``dims`` the rows of ``data`` ``(D, total)`` they are
    compared with, ``stats = (mean, inv)`` the window statistics,
    ``bank = (offsets, lengths)``.  ``task = (keep, deltas, rule, events,
    cap)``: ``keep`` one of ``KEEP_*``; for the counts ``deltas[c]`` is the
    threshold of candidate ``c``, ``rule = (RULE_*, order or gap)``,
    ``events = (ptr, idx)`` the CSR of the sorted true event indices of each
    series and ``cap`` the count cap of :data:`KEEP_PLACED`.

    Returns ``(best, counts)``: ``best`` ``(C, N)`` float64 for
    :data:`KEEP_BEST` (``+inf`` where a series is shorter than the
    candidates), else ``(0, N)``; ``counts`` ``(C, N, 1)`` int64 for
    :data:`KEEP_COUNT`, ``(C, N, 2)`` for :data:`KEEP_PLACED` (0 where a
    series is shorter), else ``(0, N, 1)``.
    """
    keep, deltas, rule, events, cap = task
    kind, param = rule
    ev_ptr, ev_idx = events
    mean, inv = stats
    offsets, lengths = bank
    n_cand = q.shape[0]
    k = q.shape[1]
    length = q.shape[2]
    scale = float(length * k)
    n_series = offsets.shape[0]
    best = np.full((n_cand if keep == KEEP_BEST else 0, n_series), np.inf)
    n_counts = 0 if keep == KEEP_BEST else n_cand
    counts = np.zeros((n_counts, n_series, 2 if keep == KEEP_PLACED else 1), dtype=np.int64)
    n_windows = np.maximum(lengths - length + 1, 0).astype(np.float64)
    ptr, items = balanced_groups(n_windows, max(1, min(n_groups, n_series)))
    max_nw = max(1, int(n_windows.max())) if n_series > 0 else 1
    for g in prange(ptr.shape[0] - 1):
        # one buffer per group, reused by its series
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
                for c in range(c0, c0 + BLOCK):
                    prof = acc[c - c0]
                    if keep == KEEP_BEST:
                        best[c, e] = _best(prof, nw, scale, euclid)
                    elif keep == KEEP_COUNT:
                        counts[c, e, 0] = _count_matches(prof, nw, scale, euclid, deltas[c], rule)
                    else:
                        rule_cap = (kind, param, cap)
                        found = _profile_offsets(prof, nw, scale, euclid, deltas[c], rule_cap)
                        trues = ev_idx[ev_ptr[e] : ev_ptr[e + 1]]
                        counts[c, e, 0] = found.shape[0]
                        counts[c, e, 1] = matched_count(found + length // 2, trues, float(length))
    return best, counts


@njit(**NJIT_FLAGS)
def _task(keep, deltas, rule, events, cap):
    """Build the ``task`` of :func:`sweep_bank` (one type for all three kernels)."""
    return (np.int64(keep), deltas, (np.int64(rule[0]), np.int64(rule[1])), events, np.int64(cap))


@njit(**NJIT_FLAGS)
def bmd_bank(
    q: np.ndarray,
    dims: np.ndarray,
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    offsets: np.ndarray,
    lengths: np.ndarray,
    euclid: bool,
    n_groups: int,
) -> np.ndarray:
    """BMD of every candidate against every series: ``(C, N)``.

    ``q.shape[0]`` must be a multiple of :data:`BLOCK` (pad with copies).
    A series shorter than the candidate gets ``+inf``.  The series are dealt
    to ``n_groups`` groups (one per thread) by their number of windows.
    """
    none = np.empty(0, dtype=np.int64)
    task = _task(KEEP_BEST, np.empty(0), (RULE_MINIMA, 0, euclid), (none, none), 0)
    return sweep_bank(q, dims, data, (mean, inv), (offsets, lengths), euclid, n_groups, task)[0]


@njit(**NJIT_FLAGS)
def count_bank(q, dims, data, stats, bank, deltas, rule, n_groups) -> np.ndarray:
    """Count the matches ``(C, N)`` of every candidate (threshold ``deltas[c]``) in every series.

    ``q``, ``dims``, ``data`` as in :func:`bmd_bank`; ``stats = (mean,
    inv)``, ``bank = (offsets, lengths)``; ``rule = (RULE_*, order or gap,
    euclid)``.  A series shorter than the candidate has no match.
    """
    none = np.empty(0, dtype=np.int64)
    task = _task(KEEP_COUNT, deltas, rule, (none, none), 0)
    counts = sweep_bank(q, dims, data, stats, bank, rule[2], n_groups, task)[1]
    return counts.reshape((counts.shape[0], counts.shape[1]))


@njit(**NJIT_FLAGS)
def place_bank(q, dims, data, stats, bank, deltas, rule, events, cap, n_groups) -> np.ndarray:
    """Count matches and matched true events ``(C, N, 2)`` of every candidate per series.

    As :func:`count_bank`, and ``events = (ptr, idx)``: the CSR of the
    sorted true event indices of each series; ``cap > 0`` keeps the ``cap``
    matches of smallest distance per series (``detection.apply_cap``).
    ``out[c, e, 0]`` holds the matches (events at ``offset + l // 2``),
    ``out[c, e, 1]`` how many of them Alg. 7 pairs with a true event within
    ``l`` samples.
    """
    task = _task(KEEP_PLACED, deltas, rule, events, cap)
    return sweep_bank(q, dims, data, stats, bank, rule[2], n_groups, task)[1]
