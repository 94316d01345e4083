"""Episodes and data sets: the data model (formats in ``docs/formats.md``).

An :class:`Episode` is one multidimensional time series of shape ``(n, D)``
with the set of event classes that occurred in it and, optionally, how often
each occurred (a label multiset) and the sample indices at which each
occurred.  A :class:`Dataset` is an ordered list of episodes that share
``D``, the dimension names and the sampling rate, and optionally the group
(recording) each episode was cut from.

Everything is validated on construction, so no NaN, ragged array or
out-of-range event index ever reaches a kernel.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Hashable, Iterable, Iterator, Mapping, Sequence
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


def label_counts(labels: object, where: str) -> tuple[set[str], dict[str, int]]:
    """Read labels as a set or a multiset: ``(label set, counts)``.

    A mapping ``{label: count}`` gives each class's count (``None``: the
    class occurred, how often is unknown); a list or tuple in which a label
    repeats is a multiset (every label in it counted); any other collection
    of strings (a set, a list without repeats) says only which classes
    occurred, and ``counts`` is empty.

    Examples
    --------
    >>> labs, counts = label_counts({"a": 2, "b": None}, "episode")
    >>> sorted(labs), counts
    (['a', 'b'], {'a': 2})
    >>> label_counts(["a", "b", "a"], "episode")[1], label_counts(["a", "b"], "episode")[1]
    ({'a': 2, 'b': 1}, {})
    >>> label_counts({"a": 0}, "row 3")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: row 3: count 0 of 'a' is below 1 (leave a class ... out)
    """
    if isinstance(labels, str):
        raise DataError(f"{where}: labels must be a collection of strings, not a string")
    counts: dict[str, int] = {}
    if isinstance(labels, Mapping):
        for lab, n in labels.items():
            if not isinstance(lab, str):
                raise DataError(f"{where}: label {lab!r} is not a string")
            if n is None:
                continue
            if isinstance(n, bool) or not isinstance(n, int | np.integer):
                raise DataError(f"{where}: count {n!r} of {lab!r} is not a whole number")
            if n < 1:
                raise DataError(
                    f"{where}: count {int(n)} of {lab!r} is below 1 "
                    "(leave a class that did not occur out)"
                )
            counts[lab] = int(n)
        return set(labels), counts
    try:
        items = list(labels)  # type: ignore[call-overload]
    except TypeError:
        raise DataError(
            f"{where}: labels must be a collection of strings, got {labels!r}"
        ) from None
    for lab in items:
        if not isinstance(lab, str):
            raise DataError(f"{where}: label {lab!r} is not a string")
    if isinstance(labels, list | tuple) and len(set(items)) < len(items):
        counts = dict(Counter(items))
    return set(items), counts


@dataclass(frozen=True, eq=False)
class Episode:
    """One recording: a multidimensional time series and its labels.

    Parameters
    ----------
    series : array_like of shape (n, D)
        The measurements, one row per sample.
    labels : iterable of str, or mapping of str to int
        The event classes that occurred at least once (may be empty).  Labels
        named in ``events`` are added automatically.  A mapping
        ``{label: count}`` or a list with repeats (a multiset,
        :func:`label_counts`) also says how often each occurred (``counts``).
    events : mapping of str to list of int, optional
        For each label, the sample indices of its occurrences.  Used for
        evaluation; learning reads them with ``supervision="timestamps"``
        or ``"auto"``.  A class with a count may have fewer times than its
        count (its times are then incomplete: learning uses the count,
        evaluation leaves the class of this episode unscored), never more.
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
    >>> Episode(np.zeros((5, 3)), labels={"push": 2}).counts
    {'push': 2}
    """

    series: np.ndarray
    labels: frozenset[str] = frozenset()
    events: dict[str, list[int]] = field(default_factory=dict)
    times: np.ndarray | None = None
    name: str = ""
    #: how often each class occurred, where the labels say (a multiset); filled from ``labels``
    counts: dict[str, int] = field(default_factory=dict)

    def __post_init__(self) -> None:
        where = self.name or "episode"
        series = _as_series(self.series, where)
        object.__setattr__(self, "series", series)
        n = series.shape[0]
        labels, counts = label_counts(self.labels, where)
        if self.counts:
            more = label_counts(dict(self.counts), where)[1]
            labels |= set(more)
            counts.update(more)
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
        for lab, count in counts.items():
            if len(events.get(lab, ())) > count:
                raise DataError(
                    f"{where}: {len(events[lab])} time stamps of {lab!r} but its count "
                    f"says {count}; give a count of at least {len(events[lab])} or fewer stamps"
                )
        object.__setattr__(self, "labels", frozenset(labels))
        object.__setattr__(self, "events", events)
        object.__setattr__(self, "counts", counts)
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

    def complete(self, label: str) -> bool:
        """Whether the times of every occurrence of ``label`` are known (see ``counts``).

        Examples
        --------
        >>> ep = Episode(np.zeros((5, 3)), labels={"a": 2}, events={"a": [1]})
        >>> ep.complete("a"), Episode(np.zeros((5, 3)), events={"a": [1]}).complete("a")
        (False, True)
        """
        n = len(self.events.get(label, ()))
        return n > 0 and n >= self.counts.get(label, 0)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Episode):
            return NotImplemented
        if self.labels != other.labels or self.events != other.events:
            return False
        if self.counts != other.counts:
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
    groups : sequence of hashable, optional
        The group of each episode: the recording it was cut from.  Episodes
        of one group stay in one fold of a cross-validation
        (:func:`mtshapelets.evaluation.cross_validate`, ``tune``'s inner
        folds).  ``None``: every episode is its own recording.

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
    >>> Dataset(ds.episodes, groups=["run1", "run1"]).groups
    ('run1', 'run1')
    """

    def __init__(
        self,
        episodes: Iterable[Episode],
        dim_names: Sequence[str] | None = None,
        rate: float = DEFAULT_RATE_HZ,
        groups: Sequence[Hashable] | None = None,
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
        self.groups: tuple[Hashable, ...] | None = check_groups(groups, len(eps))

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
            return self.subset(range(len(self))[key])
        return self.subset(key)

    def subset(self, indices: Iterable[int]) -> Dataset:
        """Return the data set of the episodes at ``indices`` (in that order)."""
        idx = [int(i) for i in indices]
        groups = None if self.groups is None else [self.groups[i] for i in idx]
        return Dataset(
            [self._episodes[i] for i in idx], dim_names=self.dim_names, rate=self.rate,
            groups=groups,
        )  # fmt: skip

    def with_groups(self, groups: Sequence[Hashable] | None) -> Dataset:
        """Return the same episodes with ``groups`` (one per episode; ``None``: none)."""
        return Dataset(self._episodes, dim_names=self.dim_names, rate=self.rate, groups=groups)

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Dataset):
            return NotImplemented
        if self.dim_names != other.dim_names or self.rate != other.rate or len(self) != len(other):
            return False
        if self.groups != other.groups:
            return False
        # time stamps compare by value: times=None means arange(n) / rate
        for a, b, ta, tb in zip(
            self._episodes, other._episodes, self.times, other.times, strict=True
        ):
            if (
                a.labels != b.labels
                or a.events != b.events
                or a.counts != b.counts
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
    def counts(self) -> list[dict[str, int]]:
        """For each episode, label -> how often it occurred, where the labels say."""
        return [ep.counts for ep in self._episodes]

    @property
    def label_counts(self) -> list[frozenset[str] | dict[str, int | None]]:
        """The labels as ``fit`` reads multisets: a count per class (``None``: unknown).

        An episode without counts gives its label set, so a data set without
        counts gives :attr:`labels`.
        """
        return [
            {lab: ep.counts.get(lab) for lab in sorted(ep.labels)} if ep.counts else ep.labels
            for ep in self._episodes
        ]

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


def check_groups(groups: Sequence[Hashable] | None, n: int) -> tuple[Hashable, ...] | None:
    """Return ``groups`` as a tuple of one hashable, non-missing value per episode.

    Examples
    --------
    >>> check_groups(["a", "a", "b"], 3)
    ('a', 'a', 'b')
    >>> check_groups(["a", "b"], 3)
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: groups has 2 entries for 3 episodes; give one group per episode
    """
    if groups is None:
        return None
    if isinstance(groups, str | bytes) or not isinstance(groups, Iterable):
        raise DataError(f"groups must hold one group per episode, got {type(groups).__name__}")
    out = tuple(v.item() if isinstance(v, np.generic) else v for v in groups)
    if len(out) != n:
        raise DataError(
            f"groups has {len(out)} entries for {n} episodes; give one group per episode"
        )
    for i, v in enumerate(out):
        if v is None or (isinstance(v, float) and not np.isfinite(v)) or v == "":
            raise DataError(f"groups: episode {i} has no group ({v!r})")
        if not isinstance(v, Hashable):
            raise DataError(f"groups: the group {v!r} of episode {i} is not hashable")
    return out
