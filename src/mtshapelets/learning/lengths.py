"""Lengths and floors of ``fit``: the candidate lengths, dimension subsets and ``sigma_min``.

The first stage after the input checks (:mod:`~mtshapelets.learning.checks`):
the lengths ``SL`` of Alg. 1, the dimension subsets the search runs over, and
the z-normalisation floor ``sigma_min`` of Eq. 2, given or estimated from the
training episodes with an empty label set.
"""

from __future__ import annotations

import itertools

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view

from mtshapelets._bank import SeriesBank, SigmaMin, check_sigma_min
from mtshapelets._kernels import stats as _ks
from mtshapelets.errors import DataError


def candidate_lengths(sl_max: int, n_lengths: int) -> tuple[int, ...]:
    """``SL = {floor(sl_max * i / n_lengths) : i = 1..n_lengths}``, zeros dropped.

    Examples
    --------
    >>> candidate_lengths(50, 3)
    (16, 33, 50)
    >>> candidate_lengths(4, 8)
    (1, 2, 3, 4)
    """
    out = sorted({(sl_max * i) // n_lengths for i in range(1, n_lengths + 1)} - {0})
    if not out:
        raise ValueError(f"sl_max={sl_max} and n_lengths={n_lengths} give no length >= 1")
    return tuple(out)


def fit_lengths(sl_max: int, n_lengths: int, series: list[np.ndarray]) -> tuple[int, ...]:
    """Return :func:`candidate_lengths`; raise ``DataError`` if every series is shorter.

    Examples
    --------
    >>> fit_lengths(50, 3, [np.zeros((20, 1))])
    (16, 33, 50)
    """
    lengths = candidate_lengths(int(sl_max), int(n_lengths))
    longest = max(s.shape[0] for s in series)
    if longest < lengths[0]:
        raise DataError(
            f"every episode is shorter than the shortest shapelet: longest episode has "
            f"{longest} samples, shortest candidate length is {lengths[0]}"
        )
    return lengths


#: without ``max_subset_size``, more dimensions than this are refused: 2^D - 1
#: subsets (4,095 at 12) would make the search grow without bound
MAX_DIMS_UNLIMITED = 12


def dimension_subsets(n_dims: int, max_size: int | None = None) -> list[tuple[int, ...]]:
    """Every non-empty subset of ``range(n_dims)``, by size then lexicographically.

    ``max_size`` keeps the subsets of at most that many dimensions.  Without
    it, ``n_dims`` above :data:`MAX_DIMS_UNLIMITED` raises ``ValueError``
    (the count grows as ``2^n_dims``); nothing is generated before the check.

    Examples
    --------
    >>> dimension_subsets(3)
    [(0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2)]
    >>> dimension_subsets(3, max_size=1)
    [(0,), (1,), (2,)]
    >>> len(dimension_subsets(40, max_size=2))
    820
    """
    if max_size is None:
        if n_dims > MAX_DIMS_UNLIMITED:
            raise ValueError(
                f"{n_dims} dimensions give 2^{n_dims} - 1 dimension subsets; pass "
                f"max_subset_size (e.g. 3) to search only subsets of up to that many dimensions"
            )
        max_size = n_dims
    top = min(int(max_size), n_dims)
    return [c for r in range(1, top + 1) for c in itertools.combinations(range(n_dims), r)]


#: ``sigma_min`` value that asks for one robust estimate per channel
PER_CHANNEL = "per-channel"


def resolve_sigma_min(
    sigma_min: SigmaMin | str | None,
    series: list[np.ndarray],
    label_sets: list[frozenset[str]],
    length: int,
) -> SigmaMin:
    """``sigma_min`` as given, or estimated from the episodes with an empty label set.

    ``None``: the largest std of any window of ``length`` samples, in any
    dimension, in the training episodes whose label set is empty
    (free-space recordings).  ``"per-channel"``: one floor per channel, the
    median over those episodes of the largest window std of that channel
    in the episode (:func:`per_channel_estimate`), so that a minority of
    unlabelled episodes that are not free space does not move it.

    Examples
    --------
    >>> import numpy as np
    >>> flat = np.zeros((20, 1)); flat[::2] = 1.0
    >>> resolve_sigma_min(None, [flat], [frozenset()], 4)
    0.5
    >>> resolve_sigma_min("per-channel", [flat], [frozenset()], 4)
    (0.5,)
    """
    if sigma_min is not None and not isinstance(sigma_min, str):
        return check_sigma_min(sigma_min, series[0].shape[1])
    empty = [s for s, lab in zip(series, label_sets, strict=True) if not lab]
    what = f"sigma_min={sigma_min!r}"
    if not empty:
        raise DataError(
            f"{what} needs training episodes with an empty label set (free-space "
            "recordings) to estimate it from; there are none: pass sigma_min explicitly"
        )
    if sigma_min == PER_CHANNEL:
        return per_channel_estimate(empty, length)
    bank = SeriesBank(empty, 0.0)
    value = _ks.max_window_std(bank.data, bank.offsets, bank.lengths, length)
    if value < 0:
        raise DataError(
            f"{what}: every episode with an empty label set is shorter than "
            f"{length} samples, so no window std can be measured; pass sigma_min explicitly"
        )
    if value == 0:
        raise DataError(
            f"{what}: every window of {length} samples in the episodes with an empty "
            "label set is constant, so the estimate is 0; pass sigma_min > 0 explicitly"
        )
    return float(value)


def per_channel_estimate(episodes: list[np.ndarray], length: int) -> tuple[float, ...]:
    """One floor per channel: the median over episodes of the episode's largest window std.

    For every episode of at least ``length`` samples and every channel, the
    largest population std of a window of ``length`` samples; the floor of
    a channel is the median of those maxima over the episodes (the largest
    one where the median is 0).  Half the episodes may be anything without
    moving the median past the other half.

    Examples
    --------
    >>> import numpy as np
    >>> quiet = [np.c_[np.tile([0.0, 1.0], 10), np.tile([0.0, 0.1], 10)] for _ in range(3)]
    >>> loud = np.c_[np.tile([0.0, 9.0], 10), np.tile([0.0, 9.0], 10)]
    >>> per_channel_estimate(quiet + [loud], 4)
    (0.5, 0.05)
    """
    tops = [
        sliding_window_view(e, length, axis=0).std(axis=-1).max(axis=0)
        for e in episodes
        if e.shape[0] >= length
    ]
    if not tops:
        raise DataError(
            f"sigma_min='per-channel': every episode with an empty label set is shorter than "
            f"{length} samples, so no window std can be measured; pass sigma_min explicitly"
        )
    m = np.array(tops)
    out = []
    for d in range(m.shape[1]):
        value = float(np.median(m[:, d]))
        if value <= 0:
            value = float(m[:, d].max())
        if value <= 0:
            raise DataError(
                f"sigma_min='per-channel': channel {d} is constant in every window of "
                f"{length} samples of the episodes with an empty label set; pass sigma_min "
                "explicitly"
            )
        out.append(value)
    return tuple(out)
