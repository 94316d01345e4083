"""Leader clustering of equal-length candidates (Alg. 6) without a pair matrix.

Candidates are rows of ``flat`` ``(n, k * l)``: the z-normalised channels of
one candidate laid end to end.  The BMD of two equal-length shapelets has a
single offset, so it is the mean absolute (or root mean square) difference of
their z-normalised cells.  Every step touches each remaining candidate once
per cluster, ``O(n_clusters * n * k * l)`` time and ``O(n)`` extra memory.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS, NJIT_REDUCE_FLAGS
from mtshapelets._kernels.stats import znorm_1d
from mtshapelets._kernels.windows import gather_znorm_serial


@njit(**NJIT_REDUCE_FLAGS)
def dist_to(flat: np.ndarray, rows: np.ndarray, v: np.ndarray, euclid: bool) -> np.ndarray:
    """Distance of ``flat[rows[i]]`` to ``v`` for every ``i`` (serial: called in a loop)."""
    n = rows.shape[0]
    cells = v.shape[0]
    out = np.empty(n)
    for i in range(n):
        r = flat[rows[i]]
        s = 0.0
        if euclid:
            for j in range(cells):
                t = r[j] - v[j]
                s += t * t
            out[i] = np.sqrt(s / cells)
        else:
            for j in range(cells):
                s += abs(r[j] - v[j])
            out[i] = s / cells
    return out


@njit(**NJIT_FLAGS)
def znorm_flat(v: np.ndarray, k: int, sigma_min: float) -> np.ndarray:
    """z-normalise each of the ``k`` channels of a flat candidate."""
    length = v.shape[0] // k
    out = np.empty_like(v)
    for x in range(k):
        out[x * length : (x + 1) * length] = znorm_1d(
            v[x * length : (x + 1) * length].copy(), sigma_min
        )
    return out


@njit(**NJIT_FLAGS)
def leader_cluster(
    flat: np.ndarray, k: int, d_max: float, sigma_min: float, euclid: bool
) -> tuple[np.ndarray, np.ndarray]:
    """Alg. 6: cluster centres and the 1-NN of each centre.

    Returns ``(nn, sizes)``: ``nn[j]`` is the index (into ``flat``) of the
    candidate nearest to centre ``j`` (ties: lowest index), ``sizes[j]`` the
    number of members that formed centre ``j``.

    The leader of each round is the first remaining candidate; the centre is
    the z-normalised mean of the remaining candidates within ``d_max`` of the
    leader; every remaining candidate within ``d_max`` of the centre leaves
    the pool, and so does the leader itself (Alg. 6 as printed would loop
    forever if the mean drifted more than ``d_max`` from its leader).
    """
    n = flat.shape[0]
    outs = np.arange(n)
    centres = []
    sizes = []
    while outs.shape[0] > 0:
        d_lead = dist_to(flat, outs, flat[outs[0]], euclid)
        mean = np.zeros(flat.shape[1])
        cnt = 0
        for i in range(outs.shape[0]):
            if d_lead[i] <= d_max:
                mean += flat[outs[i]]
                cnt += 1
        mean /= cnt
        centre = znorm_flat(mean, k, sigma_min)
        centres.append(centre)
        sizes.append(cnt)
        d_c = dist_to(flat, outs, centre, euclid)
        keep = d_c > d_max
        keep[0] = False
        outs = outs[keep]
    all_rows = np.arange(n)
    nn = np.empty(len(centres), dtype=np.int64)
    for j in range(len(centres)):
        d = dist_to(flat, all_rows, centres[j], euclid)
        nn[j] = np.argmin(d)
    return nn, np.array(sizes, dtype=np.int64)


@njit(**NJIT_PARALLEL_FLAGS)
def cluster_groups(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    dims: np.ndarray,
    positions: np.ndarray,
    ptr: np.ndarray,
    order: np.ndarray,
    length: int,
    d_max: float,
    sigma_min: float,
    euclid: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Alg. 6 on several independent groups (one per class) in parallel.

    Group ``g`` is ``positions[ptr[g]:ptr[g+1]]`` (absolute window starts in
    the bank).  Groups run in the sequence ``order`` (largest first, so the
    threads stay balanced).  Returns ``(kept, count)``: the distinct 1-NN of
    group ``g``'s centres are ``kept[ptr[g]:ptr[g] + count[g]]``, as indices
    into that group, in the order the clusters formed.
    """
    n_groups = ptr.shape[0] - 1
    k = dims.shape[0]
    kept = np.empty(ptr[-1], dtype=np.int64)
    count = np.zeros(n_groups, dtype=np.int64)
    for t in prange(n_groups):
        g = order[t]
        a = ptr[g]
        b = ptr[g + 1]
        if b == a:
            continue
        vals = gather_znorm_serial(data, mean, inv, dims, positions[a:b], length)
        flat = vals.reshape(b - a, k * length)
        nn, _ = leader_cluster(flat, k, d_max, sigma_min, euclid)
        seen = np.zeros(b - a, dtype=np.bool_)
        c = 0
        for j in range(nn.shape[0]):
            if not seen[nn[j]]:
                seen[nn[j]] = True
                kept[a + c] = nn[j]
                c += 1
        count[g] = c
    return kept, count
