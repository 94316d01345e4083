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

from mtshapelets._bank import SeriesBank, kernel_array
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
    x = kernel_array(x)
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
    n, k, length = c.shape
    # the candidates as a bank whose windows are already z-normalised (mean 0,
    # scale 1 leave every value as it is): row x holds channel x of each in turn
    data = kernel_array(c.transpose(1, 0, 2).reshape(k, n * length))
    nn, _ = _kc.leader_cluster(
        data,
        np.zeros_like(data),
        np.ones_like(data),
        np.arange(k, dtype=np.int64),
        np.arange(n, dtype=np.int64) * length,
        length,
        float(d_max),
        float(sigma_min),
        metric == "euclidean",
    )
    _, first = np.unique(nn, return_index=True)
    return nn[np.sort(first)]


@dataclass
class CandidateSet:
    """Candidates for one (class, dims, length), as windows of the training bank.

    Values are not kept: :meth:`values` gathers the z-normalised windows on
    demand, so memory stays bounded by the chunk being scored, whatever the
    pruning.
    """

    dims: np.ndarray  # (k,) dimensions
    length: int
    episodes: np.ndarray  # (C,) index of the source episode in the bank
    starts: np.ndarray  # (C,) window start inside that episode
    n_before_clustering: int

    def __len__(self) -> int:
        return int(self.episodes.shape[0])

    def values(self, bank: SeriesBank, rows: slice | np.ndarray = slice(None)) -> np.ndarray:
        """z-normalised candidates ``(C, k, l)`` (kernel layout) for ``rows``."""
        mean, inv = bank.stats(self.length)
        pos = bank.offsets[self.episodes[rows]] + self.starts[rows]
        return _kw.gather_znorm(bank.data, mean, inv, self.dims, pos, self.length)


def bank_extrema(bank: SeriesBank, w_ext: int) -> tuple[np.ndarray, np.ndarray]:
    """Extrema centres of every (episode, dimension) of ``bank`` as CSR ``(ptr, idx)``."""
    return _ke.bank_extrema(bank.data, bank.offsets, bank.lengths, int(w_ext))


def class_candidates(
    bank: SeriesBank,
    positives: np.ndarray,
    dims: np.ndarray,
    length: int,
    extrema: tuple[np.ndarray, np.ndarray] | None,
    d_max: float | None,
    euclid: bool,
) -> CandidateSet:
    """Alg. 5 (+ Alg. 6 when ``d_max`` is given) for one class.

    ``extrema`` is the CSR of :func:`bank_extrema`; ``None`` means no
    extrema pruning (every window of every positive episode is a candidate).
    """
    dims = np.ascontiguousarray(dims, dtype=np.int64)
    if extrema is None:
        ptr = np.zeros(1, dtype=np.int64)
        idx = np.zeros(0, dtype=np.int64)
    else:
        ptr, idx = extrema
    eps, starts = _ke.candidate_starts(
        ptr,
        idx,
        bank.n_dims,
        np.ascontiguousarray(positives, dtype=np.int64),
        dims,
        bank.lengths,
        int(length),
        extrema is not None,
    )
    cs = CandidateSet(dims, int(length), eps, starts, int(eps.shape[0]))
    if d_max is None:
        return cs
    return cluster_sets(bank, [cs], float(d_max), euclid)[0]


def cluster_sets(
    bank: SeriesBank, sets: list[CandidateSet], d_max: float, euclid: bool
) -> list[CandidateSet]:
    """Alg. 6 on several candidate sets of one (dims, length), in parallel.

    Each set is clustered on its own (one set per class); the result keeps
    the distinct 1-NN of the cluster centres, in the order the clusters formed.
    """
    if not sets:
        return []
    dims, length = sets[0].dims, sets[0].length
    sizes = np.array([len(cs) for cs in sets], dtype=np.int64)
    ptr = np.zeros(len(sets) + 1, dtype=np.int64)
    ptr[1:] = np.cumsum(sizes)
    positions = np.concatenate([bank.offsets[cs.episodes] + cs.starts for cs in sets]).astype(
        np.int64
    )
    mean, inv = bank.stats(length)
    # largest first, dealt alternately to the two halves that prange hands to
    # two threads, so neither gets all the big classes
    by_size = np.argsort(-sizes, kind="stable")
    order = np.concatenate([by_size[0::2], by_size[1::2]]).astype(np.int64)
    kept, count = _kc.cluster_groups(
        bank.data,
        mean,
        inv,
        dims,
        positions,
        ptr,
        order,
        length,
        float(d_max),
        bank.sigma_min,
        euclid,
    )
    out = []
    for g, cs in enumerate(sets):
        keep = kept[ptr[g] : ptr[g] + count[g]]
        out.append(
            CandidateSet(dims, length, cs.episodes[keep], cs.starts[keep], cs.n_before_clustering)
        )
    return out


