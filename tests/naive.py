"""Slow, obvious twins of the fast kernels: plain loops straight from the paper."""

from __future__ import annotations

import math

import numba
import numpy as np
from scipy.signal import argrelextrema, argrelmin
from scipy.stats import gaussian_kde

#: True in the second pass of ``make test`` (``NUMBA_DISABLE_JIT=1``): the
#: kernels then run as plain Python, so the twin tests use fewer random rounds.
NO_JIT: bool = bool(numba.config.DISABLE_JIT)


def rounds(n: int) -> int:
    """Random rounds of a twin test: ``n`` compiled, one without JIT."""
    return 1 if NO_JIT else n


def znorm(w, sigma_min):
    w = [float(v) for v in w]
    n = len(w)
    mu = sum(w) / n
    sd = math.sqrt(sum((v - mu) ** 2 for v in w) / n)
    if sd >= sigma_min and sd > 0:
        return [(v - mu) / sd for v in w]
    return [v - mu for v in w]


def window_distance(s, t, i, dims, sigma_min, metric="manhattan"):
    """Inner term of Eq. 1 for offset i; s is (l, k) raw, t is (n, D)."""
    length = len(s)
    total = 0.0
    for xi, x in enumerate(dims):
        zs = znorm([s[j][xi] for j in range(length)], sigma_min)
        zu = znorm([t[i + j][x] for j in range(length)], sigma_min)
        for j in range(length):
            d = zs[j] - zu[j]
            total += abs(d) if metric == "manhattan" else d * d
    total /= length * len(dims)
    return total if metric == "manhattan" else math.sqrt(total)


def distance_profile(s, t, dims, sigma_min, metric="manhattan"):
    s = np.asarray(s, dtype=float).tolist()
    t = np.asarray(t, dtype=float).tolist()
    return np.array(
        [window_distance(s, t, i, dims, sigma_min, metric) for i in range(len(t) - len(s) + 1)]
    )


def bmd(s, t, dims, sigma_min, metric="manhattan"):
    if len(t) < len(s):
        return math.inf
    return float(min(distance_profile(s, t, dims, sigma_min, metric)))


def bmd_matrix(shapelets, series, dims, sigma_min, metric="manhattan"):
    return np.array([[bmd(s, t, dims, sigma_min, metric) for t in series] for s in shapelets])


def entropy(pos, n):
    if n == 0 or pos in (0, n):
        return 0.0
    p = pos / n
    return -(p * math.log2(p) + (1 - p) * math.log2(1 - p))


def info_gain(d, y, delta):
    d = np.asarray(d)
    y = np.asarray(y, dtype=bool)
    left = d < delta
    n = len(d)
    h = entropy(int(y.sum()), n)
    nl = int(left.sum())
    h -= nl / n * entropy(int(y[left].sum()), nl)
    h -= (n - nl) / n * entropy(int(y[~left].sum()), n - nl)
    return h


def threshold(d, y, grid=20001, density_of_negatives=False):
    """Alg. 3 by brute force: scipy KDEs, a dense grid, every sign change refined.

    Returns (delta, ig, density) or None when the KDEs cannot be built or
    there is no crossing inside the data range.
    """
    from scipy.optimize import brentq

    d = np.asarray(d, dtype=float)
    y = np.asarray(y, dtype=bool)
    fin = np.isfinite(d)
    pos, neg = d[fin & y], d[fin & ~y]
    if len(pos) < 2 or len(neg) < 2 or np.std(pos) == 0 or np.std(neg) == 0:
        return None
    fp, fn = gaussian_kde(pos), gaussian_kde(neg)
    wp = y.sum() / len(y)
    wn = 1 - wp

    def g(x):
        return wp * fp(x)[0] - wn * fn(x)[0]

    lo, hi = d[fin].min(), d[fin].max()
    xs = np.linspace(lo, hi, grid)
    gs = wp * fp(xs) - wn * fn(xs)
    roots = []
    for a, b, ga, gb in zip(xs[:-1], xs[1:], gs[:-1], gs[1:], strict=True):
        if gb == 0:
            roots.append(b)
        elif ga != 0 and (ga > 0) != (gb > 0):
            roots.append(brentq(g, a, b, xtol=1e-14))
    if not roots:
        return None
    f = fn if density_of_negatives else fp
    scored = [(info_gain(d, y, r), -f(r)[0], -r, r) for r in roots]
    ig, negdens, _, r = max(scored)
    return r, ig, -negdens


def extrema(x, w_ext):
    x = np.asarray(x, dtype=float)
    idx = set(argrelextrema(x, np.greater, order=w_ext)[0])
    idx |= set(argrelextrema(x, np.less, order=w_ext)[0])
    dx = np.diff(x)
    idx |= {i + 1 for i in argrelextrema(dx, np.greater, order=w_ext)[0]}
    idx |= {i + 1 for i in argrelextrema(dx, np.less, order=w_ext)[0]}
    return sorted(int(i) for i in idx)


def leader_cluster(cands, d_max, sigma_min, metric="manhattan"):
    """Alg. 6 with plain lists; cands are z-normalised (k, l) arrays."""

    def dist(a, b):
        # BMD of equal-length shapelets (one offset), both z-normalised (Eq. 1)
        s = np.asarray(a).T
        t = np.asarray(b).T
        return window_distance(
            s.tolist(), t.tolist(), 0, list(range(s.shape[1])), sigma_min, metric
        )

    outs = list(range(len(cands)))
    centres = []
    while outs:
        lead = outs[0]
        ins = [i for i in outs if dist(cands[i], cands[lead]) <= d_max]
        centre = np.mean([cands[i] for i in ins], axis=0)
        centre = np.array([znorm(row, sigma_min) for row in centre])
        centres.append(centre)
        outs = [i for i in outs if i != lead and dist(cands[i], centre) > d_max]
    nn = []
    for c in centres:
        ds = [dist(cands[i], c) for i in range(len(cands))]
        # the lowest index among the nearest, distances within 1e-12 tied
        j = min(i for i in range(len(cands)) if ds[i] <= min(ds) + 1e-12)
        if j not in nn:
            nn.append(j)
    return nn


def relative_minima(d, order):
    return argrelmin(np.asarray(d, dtype=float), order=order)[0]


def window_mean_std(x, length):
    """Mean and population std of every window, one window at a time.

    Plain Python floats summed in sample order: the arithmetic the kernels
    promise (and the streaming kernel repeats), so results compare bit for bit.
    """
    x = [float(v) for v in x]
    means, stds = [], []
    for i in range(len(x) - length + 1):
        s = 0.0
        for v in x[i : i + length]:
            s += v
        mu = s / length
        var = 0.0
        for v in x[i : i + length]:
            var += (v - mu) * (v - mu)
        means.append(mu)
        stds.append(math.sqrt(var / length))
    return means, stds
