"""Leader clustering of equal-length candidates (Alg. 6) without a pair matrix.

Candidates are windows of a bank of series, given by their absolute start
``positions``; their z-normalised cells are computed where they are read,
``(data[row, p + j] - mean[row, p]) * inv[row, p]``, with exactly the
arithmetic of :func:`mtshapelets._kernels.windows.gather_znorm`, so no
candidate is ever materialised.  The BMD of two equal-length shapelets has a
single offset, so it is the mean absolute (or root mean square) difference of
their z-normalised cells.  Every step touches each remaining candidate once
per cluster, ``O(n_clusters * n * k * l)`` time and ``O(n)`` extra memory.
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS, NJIT_REDUCE_FLAGS
from mtshapelets._kernels.stats import znorm_1d
from mtshapelets._kernels.windows import _gather_one


@njit(**NJIT_REDUCE_FLAGS)
def dist_one(r: np.ndarray, v: np.ndarray, euclid: bool) -> float:
    """Mean absolute (or root mean square) difference of two flat candidates."""
    cells = v.shape[0]
    s = 0.0
    if euclid:
        for j in range(cells):
            t = r[j] - v[j]
            s += t * t
        return np.sqrt(s / cells)
    for j in range(cells):
        s += abs(r[j] - v[j])
    return s / cells


@njit(**NJIT_REDUCE_FLAGS)
def dist_window(data, mean, inv, dims, p: int, length: int, v, euclid: bool) -> float:
    """:func:`dist_one` of the window at ``p`` (z-normalised as it is read) and flat ``v``."""
    return dist_window_below(data, mean, inv, dims, p, length, v, euclid, np.inf)


@njit(**NJIT_REDUCE_FLAGS)
def dist_window_below(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    dims: np.ndarray,
    p: int,
    length: int,
    v: np.ndarray,
    euclid: bool,
    limit: float,
) -> float:
    """:func:`dist_window`, or ``inf`` as soon as it is certain to exceed ``limit``.

    The cells are summed channel by channel, each in index order; after each channel
    the distance the partial sum gives is compared with ``limit``.  The terms
    are not negative, so the sum only grows: once that distance exceeds
    ``limit`` the whole one does too, and the rest is not read.
    """
    s = 0.0
    cells = dims.shape[0] * length
    for xi in range(dims.shape[0]):
        row = dims[xi]
        mu = mean[row, p]
        sc = inv[row, p]
        t = data[row, p : p + length]
        c = v[xi * length : (xi + 1) * length]
        if euclid:
            for j in range(length):
                d = (t[j] - mu) * sc - c[j]
                s += d * d
            if np.sqrt(s / cells) > limit:
                return np.inf
        else:
            for j in range(length):
                s += abs((t[j] - mu) * sc - c[j])
            if s / cells > limit:
                return np.inf
    if euclid:
        return np.sqrt(s / cells)
    return s / cells


@njit(**NJIT_FLAGS)
def add_window(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    dims: np.ndarray,
    p: int,
    length: int,
    acc: np.ndarray,
    sign: float = 1.0,
) -> None:
    """``acc += sign * `` the z-normalised window at ``p``, flat (channels end to end).

    ``sign`` -1 subtracts the window: ``acc + (-1 * z)`` is ``acc - z``
    exactly, as ``acc + 1 * z`` is ``acc + z``.

    Reads contiguous slices, so the loop vectorises (indexing ``data[row,
    p + j]`` carries numba's negative-index handling, which kept LLVM from
    it); every cell is still ``acc + (x - mu) * sc``, rounded as before.
    """
    for xi in range(dims.shape[0]):
        row = dims[xi]
        mu = mean[row, p]
        sc = inv[row, p]
        t = data[row, p : p + length]
        a = acc[xi * length : (xi + 1) * length]
        for j in range(length):
            a[j] += sign * ((t[j] - mu) * sc)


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


#: distances to a centre this close count as a tie for its 1-NN (the lowest
#: index wins): a cluster of two is symmetric about its centre, and which of
#: the two is nearer would otherwise depend on the summation order
TIE = 1e-12

#: absolute slack (in distance units) of the triangle-inequality skip, far
#: above the rounding of distances of z-normalised windows
_TRI_SLACK = 1e-9


@njit(**NJIT_FLAGS)
def _pool_pass(
    data, mean, inv, dims, positions, length, centre, outs, a_lead, d_max, euclid, j, home, home_d
):
    """Who of the pool ``outs`` leaves with centre ``j``, and the pool's distances to it.

    A member leaves when its distance to the centre is at most ``d_max``
    (the leader ``outs[0]`` always leaves).  Its distance ``a`` to the
    leader is known, and so is the leader's ``r`` to the centre: by the
    triangle inequality the distance lies in ``[|a - r|, a + r]``, which
    often decides leaving or staying without computing it (``home_d`` then
    holds the upper bound, which keeps the later triangle skips valid).  The
    distances that may be the nearest (within ``TIE``) are computed
    afterwards; every other entry of ``d_pool`` is ``inf``.  Every decision
    is the one the computed distances give.

    Returns ``(d_pool, stay, m, best)``: ``stay[:m]`` the members who stay,
    in pool order, and ``best`` the nearest distance of the pool.
    """
    n_pool = outs.shape[0]
    d_pool = np.full(n_pool, np.inf)
    stay = np.empty(n_pool, dtype=np.int64)
    later = np.empty(n_pool, dtype=np.int64)  # decided by the bounds, distance not computed
    lower = np.empty(n_pool)
    m = 0
    n_later = 0
    i0 = outs[0]
    r = dist_window(data, mean, inv, dims, positions[i0], length, centre, euclid)
    d_pool[0] = r
    home[i0] = j
    home_d[i0] = r
    best = r
    for t in range(1, n_pool):
        i = outs[t]
        a = a_lead[i]
        lo = abs(a - r) - _TRI_SLACK
        hi = a + r + _TRI_SLACK
        if hi <= d_max or lo > d_max:
            # decided by the bounds: joins at distance at most hi, or stays
            later[n_later] = t
            lower[n_later] = lo
            n_later += 1
            d = hi
        else:
            d = dist_window(data, mean, inv, dims, positions[i], length, centre, euclid)
            d_pool[t] = d
            best = min(best, d)
        if d <= d_max:
            home[i] = j
            home_d[i] = d
        else:
            stay[m] = i
            m += 1
    # computed only where the nearest may be (best only falls, so a member
    # skipped here stays beyond the final nearest + TIE)
    for q in range(n_later):
        if lower[q] > best + TIE:
            continue
        t = later[q]
        i = outs[t]
        # only whether it is within TIE of the nearest matters: a distance
        # beyond that is left inf (and home_d keeps its upper bound)
        d = dist_window_below(
            data, mean, inv, dims, positions[i], length, centre, euclid, best + TIE
        )
        if d == np.inf:
            continue
        d_pool[t] = d
        best = min(best, d)
        if home[i] == j:
            home_d[i] = d
    return d_pool, stay, m, best


@njit(**NJIT_FLAGS)
def leader_cluster(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    dims: np.ndarray,
    positions: np.ndarray,
    length: int,
    d_max: float,
    sigma_min: float,
    euclid: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Alg. 6: cluster centres and the 1-NN of each centre.

    The candidates are the windows of ``length`` starting at the absolute
    ``positions`` in the bank (``data``, with the window statistics
    ``mean``/``inv`` of that length), on the rows ``dims``.

    Returns ``(nn, sizes)``: ``nn[j]`` is the index (into ``positions``) of
    the candidate nearest to centre ``j`` (ties: lowest index), ``sizes[j]``
    the number of members that formed centre ``j``.  Distances within
    ``TIE`` of the nearest count as ties.

    The leader of each round is the first remaining candidate; the centre is
    the z-normalised mean of the remaining candidates within ``d_max`` of the
    leader; every remaining candidate within ``d_max`` of the centre leaves
    the pool, and so does the leader itself (Alg. 6 as printed would loop
    forever if the mean drifted more than ``d_max`` from its leader).

    The 1-NN is searched among all candidates, also those that left the pool
    in earlier rounds.  Those are mostly skipped without reading them: a
    candidate that left with centre ``j'`` at distance ``a`` is at least
    ``dist(centre, centre_j') - a`` from the new centre (both distances are
    metrics), and when that exceeds the nearest distance found among the
    pool it cannot be the 1-NN.
    """
    n = positions.shape[0]
    a_lead = np.empty(n)  # distance of each pool member to the current leader
    acc = np.zeros(dims.shape[0] * length)  # sum of the next centre's members
    cnt = _first_round(data, mean, inv, dims, positions, length, d_max, euclid, a_lead, acc)
    return _later_rounds(
        data, mean, inv, dims, positions, length, (d_max, sigma_min), euclid, a_lead, acc, cnt
    )


