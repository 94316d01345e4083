"""Sliding-window mean and standard deviation, and the z-normalisation scale."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS

#: windows per tile of :func:`window_mean_std` (its sums stay in L1)
_TILE = 256


@njit(**NJIT_FLAGS)
def window_mean_std(x: np.ndarray, length: int) -> tuple[np.ndarray, np.ndarray]:
    """Mean and population std of every window ``x[i:i+length]``.

    Two passes per window (the sum, then the squared deviations from the
    mean, each in sample order), which is exact to rounding even for windows
    on a large offset.  ``O(n * length)``, done once per series, dimension
    and length.  The windows of a tile are summed side by side (the loop over
    windows is innermost and vectorises); each window's own sums still run
    in sample order, so every value is bit for bit the one-window-at-a-time
    result (the streaming kernel repeats that arithmetic).
    """
    n = x.shape[0]
    m = n - length + 1
    if m <= 0:
        return np.empty(0), np.empty(0)
    mean = np.empty(m)
    std = np.empty(m)
    s = np.empty(_TILE)
    v = np.empty(_TILE)
    for a in range(0, m, _TILE):
        w = min(_TILE, m - a)
        for i in range(w):
            s[i] = 0.0
            v[i] = 0.0
        for j in range(length):
            xj = x[a + j : a + j + w]
            for i in range(w):
                s[i] += xj[i]
        mu = mean[a : a + w]
        for i in range(w):
            mu[i] = s[i] / length
        for j in range(length):
            xj = x[a + j : a + j + w]
            for i in range(w):
                d = xj[i] - mu[i]
                v[i] += d * d
        sd = std[a : a + w]
        for i in range(w):
            sd[i] = np.sqrt(v[i] / length)
    return mean, std


@njit(**NJIT_FLAGS)
def _stats_task(data, offsets, lengths, length, sigma_min, e, x, mean, inv, std) -> None:
    o = offsets[e]
    n = lengths[e]
    if n < length:
        return
    mu, sd = window_mean_std(data[x, o : o + n], length)
    for i in range(mu.shape[0]):
        mean[x, o + i] = mu[i]
        std[x, o + i] = sd[i]
        inv[x, o + i] = 1.0 / sd[i] if (sd[i] >= sigma_min and sd[i] > 0.0) else 1.0


@njit(**NJIT_PARALLEL_FLAGS)
def bank_stats(
    data: np.ndarray, offsets: np.ndarray, lengths: np.ndarray, length: int, sigma_min: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Window statistics of a bank of concatenated series.

    ``data`` is ``(D, total)``; series ``e`` occupies
    ``data[:, offsets[e]:offsets[e] + lengths[e]]``.  Returns ``mean``,
    ``inv`` and ``std`` of shape ``(D, total)`` where entry ``offsets[e] + i``
    describes the window starting at sample ``i`` of series ``e`` (entries
    past the last window of a series are unused and set to 0).  ``inv`` is
    ``1 / std`` when ``std >= sigma_min`` (and not 0) and ``1`` otherwise
    (Eq. 2).
    """
    dd, total = data.shape
    mean = np.zeros((dd, total))
    inv = np.zeros((dd, total))
    std = np.zeros((dd, total))
    n_series = offsets.shape[0]
    for task in prange(n_series * dd):
        e = task // dd
        _stats_task(data, offsets, lengths, length, sigma_min, e, task % dd, mean, inv, std)
    return mean, inv, std


@njit(**NJIT_FLAGS)
def bank_stats_serial(
    data: np.ndarray, offsets: np.ndarray, lengths: np.ndarray, length: int, sigma_min: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Compute :func:`bank_stats` on one thread (one short series is not worth a pool)."""
    dd, total = data.shape
    mean = np.zeros((dd, total))
    inv = np.zeros((dd, total))
    std = np.zeros((dd, total))
    for e in range(offsets.shape[0]):
        for x in range(dd):
            _stats_task(data, offsets, lengths, length, sigma_min, e, x, mean, inv, std)
    return mean, inv, std


@njit(**NJIT_FLAGS)
def znorm_1d(w: np.ndarray, sigma_min: float) -> np.ndarray:
    """Eq. 2 on one window: divide by the std only if it is ``>= sigma_min``."""
    n = w.shape[0]
    s = 0.0
    for j in range(n):
        s += w[j]
    mu = s / n
    v = 0.0
    for j in range(n):
        d = w[j] - mu
        v += d * d
    sd = np.sqrt(v / n)
    scale = 1.0 / sd if (sd >= sigma_min and sd > 0.0) else 1.0
    out = np.empty(n)
    for j in range(n):
        out[j] = (w[j] - mu) * scale
    return out


@njit(**NJIT_FLAGS)
def max_window_std(
    data: np.ndarray, offsets: np.ndarray, lengths: np.ndarray, length: int
) -> float:
    """Largest std of any window of ``length`` in any dimension of the bank."""
    best = -1.0
    for e in range(offsets.shape[0]):
        o = offsets[e]
        n = lengths[e]
        if n < length:
            continue
        for x in range(data.shape[0]):
            _, sd = window_mean_std(data[x, o : o + n], length)
            for i in range(sd.shape[0]):
                if sd[i] > best:
                    best = sd[i]
    return best
