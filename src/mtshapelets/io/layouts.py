"""The data layouts users bring, one call each, to a :class:`~mtshapelets.Dataset`.

=====================  ==============================================  ======================
Layout                 What it is                                      Call
=====================  ==============================================  ======================
aeon ``numpy3D``       array ``(n_cases, n_channels, n_timepoints)``   :func:`from_aeon`
aeon ``np-list``       list of ``(n_channels, n_timepoints_i)``        :func:`from_aeon`
aeon ``numpy2D``       array ``(n_cases, n_timepoints)``, one channel  :func:`from_aeon`
pandas long format     one row per sample, an episode-id column        :func:`from_dataframe`
folder of CSV files    one CSV per episode plus ``labels.csv``         :func:`load_csv_dir`
=====================  ==============================================  ======================

:func:`to_aeon` goes back to aeon's layouts.  Each loader returns a
:class:`~mtshapelets.Dataset`, which :meth:`ShapeletEventDetector.fit
<mtshapelets.ShapeletEventDetector.fit>`, ``predict`` and ``transform`` take
as it is; its ``series`` are ``(n_timepoints, n_channels)`` arrays.

Labels
------
Every label comes back as a ``str``, whatever its type was: a value of any
hashable type becomes ``str(value)``, except that a float with a whole value
loses its ``.0`` (pandas turns an integer column with gaps into floats, so
``3.0`` comes back as ``"3"``) and ``bytes`` are decoded as UTF-8.  A
``set``, ``frozenset``, ``list``, ``tuple`` or 1-D array is a *set* of labels
(so the episode had several events); a missing value (``None``, NaN,
``pd.NA``, an empty string) or an empty collection means no event.

pandas is needed by :func:`from_dataframe` only and imported there (the
``pandas`` extra); aeon is never imported: its collections are numpy arrays.
"""

from __future__ import annotations

import csv
import math
import os
import warnings
from collections.abc import Hashable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, Literal

import numpy as np

from mtshapelets._config import DEFAULT_RATE_HZ
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.errors import DataError
from mtshapelets.io.dbcsv import _infer_rate

__all__ = ["from_aeon", "from_dataframe", "label_set", "load_csv_dir", "to_aeon"]

#: Python and numpy types read as a collection of several labels.
_LABEL_COLLECTIONS = (set, frozenset, list, tuple, np.ndarray)

#: Separator of several labels inside one cell of a ``labels.csv`` file.
LABEL_SEPARATOR = ";"

_MISSING_TYPES = ("NAType", "NaTType")


# ---------------------------------------------------------------- labels
def _is_missing(value: object) -> bool:
    """Tell whether ``value`` is a missing value (None, NaN, pd.NA, NaT, ``""``)."""
    if value is None or type(value).__name__ in _MISSING_TYPES:
        return True
    if isinstance(value, float | np.floating):
        return math.isnan(value)
    if isinstance(value, np.datetime64 | np.timedelta64):
        return bool(np.isnat(value))
    return isinstance(value, str) and value == ""


def _one_label(value: object, where: str) -> str:
    """Return one label as ``str`` (see the module docstring for the rules)."""
    if isinstance(value, str):
        return str(value)  # np.str_ -> str
    if isinstance(value, bytes | np.bytes_):
        try:
            return bytes(value).decode("utf-8")
        except UnicodeDecodeError:
            raise DataError(f"{where}: label {value!r} is bytes that are not UTF-8") from None
    if isinstance(value, float | np.floating) and math.isfinite(value) and value.is_integer():
        return str(int(value))
    if not isinstance(value, Hashable) or isinstance(value, _LABEL_COLLECTIONS):
        raise DataError(
            f"{where}: label {value!r} ({type(value).__name__}) is not a hashable scalar"
        )
    return str(value)


