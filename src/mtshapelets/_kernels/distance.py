"""Distance profiles and best match distances (Eq. 1) over a bank of series.

Layout conventions (chosen for the inner loop, never exposed publicly):

* ``data``: ``(D, total)`` float64, the series of a bank concatenated along
  time, one row per dimension; ``offsets``/``lengths`` locate each series.
* ``mean``/``inv``: window statistics from :func:`stats.bank_stats`.
* ``q``: candidates ``(C, k, l)``, already z-normalised, dimension-major so
  that one candidate channel is contiguous.
* ``dims``: ``(k,)`` int64 rows of ``data`` that candidate channel ``x``
  is compared with.

The hot loop runs over window offsets ``i`` (contiguous, SIMD-friendly) for
a block of four candidates at once, so each z-normalised series value is
computed once and used four times.  Sums run in a fixed order, so results do
not depend on the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS

BLOCK = 4


@njit(**NJIT_FLAGS)
def _accumulate_block(
    q: np.ndarray,
    c0: int,
    dims: np.ndarray,
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    o: int,
    nw: int,
    euclid: bool,
    acc: np.ndarray,
) -> None:
    """``acc[b, i] = sum_x sum_j dist(q[c0+b, x, j], z(series window i)[x][j])``."""
    length = q.shape[2]
    for b in range(BLOCK):
        for i in range(nw):
            acc[b, i] = 0.0
    for xi in range(dims.shape[0]):
        row = dims[xi]
        t = data[row]
        mu = mean[row, o : o + nw]
        sc = inv[row, o : o + nw]
        a0 = acc[0]
        a1 = acc[1]
        a2 = acc[2]
        a3 = acc[3]
        for j in range(length):
            q0 = q[c0, xi, j]
            q1 = q[c0 + 1, xi, j]
            q2 = q[c0 + 2, xi, j]
            q3 = q[c0 + 3, xi, j]
            tj = t[o + j : o + j + nw]
            if euclid:
                for i in range(nw):
                    z = (tj[i] - mu[i]) * sc[i]
                    d0 = q0 - z
                    d1 = q1 - z
                    d2 = q2 - z
                    d3 = q3 - z
                    a0[i] += d0 * d0
                    a1[i] += d1 * d1
                    a2[i] += d2 * d2
                    a3[i] += d3 * d3
            else:
                for i in range(nw):
                    z = (tj[i] - mu[i]) * sc[i]
                    a0[i] += abs(q0 - z)
                    a1[i] += abs(q1 - z)
                    a2[i] += abs(q2 - z)
                    a3[i] += abs(q3 - z)


@njit(**NJIT_PARALLEL_FLAGS)
def bmd_bank(
    q: np.ndarray,
    dims: np.ndarray,
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    offsets: np.ndarray,
    lengths: np.ndarray,
    euclid: bool,
) -> np.ndarray:
    """BMD of every candidate against every series: ``(C, N)``.

    ``q.shape[0]`` must be a multiple of :data:`BLOCK` (pad with copies).
    A series shorter than the candidate gets ``+inf``.
    """
    n_cand = q.shape[0]
    length = q.shape[2]
    cells = length * dims.shape[0]
    n_series = offsets.shape[0]
    n_blocks = n_cand // BLOCK
    out = np.empty((n_cand, n_series))
    max_nw = 0
    for e in range(n_series):
        max_nw = max(max_nw, lengths[e] - length + 1)
    for task in prange(n_series * n_blocks):
        e = task // n_blocks
        c0 = (task % n_blocks) * BLOCK
        nw = lengths[e] - length + 1
        if nw <= 0:
            for b in range(BLOCK):
                out[c0 + b, e] = np.inf
            continue
        acc = np.empty((BLOCK, nw))
        _accumulate_block(q, c0, dims, data, mean, inv, offsets[e], nw, euclid, acc)
        for b in range(BLOCK):
            best = acc[b, 0]
            for i in range(1, nw):
                if acc[b, i] < best:
                    best = acc[b, i]
            if euclid:
                out[c0 + b, e] = np.sqrt(best / cells)
            else:
                out[c0 + b, e] = best / cells
    return out


@njit(**NJIT_FLAGS)
def profile_one(
    q: np.ndarray,
    dims: np.ndarray,
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    o: int,
    n: int,
    euclid: bool,
) -> np.ndarray:
    """Distance profile of candidate ``q[0]`` (``q`` padded to ``BLOCK``) on one series."""
    length = q.shape[2]
    nw = n - length + 1
    if nw <= 0:
        return np.empty(0)
    cells = length * dims.shape[0]
    acc = np.empty((BLOCK, nw))
    _accumulate_block(q, 0, dims, data, mean, inv, o, nw, euclid, acc)
    out = np.empty(nw)
    for i in range(nw):
        v = acc[0, i] / cells
        out[i] = np.sqrt(v) if euclid else v
    return out