@njit(**NJIT_FLAGS)
def _first_round(data, mean, inv, dims, positions, length, d_max, euclid, a_lead, acc) -> int:
    """Round 0 of Alg. 6: every distance to the leader (candidate 0) into ``a_lead``.

    Adds the members (within ``d_max`` of the leader) to ``acc`` in index
    order and returns their number.
    """
    lead = np.empty((dims.shape[0], length))
    _gather_one(data, mean, inv, dims, positions[0], length, lead)
    lf = lead.reshape(-1)
    cnt = 0
    for i in range(positions.shape[0]):
        # the leader is its own member: exactly 0 (a fused multiply-add can
        # round its distance to itself a hair above 0, which d_max 0 would refuse)
        a = 0.0 if i == 0 else dist_window(data, mean, inv, dims, positions[i], length, lf, euclid)
        a_lead[i] = a
        if a <= d_max:
            add_window(data, mean, inv, dims, positions[i], length, acc)
            cnt += 1
    return cnt


@njit(**NJIT_FLAGS)
def _later_rounds(data, mean, inv, dims, positions, length, limits, euclid, a_lead, acc, cnt):
    """Alg. 6 from the first centre on, given round 0 (:func:`_first_round`).

    ``a_lead`` holds every candidate's distance to the leader (candidate 0),
    ``acc`` the sum of its ``cnt`` members; ``limits`` is ``(d_max,
    sigma_min)``.  Returns ``(nn, sizes)`` as :func:`leader_cluster`.
    """
    d_max, sigma_min = limits
    k = dims.shape[0]
    n = positions.shape[0]
    cells = k * length
    outs = np.arange(n)  # the pool, in index order
    home = np.full(n, -1, dtype=np.int64)  # centre a candidate left with
    home_d = np.zeros(n)  # its distance to that centre
    centres = []
    nn_list = []
    sizes = []
    lead = np.empty(cells)  # the current leader's window, flat
    lead2 = lead.reshape((k, length))
    while True:
        centre = znorm_flat(acc / cnt, k, sigma_min)
        j = len(centres)
        sizes.append(cnt)
        acc[:] = 0.0
        cnt = 0
        # one pass over the pool: the distance to this centre decides who
        # leaves (the leader always does); for those who stay, the distance
        # to the next leader (the first who stays) already forms the next mean
        d_pool, stay, m, best = _pool_pass(
            data,
            mean,
            inv,
            dims,
            positions,
            length,
            centre,
            outs,
            a_lead,
            d_max,
            euclid,
            j,
            home,
            home_d,
        )
        # the next leader (the first who stays) and the members of its mean
        for t in range(m):
            i = stay[t]
            p = positions[i]
            if t == 0:
                _gather_one(data, mean, inv, dims, p, length, lead2)
            a = 0.0 if t == 0 else dist_window(data, mean, inv, dims, p, length, lead, euclid)
            a_lead[i] = a  # the leader (t == 0) is its own member, as in round 0
            if a <= d_max:
                add_window(data, mean, inv, dims, p, length, acc)
                cnt += 1
        # candidates that left in earlier rounds and may be within TIE of the nearest
        extra_i = []
        extra_d = []
        if j > 0:
            dcc = np.empty(j)
            for q in range(j):
                dcc[q] = dist_one(centres[q], centre, euclid)
            for r in range(n):
                h = home[r]
                if h < 0 or h == j or dcc[h] - home_d[r] > best + TIE + _TRI_SLACK:
                    continue
                d = dist_window_below(
                    data, mean, inv, dims, positions[r], length, centre, euclid, best + TIE
                )
                if d <= best + TIE:
                    extra_i.append(r)
                    extra_d.append(d)
                    best = min(best, d)
        best_i = n
        for t in range(outs.shape[0]):
            if d_pool[t] <= best + TIE and outs[t] < best_i:
                best_i = outs[t]
        for q in range(len(extra_i)):
            if extra_d[q] <= best + TIE and extra_i[q] < best_i:
                best_i = extra_i[q]
        centres.append(centre)
        nn_list.append(best_i)
        if m == 0:
            break
        outs = stay[:m].copy()
    nn = np.empty(len(nn_list), dtype=np.int64)
    for j in range(len(nn_list)):
        nn[j] = nn_list[j]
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
    kept = np.empty(ptr[-1], dtype=np.int64)
    count = np.zeros(n_groups, dtype=np.int64)
    for t in prange(n_groups):
        g = order[t]
        a = ptr[g]
        b = ptr[g + 1]
        if b == a:
            continue
        nn, _ = leader_cluster(
            data, mean, inv, dims, positions[a:b], length, d_max, sigma_min, euclid
        )
        seen = np.zeros(b - a, dtype=np.bool_)
        c = 0
        for j in range(nn.shape[0]):
            if not seen[nn[j]]:
                seen[nn[j]] = True
                kept[a + c] = nn[j]
                c += 1
        count[g] = c
    return kept, count


