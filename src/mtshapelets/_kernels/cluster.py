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

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_REDUCE_FLAGS
from mtshapelets._kernels.stats import znorm_1d


@njit(**NJIT_PARALLEL_REDUCE_FLAGS)
def dist_to(flat: np.ndarray, rows: np.ndarray, v: np.ndarray, euclid: bool) -> np.ndarray:
    """Distance of ``flat[rows[i]]`` to ``v`` for every ``i``."""
    n = rows.shape[0]
    cells = v.shape[0]
    out = np.empty(n)
    for i in prange(n):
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
