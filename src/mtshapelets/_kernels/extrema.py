"""Strict relative extrema, as ``scipy.signal.argrelextrema`` with ``mode="clip"``."""

from __future__ import annotations

import numpy as np
from numba import njit

from mtshapelets._config import NJIT_FLAGS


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
def extrema_centres(x: np.ndarray, order: int) -> np.ndarray:
    """Sorted indices of the extrema of ``x`` and (shifted by one) of ``diff(x)``."""
    n = x.shape[0]
    mark = np.zeros(n, dtype=np.bool_)
    _mark(x, order, 1.0, 0, mark)
    _mark(x, order, -1.0, 0, mark)
    if n > 1:
        dx = np.empty(n - 1)
        for i in range(n - 1):
            dx[i] = x[i + 1] - x[i]
        _mark(dx, order, 1.0, 1, mark)
        _mark(dx, order, -1.0, 1, mark)
    return np.flatnonzero(mark).astype(np.int64)