# ---------------------------------------------------------------------------
# Alg. 6 for every dimension subset of one (class, length) at once
#
# The candidate set of a subset S is the union of the extrema windows of its
# dimensions: the windows of the union U over all dimensions whose mark bits
# (which dimensions' extrema made them candidates) meet S, in U's order.  In
# round 0 every candidate is compared with the leader (the first candidate)
# and the members are summed; the subsets share that work.  The leader of S
# is the first window of U that S holds, so few subsets have their own; the
# distance of a window to a leader is a sum over channels, so per-channel sums
# to each leader are computed once and added per subset; and the sum of the
# members is the sum of the whole set (per group of windows with the same
# mark bits, shared) less the non-members, when those are the fewer.


@njit(**NJIT_REDUCE_FLAGS)
def _chan_dist(t: np.ndarray, mu: float, sc: float, c: np.ndarray, euclid: bool) -> float:
    """Sum over one channel of ``|z - c|`` (or ``(z - c)^2``), ``z = (t - mu) * sc``."""
    s = 0.0
    if euclid:
        for j in range(t.shape[0]):
            d = (t[j] - mu) * sc - c[j]
            s += d * d
    else:
        for j in range(t.shape[0]):
            s += abs((t[j] - mu) * sc - c[j])
    return s


@njit(**NJIT_FLAGS)
def _bit_rows(bits: int, n_rows: int) -> np.ndarray:
    """Return the rows whose bit is set in ``bits``, ascending."""
    c = 0
    for r in range(n_rows):
        if (bits >> r) & 1:
            c += 1
    out = np.empty(c, dtype=np.int64)
    c = 0
    for r in range(n_rows):
        if (bits >> r) & 1:
            out[c] = r
            c += 1
    return out


