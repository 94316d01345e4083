"""Splitting episodes for evaluation: k folds, folds of groups and a single train fraction.

All shuffle with ``numpy.random.default_rng(seed)``, so a seed fixes the
split on every machine.  Index arrays are returned sorted, so a split keeps
the episodes in their original order.

Episodes cut from one recording share samples; k-fold over episodes then
tests on samples it trained on.  :func:`group_kfold_indices` keeps every
group (recording) in one fold, and :func:`shared_runs` finds episodes that
share a run of identical samples, which :func:`~mtshapelets.evaluation.cross_validate`
warns of (:class:`SharedSamplesWarning`) when no groups are given.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Sequence
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from mtshapelets.learning.tuning import group_folds

__all__ = [
    "SHARED_RUN",
    "SharedSamplesWarning",
    "group_kfold_indices",
    "kfold_indices",
    "shared_runs",
    "split_leaks",
    "train_test_indices",
    "train_test_split",
]

#: samples in a row, identical in two episodes (and moving), that make
#: :func:`shared_runs` call the episodes pieces of one recording
SHARED_RUN = 32


class SharedSamplesWarning(UserWarning):
    """Episodes in different folds share a run of identical samples (one recording)."""


def _check_seed(seed: object) -> int:
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    return int(seed)


def kfold_indices(n: int, folds: int, seed: int = 0) -> list[tuple[np.ndarray, np.ndarray]]:
    """Shuffled k-fold split of ``n`` episodes.

    Parameters
    ----------
    n : int
        Number of episodes.
    folds : int
        Number of folds ``K``, ``2 <= K <= n``.  Test folds differ in size by
        at most one episode.
    seed : int, default 0
        Seed of the shuffle.

    Returns
    -------
    list of (ndarray, ndarray)
        For each fold, the sorted training and test indices.  Every episode
        is in exactly one test fold.

    Examples
    --------
    >>> [test.tolist() for _, test in kfold_indices(7, 3, seed=0)]
    [[2, 3, 4], [5, 6], [0, 1]]
    """
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    if isinstance(folds, bool) or not isinstance(folds, int | np.integer) or folds < 2:
        raise ValueError(f"folds must be an integer >= 2, got {folds!r}")
    if folds > n:
        raise ValueError(f"cannot split {n} episodes into {folds} folds; use at most {n} folds")
    perm = np.random.default_rng(_check_seed(seed)).permutation(int(n))
    out = []
    for test in np.array_split(perm, int(folds)):
        mask = np.ones(n, dtype=bool)
        mask[test] = False
        out.append((np.flatnonzero(mask), np.sort(test)))
    return out


def train_test_indices(
    labels: Sequence[Iterable[str]],
    train_fraction: float,
    seed: int = 0,
    *,
    min_class_episodes: int = 3,
) -> tuple[np.ndarray, np.ndarray]:
    """Shuffled split into ``round(train_fraction * n)`` training episodes and the rest.

    Parameters
    ----------
    labels : sequence of iterables of str
        The label set of each episode.
    train_fraction : float
        Share of episodes used for training, ``0 < F < 1``.  The training part
        gets ``round(F * n)`` episodes (at least 1, at most ``n - 1``).
    seed : int, default 0
        Seed of the shuffle.
    min_class_episodes : int, default 3
        Every class must be in at least ``min(min_class_episodes, n_c)``
        training episodes, where ``n_c`` is the number of episodes with the
        class (the paper ensured 3 for its 10 % split).  Episodes without any
        event count as one more class, so the training part also has some to
        estimate ``sigma_min`` from.  ``0`` gives a plain random split.

    Returns
    -------
    (ndarray, ndarray)
        Sorted training and test indices.

    Notes
    -----
    The episodes are shuffled once.  Each class (in sorted order) first
    claims its earliest episodes in that order until it has enough; the rest
    of the training part is filled in shuffled order.  When the plain split
    ``perm[:n_train]`` already satisfies the requirement this gives exactly
    that split.  If the requirement needs more than ``n_train`` episodes a
    :class:`ValueError` says so.

    Examples
    --------
    >>> labels = [set()] * 8 + [{"a"}, {"a"}]
    >>> train, test = train_test_indices(labels, 0.2, seed=0, min_class_episodes=1)
    >>> len(train), len(test), bool({8, 9} & set(train.tolist()))
    (2, 8, True)
    """
    sets = [frozenset(s) for s in labels]
    n = len(sets)
    f = float(train_fraction)
    if not 0.0 < f < 1.0:
        raise ValueError(f"train_fraction must be between 0 and 1 (exclusive), got {f!r}")
    if n < 2:
        raise ValueError(f"need at least 2 episodes for a train/test split, got {n}")
    k = int(min_class_episodes)
    if k < 0:
        raise ValueError(f"min_class_episodes must be >= 0, got {min_class_episodes!r}")
    n_train = min(max(int(np.floor(f * n + 0.5)), 1), n - 1)
    perm = np.random.default_rng(_check_seed(seed)).permutation(n)
    chosen: list[int] = []
    taken = np.zeros(n, dtype=bool)
    if k > 0:
        groups = [[c in s for s in sets] for c in sorted(set().union(*sets))]
        groups.append([not s for s in sets])  # episodes without events
        for member in groups:
            need = min(k, sum(member))
            have = 0
            for i in perm:
                if have >= need:
                    break
                if member[i]:
                    have += 1
                    if not taken[i]:
                        taken[i] = True
                        chosen.append(int(i))
    if len(chosen) > n_train:
        raise ValueError(
            f"train_fraction {f:g} gives {n_train} training episodes, but {len(chosen)} are "
            f"needed so that every class (and episodes without events) is in at least "
            f"{k} of them; use a larger train fraction or a smaller min_class_episodes "
            "(--min-class-episodes)"
        )
    for i in perm:
        if len(chosen) >= n_train:
            break
        if not taken[i]:
            taken[i] = True
            chosen.append(int(i))
    return np.flatnonzero(taken), np.flatnonzero(~taken)


def train_test_split(
    dataset: Any, train_fraction: float, seed: int = 0, *, min_class_episodes: int = 3
) -> tuple[Any, Any]:
    """Split a :class:`~mtshapelets.Dataset` into training and test data sets.

    See :func:`train_test_indices` for the parameters; this applies the
    indices with :meth:`Dataset.subset`.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> ds = Dataset([Episode(np.zeros((5, 3))) for _ in range(10)])
    >>> train, test = train_test_split(ds, 0.9, seed=1)
    >>> len(train), len(test)
    (9, 1)
    """
    train, test = train_test_indices(
        dataset.labels, train_fraction, seed, min_class_episodes=min_class_episodes
    )
    return dataset.subset(train), dataset.subset(test)


def group_kfold_indices(
    labels: Sequence[Iterable[str]], groups: Sequence[Hashable], folds: int, seed: int = 0
) -> list[tuple[np.ndarray, np.ndarray]]:
    """K folds with every group in one fold, each class spread as far as groups allow.

    Parameters
    ----------
    labels : sequence of iterables of str
        The label set of each episode.
    groups : sequence of hashable
        The group (recording) of each episode.
    folds : int
        Number of folds, at least 2 and at most the number of groups.
    seed : int, default 0
        Seed of the shuffle of the groups.

    Returns
    -------
    list of (ndarray, ndarray)
        For each fold, the sorted training and test indices
        (:func:`mtshapelets.learning.tuning.group_folds`).

    Examples
    --------
    >>> split = group_kfold_indices([{"a"}, {"a"}, set(), {"a"}], ["r1", "r1", "r2", "r3"], 2)
    >>> [test.tolist() for _, test in split]
    [[0, 1], [2, 3]]
    """
    if isinstance(folds, bool) or not isinstance(folds, int | np.integer) or folds < 2:
        raise ValueError(f"folds must be an integer >= 2, got {folds!r}")
    n = len(labels)
    out = []
    for test in group_folds(labels, groups, int(folds), _check_seed(seed)):
        mask = np.ones(n, dtype=bool)
        mask[test] = False
        out.append((np.flatnonzero(mask), test))
    return out


def _row_hashes(x: np.ndarray) -> np.ndarray:
    """One 64-bit hash of every sample (row) of ``x``, from its exact bits."""
    bits = np.ascontiguousarray(x, dtype=np.float64).view(np.uint64)
    h = np.full(bits.shape[0], np.uint64(0x9E3779B97F4A7C15))
    for d in range(bits.shape[1]):
        h = (h ^ bits[:, d]) * np.uint64(0x100000001B3)
    return h


def shared_runs(series: Sequence[np.ndarray], run: int = SHARED_RUN) -> list[tuple[int, int]]:
    """Pairs of episodes that share ``run`` identical samples in a row, of a moving signal.

    Every window of ``run`` samples is hashed from its exact bits; windows in
    which fewer than ``run // 2`` samples differ from the one before (a
    constant, saturated or mostly flat signal, which unrelated recordings
    share too) are left out, and a pair found by hash is confirmed by
    comparing the samples.  Linear in the number of samples (one sort of the
    window hashes).

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> rec = rng.normal(size=(200, 3))
    >>> shared_runs([rec[:120], rng.normal(size=(90, 3)), rec[80:]], run=32)
    [(0, 2)]
    """
    power = np.uint64(0xC2B2AE3D27D4EB4F) ** np.arange(run, dtype=np.uint64)[::-1]
    hashes, owner, start = [], [], []
    for e, x in enumerate(series):
        x = np.asarray(x)
        if x.shape[0] < run:
            continue
        h = _row_hashes(x)
        win = sliding_window_view(h, run) @ power  # wraps modulo 2**64
        moved = np.concatenate([[0], np.cumsum(h[1:] != h[:-1])])
        # a run is evidence only where the signal moves: at least every other sample
        varied = (moved[run - 1 :] - moved[: moved.shape[0] - run + 1]) >= run // 2
        keep = np.flatnonzero(varied)
        hashes.append(win[keep])
        owner.append(np.full(keep.shape[0], e, dtype=np.int64))
        start.append(keep)
    if not hashes:
        return []
    hv, ov, sv = np.concatenate(hashes), np.concatenate(owner), np.concatenate(start)
    order = np.argsort(hv, kind="stable")
    hv, ov, sv = hv[order], ov[order], sv[order]
    hit = np.flatnonzero((hv[1:] == hv[:-1]) & (ov[1:] != ov[:-1]))
    pairs: dict[tuple[int, int], tuple[int, int, int, int]] = {}
    for k in hit:
        a, b = int(ov[k]), int(ov[k + 1])
        key = (min(a, b), max(a, b))
        if key not in pairs:
            pairs[key] = (a, int(sv[k]), b, int(sv[k + 1]))
    out = []
    for key, (a, sa, b, sb) in sorted(pairs.items()):
        xa, xb = np.asarray(series[a]), np.asarray(series[b])
        if np.array_equal(xa[sa : sa + run], xb[sb : sb + run]):
            out.append(key)
    return out


def split_leaks(
    series: Sequence[np.ndarray], splits: Sequence[tuple[np.ndarray, np.ndarray]]
) -> list[tuple[int, int]]:
    """Pairs of :func:`shared_runs` whose episodes are tested in different folds.

    Examples
    --------
    >>> rng = np.random.default_rng(0)
    >>> rec = rng.normal(size=(200, 3))
    >>> eps = [rec[:120], rng.normal(size=(90, 3)), rec[80:]]
    >>> split_leaks(eps, [(np.array([1, 2]), np.array([0])), (np.array([0]), np.array([1, 2]))])
    [(0, 2)]
    """
    fold = np.full(len(series), -1, dtype=np.int64)
    for f, (_, test) in enumerate(splits):
        fold[test] = f
    return [(a, b) for a, b in shared_runs(series) if fold[a] != fold[b]]
