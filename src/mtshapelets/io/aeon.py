"""aeon (and sktime) collections to and from a :class:`~mtshapelets.Dataset`.

:func:`from_aeon` reads aeon's ``numpy3D`` ``(n_cases, n_channels,
n_timepoints)``, ``np-list`` (a list of ``(n_channels, n_timepoints_i)``
arrays) and ``numpy2D`` ``(n_cases, n_timepoints)`` collections;
:func:`to_aeon` goes back.  aeon keeps time on the last axis, mtshapelets on
the first.  aeon is never imported: its collections are numpy arrays.

See Also
--------
mtshapelets.io.layouts : Every layout, in one table.
mtshapelets.io.labels : How the labels ``y`` are read.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Literal

import numpy as np

from mtshapelets._config import DEFAULT_RATE_HZ
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.errors import DataError
from mtshapelets.io.labels import _check_rate, _label_sets

__all__ = ["from_aeon", "to_aeon"]


def _aeon_cases(X: object) -> list[np.ndarray]:
    """Return the cases of an aeon collection as ``(n_channels, n_timepoints)`` arrays."""
    if type(X).__name__ == "DataFrame":
        raise DataError("from_aeon: got a DataFrame; for pandas long format use mts.from_dataframe")
    if isinstance(X, np.ndarray):
        if X.ndim == 3:
            return list(X)
        if X.ndim == 2:  # aeon's numpy2D: univariate
            return [row[None, :] for row in X]
        raise DataError(
            f"from_aeon: X has shape {X.shape}; expected aeon's numpy3D "
            "(n_cases, n_channels, n_timepoints), numpy2D (n_cases, n_timepoints) or "
            "np-list (a list of (n_channels, n_timepoints) arrays)"
        )
    if isinstance(X, str | bytes | Mapping) or not isinstance(X, Iterable):
        raise DataError(
            f"from_aeon: X must be a 3-D array or a list of 2-D arrays, got {type(X).__name__}"
        )
    cases = []
    for i, case in enumerate(X):
        try:
            arr = np.asarray(case, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise DataError(f"from_aeon: case {i} is not numeric ({exc})") from None
        if arr.ndim != 2:
            raise DataError(
                f"from_aeon: case {i} has shape {arr.shape}; aeon's np-list holds 2-D "
                "arrays (n_channels, n_timepoints)"
            )
        cases.append(arr)
    return cases


def from_aeon(
    X: object,
    y: object = None,
    *,
    rate: float = DEFAULT_RATE_HZ,
    dim_names: Sequence[str] | None = None,
) -> Dataset:
    """Convert an aeon (or sktime) collection to a :class:`~mtshapelets.Dataset`.

    aeon keeps time on the last axis; mtshapelets on the first.  Each case
    ``X[i]`` of shape ``(n_channels, n_timepoints)`` becomes an episode of
    shape ``(n_timepoints, n_channels)``.  aeon itself is not needed.

    Parameters
    ----------
    X : ndarray or list of ndarray
        ``numpy3D``: an array ``(n_cases, n_channels, n_timepoints)``;
        ``np-list``: a list of ``(n_channels, n_timepoints_i)`` arrays (cases
        of different lengths); ``numpy2D``: an array ``(n_cases,
        n_timepoints)`` of univariate cases.
    y : array_like, optional
        One entry per case: a label of any hashable type (aeon's class
        labels) or a collection of labels; see :mod:`~mtshapelets.io.labels`.  Every
        label comes back as ``str``.  ``None``: episodes without labels (for
        ``predict`` and ``detect``).
    rate : float, default 25.0
        Sampling rate in Hz (aeon collections do not record one).
    dim_names : sequence of str, optional
        Channel names; ``None`` gives ``x, y, z`` for three channels and
        ``d0, d1, ...`` otherwise.

    Returns
    -------
    Dataset
        Episodes named ``"case <i>"``, without time stamps or event indices.

    Raises
    ------
    DataError
        A shape that is none of aeon's layouts, cases with different numbers
        of channels, non-finite values, or ``y`` of the wrong length.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.arange(2 * 3 * 5, dtype=float).reshape(2, 3, 5)  # 2 cases, 3 channels
    >>> ds = from_aeon(X, np.array([1, 2]))
    >>> ds.series[0].shape, ds.labels
    ((5, 3), [frozenset({'1'}), frozenset({'2'})])
    >>> ragged = from_aeon([np.zeros((2, 4)), np.ones((2, 7))], ["a", "b"])
    >>> [s.shape for s in ragged.series], ragged.dim_names
    ([(4, 2), (7, 2)], ('d0', 'd1'))
    """
    cases = _aeon_cases(X)
    if not cases:
        raise DataError("from_aeon: X holds no cases")
    n_channels = cases[0].shape[0]
    for i, case in enumerate(cases):
        if case.shape[0] != n_channels:
            raise DataError(
                f"from_aeon: case {i} has {case.shape[0]} channels, case 0 has {n_channels} "
                "(an np-list's cases must share n_channels; shape is (n_channels, n_timepoints))"
            )
        if case.shape[1] == 0:
            raise DataError(f"from_aeon: case {i} has no timepoints")
    labels = _label_sets(y, len(cases), "from_aeon: y")
    episodes = [
        Episode(np.ascontiguousarray(case.T), labels=lab, name=f"case {i}")
        for i, (case, lab) in enumerate(zip(cases, labels, strict=True))
    ]
    return Dataset(episodes, dim_names=dim_names, rate=_check_rate(rate))


def to_aeon(
    data: Dataset | Sequence[np.ndarray],
    labels: Sequence[object] | None = None,
    *,
    layout: Literal["auto", "numpy3D", "np-list"] = "auto",
    label_type: Literal["single", "sets"] = "single",
) -> tuple[np.ndarray | list[np.ndarray], np.ndarray | None]:
    """Convert episodes to an aeon collection ``(X, y)``; the inverse of :func:`from_aeon`.

    Parameters
    ----------
    data : Dataset or sequence of arrays of shape (n_i, D)
        The episodes (a Dataset brings its labels).
    labels : sequence, optional
        One label or label set per episode; overrides a Dataset's own.
    layout : {"auto", "numpy3D", "np-list"}, default "auto"
        ``"numpy3D"``: one float64 array ``(n_cases, n_channels,
        n_timepoints)`` (all episodes must have the same length);
        ``"np-list"``: a list of ``(n_channels, n_timepoints_i)`` arrays;
        ``"auto"``: ``numpy3D`` when the lengths agree, else ``np-list``.
    label_type : {"single", "sets"}, default "single"
        ``"single"``: ``y`` is a ``str`` array, one class per case, as aeon's
        classifiers expect (every episode must have exactly one label);
        ``"sets"``: ``y`` is an object array of ``frozenset`` of ``str``.

    Returns
    -------
    X : ndarray or list of ndarray
    y : ndarray or None
        ``None`` when ``data`` is a list of arrays and no labels are given.
        Time stamps, event indices, the rate and dimension names are not
        part of aeon's layout and are dropped.

    Examples
    --------
    >>> import numpy as np
    >>> ds = from_aeon(np.zeros((3, 2, 6)), ["a", "b", "a"])
    >>> X, y = to_aeon(ds)
    >>> X.shape, y.tolist()
    ((3, 2, 6), ['a', 'b', 'a'])
    >>> X, y = to_aeon([np.zeros((4, 2)), np.zeros((5, 2))])
    >>> [x.shape for x in X], y
    ([(2, 4), (2, 5)], None)
    """
    if layout not in ("auto", "numpy3D", "np-list"):
        raise DataError(f"layout must be 'auto', 'numpy3D' or 'np-list', got {layout!r}")
    if label_type not in ("single", "sets"):
        raise DataError(f"label_type must be 'single' or 'sets', got {label_type!r}")
    if isinstance(data, Dataset):
        series = data.series
        sets: list[frozenset[str]] | None = data.labels
    else:
        series = Dataset(
            [Episode(s, name=f"series {i}") for i, s in enumerate(data)], dim_names=None
        ).series
        sets = None
    if labels is not None:
        sets = _label_sets(labels, len(series), "to_aeon: labels")
    lengths = {s.shape[0] for s in series}
    if layout == "numpy3D" and len(lengths) > 1:
        raise DataError(
            f"to_aeon: layout='numpy3D' needs episodes of one length, got lengths "
            f"{min(lengths)}..{max(lengths)}; use layout='np-list' (or 'auto')"
        )
    X: np.ndarray | list[np.ndarray]
    if layout == "np-list" or len(lengths) > 1 or not series:
        X = [np.ascontiguousarray(s.T) for s in series]
    else:
        X = np.ascontiguousarray(np.stack(series).transpose(0, 2, 1))
    return X, None if sets is None else _aeon_y(sets, label_type)


def _aeon_y(sets: list[frozenset[str]], label_type: str) -> np.ndarray:
    if label_type == "sets":
        y = np.empty(len(sets), dtype=object)
        y[:] = sets
        return y
    for i, s in enumerate(sets):
        if len(s) != 1:
            raise DataError(
                f"to_aeon: episode {i} has {len(s)} labels {sorted(s)}; aeon's y holds one "
                "class per case: pass label_type='sets' for label sets"
            )
    return np.array([next(iter(s)) for s in sets], dtype=str)