@njit(**NJIT_FLAGS)
def _mask_sums(data, mean, inv, upos, gid, n_groups, rows, length) -> np.ndarray:
    """Per group of equal mark bits, the sum of its z-normalised windows on ``rows``.

    ``out[g, xi * length + j]``: windows of group ``g`` in U's order.
    """
    out = np.zeros((n_groups, rows.shape[0] * length))
    for i in range(upos.shape[0]):
        add_window(data, mean, inv, rows, upos[i], length, out[gid[i]])
    return out


@njit(**NJIT_FLAGS)
def _leader_profile(data, mean, inv, upos, umask, ubits, col, length, euclid, prof):
    """Per-channel distance sums of every window of U that meets ``ubits`` to its leader.

    The leader is the first such window; ``prof[i, col[row]]`` for each row of
    ``ubits``.  Returns the leader's index into U.
    """
    rows = _bit_rows(ubits, data.shape[0])
    lead_i = -1
    for i in range(upos.shape[0]):
        if umask[i] & ubits:
            lead_i = i
            break
    lead = np.empty((rows.shape[0], length))
    _gather_one(data, mean, inv, rows, upos[lead_i], length, lead)
    for i in range(lead_i, upos.shape[0]):
        if not umask[i] & ubits:
            continue
        p = upos[i]
        for xi in range(rows.shape[0]):
            row = rows[xi]
            prof[i, col[row]] = _chan_dist(
                data[row, p : p + length], mean[row, p], inv[row, p], lead[xi], euclid
            )
    return lead_i


