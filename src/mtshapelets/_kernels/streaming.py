"""numba kernels of the streaming detector (private).

All state of a :class:`mtshapelets.streaming.StreamingDetector` lives in two
flat arrays, so that one update is one compiled call with three arguments
(a numba call costs roughly 0.1 µs per array argument, which matters when
the whole update must stay below 10 µs):

``F`` (float64) holds, at offsets read from the header of ``I``:

* ``buf``  ``(D, 2 * cap)``: the last ``cap`` samples, each written twice
  (columns ``c`` and ``c + cap``) so that the window ending at the newest
  sample is always a contiguous slice;
* ``hist`` per shapelet a ring of the last ``2 k + 1`` clipped
  distance-profile values (what the relative-minimum rule of order ``k``
  needs);
* ``q``    the z-normalised shapelets, one row of ``l`` values per dimension;
* ``run`` per shapelet the smallest distance of its open excursion (the
  excursion rule, :mod:`mtshapelets._kernels.matches`);
* ``delta`` per shapelet; ``mu``/``sc`` scratch for the window statistics of
  every distinct ``(length, dimension)`` pair; ``outd`` the distances of the
  events confirmed by the last single-sample update; ``sigma_min``.

``I`` (int64) holds the header (below), a table of shapelets
(:data:`SHP_FIELDS` entries each), a table of distinct ``(length, dim)``
pairs, a table mapping every (shapelet, dimension) cell to its pair and
series column, the event output of the last single-sample update
(``(shapelet, offset, arrival)`` triples) and, per shapelet, the state of its
open excursion (open flag, offset of its smallest distance, last offset
below ``delta``).

Every profile value is computed with exactly the arithmetic of the offline
kernels (:func:`mtshapelets._kernels.stats.window_mean_std`: the sum then the
sum of squared deviations, in sample order; the scale of
:func:`mtshapelets._kernels.stats.bank_stats`; then
:func:`mtshapelets._kernels.distance._accumulate_block`: dimensions outer,
window positions in groups of four summed pairwise ``(c0 + c1) + (c2 + c3)``
and added to one accumulator, the remainder one by one), so the online
profile is bit for bit the offline one and strict-minimum comparisons (ties
included) decide the same way.  Whoever changes the order of those sums must
change it here too: ``tests/test_streaming.py`` compares the two bit for
bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtshapelets._config import NJIT_FLAGS

# --- header of I -----------------------------------------------------------
H_N = 0  # samples consumed since the stream began
H_D = 1  # series dimensions
H_CAP = 2  # ring capacity (longest shapelet)
H_S = 3  # number of shapelets
H_P = 4  # number of distinct (length, dim) pairs
H_EUCLID = 5  # 1 for the Euclidean metric
H_F_BUF = 6
H_F_HIST = 7
H_F_Q = 8
H_F_DELTA = 9
H_F_MU = 10
H_F_SC = 11
H_F_OUTD = 12
H_F_SIGMA = 13
H_I_SHP = 14
H_I_PAIR = 15
H_I_CELL = 16
H_I_OUT = 17
H_F_RUN = 18
H_I_RUN = 19
HEADER = 20

# --- one row of the shapelet table -----------------------------------------
S_LEN = 0  # l
S_K = 1  # number of dimensions
S_ORDER = 2  # order of the relative-minimum rule
S_CELL = 3  # first row in the cell table
S_Q = 4  # offset of its values in the q region
S_HIST = 5  # offset of its ring in the hist region
S_HLEN = 6  # ring size 2 * order + 1 (1 for the excursion rule)
S_RULE = 7  # RULE_MINIMA or RULE_EXCURSION; with the latter S_ORDER holds the merge gap
SHP_FIELDS = 8

RULE_MINIMA = 0
RULE_EXCURSION = 1


@njit(**NJIT_FLAGS)
def _check_finite(x: np.ndarray) -> int:
    """Column of the first non-finite value of ``x``, or -1."""
    for c in range(x.shape[0]):
        if not np.isfinite(x[c]):
            return c
    return -1


@njit(**NJIT_FLAGS)
def _is_minimum(hist: np.ndarray, h0: int, hlen: int, i: int, lo: int, hi: int) -> bool:
    """Tell whether profile offset ``i`` is strictly below every offset in ``lo..hi``."""
    v = hist[h0 + i % hlen]
    for j in range(lo, hi + 1):
        if j != i and not v < hist[h0 + j % hlen]:
            return False
    return True


@njit(**NJIT_FLAGS)
def _step(
    x: np.ndarray, F: np.ndarray, I: np.ndarray, out_i: np.ndarray, out_d: np.ndarray, n_out: int
) -> int:
    """Consume one finite sample; append confirmed events; return the new count."""
    n = I[H_N]
    dd = I[H_D]
    cap = I[H_CAP]
    n_shp = I[H_S]
    n_pair = I[H_P]
    euclid = I[H_EUCLID] == 1
    f_buf = I[H_F_BUF]
    f_hist = I[H_F_HIST]
    f_q = I[H_F_Q]
    f_delta = I[H_F_DELTA]
    f_mu = I[H_F_MU]
    f_sc = I[H_F_SC]
    sigma_min = F[I[H_F_SIGMA]]
    i_shp = I[H_I_SHP]
    i_pair = I[H_I_PAIR]
    i_cell = I[H_I_CELL]
    width = 2 * cap

    col = n % cap
    for c in range(dd):
        v = x[c]
        F[f_buf + c * width + col] = v
        F[f_buf + c * width + col + cap] = v
    avail = n + 1
    end = col + cap  # column of the newest sample in the doubled ring

    # window statistics of every distinct (length, dim), as window_mean_std
    for p in range(n_pair):
        length = I[i_pair + 2 * p]
        if length > avail:
            continue
        row = f_buf + I[i_pair + 2 * p + 1] * width
        start = row + end - length + 1
        s = 0.0
        for j in range(length):
            s += F[start + j]
        mu = s / length
        var = 0.0
        for j in range(length):
            d = F[start + j] - mu
            var += d * d
        sd = np.sqrt(var / length)
        F[f_mu + p] = mu
        # exactly the scale of stats.bank_stats (a zero std is never divided out)
        F[f_sc + p] = 1.0 / sd if (sd >= sigma_min and sd > 0.0) else 1.0

    for s_idx in range(n_shp):
        base = i_shp + s_idx * SHP_FIELDS
        length = I[base + S_LEN]
        if length > avail:
            continue
        k = I[base + S_K]
        order = I[base + S_ORDER]
        cell0 = I[base + S_CELL]
        q0 = f_q + I[base + S_Q]
        h0 = f_hist + I[base + S_HIST]
        hlen = I[base + S_HLEN]
        # distance of the newest window, as _accumulate_block
        acc = 0.0
        for xi in range(k):
            pair = I[i_cell + 2 * (cell0 + xi)]
            dim = I[i_cell + 2 * (cell0 + xi) + 1]
            mu = F[f_mu + pair]
            sc = F[f_sc + pair]
            start = f_buf + dim * width + end - length + 1
            qrow = q0 + xi * length
            # four cells summed pairwise, then added: the order of the offline kernel
            j = 0
            if euclid:
                while j + 4 <= length:
                    d0 = F[qrow + j] - (F[start + j] - mu) * sc
                    d1 = F[qrow + j + 1] - (F[start + j + 1] - mu) * sc
                    d2 = F[qrow + j + 2] - (F[start + j + 2] - mu) * sc
                    d3 = F[qrow + j + 3] - (F[start + j + 3] - mu) * sc
                    acc += (d0 * d0 + d1 * d1) + (d2 * d2 + d3 * d3)
                    j += 4
                while j < length:
                    e = F[qrow + j] - (F[start + j] - mu) * sc
                    acc += e * e
                    j += 1
            else:
                while j + 4 <= length:
                    d0 = abs(F[qrow + j] - (F[start + j] - mu) * sc)
                    d1 = abs(F[qrow + j + 1] - (F[start + j + 1] - mu) * sc)
                    d2 = abs(F[qrow + j + 2] - (F[start + j + 2] - mu) * sc)
                    d3 = abs(F[qrow + j + 3] - (F[start + j + 3] - mu) * sc)
                    acc += (d0 + d1) + (d2 + d3)
                    j += 4
                while j < length:
                    acc += abs(F[qrow + j] - (F[start + j] - mu) * sc)
                    j += 1
        val = acc / (length * k)
        if euclid:
            val = np.sqrt(val)
        delta = F[f_delta + s_idx]
        o = avail - length  # offset of the newest window
        if I[base + S_RULE] == RULE_EXCURSION:
            if _excursion_step(F, I, s_idx, o, val, delta, order):
                r = I[H_I_RUN] + 3 * s_idx
                out_i[n_out, 0] = s_idx
                out_i[n_out, 1] = I[r + 1]
                out_i[n_out, 2] = n
                out_d[n_out] = F[I[H_F_RUN] + s_idx]
                n_out += 1
                I[r] = 0
            continue
        clipped = val if val < delta else delta  # np.minimum(profile, delta)
        F[h0 + o % hlen] = clipped
        # offset o - order now has its whole right-hand side
        i = o - order
        if i >= 1 and _is_minimum(F, h0, hlen, i, max(0, i - order), o):
            out_i[n_out, 0] = s_idx
            out_i[n_out, 1] = i
            out_i[n_out, 2] = n
            out_d[n_out] = F[h0 + i % hlen]
            n_out += 1
    I[H_N] = avail
    return n_out


@njit(**NJIT_FLAGS)
def _excursion_step(
    F: np.ndarray, I: np.ndarray, s_idx: int, o: int, val: float, delta: float, gap: int
) -> bool:
    """Feed profile offset ``o`` to the open excursion; True when it has just closed.

    As :func:`mtshapelets._kernels.matches.excursion_offsets`: a value below
    ``delta`` within ``gap`` offsets of the last one extends the excursion
    (its smallest distance, the first on ties, is kept), else opens one; the
    excursion closes at the first offset more than ``gap`` after its last.
    """
    r = I[H_I_RUN] + 3 * s_idx
    f = I[H_F_RUN] + s_idx
    if val < delta:
        if I[r] == 1:
            if val < F[f]:
                F[f] = val
                I[r + 1] = o
        else:
            I[r] = 1
            F[f] = val
            I[r + 1] = o
        I[r + 2] = o
        return False
    return I[r] == 1 and o - I[r + 2] > gap


@njit(**NJIT_FLAGS)
def update_one(x: np.ndarray, F: np.ndarray, I: np.ndarray) -> int:
    """Consume one sample ``(D,)``; events go to the output regions of ``F``/``I``.

    Returns the number of events, or ``-1 - column`` if the sample is not
    finite (then nothing is consumed).
    """
    bad = _check_finite(x)
    if bad >= 0:
        return -1 - bad
    n_shp = I[H_S]
    o = I[H_I_OUT]
    out_i = I[o : o + 3 * n_shp].reshape((n_shp, 3))
    f = I[H_F_OUTD]
    out_d = F[f : f + n_shp]
    return _step(x, F, I, out_i, out_d, 0)


@njit(**NJIT_FLAGS)
def update_block(
    x: np.ndarray, F: np.ndarray, I: np.ndarray, out_i: np.ndarray, out_d: np.ndarray
) -> int:
    """Consume a block ``(B, D)``; ``out_*`` hold ``B * n_shapelets`` events.

    Returns the number of events, or ``-1 - (row * D + column)`` for the
    first non-finite value (then nothing of the block is consumed).
    """
    dd = x.shape[1]
    for r in range(x.shape[0]):
        bad = _check_finite(x[r])
        if bad >= 0:
            return -1 - (r * dd + bad)
    n_out = 0
    for r in range(x.shape[0]):
        n_out = _step(x[r], F, I, out_i, out_d, n_out)
    return n_out


@njit(**NJIT_FLAGS)
def finish(F: np.ndarray, I: np.ndarray, out_i: np.ndarray, out_d: np.ndarray) -> int:
    """End the stream: find the minima among the last offsets, with clipped windows.

    Offsets ``i <= m - 1 - order`` were decided by :func:`_step`; the rest
    (``i <= m - 2``, never the last offset) compare only with the offsets
    that exist, as ``argrelmin(mode="clip")`` does.  ``out_*`` hold
    ``sum(order)`` events plus one per shapelet (its open excursion).
    """
    n = I[H_N]
    f_hist = I[H_F_HIST]
    i_shp = I[H_I_SHP]
    n_out = 0
    for s_idx in range(I[H_S]):
        base = i_shp + s_idx * SHP_FIELDS
        length = I[base + S_LEN]
        order = I[base + S_ORDER]
        h0 = f_hist + I[base + S_HIST]
        hlen = I[base + S_HLEN]
        m = n - length + 1
        if I[base + S_RULE] == RULE_EXCURSION:
            r = I[H_I_RUN] + 3 * s_idx
            if I[r] == 1:
                out_i[n_out, 0] = s_idx
                out_i[n_out, 1] = I[r + 1]
                out_i[n_out, 2] = n - 1
                out_d[n_out] = F[I[H_F_RUN] + s_idx]
                n_out += 1
                I[r] = 0
            continue
        for i in range(max(1, m - order), m - 1):
            if _is_minimum(F, h0, hlen, i, max(0, i - order), m - 1):
                out_i[n_out, 0] = s_idx
                out_i[n_out, 1] = i
                out_i[n_out, 2] = n - 1
                out_d[n_out] = F[h0 + i % hlen]
                n_out += 1
    return n_out
