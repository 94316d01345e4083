"""Gathering z-normalised windows out of a bank of series."""

from __future__ import annotations

import numpy as np
from numba import njit

from mtshapelets._config import NJIT_FLAGS


@njit(**NJIT_FLAGS)
def _gather_one(data, mean, inv, dims, p, length, out) -> None:
    """Write the z-normalised window starting at absolute position ``p`` to ``out`` (k, l)."""
    for xi in range(dims.shape[0]):
        row = dims[xi]
        mu = mean[row, p]
        sc = inv[row, p]
        for j in range(length):
            out[xi, j] = (data[row, p + j] - mu) * sc


@njit(**NJIT_FLAGS)
def gather_znorm(
    data: np.ndarray,
    mean: np.ndarray,
    inv: np.ndarray,
    dims: np.ndarray,
    positions: np.ndarray,
    length: int,
) -> np.ndarray:
    """z-normalised windows ``(C, k, length)`` starting at absolute ``positions``.

    ``mean``/``inv`` are the bank statistics for ``length``, so the result is
    bit-identical to z-normalising each window on its own (Eq. 2).  Serial:
    a chunk is at most a few MB, gathered in about a millisecond, less than
    waking the thread pool costs on a busy machine
    (``docs/decisions/six-d-speed.md``).
    """
    out = np.empty((positions.shape[0], dims.shape[0], length))
    for i in range(positions.shape[0]):
        _gather_one(data, mean, inv, dims, positions[i], length, out[i])
    return out
