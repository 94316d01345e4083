"""Distance profiles (Eq. 1) of blocks of candidates on the windows of a series.

Layout conventions (chosen for the inner loop, never exposed publicly):

* ``data``: ``(D, total)`` float64, the series of a bank concatenated along
  time, one row per dimension; ``offsets``/``lengths`` locate each series.
* ``mean``/``inv``: window statistics from :func:`stats.bank_stats`.
* ``q``: candidates ``(C, k, l)``, already z-normalised, dimension-major so
  that one candidate channel is contiguous.
* ``dims``: ``(k,)`` int64 rows of ``data`` that candidate channel ``x``
  is compared with.

Each series's z-normalised windows are built once (``fill_windows``) and
swept by every candidate (:func:`mtshapelets._kernels.sweep.sweep_bank`, the
loop over a bank); the hot loop runs over window offsets ``i``
(contiguous, SIMD-friendly) for a block of four candidates and four shapelet
positions at once.  Sums run in a fixed order, so results do
not depend on the number of threads.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtshapelets._config import NJIT_FLAGS

BLOCK = 4


@njit(**NJIT_FLAGS)
def fill_windows(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    dims: np.ndarray,
    o: int,
    nw: int,
    length: int,
    z: np.ndarray,
) -> None:
    """``z[x, j, i] = z-normalised value j of window i`` of one series, channel ``dims[x]``.

    Row ``j`` is contiguous over windows, which is what the hot loop streams.
    Computed once per series and reused by every candidate.
    """
    for xi in range(dims.shape[0]):
        row = dims[xi]
        t = data[row]
        mu = mean[row, o : o + nw]
        sc = inv[row, o : o + nw]
        for j in range(length):
            zj = z[xi, j]
            tj = t[o + j : o + j + nw]
            for i in range(nw):
                zj[i] = (tj[i] - mu[i]) * sc[i]


@njit(**NJIT_FLAGS)
def _accumulate_block(
    q: np.ndarray, c0: int, xi: int, zx: np.ndarray, nw: int, euclid: bool, acc: np.ndarray
) -> None:
    """``acc[b, i] += sum_j dist(q[c0+b, xi, j], zx[j, i])`` for a block of four candidates.

    Four candidates share each z-normalised value and four consecutive ``j``
    are summed before ``acc`` is touched, so the accumulators are loaded and
    stored once per four cells; the loop over windows ``i`` is contiguous and
    vectorises.
    """
    length = zx.shape[0]
    a0 = acc[0]
    a1 = acc[1]
    a2 = acc[2]
    a3 = acc[3]
    j = 0
    while j + 4 <= length:
        z0 = zx[j]
        z1 = zx[j + 1]
        z2 = zx[j + 2]
        z3 = zx[j + 3]
        p00, p01, p02, p03 = q[c0, xi, j], q[c0, xi, j + 1], q[c0, xi, j + 2], q[c0, xi, j + 3]
        p10, p11, p12, p13 = (
            q[c0 + 1, xi, j],
            q[c0 + 1, xi, j + 1],
            q[c0 + 1, xi, j + 2],
            q[c0 + 1, xi, j + 3],
        )
        p20, p21, p22, p23 = (
            q[c0 + 2, xi, j],
            q[c0 + 2, xi, j + 1],
            q[c0 + 2, xi, j + 2],
            q[c0 + 2, xi, j + 3],
        )
        p30, p31, p32, p33 = (
            q[c0 + 3, xi, j],
            q[c0 + 3, xi, j + 1],
            q[c0 + 3, xi, j + 2],
            q[c0 + 3, xi, j + 3],
        )
        if euclid:
            for i in range(nw):
                w0 = z0[i]
                w1 = z1[i]
                w2 = z2[i]
                w3 = z3[i]
                d0, d1, d2, d3 = p00 - w0, p01 - w1, p02 - w2, p03 - w3
                a0[i] += (d0 * d0 + d1 * d1) + (d2 * d2 + d3 * d3)
                d0, d1, d2, d3 = p10 - w0, p11 - w1, p12 - w2, p13 - w3
                a1[i] += (d0 * d0 + d1 * d1) + (d2 * d2 + d3 * d3)
                d0, d1, d2, d3 = p20 - w0, p21 - w1, p22 - w2, p23 - w3
                a2[i] += (d0 * d0 + d1 * d1) + (d2 * d2 + d3 * d3)
                d0, d1, d2, d3 = p30 - w0, p31 - w1, p32 - w2, p33 - w3
                a3[i] += (d0 * d0 + d1 * d1) + (d2 * d2 + d3 * d3)
        else:
            for i in range(nw):
                w0 = z0[i]
                w1 = z1[i]
                w2 = z2[i]
                w3 = z3[i]
                a0[i] += (abs(p00 - w0) + abs(p01 - w1)) + (abs(p02 - w2) + abs(p03 - w3))
                a1[i] += (abs(p10 - w0) + abs(p11 - w1)) + (abs(p12 - w2) + abs(p13 - w3))
                a2[i] += (abs(p20 - w0) + abs(p21 - w1)) + (abs(p22 - w2) + abs(p23 - w3))
                a3[i] += (abs(p30 - w0) + abs(p31 - w1)) + (abs(p32 - w2) + abs(p33 - w3))
        j += 4
    while j < length:
        zj = zx[j]
        p0, p1, p2, p3 = q[c0, xi, j], q[c0 + 1, xi, j], q[c0 + 2, xi, j], q[c0 + 3, xi, j]
        if euclid:
            for i in range(nw):
                w = zj[i]
                a0[i] += (p0 - w) * (p0 - w)
                a1[i] += (p1 - w) * (p1 - w)
                a2[i] += (p2 - w) * (p2 - w)
                a3[i] += (p3 - w) * (p3 - w)
        else:
            for i in range(nw):
                w = zj[i]
                a0[i] += abs(p0 - w)
                a1[i] += abs(p1 - w)
                a2[i] += abs(p2 - w)
                a3[i] += abs(p3 - w)
        j += 1


@njit(**NJIT_FLAGS)
def _block_profiles(q, c0, z, nw, euclid, acc) -> None:
    """Sum the (un-normalised) distance profiles of candidates ``c0..c0+3`` into ``acc``."""
    for b in range(BLOCK):
        for i in range(nw):
            acc[b, i] = 0.0
    for xi in range(q.shape[1]):
        _accumulate_block(q, c0, xi, z[xi], nw, euclid, acc)


@njit(**NJIT_FLAGS)
def balanced_groups(cost: np.ndarray, n_groups: int) -> tuple[np.ndarray, np.ndarray]:
    """Deal items to ``n_groups`` groups of near-equal total ``cost`` (CSR ``(ptr, items)``).

    Largest first, each to the group with the least cost so far (ties: the
    lowest group); within a group the items keep ascending order.  A
    ``prange`` over the groups then gives every thread one group, whatever
    the lengths of the series.
    """
    n = cost.shape[0]
    order = np.argsort(-cost, kind="mergesort")
    load = np.zeros(n_groups)
    group = np.empty(n, dtype=np.int64)
    count = np.zeros(n_groups, dtype=np.int64)
    for i in order:
        g = 0
        for h in range(1, n_groups):
            if load[h] < load[g]:
                g = h
        group[i] = g
        load[g] += cost[i]
        count[g] += 1
    ptr = np.zeros(n_groups + 1, dtype=np.int64)
    for g in range(n_groups):
        ptr[g + 1] = ptr[g] + count[g]
    fill = ptr[:-1].copy()
    items = np.empty(n, dtype=np.int64)
    for i in range(n):
        items[fill[group[i]]] = i
        fill[group[i]] += 1
    return ptr, items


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
    k = q.shape[1]
    length = q.shape[2]
    nw = n - length + 1
    if nw <= 0:
        return np.empty(0)
    cells = length * k
    z = np.empty((k, length, nw))
    fill_windows(data, mean, inv, dims, o, nw, length, z)
    acc = np.empty((BLOCK, nw))
    # np.int64(0), not the literal 0, which numba would compile a second
    # specialisation of _block_profiles (and _accumulate_block) for
    _block_profiles(q, np.int64(0), z, nw, euclid, acc)
    out = np.empty(nw)
    for i in range(nw):
        v = acc[0, i] / cells
        out[i] = np.sqrt(v) if euclid else v
    return out