@njit(**NJIT_FLAGS)
def _subset_first_round(
    data, mean, inv, upos, umask, bits, rows, col, prof, sums, masks, length, d_max, euclid
):
    """Round 0 of Alg. 6 for the subset ``bits`` (rows ``rows``) from the shared sums.

    Returns ``(idx, a_lead, acc, cnt)``: the subset's candidates as indices
    into U, their distances to the leader, the sum of the members and their
    number.  The distance is the per-channel sums of ``prof`` added in the
    order of ``rows``; the members' sum is added in index order when the
    members are the fewer (as :func:`_first_round`), else it is the sums of
    the mark groups the subset holds (``sums``, ``masks``) less the non-members.
    """
    n_u = upos.shape[0]
    n = 0
    for i in range(n_u):
        if umask[i] & bits:
            n += 1
    idx = np.empty(n, dtype=np.int64)
    n = 0
    for i in range(n_u):
        if umask[i] & bits:
            idx[n] = i
            n += 1
    k = rows.shape[0]
    cells = k * length
    a_lead = np.empty(n)
    cnt = 0
    for t in range(n):
        i = idx[t]
        s = 0.0
        for xi in range(k):
            s += prof[i, col[rows[xi]]]
        a = np.sqrt(s / cells) if euclid else s / cells
        if t == 0:
            a = 0.0  # the leader is its own member, as in _first_round
        a_lead[t] = a
        if a <= d_max:
            cnt += 1
    acc = np.zeros(cells)
    if cnt <= n - cnt:
        for t in range(n):
            if a_lead[t] <= d_max:
                add_window(data, mean, inv, rows, upos[idx[t]], length, acc)
        return idx, a_lead, acc, cnt
    for g in range(masks.shape[0]):
        if not masks[g] & bits:
            continue
        for xi in range(k):
            c0 = col[rows[xi]] * length
            acc[xi * length : (xi + 1) * length] += sums[g, c0 : c0 + length]
    for t in range(n):
        if a_lead[t] > d_max:
            add_window(data, mean, inv, rows, upos[idx[t]], length, acc, -1.0)
    return idx, a_lead, acc, cnt


