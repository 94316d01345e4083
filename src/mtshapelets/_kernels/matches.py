"""Matches of candidates in series: the detection rules of Alg. 4 and its variants (private).

Two rules turn a distance profile into matches (events):

* ``minima`` (the paper): strict relative minima of order ``k`` of the
  profile clipped at ``delta`` (``argrelmin(mode="clip")``: the first and
  last offsets never qualify);
* ``excursion``: every maximal run of offsets with a distance below
  ``delta``, runs separated by at most ``gap`` offsets at or above ``delta``
  merged, gives one match at the run's smallest distance (the first on ties).

:func:`mtshapelets._kernels.sweep.count_bank` counts the matches of many
candidates in every series of a bank with these rules and the arithmetic of
:func:`~mtshapelets._kernels.sweep.bmd_bank`, so the counts are those
:func:`mtshapelets.detection.detect_shapelet` finds.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtshapelets._config import NJIT_FLAGS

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
def _is_minimum(d: np.ndarray, i: int, order: int) -> bool:
    """Whether ``d[i]`` is strictly below every other ``d[j]``, ``|j - i| <= order``."""
    v = d[i]
    for j in range(max(0, i - order), min(d.shape[0] - 1, i + order) + 1):
        if j != i and not v < d[j]:
            return False
    return True


@njit(**NJIT_FLAGS)
def minima_offsets(d: np.ndarray, order: int) -> np.ndarray:
    """Offsets of the strict relative minima of order ``order`` of ``d`` (argrelmin, clip).

    The first and last offsets never qualify.
    """
    m = d.shape[0]
    out = np.empty(m, dtype=np.int64)
    n_out = 0
    for i in range(1, m - 1):
        if _is_minimum(d, i, order):
            out[n_out] = i
            n_out += 1
    return out[:n_out]


@njit(**NJIT_FLAGS)
def _profile(acc: np.ndarray, nw: int, scale: float, euclid: bool) -> np.ndarray:
    """Turn the un-normalised sums ``acc[:nw]`` into a distance profile (a new array)."""
    prof = np.empty(nw)
    for i in range(nw):
        v = acc[i] / scale
        if euclid:
            v = np.sqrt(v)
        prof[i] = v
    return prof


@njit(**NJIT_FLAGS)
def _clip(prof: np.ndarray, delta: float) -> np.ndarray:
    """Clip ``prof`` at ``delta`` in place (a NaN becomes ``delta``); return it."""
    for i in range(prof.shape[0]):
        if not prof[i] < delta:
            prof[i] = delta
    return prof


@njit(**NJIT_FLAGS)
def _count_matches(
    acc: np.ndarray, nw: int, scale: float, euclid: bool, delta: float, rule: tuple[int, int]
) -> int:
    """Count the matches of the profile in ``acc[:nw]``, ``rule = (RULE_*, order or gap)``."""
    kind, param = rule
    n = 0
    if kind == RULE_MINIMA:
        clipped = _clip(_profile(acc, nw, scale, euclid), delta)
        for i in range(1, nw - 1):
            if _is_minimum(clipped, i, param):
                n += 1
        return n
    # below-delta runs, merged across gaps of at most param offsets
    last = -param - 2
    for i in range(nw):
        v = acc[i] / scale
        if euclid:
            v = np.sqrt(v)
        if v < delta:
            if i - last - 1 > param:
                n += 1
            last = i
    return n


@njit(**NJIT_FLAGS)
def _profile_offsets(
    acc: np.ndarray, nw: int, scale: float, euclid: bool, delta: float, rule: tuple[int, int, int]
) -> np.ndarray:
    """Offsets of the matches of the profile in ``acc[:nw]``, ``rule = (RULE_*, param, cap)``."""
    kind, param, cap = rule
    prof = _profile(acc, nw, scale, euclid)
    if kind == RULE_EXCURSION:
        return _capped(excursion_offsets(prof, delta, param), prof, cap)
    return _capped(minima_offsets(_clip(prof, delta), param), prof, cap)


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