#: dimension subsets are clustered together (:func:`cluster_subsets`) when
#: every dimension's mark fits one bit of an int64
MAX_SHARED_DIMS = 62


def cluster_subsets(
    bank: SeriesBank,
    positives: list[np.ndarray],
    subsets: list[tuple[int, ...]],
    length: int,
    extrema: tuple[np.ndarray, np.ndarray] | None,
    d_max: float,
    euclid: bool,
) -> list[list[CandidateSet]]:
    """Alg. 5 + Alg. 6 for every dimension subset of one length, the classes in parallel.

    ``positives[c]`` are the episodes of class ``c``.  Returns
    ``out[s][c]``: what :func:`class_candidates` followed by
    :func:`cluster_sets` gives for subset ``subsets[s]`` and class ``c``
    (the same candidates, kept in the same order), with the first round of
    every clustering shared between the subsets
    (:func:`mtshapelets._kernels.cluster.cluster_subsets`).
    """
    every = sorted({x for dims in subsets for x in dims})
    if extrema is None:
        ptr = np.zeros(1, dtype=np.int64)
        idx = np.zeros(0, dtype=np.int64)
    else:
        ptr, idx = extrema
    union = np.array(every, dtype=np.int64)
    # only the episodes, absolute starts and marks are kept (the start in the
    # episode is read back at the end): the union of all classes is held
    # while the kernel runs
    eps_l, upos_l, umask_l = [], [], []
    for pos in positives:
        eps, starts, marks = _ke.candidate_marks(
            ptr,
            idx,
            bank.n_dims,
            np.ascontiguousarray(pos, dtype=np.int64),
            union,
            bank.lengths,
            int(length),
            extrema is not None,
        )
        eps_l.append(eps)
        upos_l.append(bank.offsets[eps] + starts)
        umask_l.append(marks)
        del eps, starts, marks
    sizes = np.array([u.shape[0] for u in upos_l], dtype=np.int64)
    uptr = np.zeros(len(upos_l) + 1, dtype=np.int64)
    uptr[1:] = np.cumsum(sizes)
    upos = np.concatenate(upos_l).astype(np.int64)
    umask = np.concatenate(umask_l).astype(np.int64)
    del upos_l, umask_l
    sub_bits = np.array([sum(1 << x for x in dims) for dims in subsets], dtype=np.int64)
    sub_ptr = np.zeros(len(subsets) + 1, dtype=np.int64)
    sub_ptr[1:] = np.cumsum([len(dims) for dims in subsets])
    sub_rows = np.array([x for dims in subsets for x in dims], dtype=np.int64)
    mean, inv = bank.stats(length)
    by_size = np.argsort(-sizes, kind="stable")
    order = np.concatenate([by_size[0::2], by_size[1::2]]).astype(np.int64)
    kept, bptr, where, ok = _kc.cluster_subsets(
        bank.data,
        mean,
        inv,
        upos,
        umask,
        uptr,
        (sub_bits, sub_ptr, sub_rows),
        order,
        int(length),
        float(d_max),
        bank.sigma_min,
        euclid,
    )
    out: list[list[CandidateSet]] = [[] for _ in subsets]
    for g in range(len(positives)):
        pos = upos[uptr[g] : uptr[g + 1]]
        marks = umask[uptr[g] : uptr[g + 1]]
        eps = eps_l[g]
        starts = pos - bank.offsets[eps]
        for s, dims_t in enumerate(subsets):
            dims = np.array(dims_t, dtype=np.int64)
            if not ok[g]:  # more clusters than the buffer holds: one subset at a time
                keep = np.flatnonzero(marks & sub_bits[s])
                cs = CandidateSet(dims, int(length), eps[keep], starts[keep], int(keep.shape[0]))
                out[s].append(cluster_sets(bank, [cs], float(d_max), euclid)[0])
                continue
            at = int(bptr[g] + where[g, 0, s])
            keep = kept[at : at + where[g, 1, s]]
            out[s].append(
                CandidateSet(dims, int(length), eps[keep], starts[keep], int(where[g, 2, s]))
            )
    return out