def label_set(value: object, where: str = "label") -> frozenset[str]:
    """Return the set of ``str`` labels that ``value`` stands for.

    Parameters
    ----------
    value : object
        One label of any hashable type, a collection of labels (``set``,
        ``frozenset``, ``list``, ``tuple``, 1-D array) or a missing value
        (``None``, NaN, ``pd.NA``, ``""``) for no label.
    where : str
        Where the value came from, for error messages.

    Returns
    -------
    frozenset of str

    Raises
    ------
    DataError
        If an element of a collection is missing, empty, a collection itself,
        or not hashable.

    Examples
    --------
    >>> import numpy as np
    >>> label_set("walking"), label_set(np.int64(3)), label_set(2.0)
    (frozenset({'walking'}), frozenset({'3'}), frozenset({'2'}))
    >>> sorted(label_set(("push", 7))), label_set(None), label_set([])
    (['7', 'push'], frozenset(), frozenset())
    """
    if isinstance(value, _LABEL_COLLECTIONS):
        items = np.asarray(value, dtype=object) if isinstance(value, np.ndarray) else value
        if isinstance(items, np.ndarray) and items.ndim != 1:
            raise DataError(f"{where}: a label array must be 1-D, got shape {items.shape}")
        out = set()
        for item in items:
            if _is_missing(item):
                raise DataError(f"{where}: the label set {value!r} holds a missing value")
            out.add(_one_label(item, where))
        return frozenset(out)
    if _is_missing(value):
        return frozenset()
    return frozenset({_one_label(value, where)})


def _label_sets(y: object, n: int, what: str) -> list[frozenset[str]]:
    """Coerce one label entry per episode; ``None`` gives ``n`` empty sets."""
    if y is None:
        return [frozenset()] * n
    if isinstance(y, str | bytes) or not isinstance(y, Iterable):
        raise DataError(f"{what} must hold one entry per episode, got {type(y).__name__}")
    items = list(y)
    if len(items) != n:
        raise DataError(f"{what} has {len(items)} entries for {n} episodes; they must pair up")
    return [label_set(v, f"{what}[{i}]") for i, v in enumerate(items)]


def _check_rate(rate: object) -> float:
    try:
        value = float(rate)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise DataError(f"rate must be a positive number of Hz, got {rate!r}")
    return value


# ------------------------------------------------------------------ aeon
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
        labels) or a collection of labels; see the module docstring.  Every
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


# ---------------------------------------------------------------- pandas
def _require_pandas(what: str) -> Any:
    try:
        import pandas as pd
    except ImportError:
        raise ImportError(
            f"{what} needs pandas: pip install 'mtshapelets[pandas]' (or pip install pandas)"
        ) from None
    return pd


def _time_seconds(pd: Any, col: Any, name: object) -> np.ndarray:
    """Return a time column as float seconds (datetimes: since the Unix epoch)."""
    if pd.api.types.is_datetime64_any_dtype(col) or pd.api.types.is_timedelta64_dtype(col):
        if col.isna().any():
            raise DataError(f"from_dataframe: time column {name!r} has missing values")
        if pd.api.types.is_datetime64_any_dtype(col):
            col = col - pd.Timestamp(0, tz=getattr(col.dt, "tz", None))
        return col.dt.total_seconds().to_numpy(dtype=np.float64)
    if not pd.api.types.is_numeric_dtype(col) or pd.api.types.is_bool_dtype(col):
        raise DataError(
            f"from_dataframe: time column {name!r} has dtype {col.dtype}; expected numbers "
            "of seconds, datetimes or timedeltas"
        )
    t = col.to_numpy(dtype=np.float64, na_value=np.nan)
    if not np.isfinite(t).all():
        row = col.index[int(np.argmin(np.isfinite(t)))]
        raise DataError(f"from_dataframe: time column {name!r} is not finite at row {row!r}")
    return t


