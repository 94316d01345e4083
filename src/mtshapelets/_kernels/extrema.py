"""Strict relative extrema, as ``scipy.signal.argrelextrema`` with ``mode="clip"``."""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS


@njit(**NJIT_FLAGS)
def _mark(x: np.ndarray, order: int, sign: float, shift: int, out: np.ndarray) -> None:
    """Set ``out[i + shift]`` where ``sign * x[i]`` beats every neighbour within ``order``.

    With ``mode="clip"`` the neighbours past either end are the end sample
    itself, so the first and last samples never qualify.
    """
    n = x.shape[0]
    for i in range(1, n - 1):
        v = sign * x[i]
        ok = True
        for s in range(1, order + 1):
            lo = i - s if i - s > 0 else 0
            hi = i + s if i + s < n - 1 else n - 1
            if not (v > sign * x[lo] and v > sign * x[hi]):
                ok = False
                break
        if ok:
            out[i + shift] = True


@njit(**NJIT_FLAGS)
def _mark_centres(x: np.ndarray, order: int, mark: np.ndarray) -> None:
    """Set ``mark`` at the extrema of ``x`` and (shifted by one) of ``diff(x)``."""
    n = x.shape[0]
    # shifts as int64 values, not literals: numba compiles _mark once, not
    # once per literal
    none = np.int64(0)
    one = np.int64(1)
    _mark(x, order, 1.0, none, mark)
    _mark(x, order, -1.0, none, mark)
    if n > 1:
        dx = np.empty(n - 1)
        for i in range(n - 1):
            dx[i] = x[i + 1] - x[i]
        _mark(dx, order, 1.0, one, mark)
        _mark(dx, order, -1.0, one, mark)


@njit(**NJIT_FLAGS)
def extrema_centres(x: np.ndarray, order: int) -> np.ndarray:
    """Sorted indices of the extrema of ``x`` and (shifted by one) of ``diff(x)``."""
    mark = np.zeros(x.shape[0], dtype=np.bool_)
    _mark_centres(x, order, mark)
    return np.flatnonzero(mark).astype(np.int64)


@njit(**NJIT_PARALLEL_FLAGS)
def bank_extrema(
    data: np.ndarray, offsets: np.ndarray, lengths: np.ndarray, order: int
) -> tuple[np.ndarray, np.ndarray]:
    """Extrema centres of every (series, dimension) of a bank, as CSR.

    Entry ``e * D + x`` of the pointer array starts the centres of series
    ``e``, dimension ``x`` in the index array.  One task per (series,
    dimension): the marks first, then, once the counts are known, the indices.
    """
    d = data.shape[0]
    n_series = offsets.shape[0]
    n_tasks = n_series * d
    # marks of task t live at base[t]: their own storage (a bank's series may
    # share samples, a task's marks may not)
    base = np.zeros(n_tasks + 1, dtype=np.int64)
    for t in range(n_tasks):
        base[t + 1] = base[t] + lengths[t // d]
    mark = np.zeros(base[-1], dtype=np.bool_)
    counts = np.zeros(n_tasks, dtype=np.int64)
    for t in prange(n_tasks):
        e = t // d
        o = offsets[e]
        n = lengths[e]
        m = mark[base[t] : base[t] + n]
        _mark_centres(data[t % d, o : o + n], order, m)
        c = 0
        for i in range(n):
            if m[i]:
                c += 1
        counts[t] = c
    ptr = np.zeros(n_tasks + 1, dtype=np.int64)
    for t in range(n_tasks):
        ptr[t + 1] = ptr[t] + counts[t]
    idx = np.empty(ptr[-1], dtype=np.int64)
    for t in prange(n_tasks):
        m = mark[base[t] : base[t + 1]]
        k = ptr[t]
        for i in range(m.shape[0]):
            if m[i]:
                idx[k] = i
                k += 1
    return ptr, idx


@njit(**NJIT_FLAGS)
def candidate_starts(ext_ptr, ext_idx, n_dims, positives, dims, lengths, length, use_extrema):
    """Source episode and start of every candidate window of one class (Alg. 5).

    With ``use_extrema`` the windows are centred on the extrema of the
    dimensions in ``dims`` (clipped into the series, duplicates removed),
    otherwise every window of every positive episode.  Ordered by episode,
    then start: the windows of :func:`candidate_marks`, without their marks
    (the arguments are those of :func:`candidate_marks`).
    """
    eps, starts, _ = candidate_marks(
        ext_ptr, ext_idx, n_dims, positives, dims, lengths, length, use_extrema
    )
    return eps, starts


@njit(**NJIT_FLAGS)
def candidate_marks(
    ext_ptr: np.ndarray,
    ext_idx: np.ndarray,
    n_dims: int,
    positives: np.ndarray,
    dims: np.ndarray,
    lengths: np.ndarray,
    length: int,
    use_extrema: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`candidate_starts` with the dimensions that made each window a candidate.

    Returns ``(eps, starts, marks)``: bit ``x`` of ``marks[i]`` is set when
    an extremum of dimension ``x`` (one of ``dims``, each below 63) is the
    centre of window ``i`` (every bit of ``dims`` without ``use_extrema``).
    The candidates of a subset ``S`` of ``dims`` are then exactly the windows
    whose marks meet ``S``, in this order.  A dimension of 63 or more sets
    bit ``x % 63`` (its windows are still marked, which is all
    :func:`candidate_starts` reads).
    """
    half = length // 2
    every = 0
    for x in dims:
        every |= 1 << (x % 63)
    total = 0
    for e in positives:
        if lengths[e] >= length:
            total += lengths[e] - length + 1
    eps = np.empty(total, dtype=np.int64)
    starts = np.empty(total, dtype=np.int64)
    marks = np.empty(total, dtype=np.int64)
    k = 0
    for e in positives:
        n = lengths[e]
        if n < length:
            continue
        m = n - length + 1
        if not use_extrema:
            for s in range(m):
                eps[k] = e
                starts[k] = s
                marks[k] = every
                k += 1
            continue
        mark = np.zeros(m, dtype=np.int64)
        for x in dims:
            base = e * n_dims + x
            for p in range(ext_ptr[base], ext_ptr[base + 1]):
                s = ext_idx[p] - half
                if s < 0:
                    s = 0
                elif s > m - 1:
                    s = m - 1
                mark[s] |= 1 << (x % 63)
        for s in range(m):
            if mark[s]:
                eps[k] = e
                starts[k] = s
                marks[k] = mark[s]
                k += 1
    return eps[:k], starts[:k], marks[:k]
