"""Threshold selection of Alg. 3: Gaussian KDEs, the 0.5 crossings of ``P_c``, IG.

``P_c(d) = 0.5`` exactly where ``g(d) = log(p_c f_c(d)) - log(p̄_c f̄_c(d))``
changes sign, so the crossings are the roots of ``g`` (in log space nothing
underflows).  The split ``BMD < delta`` only changes when ``delta`` passes one
of the sorted distinct BMD values, so the line between the smallest and the
largest distance falls into intervals ``(u_k, u_{k+1}]`` of constant
information gain.  A certified sweep (:func:`_sweep_roots`) finds every root
there while evaluating ``g`` only where it comes near zero; each sign change
is refined by the Illinois method to ``1e-12`` relative, and the root in the
interval of highest gain wins (ties: lower density, then smaller ``delta``).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS
from mtshapelets._kernels.compile import parallel_and_serial, serial_below

SQRT_2PI = np.sqrt(2.0 * np.pi)

#: How the threshold of a candidate was found.
KIND_KDE = 0  # a root of P_c - 0.5 (Alg. 3)
KIND_NO_CROSSING = 1  # both KDEs exist but P_c never crosses 0.5 between the data
KIND_DEGENERATE = 2  # a KDE cannot be built (fewer than 2 values or zero spread)
KIND_PRUNED = 3  # no split can reach the gain to beat: not computed


@njit(**NJIT_FLAGS)
def entropy2(pos: float, total: float) -> float:
    """Binary entropy in bits of ``pos`` positives among ``total``."""
    if total <= 0.0 or pos <= 0.0 or pos >= total:
        return 0.0
    p = pos / total
    q = 1.0 - p
    return -(p * np.log2(p) + q * np.log2(q))


@njit(**NJIT_FLAGS)
def info_gain(pos_left: float, n_left: float, pos_all: float, n_all: float) -> float:
    """Information gain of splitting ``n_all`` items into ``n_left`` and the rest."""
    return _gain_from(entropy2(pos_all, n_all), pos_left, n_left, pos_all, n_all)


@njit(**NJIT_FLAGS)
def _gain_from(h_all: float, pos_left: float, n_left: float, pos_all: float, n_all: float):
    """:func:`info_gain` given ``h_all``, the entropy of all items (for loops over splits)."""
    n_right = n_all - n_left
    pos_right = pos_all - pos_left
    h = h_all
    h -= (n_left / n_all) * entropy2(pos_left, n_left)
    h -= (n_right / n_all) * entropy2(pos_right, n_right)
    return h


@njit(**NJIT_FLAGS)
def log_kde(x: float, data: np.ndarray, h: float) -> float:
    """Log of the Gaussian KDE with bandwidth ``h`` at ``x`` (log-sum-exp, no underflow)."""
    m = -np.inf
    for v in data:
        u = (x - v) / h
        e = -0.5 * u * u
        if e > m:
            m = e
    s = 0.0
    for v in data:
        u = (x - v) / h
        s += np.exp(-0.5 * u * u - m)
    return m + np.log(s) - np.log(data.shape[0] * h * SQRT_2PI)


@njit(**NJIT_FLAGS)
def log_kde_sorted(x: float, data: np.ndarray, h: float) -> float:
    """:func:`log_kde` for ascending ``data``, summing only the terms that matter.

    Terms smaller than ``exp(-40)`` times the largest (the nearest point's)
    are skipped; with ``n`` points that changes the log by at most
    ``n * 4e-18``, so the cost is a binary search plus the points within a
    few bandwidths of ``x``.
    """
    n = data.shape[0]
    i = np.searchsorted(data, x)
    dmin = np.inf
    if i < n:
        dmin = data[i] - x
    if i > 0 and x - data[i - 1] < dmin:
        dmin = x - data[i - 1]
    umin = dmin / h
    r = h * np.sqrt(umin * umin + 80.0)
    lo = np.searchsorted(data, x - r)
    hi = np.searchsorted(data, x + r, side="right")
    base = 0.5 * umin * umin
    s = 0.0
    for k in range(lo, hi):
        u = (x - data[k]) / h
        s += np.exp(base - 0.5 * u * u)
    return -base + np.log(s) - np.log(n * h * SQRT_2PI)


@njit(**NJIT_FLAGS)
def kde(x: float, data: np.ndarray, h: float) -> float:
    """Gaussian KDE with bandwidth ``h`` evaluated at ``x``."""
    return np.exp(log_kde(x, data, h))


@njit(**NJIT_FLAGS)
def scott_bandwidth(data: np.ndarray) -> float:
    """Scott's rule as in ``scipy.stats.gaussian_kde``: ``std(ddof=1) * n**-0.2``.

    Returns 0 when there are fewer than two values or no spread.
    """
    n = data.shape[0]
    if n < 2:
        return 0.0
    mu = 0.0
    for v in data:
        mu += v
    mu /= n
    ss = 0.0
    for v in data:
        ss += (v - mu) * (v - mu)
    sd = np.sqrt(ss / (n - 1))
    return sd * n ** (-0.2)


@njit(**NJIT_FLAGS)
def _g(x, pos, hp, wp, neg, hn, wn):
    """``log(p_c f_c(x)) - log(p̄_c f̄_c(x))``: zero exactly where ``P_c(x) = 0.5``.

    In log space it never underflows, so crossings far from both classes
    (where both densities are below the smallest float) are still found.
    ``wp``/``wn`` are the log priors; ``pos``/``neg`` are sorted.
    """
    return (wp + log_kde_sorted(x, pos, hp)) - (wn + log_kde_sorted(x, neg, hn))


@njit(**NJIT_FLAGS)
def _illinois(a, b, ga, gb, pos, hp, wp, neg, hn, wn):
    """Root of g in [a, b] given a sign change ``ga * gb < 0`` (Illinois method)."""
    side = 0
    for _ in range(200):
        if b - a <= 1e-12 * max(1.0, abs(a), abs(b)):
            break
        den = gb - ga
        c = (a * gb - b * ga) / den if den != 0.0 else 0.5 * (a + b)
        if not (a < c < b):
            c = 0.5 * (a + b)
        gc = _g(c, pos, hp, wp, neg, hn, wn)
        if gc == 0.0:
            return c
        if (gc > 0.0) == (ga > 0.0):
            a = c
            ga = gc
            if side == -1:
                gb *= 0.5
            side = -1
        else:
            b = c
            gb = gc
            if side == 1:
                ga *= 0.5
            side = 1
    return a if abs(ga) < abs(gb) else b


@njit(**NJIT_FLAGS)
def _lipschitz(a, b, pos, hp, neg, hn):
    """Bound on ``|g'|`` over ``[a, b]``.

    ``d/dx log f(x) = -sum_i w_i (x - d_i) / h**2`` with weights summing to
    one, so its size is at most ``max_i |x - d_i| / h**2``; over ``x`` in
    ``[a, b]`` that maximum sits at an end of the interval and an end of the
    (sorted) data.
    """
    mp = max(abs(a - pos[0]), abs(a - pos[-1]), abs(b - pos[0]), abs(b - pos[-1]))
    mn = max(abs(a - neg[0]), abs(a - neg[-1]), abs(b - neg[0]), abs(b - neg[-1]))
    return mp / (hp * hp) + mn / (hn * hn)


@njit(**NJIT_FLAGS)
def _scan(cur, gcur, b, s, step, pos, hp, wp, neg, hn, wn, roots, where, found):
    """Certified search for the roots of ``g`` in ``(cur, b]``, ``g(cur) = gcur`` known.

    ``|g(x)| > L (b - x)`` (``L`` from :func:`_lipschitz`) proves that ``g``
    has no root in ``(x, b]``; otherwise ``g`` is evaluated a little further
    on (by ``|g(x)| / L``, at least ``step``, at most ``b``) and a sign change
    is refined by the Illinois method.  Two roots closer together than
    ``step`` can be missed; nothing else.  Roots go to ``roots[found:]``
    with split index ``s``.  Returns ``(found, x, g(x))`` for the last point
    where ``g`` is known.
    """
    while cur < b:
        lip = _lipschitz(cur, b, pos, hp, neg, hn)
        if gcur != 0.0 and abs(gcur) > lip * (b - cur) * (1.0 + 1e-9) + 1e-12:
            break  # certified: no root in (cur, b]
        nxt = cur + abs(gcur) / lip if lip > 0.0 else b
        if nxt < cur + step:
            nxt = cur + step
        if nxt > b:
            nxt = b
        gn = _g(nxt, pos, hp, wp, neg, hn, wn)
        x = np.nan
        if gn == 0.0:
            x = nxt
        elif gcur != 0.0 and (gcur > 0.0) != (gn > 0.0):
            x = _illinois(cur, nxt, gcur, gn, pos, hp, wp, neg, hn, wn)
        if not np.isnan(x) and found < roots.shape[0]:
            roots[found] = x
            where[found] = s
            found += 1
        cur = nxt
        gcur = gn
    return found, cur, gcur


@njit(**NJIT_FLAGS)
def _sweep_roots(uniq, m, step, pos, hp, wp, neg, hn, wn, roots, where):
    """All roots of ``g`` in ``(u_0, u_{m-1}]``, by one certified sweep upwards.

    The point where ``g`` is known is carried from one interval to the next,
    so most of the line is crossed without evaluating ``g`` (see
    :func:`_scan`).  Writes roots to ``roots`` and the split each falls in
    (``u_s < x <= u_{s+1}``) to ``where``; returns how many.
    """
    found = np.int64(0)  # not the literal 0: one compilation of _scan, not two
    cur = uniq[0]
    gcur = _g(cur, pos, hp, wp, neg, hn, wn)
    for s in range(m - 1):
        found, cur, gcur = _scan(
            cur, gcur, uniq[s + 1], s, step, pos, hp, wp, neg, hn, wn, roots, where, found
        )
    return found


@njit(**NJIT_FLAGS)
def _best_levels_roots(uniq, gains, n_split, step, pos, hp, wp, neg, hn, wn, roots, where):
    """Roots in the intervals of the three highest information-gain levels.

    Most good candidates cross ``P_c = 0.5`` right in their best split, which
    this finds with a handful of evaluations of ``g``.  Returns how many roots
    were found (all of the highest level that has any), 0 if none.
    """
    rank = np.argsort(-gains, kind="mergesort")
    r = 0
    levels = 0
    found = np.int64(0)  # not the literal 0: one compilation of _scan, not two
    while r < n_split and levels < 3:
        level = gains[rank[r]]
        while r < n_split and gains[rank[r]] == level:
            s = rank[r]
            g0 = _g(uniq[s], pos, hp, wp, neg, hn, wn)
            found, _, _ = _scan(
                uniq[s], g0, uniq[s + 1], s, step, pos, hp, wp, neg, hn, wn, roots, where, found
            )
            r += 1
        if found > 0:
            return found
        levels += 1
    return 0


@njit(**NJIT_FLAGS)
def train_one(d: np.ndarray, y: np.ndarray, density_of_negatives: bool, floor: float = -np.inf):
    """Alg. 3 for one candidate.

    Parameters
    ----------
    d : (N,) BMDs, ``+inf`` for series shorter than the candidate.
    y : (N,) bool, whether each series contains the class.
    density_of_negatives : use ``f̄_c(delta)`` instead of ``f_c(delta)`` as the
        tie-breaking density.
    floor : information gain another candidate already reached.  The gain
        of any threshold is at most the best split's, so a candidate whose
        best split stays below ``floor`` cannot win: it is returned at once
        with ``kind = KIND_PRUNED``, gain = its best split's, delta NaN.

    Returns
    -------
    delta, info_gain, log_density, kind
        ``log_density`` is the log of the tie-breaking density at ``delta``
        (``+inf`` when that KDE cannot be built, so such a candidate loses
        every tie).
    """
    n_all = d.shape[0]
    pos_all = 0.0
    n_fin = 0
    for i in range(n_all):
        if y[i]:
            pos_all += 1.0
        if np.isfinite(d[i]):
            n_fin += 1
    order = np.argsort(d, kind="mergesort")
    vals = np.empty(n_fin)
    labs = np.empty(n_fin, dtype=np.bool_)
    k = 0
    n_pos_fin = 0
    for i in order:
        if np.isfinite(d[i]):
            vals[k] = d[i]
            labs[k] = y[i]
            if y[i]:
                n_pos_fin += 1
            k += 1
    pos = np.empty(n_pos_fin)
    neg = np.empty(n_fin - n_pos_fin)
    a = 0
    b = 0
    for i in range(n_fin):
        if labs[i]:
            pos[a] = vals[i]
            a += 1
        else:
            neg[b] = vals[i]
            b += 1
    # distinct values u_0 < ... < u_{m-1}; split k: d <= u_k, i.e. delta in (u_k, u_{k+1}]
    m = np.int64(0)  # not the literal 0: one compilation of _sweep_roots, not two
    uniq = np.empty(n_fin)
    cum_n = np.empty(n_fin)
    cum_p = np.empty(n_fin)
    cn = 0.0
    cp = 0.0
    for i in range(n_fin):
        cn += 1.0
        if labs[i]:
            cp += 1.0
        if i == n_fin - 1 or vals[i + 1] != vals[i]:
            uniq[m] = vals[i]
            cum_n[m] = cn
            cum_p[m] = cp
            m += 1
    n_split = m - 1 if m > 1 else 0
    gains = np.empty(n_split)
    for s in range(n_split):
        gains[s] = info_gain(cum_p[s], cum_n[s], pos_all, float(n_all))

    top = 0.0
    for s in range(n_split):
        if gains[s] > top:
            top = gains[s]
    if top < floor:
        return np.nan, top, np.inf, KIND_PRUNED

    hp = scott_bandwidth(pos)
    hn = scott_bandwidth(neg)
    kde_ok = hp > 0.0 and hn > 0.0
    wp = np.log(pos_all / n_all) if pos_all > 0 else -np.inf
    wn = np.log(1.0 - pos_all / n_all) if pos_all < n_all else -np.inf

    if kde_ok and n_split > 0:
        roots = np.empty(4 * m + 8)
        where = np.empty(4 * m + 8, dtype=np.int64)
        step = 0.25 * min(hp, hn)
        # the best gain levels first; only if they hold no root, the whole line
        nr = _best_levels_roots(uniq, gains, n_split, step, pos, hp, wp, neg, hn, wn, roots, where)
        if nr == 0:
            nr = _sweep_roots(uniq, m, step, pos, hp, wp, neg, hn, wn, roots, where)
        best_gain = -1.0
        best_delta = np.inf
        best_dens = np.inf
        for q in range(nr):
            x = roots[q]
            gain = gains[where[q]]
            if gain < best_gain:
                continue
            if density_of_negatives:
                dens = log_kde_sorted(x, neg, hn)
            else:
                dens = log_kde_sorted(x, pos, hp)
            if gain > best_gain or dens < best_dens or (dens == best_dens and x < best_delta):
                best_gain = gain
                best_delta = x
                best_dens = dens
        if nr > 0:
            return best_delta, best_gain, best_dens, KIND_KDE
    # fallback: midpoint of the best split by information gain (ties: lowest split)
    kind = KIND_NO_CROSSING if kde_ok else KIND_DEGENERATE
    if n_split > 0:
        best = 0
        for s in range(1, n_split):
            if gains[s] > gains[best]:
                best = s
        delta = 0.5 * (uniq[best] + uniq[best + 1])
        gain = gains[best]
    elif m == 1:
        delta = uniq[0]
        gain = 0.0
    else:
        delta = 0.0
        gain = 0.0
    if density_of_negatives:
        dens = log_kde_sorted(delta, neg, hn) if hn > 0.0 else np.inf
    else:
        dens = log_kde_sorted(delta, pos, hp) if hp > 0.0 else np.inf
    return delta, gain, dens, kind


@njit(**NJIT_FLAGS)
def _train_row(dmat, y, density_of_negatives, floor, i, out):
    """:func:`train_one` of row ``i`` into ``out = (delta, gain, dens, kind)``."""
    delta, gain, dens, kind = out
    a, b, e, k = train_one(dmat[i], y, density_of_negatives, floor)
    delta[i] = a
    gain[i] = b
    dens[i] = e
    kind[i] = k


@njit(**NJIT_FLAGS)
def _train_outputs(c: int):
    return np.empty(c), np.empty(c), np.empty(c), np.empty(c, dtype=np.int64)


def train_many(dmat: np.ndarray, y: np.ndarray, density_of_negatives: bool, floor: float):
    """:func:`train_one` for every row of ``dmat`` ``(C, N)`` with the same ``floor``."""
    out = _train_outputs(dmat.shape[0])
    for i in prange(dmat.shape[0]):
        _train_row(dmat, y, density_of_negatives, floor, i, out)
    return out


train_many, train_many_serial = parallel_and_serial(train_many)


#: below this many distances a call of :func:`train_rows` or
#: :func:`gain_upper_bounds` runs in the calling thread: the work (well under
#: a millisecond) is less than waking the thread pool costs on a busy machine
SERIAL_BELOW = 32_768

#: :func:`train_many`, serial for small ``dmat`` (:data:`SERIAL_BELOW`); same results
train_rows = serial_below(train_many, train_many_serial, SERIAL_BELOW)


@njit(**NJIT_FLAGS)
def gain_upper_bound(
    d: np.ndarray, y: np.ndarray, pos_rest: float, neg_rest: float, stop: float = np.inf
) -> float:
    """Largest information gain any threshold could reach once more series are known.

    ``d``/``y`` are the distances and labels known so far; ``pos_rest`` and
    ``neg_rest`` series (positive and negative) are still to come, anywhere.
    The gain of a split is convex in its left-hand counts (the conditional
    entropy is a sum of perspectives of the concave binary entropy), so over
    every placement of the unknown series it peaks at a corner: all unknown
    positives on one side, all unknown negatives on one side.  Maximising
    over the known splits and the four corners bounds the gain of every
    threshold on the full data (Ye & Keogh's optimistic gain, made exact).

    The search ends as soon as a gain ``>= stop`` is found (a caller that
    only asks whether the bound reaches ``stop`` needs no more); with the
    default ``stop = inf`` the bound is exact.
    """
    n = d.shape[0]
    order = np.argsort(d, kind="mergesort")
    pos_known = 0.0
    for i in range(n):
        if y[i]:
            pos_known += 1.0
    pos_all = pos_known + pos_rest
    n_all = n + pos_rest + neg_rest
    h_all = entropy2(pos_all, n_all)
    best = 0.0
    pl = 0.0
    nl = 0.0
    # splits fall between groups of equal distances.  Between two groups of
    # the same single label the counts move along one axis, where the (convex)
    # gain peaks at an end of the run: only splits where the label changes
    # (or a group holds both labels), and the two ends, are evaluated.
    prev = -1  # label of the group left of the split: 0/1, 2 both, -1 none
    k = 0
    while True:
        nxt = -1
        g = k
        if k < n:
            first = y[order[k]]
            nxt = 1 if first else 0
            while g < n and d[order[g]] == d[order[k]]:
                if y[order[g]] != first:
                    nxt = 2
                g += 1
        if k == 0 or k == n or prev != nxt or prev == 2:
            for a in (0.0, pos_rest):
                for b in (0.0, neg_rest):
                    gain = _gain_from(h_all, pl + a, pl + nl + a + b, pos_all, n_all)
                    if gain > best:
                        best = gain
            if best >= stop:
                return best
        if k == n:
            break
        for i in range(k, g):
            if y[order[i]]:
                pl += 1.0
            else:
                nl += 1.0
        prev = nxt
        k = g
    return best


def gain_upper_bounds_owned(
    dmat: np.ndarray,
    owner: np.ndarray,
    ys: np.ndarray,
    pos_rest: np.ndarray,
    neg_rest: np.ndarray,
    stop: np.ndarray,
) -> np.ndarray:
    """:func:`gain_upper_bound` of every row, row ``i`` with the labels of class ``owner[i]``.

    ``ys`` is ``(n_classes, K)`` (labels of the known series per class),
    ``pos_rest``/``neg_rest`` the unknown positives/negatives per class and
    ``stop`` each class's early stop (``inf``: exact bounds).
    """
    out = np.empty(dmat.shape[0])
    for i in prange(dmat.shape[0]):
        k = owner[i]
        out[i] = gain_upper_bound(dmat[i], ys[k], pos_rest[k], neg_rest[k], stop[k])
    return out


gain_upper_bounds_owned, gain_upper_bounds_serial = parallel_and_serial(
    gain_upper_bounds_owned, "gain_upper_bounds_serial"
)

#: :func:`gain_upper_bounds_owned`, serial for small ``dmat``; same results
gain_upper_bounds = serial_below(gain_upper_bounds_owned, gain_upper_bounds_serial, SERIAL_BELOW)