def _pick_channels(pd: Any, df: Any, channels: object, used: list[object]) -> list[object]:
    """Return the channel columns: the given ones, or every other numeric column."""
    if channels is None:
        picked = [
            c
            for c in df.columns
            if c not in used
            and pd.api.types.is_numeric_dtype(df[c])
            and not pd.api.types.is_bool_dtype(df[c])
        ]
        if not picked:
            raise DataError(
                "from_dataframe: no numeric column left for the channels; name them with "
                f"channels=[...] (columns: {list(df.columns)})"
            )
        return picked
    if isinstance(channels, str) or not isinstance(channels, Iterable):
        raise DataError(
            f"from_dataframe: channels must be a list of column names, got {channels!r}"
        )
    picked = list(channels)
    if not picked:
        raise DataError("from_dataframe: channels is empty; name at least one column")
    for c in picked:
        if picked.count(c) > 1 or c in used:
            raise DataError(f"from_dataframe: column {c!r} is named twice (channels, episode, ...)")
        if not pd.api.types.is_numeric_dtype(df[c]) or pd.api.types.is_bool_dtype(df[c]):
            raise DataError(
                f"from_dataframe: channel column {c!r} has dtype {df[c].dtype}, not numbers"
            )
    return picked


def _column_labels(
    pd: Any, col: Any, codes: np.ndarray, n: int, name: object, marks: bool = False
) -> tuple[list[set[str]], list[list[tuple[int, str]]]]:
    """Per episode: the union of a column's labels (and, with ``marks``, each labelled row).

    Each distinct value is coerced once, so a label repeated on every row of
    a long frame costs one :func:`label_set` call, not one per row.
    """
    try:
        vcodes, uniq = pd.factorize(col)  # missing values get code -1
        uniq = list(uniq)
    except TypeError:  # unhashable cells (lists): every row on its own
        vcodes, uniq = np.arange(len(col)), list(col.to_numpy(dtype=object))
    uniq_sets = []
    for j, value in enumerate(uniq):
        try:
            uniq_sets.append(label_set(value))
        except DataError:
            row = col.index[int(np.argmax(vcodes == j))]
            label_set(value, f"from_dataframe: column {name!r}, row {row!r}")  # raises
    sets: list[set[str]] = [set() for _ in range(n)]
    rows: list[list[tuple[int, str]]] = [[] for _ in range(n)]
    hit = np.flatnonzero(vcodes >= 0)
    hit = hit[np.array([bool(uniq_sets[v]) for v in vcodes[hit]], dtype=bool)]
    for pair in np.unique(codes[hit].astype(np.int64) * len(uniq) + vcodes[hit]):
        sets[int(pair // len(uniq))] |= uniq_sets[int(pair % len(uniq))]
    for pos in hit if marks else ():
        rows[codes[pos]].extend((int(pos), lab) for lab in uniq_sets[vcodes[pos]])
    return sets, rows


def _mapping_labels(mapping: object, ids: Sequence[object]) -> list[frozenset[str]]:
    """Look each episode id up in a label mapping (a dict or a pandas Series)."""
    table = dict(mapping.items())  # type: ignore[attr-defined]
    missing = [i for i in ids if i not in table]
    if missing:
        raise DataError(
            f"from_dataframe: the labels mapping has no entry for episode(s) {missing[:5]!r}"
            + (f" and {len(missing) - 5} more" if len(missing) > 5 else "")
            + " (map an episode without events to an empty set)"
        )
    known = set(ids)
    extra = [k for k in table if k not in known]
    if extra:
        raise DataError(
            f"from_dataframe: the labels mapping names episode(s) {extra[:5]!r} that are "
            "not in the frame"
        )
    return [label_set(table[i], f"from_dataframe: labels[{i!r}]") for i in ids]


def _check_columns(df: Any, names: list[object]) -> Any:
    """Move index levels that are named into columns; refuse names that are nowhere."""
    if any(n not in df.columns and n in df.index.names for n in names):
        df = df.reset_index()
    for n in names:
        if n not in df.columns:
            raise DataError(
                f"from_dataframe: no column {n!r} in the frame (columns: {list(df.columns)}, "
                f"index levels: {list(df.index.names)})"
            )
    return df


def _time_order(t: np.ndarray, where: str) -> np.ndarray:
    """Return the order that sorts ``t``; refuse a time stamp that occurs twice."""
    order = np.argsort(t, kind="stable")
    ts = t[order]
    dup = np.flatnonzero(np.diff(ts) == 0)
    if dup.size:
        raise DataError(f"{where}: time {float(ts[dup[0]])!r} occurs twice")
    return order


def from_dataframe(
    df: Any,
    *,
    episode: Hashable = "episode",
    time: Hashable | None = None,
    channels: Sequence[Hashable] | None = None,
    labels: Hashable | Mapping[Any, object] | None = None,
    events: Hashable | None = None,
    rate: float | None = None,
) -> Dataset:
    """Convert a pandas frame in long format (one row per sample) to a Dataset.

    Parameters
    ----------
    df : pandas.DataFrame
        One row per sample.  A column named by ``episode``, ``time``,
        ``labels`` or ``events`` may also be an index level (aeon's and
        sktime's ``pd-multiindex`` frames index by (case, time)).
    episode : hashable, default "episode"
        The column that says which episode a row belongs to (any hashable
        values).  Episodes come in the order of their first row and are named
        ``str(id)``.
    time : hashable, optional
        A column of time stamps: numbers of seconds, datetimes (converted to
        seconds since the Unix epoch) or timedeltas.  Rows are sorted by it
        within each episode; a time that occurs twice in one episode is
        refused.  ``None``: rows stay in frame order and episodes have no
        time stamps.
    channels : sequence of hashable, optional
        The measurement columns, in this order; ``None`` takes every other
        numeric (non-boolean) column in frame order.
    labels : hashable or mapping, optional
        Either the name of a column, or a mapping from episode id to that
        episode's label (or label set): a ``dict`` or a pandas ``Series``
        indexed by episode id.  A column may repeat the episode's label (or
        label set) on every row or give it on some rows only (missing
        elsewhere): the episode's label set is the union of the column's
        values over its rows.  A mapping must name every episode of the frame
        and no other.  Every label comes back as ``str`` (module docstring).
    events : hashable, optional
        A column that names, on the row where an event happened, its label
        (missing on other rows).  Gives the episodes' event indices, used by
        evaluation (``match_events``); the labels named are added to the
        label sets.
    rate : float, optional
        Sampling rate in Hz; ``None`` infers it from ``time`` as
        :func:`~mtshapelets.load_db_csv` does (25 Hz without ``time``).

    Returns
    -------
    Dataset

    Raises
    ------
    ImportError
        If pandas is not installed (the ``pandas`` extra).
    DataError
        A column that is not in the frame, a non-numeric channel, missing
        episode ids or time stamps, a duplicate time, an unhashable label,
        or a label mapping that does not match the episodes.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({
    ...     "run": ["r1"] * 3 + ["r2"] * 2,
    ...     "t": [0.0, 0.1, 0.2, 0.0, 0.1],
    ...     "fx": [1.0, 2.0, 3.0, 4.0, 5.0],
    ...     "fz": [0.0, 0.5, 0.0, 0.5, 0.0],
    ...     "event": [None, "touch", None, None, None],
    ... })
    >>> ds = from_dataframe(df, episode="run", time="t", events="event")
    >>> ds.dim_names, ds.rate, ds.labels, ds.events[0]
    (('fx', 'fz'), 10.0, [frozenset({'touch'}), frozenset()], {'touch': [1]})
    >>> ds = from_dataframe(df, episode="run", labels={"r1": {"touch", "lift"}, "r2": []})
    >>> [sorted(s) for s in ds.labels], ds.dim_names
    ([['lift', 'touch'], []], ('t', 'fx', 'fz'))
    """
    pd = _require_pandas("from_dataframe")
    if not isinstance(df, pd.DataFrame):
        raise DataError(f"from_dataframe: df must be a pandas DataFrame, got {type(df).__name__}")
    label_col = None if labels is None or _is_mapping(pd, labels) else labels
    roles = [c for c in (episode, time, label_col, events) if c is not None]
    df = _check_columns(df, roles + ([] if channels is None else list(channels)))  # type: ignore[arg-type]
    if len(df) == 0:
        raise DataError("from_dataframe: the frame has no rows")
    chans = _pick_channels(pd, df, channels, roles)
    ids = df[episode]
    if ids.isna().any():
        row = ids.index[int(np.argmax(ids.isna().to_numpy()))]
        raise DataError(f"from_dataframe: episode column {episode!r} is missing at row {row!r}")
    codes, uniques = pd.factorize(ids, sort=False)
    n = len(uniques)
    t = None if time is None else _time_seconds(pd, df[time], time)
    try:
        values = df[chans].to_numpy(dtype=np.float64, na_value=np.nan)
    except (TypeError, ValueError) as exc:
        raise DataError(f"from_dataframe: channel columns are not numeric ({exc})") from None
    sets: list[set[str]] = [set() for _ in range(n)]
    if label_col is not None:
        sets, _ = _column_labels(pd, df[label_col], codes, n, label_col)
    elif labels is not None:
        sets = [set(s) for s in _mapping_labels(labels, uniques.tolist())]
    marks: list[list[tuple[int, str]]] = [[] for _ in range(n)]
    if events is not None:
        _, marks = _column_labels(pd, df[events], codes, n, events, marks=True)
    episodes = _split_episodes(values, t, codes, [str(u) for u in uniques], sets, marks)
    if rate is None:
        rate = DEFAULT_RATE_HZ if t is None else _infer_rate([e.times for e in episodes])  # type: ignore[misc]
    return Dataset(episodes, dim_names=[str(c) for c in chans], rate=_check_rate(rate))


def _split_episodes(
    values: np.ndarray,
    t: np.ndarray | None,
    codes: np.ndarray,
    names: list[str],
    sets: list[set[str]],
    marks: list[list[tuple[int, str]]],
) -> list[Episode]:
    """Cut the frame's rows into episodes (sorted by time where there is one)."""
    rows_of = np.argsort(codes, kind="stable")
    ends = np.cumsum(np.bincount(codes, minlength=len(names)))
    sample = np.empty(codes.shape[0], dtype=np.int64)  # row -> index in its episode
    episodes = []
    for k, name in enumerate(names):
        rows = rows_of[(ends[k - 1] if k else 0) : ends[k]]
        times = None
        if t is not None:
            rows = rows[_time_order(t[rows], f"from_dataframe: episode {name!r}")]
            times = t[rows]
        sample[rows] = np.arange(rows.shape[0])
        ev: dict[str, list[int]] = {}
        for pos, lab in marks[k]:
            ev.setdefault(lab, []).append(int(sample[pos]))
        ev = {lab: sorted(idx) for lab, idx in ev.items()}
        episodes.append(Episode(values[rows], labels=sets[k], events=ev, times=times, name=name))
    return episodes


def _is_mapping(pd: Any, value: object) -> bool:
    return isinstance(value, Mapping | pd.Series)


# ------------------------------------------------------------- CSV folder
def _read_header(path: Path, delimiter: str) -> list[str]:
    with path.open(newline="", encoding="utf-8-sig") as f:
        try:
            header = next(csv.reader(f, delimiter=delimiter), None)
        except (csv.Error, UnicodeDecodeError) as exc:
            raise DataError(f"{path}: cannot read the header ({exc})") from None
    if not header or not any(h.strip() for h in header):
        raise DataError(f"{path}: the file is empty; expected a header row of column names")
    names = [h.strip() for h in header]
    for name in names:
        if not name:
            raise DataError(f"{path}: the header has a column without a name")
        if names.count(name) > 1:
            raise DataError(f"{path}: the header has column {name!r} twice")
    return names


def _read_values(path: Path, n_cols: int, delimiter: str) -> np.ndarray:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "input contained no data"
        try:
            arr = np.loadtxt(
                path, delimiter=delimiter, skiprows=1, ndmin=2, dtype=np.float64,
                encoding="utf-8-sig", quotechar='"',
            )  # fmt: skip
        except ValueError as exc:
            raise DataError(f"{path}: {exc}") from None
    if arr.shape[0] == 0:
        raise DataError(f"{path}: no samples (the file has a header but no data rows)")
    if arr.shape[1] != n_cols:
        raise DataError(f"{path}: rows have {arr.shape[1]} values, the header has {n_cols} columns")
    return arr


def _read_episode(
    path: Path, time: str | None, channels: Sequence[str] | None, delimiter: str
) -> tuple[list[str], np.ndarray, np.ndarray | None]:
    """Return (channel names, series, times or None) of one episode file."""
    header = _read_header(path, delimiter)
    has_time = time is not None and time in header
    if channels is None:
        names = [h for h in header if not (has_time and h == time)]
    else:
        names = [str(c) for c in channels]
        for c in names:
            if c not in header:
                raise DataError(f"{path}: no column {c!r} (channels); the header is {header}")
    if not names:
        raise DataError(f"{path}: no channel columns (the header is {header})")
    arr = _read_values(path, len(header), delimiter)
    series = arr[:, [header.index(c) for c in names]]
    if not has_time:
        return names, series, None
    t = arr[:, header.index(time)]  # type: ignore[arg-type]
    order = _time_order(t, f"{path}: column {time!r}")
    return names, series[order], t[order]


def _read_labels_file(path: Path, delimiter: str) -> dict[str, set[str]]:
    """Read ``episode,labels`` rows: episode id -> union of its labels, in file order."""
    if not path.is_file():
        raise DataError(
            f"{path}: no labels file; write one with columns episode,labels (one row per "
            "episode file, labels separated by ';') or pass labels=None for unlabelled data"
        )
    with path.open(newline="", encoding="utf-8-sig") as f:
        try:
            rows = list(csv.reader(f, delimiter=delimiter))
        except (csv.Error, UnicodeDecodeError) as exc:
            raise DataError(f"{path}: cannot read the labels file ({exc})") from None
    header = [h.strip() for h in rows[0]] if rows else []
    if "episode" not in header or "labels" not in header:
        raise DataError(f"{path}: the header is {header}; expected the columns episode,labels")
    i_ep, i_lab = header.index("episode"), header.index("labels")
    out: dict[str, set[str]] = {}
    for line, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue  # blank line
        ep = row[i_ep].strip() if i_ep < len(row) else ""
        if not ep:
            raise DataError(f"{path}: line {line}: empty episode name")
        cell = row[i_lab] if i_lab < len(row) else ""
        labs = {lab.strip() for lab in cell.split(LABEL_SEPARATOR)} - {""}
        out.setdefault(ep.removesuffix(".csv"), set()).update(labs)
    if not out:
        raise DataError(f"{path}: the labels file names no episode")
    return out


def load_csv_dir(
    path: str | os.PathLike[str],
    *,
    labels: str | os.PathLike[str] | None = "labels.csv",
    time: str | None = "t",
    channels: Sequence[str] | None = None,
    rate: float | None = None,
    delimiter: str = ",",
) -> Dataset:
    r"""Load a folder with one CSV file per episode and a labels file.

    The layout::

        recordings/
            labels.csv        episode,labels
                              run01,touch;lift
                              run02,
                              run03,touch
            run01.csv         t,fx,fy,fz
                              0.00,0.1,-0.2,9.8
                              ...
            run02.csv
            run03.csv

    Each episode file has a header row of column names and one row per
    sample; every column but the time column is a channel, and all files
    must have the same channels.  The labels file has the columns
    ``episode`` (the file name, with or without ``.csv``) and ``labels``
    (the episode's labels separated by ``;``, empty for an episode without
    events); an episode may also take several rows, one label each, whose
    labels are joined.  Other columns are ignored.

    Parameters
    ----------
    path : str or path-like
        The folder.
    labels : str or path-like or None, default "labels.csv"
        The labels file, relative to ``path`` (or an absolute path).  It must
        name every episode file and no other.  ``None``: no labels file;
        every ``*.csv`` in the folder is an unlabelled episode.
    time : str or None, default "t"
        The time column (seconds), used where the files have it: rows are
        sorted by it and it gives the episodes' time stamps.  ``None``: every
        column is a channel.
    channels : sequence of str, optional
        The channel columns to load, in this order; ``None``: all but time.
    rate : float, optional
        Sampling rate in Hz; ``None`` infers it from the time column like
        :func:`~mtshapelets.load_db_csv` (25 Hz without one).
    delimiter : str, default ","
        The field separator of every file.

    Returns
    -------
    Dataset
        Episodes in the labels file's order (file-name order with
        ``labels=None``), each named by its file name without ``.csv``.

    Raises
    ------
    DataError
        A missing labels file, an episode file the labels file does not name
        or a labels row without its file, files with different channels,
        empty or non-numeric files, a time that occurs twice.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> d = pathlib.Path(tempfile.mkdtemp())
    >>> _ = (d / "a.csv").write_text("t,fx,fz\n0.0,1.0,2.0\n0.5,1.5,2.5\n")
    >>> _ = (d / "b.csv").write_text("t,fx,fz\n0.0,0.0,0.0\n0.5,0.1,0.2\n1.0,0.0,0.0\n")
    >>> _ = (d / "labels.csv").write_text("episode,labels\nb,push;lift\na,\n")
    >>> ds = load_csv_dir(d)
    >>> [e.name for e in ds], [sorted(s) for s in ds.labels], ds.dim_names, ds.rate
    (['b', 'a'], [['lift', 'push'], []], ('fx', 'fz'), 2.0)
    """
    folder = Path(path)
    if not folder.is_dir():
        raise DataError(f"{folder}: not a folder (load_csv_dir reads a folder of CSV files)")
    label_path = None if labels is None else folder / labels
    files = {
        p.stem: p
        for p in sorted(folder.glob("*.csv"))
        if p.is_file() and (label_path is None or p.resolve() != label_path.resolve())
    }
    if not files:
        raise DataError(f"{folder}: no episode files (*.csv) in the folder")
    if label_path is None:
        table: dict[str, set[str]] = {stem: set() for stem in files}
    else:
        table = _read_labels_file(label_path, delimiter)
        _check_pairs(label_path, table, files)
    episodes = []
    first: tuple[Path, list[str]] | None = None
    for stem, labs in table.items():
        names, series, times = _read_episode(files[stem], time, channels, delimiter)
        if first is None:
            first = (files[stem], names)
        elif names != first[1]:
            raise DataError(
                f"{files[stem]}: channels {names} differ from {first[1]} of {first[0].name}"
            )
        episodes.append(Episode(series, labels=labs, times=times, name=stem))
    if rate is None:
        stamped = [e.times for e in episodes if e.times is not None]
        rate = _infer_rate(stamped) if stamped else DEFAULT_RATE_HZ  # type: ignore[arg-type]
    return Dataset(episodes, dim_names=first[1] if first else None, rate=_check_rate(rate))


def _check_pairs(label_path: Path, table: Mapping[str, object], files: Mapping[str, Path]) -> None:
    """Refuse labels rows without a file and files without a labels row."""
    no_file = [ep for ep in table if ep not in files]
    if no_file:
        raise DataError(
            f"{label_path}: names episode(s) {no_file[:5]} that have no .csv file in the folder"
        )
    unlabelled = [stem for stem in files if stem not in table]
    if unlabelled:
        raise DataError(
            f"{label_path}: has no row for episode file(s) {[s + '.csv' for s in unlabelled[:5]]}"
            " (give an episode without events an empty labels cell)"
        )
