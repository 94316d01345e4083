"""Checks of the estimator's input: series, label sets, training data.

Private helpers of :class:`~mtshapelets.ShapeletEventDetector`; every
failure is one :class:`~mtshapelets.DataError` (or ``ValueError`` for a bad
argument) that names the episode and the problem.

A 3-D array is never a list of episodes: it is almost always an aeon/sktime
collection ``(n_cases, n_channels, n_timepoints)``, which iterating would
silently read as episodes of shape ``(n_channels, n_timepoints)``, with the
time axis taken as dimensions (``2 ** n_timepoints`` dimension subsets).
:func:`refuse_ndarray_3d` stops that at once and points to
:func:`mtshapelets.from_aeon`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from mtshapelets.dataset import Dataset, label_counts
from mtshapelets.errors import DataError, LayoutError

__all__ = [
    "TrainingData",
    "as_series_list",
    "check_int",
    "check_label_counts",
    "check_labels",
    "check_series",
    "refuse_ndarray_3d",
]


def check_int(name: str, value: object, minimum: int) -> int:
    """``value`` as an ``int`` if it is an integer ``>= minimum``, else ``ValueError``.

    Examples
    --------
    >>> check_int("w_ext", 25, 1)
    25
    >>> check_int("w_ext", 0, 1)
    Traceback (most recent call last):
    ...
    ValueError: w_ext must be an integer >= 1, got 0
    """
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    return int(value)


def check_series(s: object, where: str) -> np.ndarray:
    """One episode as a C-contiguous float64 array of shape ``(n, D)``, all finite.

    Examples
    --------
    >>> check_series([[1, 2], [3, 4]], "series 0").dtype
    dtype('float64')
    >>> check_series([1, 2, 3], "series 0")
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: series 0: expected shape (n, D), got (3,)
    """
    try:
        arr = np.asarray(s, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{where}: not a numeric array ({exc})") from None
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise DataError(f"{where}: expected shape (n, D), got {arr.shape}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise DataError(f"{where}: non-finite value at sample {i}, dimension {j}")
    return np.ascontiguousarray(arr)


def as_series_list(series_list: object, what: str = "series") -> list[np.ndarray]:
    """Episodes (a sequence of ``(n_i, D)`` arrays or a Dataset) as checked arrays.

    Examples
    --------
    >>> [s.shape for s in as_series_list([[[0.0]] * 3, [[1.0]] * 5])]
    [(3, 1), (5, 1)]
    """
    if isinstance(series_list, Dataset):
        series_list = series_list.series
    if isinstance(series_list, np.ndarray) and series_list.ndim == 2:
        raise DataError(
            f"{what} must be a list of (n, D) arrays; got one array of {series_list.shape}"
        )
    return [check_series(s, f"{what} {i}") for i, s in enumerate(series_list)]  # type: ignore[arg-type, union-attr]


def check_labels(lab: object, i: int) -> list[str]:
    """Return the labels of episode ``i`` as a list of strings.

    Examples
    --------
    >>> sorted(check_labels({"b", "a"}, 0))
    ['a', 'b']
    >>> check_labels("touch", 3)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: labels of episode 3: expected a set of strings, got the ...
    """
    if isinstance(lab, str):
        raise DataError(f"labels of episode {i}: expected a set of strings, got the string {lab!r}")
    try:
        items = list(lab)  # type: ignore[call-overload]
    except TypeError:
        raise DataError(f"labels of episode {i}: expected a set of strings, got {lab!r}") from None
    for v in items:
        if not isinstance(v, str):
            raise DataError(f"labels of episode {i}: label {v!r} is not a string")
    return items


def check_label_counts(lab: object, i: int) -> tuple[frozenset[str], dict[str, int]]:
    """Return the label set of episode ``i`` and its counts (a multiset's; else empty).

    A mapping ``{label: count}`` (``None``: unknown) or a list with repeats
    says how often each class occurred (:func:`mtshapelets.dataset.label_counts`).

    Examples
    --------
    >>> check_label_counts(["a", "a"], 0)
    (frozenset({'a'}), {'a': 2})
    >>> check_label_counts({"a": 0}, 4)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: labels of episode 4: count 0 of 'a' is below 1 ...
    """
    if not isinstance(lab, dict) and not hasattr(lab, "keys"):
        items = check_labels(lab, i)
        if not isinstance(lab, list | tuple) or len(set(items)) == len(items):
            return frozenset(items), {}
        lab = items
    labels, counts = label_counts(lab, f"labels of episode {i}")
    return frozenset(labels), counts


@dataclass(frozen=True)
class TrainingData:
    """Checked training episodes with their label sets, rate and dimension names.

    ``counts``: per episode, how often each class occurred where the labels
    say (label multisets); ``None`` when no episode's labels say.
    """

    series: list[np.ndarray]
    label_sets: list[frozenset[str]]
    rate: float | None
    dim_names: tuple[str, ...] | None
    counts: list[dict[str, int]] | None = None

    @property
    def n_dims(self) -> int:
        """Number of dimensions of every episode."""
        return self.series[0].shape[1]

    @property
    def classes(self) -> tuple[str, ...]:
        """Every class that occurs in a label set, sorted."""
        return tuple(sorted(set().union(*self.label_sets)))

    @classmethod
    def check(
        cls,
        series_list: object,
        labels: Sequence[Iterable[str]] | None,
        rate: float | None = None,
        dim_names: Sequence[str] | None = None,
    ) -> TrainingData:
        """Check what ``fit`` was given; a :class:`Dataset` brings labels, rate and names.

        Examples
        --------
        >>> td = TrainingData.check([[[0.0, 1.0]] * 4], [{"a"}], rate=25.0)
        >>> td.n_dims, td.classes, td.rate
        (2, ('a',), 25.0)
        """
        if isinstance(series_list, Dataset):
            ds = series_list
            series_list = ds.series
            labels = ds.label_counts if labels is None else labels
            rate = ds.rate if rate is None else rate
            dim_names = ds.dim_names if dim_names is None else dim_names
        refuse_ndarray_3d(series_list, "fit")
        if labels is None:
            raise DataError("fit needs labels: one set of class names per episode")
        series = as_series_list(series_list)
        checked = [check_label_counts(lab, i) for i, lab in enumerate(labels)]
        label_sets = [labs for labs, _ in checked]
        counts = [n for _, n in checked] if any(n for _, n in checked) else None
        if len(series) != len(label_sets):
            raise DataError(
                f"got {len(series)} series but {len(label_sets)} label sets; they must pair up"
            )
        if not series:
            raise DataError("no training episodes given")
        n_dims = series[0].shape[1]
        for i, s in enumerate(series):
            if s.shape[1] != n_dims:
                raise DataError(f"series {i} has {s.shape[1]} dimensions, series 0 has {n_dims}")
        if rate is not None and not (np.isfinite(float(rate)) and float(rate) > 0):
            raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
        if dim_names is not None and len(tuple(dim_names)) != n_dims:
            raise ValueError(f"dim_names has {len(tuple(dim_names))} names for {n_dims} dimensions")
        if not set().union(*label_sets):
            raise DataError("no episode has a label: nothing to learn")
        return cls(
            series,
            label_sets,
            None if rate is None else float(rate),
            None if dim_names is None else tuple(str(d) for d in dim_names),
            counts,
        )


def refuse_ndarray_3d(X: object, where: str) -> None:
    """Raise :class:`~mtshapelets.errors.LayoutError` if ``X`` is a 3-D array.

    Costs one attribute look-up: nothing is converted or copied, so a huge
    array is refused as fast as a small one.  Anything with ``ndim == 3``
    counts (numpy arrays and array-likes such as tensors or xarray objects);
    lists pass through untouched.

    Parameters
    ----------
    X : object
        What the caller was given as its collection of episodes.
    where : str
        The name of the calling method, for the message (e.g. ``"fit"``).

    Raises
    ------
    ~mtshapelets.errors.LayoutError
        If ``X`` has three dimensions.  The message names ``mts.from_aeon``.

    Examples
    --------
    >>> import numpy as np
    >>> refuse_ndarray_3d([np.zeros((10, 3))], "fit")  # a list of episodes: fine
    >>> refuse_ndarray_3d(np.zeros((4, 3, 10)), "fit")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mtshapelets.errors.LayoutError: fit: got one 3-D array of shape (4, 3, 10); ...
    """
    if getattr(X, "ndim", None) != 3:
        return
    shape = tuple(int(v) for v in getattr(X, "shape", ()))
    raise LayoutError(
        f"{where}: got one 3-D array of shape {shape}; episodes must be a list of "
        "(n_timepoints, n_channels) arrays. For an aeon/sktime collection "
        "(n_cases, n_channels, n_timepoints) use mts.from_aeon(X, y)"
    )
