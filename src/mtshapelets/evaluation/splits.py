"""Splitting episodes for evaluation: k folds and a single train fraction.

Both shuffle the episodes with ``numpy.random.default_rng(seed)``, so a seed
fixes the split on every machine.  Index arrays are returned sorted, so a
split keeps the episodes in their original order.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

__all__ = ["kfold_indices", "train_test_indices", "train_test_split"]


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
