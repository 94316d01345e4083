"""Candidate shapelets and their pruning (Alg. 5 and Alg. 6).

For one class ``c``, dimension subset ``dims`` and length ``l``:

* **extrema pruning** (Alg. 5): in every training episode that contains
  ``c`` and every dimension of ``dims``, the strict relative minima and
  maxima (``scipy.signal.argrelextrema`` with ``order=w_ext``) of the raw
  series and of its first difference; each index is the centre of a window
  of length ``l`` (clipped into the series).  Without it, every window of
  every positive episode is a candidate.
* **cluster pruning** (Alg. 6): leader clustering of the z-normalised
  windows with threshold ``d_max``; the candidates are the 1-NN of the
  cluster centres.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets._kernels import cluster as _kc
from mtshapelets._kernels import extrema as _ke
from mtshapelets._kernels import windows as _kw

__all__ = ["PRUNING", "CandidateSet", "class_candidates", "extrema_indices", "leader_cluster"]

#: pruning name -> (use extrema, use clustering)
PRUNING: dict[str, tuple[bool, bool]] = {
    "both": (True, True),
    "extrema": (True, False),
    "cluster": (False, True),
    "none": (False, False),
}


def extrema_indices(x: np.ndarray, w_ext: int) -> np.ndarray:
    """Centres of the relative extrema of a 1-D series and of its first difference.

    Strict relative minima and maxima with ``order=w_ext`` samples on each
    side (``scipy.signal.argrelextrema``, ``mode="clip"``).  An extremum of
    the difference ``x[i+1] - x[i]`` at ``i`` is placed at ``i + 1``, the
    sample where the change is complete.

    Examples
    --------
    >>> x = np.array([0., 0., 1., 3., 1., 0., 0., -2., 0., 0.])
    >>> extrema_indices(x, w_ext=2).tolist()
    [3, 4, 7, 8]
    """
    x = np.ascontiguousarray(np.asarray(x, dtype=np.float64))
    if x.ndim != 1:
        raise ValueError(f"extrema_indices expects a 1-D series, got shape {x.shape}")
    if w_ext < 1:
        raise ValueError(f"w_ext must be >= 1, got {w_ext}")
    return _ke.extrema_centres(x, int(w_ext))


def leader_cluster(
    candidates: np.ndarray, d_max: float, sigma_min: float, metric: str = "manhattan"
) -> np.ndarray:
    """Alg. 6 on z-normalised candidates ``(C, k, l)``; indices of the kept ones.

    Returns the distinct 1-NN of the cluster centres, in the order the
    clusters were formed.

    Examples
    --------
    >>> a = np.array([[[-1., 0., 1.]], [[-1., 0.1, 1.]], [[1., 0., -1.]]])
    >>> leader_cluster(a, d_max=0.5, sigma_min=0.1).tolist()
    [0, 2]
    """
    c = np.asarray(candidates, dtype=np.float64)
    if c.ndim != 3:
        raise ValueError(f"candidates must have shape (C, k, l), got {c.shape}")
    if c.shape[0] == 0:
        return np.empty(0, dtype=np.int64)
    flat = np.ascontiguousarray(c.reshape(c.shape[0], -1))
    nn, _ = _kc.leader_cluster(flat, c.shape[1], float(d_max), float(sigma_min),
                               metric == "euclidean")
    _, first = np.unique(nn, return_index=True)
    return nn[np.sort(first)]


@dataclass
class CandidateSet:
    """Candidates for one (class, dims, length): values and where they came from."""

    values: np.ndarray  # (C, k, l) z-normalised, kernel layout
    episodes: np.ndarray  # (C,) index of the source episode in the bank
    starts: np.ndarray  # (C,) window start inside that episode
    n_before_clustering: int


def class_candidates(
    bank: SeriesBank,
    positives: np.ndarray,
    dims: np.ndarray,
    length: int,
    extrema: dict[tuple[int, int], np.ndarray] | None,
    d_max: float | None,
    euclid: bool,
) -> CandidateSet:
    """Alg. 5 (+ Alg. 6 when ``d_max`` is given) for one class.

    ``extrema`` maps ``(episode, dim)`` to centre indices; ``None`` means no
    extrema pruning (every window is a candidate).
    """
    eps: list[np.ndarray] = []
    starts: list[np.ndarray] = []
    for e in positives:
        n = int(bank.lengths[e])
        if n < length:
            continue
        if extrema is None:
            s = np.arange(n - length + 1, dtype=np.int64)
        else:
            centres = np.concatenate([extrema[(int(e), int(x))] for x in dims])
            s = np.unique(np.clip(centres - length // 2, 0, n - length))
        eps.append(np.full(s.shape[0], e, dtype=np.int64))
        starts.append(s)
    if not eps:
        empty = np.empty((0, dims.shape[0], length))
        return CandidateSet(empty, np.empty(0, np.int64), np.empty(0, np.int64), 0)
    ep_arr = np.concatenate(eps)
    st_arr = np.concatenate(starts)
    mean, inv = bank.stats(length)
    values = _kw.gather_znorm(bank.data, mean, inv, dims, bank.offsets[ep_arr] + st_arr, length)
    n_before = values.shape[0]
    if d_max is not None and n_before > 0:
        flat = values.reshape(n_before, -1)
        nn, _ = _kc.leader_cluster(flat, dims.shape[0], float(d_max), bank.sigma_min, euclid)
        _, first = np.unique(nn, return_index=True)
        keep = nn[np.sort(first)]
        values, ep_arr, st_arr = values[keep], ep_arr[keep], st_arr[keep]
    return CandidateSet(np.ascontiguousarray(values), ep_arr, st_arr, n_before)
