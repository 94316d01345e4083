"""Alg. 3: the distance threshold of one candidate shapelet, and its information gain.

The search thresholds candidates a chunk at a time with the kernel
(:func:`mtshapelets._kernels.threshold.train_rows`);
:func:`train_threshold` is the same rule for one candidate's distances.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtshapelets._bank import kernel_array
from mtshapelets._kernels import threshold as _kt

__all__ = ["Threshold", "information_gain", "train_threshold"]

_KINDS = {
    _kt.KIND_KDE: "kde",
    _kt.KIND_NO_CROSSING: "no-crossing",
    _kt.KIND_DEGENERATE: "degenerate",
}

#: the search's names of every kernel threshold kind (a pruned candidate has none)
THRESHOLD_KINDS = {**_KINDS, _kt.KIND_PRUNED: "pruned"}


@dataclass(frozen=True)
class Threshold:
    """Result of Alg. 3.

    ``kind`` is ``"kde"`` when ``delta`` is a 0.5 crossing of ``P_c``,
    ``"no-crossing"`` when ``P_c`` never crosses 0.5 between the data and
    ``"degenerate"`` when a KDE cannot be built (fewer than two finite
    distances in a class, or all equal); in both fallbacks ``delta`` is the
    midpoint of the split with the highest information gain.
    """

    delta: float
    info_gain: float
    density: float
    log_density: float
    kind: str


def train_threshold(distances, contains, *, tie_density: str = "positive") -> Threshold:
    """Alg. 3: KDE-based threshold with the highest information gain.

    Parameters
    ----------
    distances : array_like of shape (N,)
        BMD of the candidate to each training series (``inf`` allowed: a
        series shorter than the candidate, counted on the far side of any
        threshold and left out of the KDEs).
    contains : array_like of bool, shape (N,)
        Whether each series contains the class.
    tie_density : {"positive", "negative"}
        Density reported for tie-breaking: ``f_c(delta)`` or ``f̄_c(delta)``.

    Examples
    --------
    >>> t = train_threshold([0.1, 0.15, 0.12, 0.9, 1.0, 0.95], [1, 1, 1, 0, 0, 0])
    >>> bool(0.15 < t.delta < 0.9), t.info_gain, t.kind
    (True, 1.0, 'kde')
    """
    d = kernel_array(distances)
    y = kernel_array(contains, bool)
    if d.ndim != 1 or d.shape != y.shape or d.shape[0] == 0:
        raise ValueError(
            f"distances and contains must be 1-D of equal non-zero length, got {d.shape} "
            f"and {y.shape}"
        )
    if np.isnan(d).any() or (d < 0).any():
        raise ValueError("distances must be >= 0 (inf allowed, NaN not)")
    if tie_density not in ("positive", "negative"):
        raise ValueError(f"tie_density must be 'positive' or 'negative', got {tie_density!r}")
    delta, gain, logd, kind = _kt.train_one(d, y, tie_density == "negative", -np.inf)
    return Threshold(float(delta), float(gain), float(np.exp(logd)), float(logd), _KINDS[int(kind)])


def information_gain(distances, contains, delta: float) -> float:
    """Information gain (bits) of the split ``distance < delta``.

    Examples
    --------
    >>> information_gain([0.1, 0.2, 0.8, 0.9], [1, 1, 0, 0], 0.5)
    1.0
    """
    d = np.asarray(distances, dtype=np.float64)
    y = np.asarray(contains, dtype=bool)
    left = d < delta
    return float(
        _kt.info_gain(float(y[left].sum()), float(left.sum()), float(y.sum()), float(d.shape[0]))
    )