@njit(**NJIT_FLAGS)
def cluster_subsets_one(
    data, mean, inv, upos, umask, sub_bits, sub_ptr, sub_rows,
    length, d_max, sigma_min, euclid, out, where,
):  # fmt: skip
    """Alg. 6 on the candidate set of every subset of one group (class) of U.

    ``upos``/``umask``: U's windows (absolute starts) and mark bits;
    subset ``s`` has bits ``sub_bits[s]`` and rows ``sub_rows[sub_ptr[s]:
    sub_ptr[s + 1]]``.  The distinct 1-NN of subset ``s``'s centres, as
    indices into U in the order the clusters formed, go to ``out`` from
    ``where[0, s]`` on (``where[1, s]`` of them); ``where[2, s]`` is the size of
    its candidate set.  Returns False (and stops) if ``out`` is too short.
    """
    n_sub = sub_bits.shape[0]
    all_bits = 0
    for s in range(n_sub):
        all_bits |= sub_bits[s]
    rows_all = _bit_rows(all_bits, data.shape[0])
    col = np.full(data.shape[0], -1, dtype=np.int64)
    for xi in range(rows_all.shape[0]):
        col[rows_all[xi]] = xi
    masks = np.unique(umask & all_bits)
    gid = np.searchsorted(masks, umask & all_bits)
    sums = _mask_sums(data, mean, inv, upos, gid, masks.shape[0], rows_all, length)
    prof = np.empty((upos.shape[0], rows_all.shape[0]))
    lead_of = np.full(n_sub, -1, dtype=np.int64)
    for s in range(n_sub):
        for i in range(upos.shape[0]):
            if umask[i] & sub_bits[s]:
                lead_of[s] = i
                break
    done = np.zeros(n_sub, dtype=np.bool_)
    used = 0
    for s0 in range(n_sub):
        if done[s0] or lead_of[s0] < 0:
            continue
        ubits = 0
        for s in range(s0, n_sub):
            if lead_of[s] == lead_of[s0]:
                ubits |= sub_bits[s]
        _leader_profile(data, mean, inv, upos, umask, ubits, col, length, euclid, prof)
        for s in range(s0, n_sub):
            if lead_of[s] != lead_of[s0]:
                continue
            done[s] = True
            rows = sub_rows[sub_ptr[s] : sub_ptr[s + 1]]
            idx, a_lead, acc, cnt = _subset_first_round(
                data,
                mean,
                inv,
                upos,
                umask,
                sub_bits[s],
                rows,
                col,
                prof,
                sums,
                masks,
                length,
                d_max,
                euclid,
            )
            where[2, s] = idx.shape[0]
            where[0, s] = used
            nn, _ = _later_rounds(
                data,
                mean,
                inv,
                rows,
                upos[idx],
                length,
                (d_max, sigma_min),
                euclid,
                a_lead,
                acc,
                cnt,
            )
            seen = np.zeros(idx.shape[0], dtype=np.bool_)
            for j in range(nn.shape[0]):
                if seen[nn[j]]:
                    continue
                seen[nn[j]] = True
                if used >= out.shape[0]:
                    return False
                out[used] = idx[nn[j]]
                used += 1
                where[1, s] += 1
    return True


@njit(**NJIT_PARALLEL_FLAGS)
def cluster_subsets(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    upos: np.ndarray,
    umask: np.ndarray,
    uptr: np.ndarray,
    subsets: tuple[np.ndarray, np.ndarray, np.ndarray],
    order: np.ndarray,
    length: int,
    d_max: float,
    sigma_min: float,
    euclid: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """:func:`cluster_subsets_one` on several groups (one per class) in parallel.

    Group ``g`` is ``upos[uptr[g]:uptr[g+1]]`` (with its ``umask``);
    ``subsets`` is ``(sub_bits, sub_ptr, sub_rows)``.  Groups run in the
    sequence ``order``.  Returns ``(kept, bptr, where, ok)``: the kept
    candidates of group ``g`` and subset ``s`` (indices into the group) are
    ``kept[bptr[g] + where[g, 0, s]:]``, ``where[g, 1, s]`` of them, out of
    ``where[g, 2, s]``; ``ok[g]`` is False where its buffer was too short (the
    caller clusters that group another way).
    """
    sub_bits, sub_ptr, sub_rows = subsets
    n_groups = uptr.shape[0] - 1
    n_sub = sub_bits.shape[0]
    bptr = np.zeros(n_groups + 1, dtype=np.int64)
    for g in range(n_groups):
        bptr[g + 1] = bptr[g] + max(uptr[g + 1] - uptr[g], 8 * n_sub)
    kept = np.empty(bptr[-1], dtype=np.int64)
    where = np.zeros((n_groups, 3, n_sub), dtype=np.int64)
    ok = np.ones(n_groups, dtype=np.bool_)
    for t in prange(n_groups):
        g = order[t]
        a, b = uptr[g], uptr[g + 1]
        if b == a:
            continue
        ok[g] = cluster_subsets_one(
            data,
            mean,
            inv,
            upos[a:b],
            umask[a:b],
            sub_bits,
            sub_ptr,
            sub_rows,
            length,
            d_max,
            sigma_min,
            euclid,
            kept[bptr[g] : bptr[g + 1]],
            where[g],
        )
    return kept, bptr, where, ok
