"""Episodes and data sets: the data model (formats in ``docs/formats.md``).

An :class:`Episode` is one multidimensional time series of shape ``(n, D)``
with the set of event classes that occurred in it and, optionally, the sample
indices at which each occurred.  A :class:`Dataset` is an ordered list of
episodes that share ``D``, the dimension names and the sampling rate.

Everything is validated on construction, so no NaN, ragged array or
out-of-range event index ever reaches a kernel.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from mtshapelets._config import DEFAULT_DIM_NAMES, DEFAULT_RATE_HZ
from mtshapelets.errors import DataError

__all__ = ["Dataset", "Episode"]


def _as_series(series: object, where: str) -> np.ndarray:
    """Return ``series`` as a finite C-contiguous float64 array of shape (n, D)."""
    try:
        arr = np.asarray(series, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{where}: series is not numeric ({exc})") from None
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2:
        raise DataError(f"{where}: series must have shape (n, D), got {arr.shape}")
    if arr.shape[1] == 0:
        raise DataError(f"{where}: series has no dimensions (shape {arr.shape})")
    bad = ~np.isfinite(arr)
    if bad.any():
        sample, dim = (int(v) for v in np.argwhere(bad)[0])
        raise DataError(
            f"{where}: non-finite value {arr[sample, dim]!r} at sample {sample}, dimension {dim}"
        )
    return np.ascontiguousarray(arr)


@dataclass(frozen=True, eq=False)
class Episode:
    """One recording: a multidimensional time series and its labels.

    Parameters
    ----------
    series : array_like of shape (n, D)
        The measurements, one row per sample.
    labels : iterable of str
        The event classes that occurred at least once (may be empty).  Labels
        named in ``events`` are added automatically.
    events : mapping of str to list of int, optional
        For each label, the sample indices of its occurrences.  Used for
        evaluation; learning reads them only with ``supervision="timestamps"``.
    times : array_like of shape (n,), optional
        Time stamps in seconds.  ``None`` means ``arange(n) / rate``.
    name : str, optional
        A name for messages (e.g. ``"row 17"``).

    Examples
    --------
    >>> import numpy as np
    >>> ep = Episode(np.zeros((5, 3)), labels={"push"}, events={"push": [2]})
    >>> ep.n_samples, sorted(ep.labels)
    (5, ['push'])
    """

    series: np.ndarray
    labels: frozenset[str] = frozenset()
    events: dict[str, list[int]] = field(default_factory=dict)
    times: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        where = self.name or "episode"
        series = _as_series(self.series, where)
        object.__setattr__(self, "series", series)
        n = series.shape[0]
        if isinstance(self.labels, str):
            raise DataError(f"{where}: labels must be a collection of strings, not a string")
        labels = set()
        for lab in self.labels:
            if not isinstance(lab, str):
                raise DataError(f"{where}: label {lab!r} is not a string")
            labels.add(lab)
        events: dict[str, list[int]] = {}
        if not isinstance(self.events, Mapping):
            raise DataError(f"{where}: events must be a mapping label -> list of indices")
        for lab, idx in self.events.items():
            if not isinstance(lab, str):
                raise DataError(f"{where}: event label {lab!r} is not a string")
            out = []
            for v in idx:
                if isinstance(v, bool) or not isinstance(v, int | np.integer):
                    raise DataError(f"{where}: event index {v!r} of {lab!r} is not an integer")
                v = int(v)
                if not 0 <= v < n:
                    raise DataError(
                        f"{where}: event index {v} of {lab!r} is outside the episode (0..{n - 1})"
                    )
                out.append(v)
            if out:  # an empty list says no more than the label itself
                events[lab] = out
            labels.add(lab)
        object.__setattr__(self, "labels", frozenset(labels))
        object.__setattr__(self, "events", events)
        if self.times is not None:
            times = np.ascontiguousarray(np.asarray(self.times, dtype=np.float64))
            if times.shape != (n,):
                raise DataError(
                    f"{where}: times has shape {times.shape}, expected ({n},) like the series"
                )
            if not np.isfinite(times).all():
                i = int(np.argmin(np.isfinite(times)))
                raise DataError(f"{where}: non-finite time stamp at sample {i}")
            object.__setattr__(self, "times", times)

    @property
    def n_samples(self) -> int:
        """Number of samples ``n``."""
        return int(self.series.shape[0])

    @property
    def n_dims(self) -> int:
        """Number of dimensions ``D``."""
        return int(self.series.shape[1])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Episode):
            return NotImplemented
        if self.labels != other.labels or self.events != other.events:
            return False
        if self.series.shape != other.series.shape or not np.array_equal(self.series, other.series):
            return False
        if (self.times is None) != (other.times is None):
            return False
        return self.times is None or np.array_equal(self.times, other.times)

    __hash__ = None  # type: ignore[assignment]


class Dataset(Sequence[Episode]):
    """An ordered list of episodes with common dimensions and sampling rate.

    Parameters
    ----------
    episodes : iterable of Episode
        The episodes.  All must have ``len(dim_names)`` dimensions.
    dim_names : sequence of str or None, default None
        Names of the dimensions.  ``None``: ``x, y, z`` if the episodes have
        three dimensions (or there are none) and ``d0, d1, ...`` otherwise.
    rate : float, default 25.0
        Sampling rate in Hz.

    Examples
    --------
    >>> import numpy as np
    >>> ds = Dataset([Episode(np.zeros((4, 3))), Episode(np.ones((6, 3)), labels={"a"})])
    >>> len(ds), ds.n_dims, ds.classes, ds.dim_names
    (2, 3, ('a',), ('x', 'y', 'z'))
    >>> Dataset([Episode(np.zeros((4, 2)))]).dim_names
    ('d0', 'd1')
    >>> [s.shape for s in ds.series]
    [(4, 3), (6, 3)]
    """

    def __init__(
        self,
        episodes: Iterable[Episode],
        dim_names: Sequence[str] | None = None,
        rate: float = DEFAULT_RATE_HZ,
    ) -> None:
        eps = list(episodes)
        for i, ep in enumerate(eps):
            if not isinstance(ep, Episode):
                raise DataError(f"episode {i}: expected an Episode, got {type(ep).__name__}")
        if dim_names is None:
            d = eps[0].n_dims if eps else len(DEFAULT_DIM_NAMES)
            dim_names = DEFAULT_DIM_NAMES if d == 3 else tuple(f"d{k}" for k in range(d))
        names = tuple(str(n) for n in dim_names)
        if not names:
            raise DataError("dim_names is empty: a data set needs at least one dimension")
        if len(set(names)) != len(names):
            raise DataError(f"dim_names has duplicates: {names}")
        for i, ep in enumerate(eps):
            if ep.n_dims != len(names):
                raise DataError(
                    f"{ep.name or f'episode {i}'}: has {ep.n_dims} dimensions, "
                    f"the data set has {len(names)} ({', '.join(names)})"
                )
        rate = float(rate)
        if not np.isfinite(rate) or rate <= 0:
            raise DataError(f"rate must be a positive number of Hz, got {rate!r}")
        self._episodes: tuple[Episode, ...] = tuple(eps)
        self.dim_names: tuple[str, ...] = names
        self.rate: float = rate

    # -- sequence protocol -------------------------------------------------
    def __len__(self) -> int:
        return len(self._episodes)

    def __iter__(self) -> Iterator[Episode]:
        return iter(self._episodes)

    def __getitem__(self, key):  # type: ignore[override]
        """Return one :class:`Episode` for an int, a :class:`Dataset` otherwise."""
        if isinstance(key, int | np.integer):
            return self._episodes[int(key)]
        if isinstance(key, slice):
            return self._with(self._episodes[key])
        return self.subset(key)

    def subset(self, indices: Iterable[int]) -> Dataset:
        """Return the data set of the episodes at ``indices`` (in that order)."""
        return self._with([self._episodes[int(i)] for i in indices])

    def _with(self, episodes: Iterable[Episode]) -> Dataset:
        return Dataset(episodes, dim_names=self.dim_names, rate=self.rate)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Dataset):
            return NotImplemented
        if self.dim_names != other.dim_names or self.rate != other.rate or len(self) != len(other):
            return False
        # time stamps compare by value: times=None means arange(n) / rate
        for a, b, ta, tb in zip(
            self._episodes, other._episodes, self.times, other.times, strict=True
        ):
            if (
                a.labels != b.labels
                or a.events != b.events
                or a.series.shape != b.series.shape
                or not np.array_equal(a.series, b.series)
                or not np.array_equal(ta, tb)
            ):
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return (
            f"Dataset({len(self)} episodes, dims={self.dim_names}, rate={self.rate:g} Hz, "
            f"classes={list(self.classes)})"
        )

    # -- columns -----------------------------------------------------------
    @property
    def episodes(self) -> tuple[Episode, ...]:
        """The episodes, in order."""
        return self._episodes

    @property
    def series(self) -> list[np.ndarray]:
        """The ``(n_i, D)`` float64 arrays, one per episode."""
        return [ep.series for ep in self._episodes]

    @property
    def labels(self) -> list[frozenset[str]]:
        """The label set of each episode."""
        return [ep.labels for ep in self._episodes]

    @property
    def events(self) -> list[dict[str, list[int]]]:
        """For each episode, label -> sample indices of its occurrences."""
        return [ep.events for ep in self._episodes]

    @property
    def times(self) -> list[np.ndarray]:
        """Time stamps in seconds per episode (``arange(n) / rate`` where unknown)."""
        return [
            ep.times if ep.times is not None else np.arange(ep.n_samples) / self.rate
            for ep in self._episodes
        ]

    @property
    def n_dims(self) -> int:
        """Number of dimensions ``D``."""
        return len(self.dim_names)

    @property
    def classes(self) -> tuple[str, ...]:
        """All labels that occur in the data set, sorted."""
        out: set[str] = set()
        for ep in self._episodes:
            out |= ep.labels
        return tuple(sorted(out))

    @property
    def duration_s(self) -> float:
        """Total duration in seconds (sum of samples over the rate)."""
        return sum(ep.n_samples for ep in self._episodes) / self.rate

    def event_counts(self) -> dict[str, int]:
        """Count the labelled occurrences of each class (sorted by class)."""
        counts = dict.fromkeys(self.classes, 0)
        for ep in self._episodes:
            for lab, idx in ep.events.items():
                counts[lab] += len(idx)
        return counts
