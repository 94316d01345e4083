"""pandas frames in long format, one row per sample, to a :class:`~mtshapelets.Dataset`.

:func:`from_dataframe` cuts the rows into episodes by an episode-id column;
time, label and event columns are optional, and the columns it names may
also be index levels (aeon's and sktime's ``pd-multiindex`` frames).
pandas (the ``pandas`` extra) is imported when :func:`from_dataframe` is
called, not when this module is, so the package works without it.

See Also
--------
mtshapelets.io.layouts : Every layout, in one table.
mtshapelets.io.labels : How the label and event columns are read.
"""

from __future__ import annotations

from collections.abc import Hashable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._config import DEFAULT_RATE_HZ
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.errors import DataError
from mtshapelets.io.dbcsv import _infer_rate
from mtshapelets.io.labels import _check_rate, _time_order, label_set

__all__ = ["from_dataframe"]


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


def from_dataframe(
    df: Any,
    *,
    episode: Hashable = "episode",
    time: Hashable | None = None,
    channels: Sequence[Hashable] | None = None,
    labels: Hashable | Mapping[Any, object] | None = None,
    events: Hashable | None = None,
    rate: float | None = None,
    group: Hashable | Mapping[Any, object] | None = None,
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
        and no other.  Every label comes back as ``str`` (:mod:`~mtshapelets.io.labels`).
    events : hashable, optional
        A column that names, on the row where an event happened, its label
        (missing on other rows).  Gives the episodes' event indices, used by
        evaluation (``match_events``) and by ``supervision="timestamps"`` /
        ``"auto"``; the labels named are added to the label sets.  An episode
        with labels but no marked rows carries presence only.
    rate : float, optional
        Sampling rate in Hz; ``None`` infers it from ``time`` as
        :func:`~mtshapelets.load_db_csv` does (25 Hz without ``time``).
    group : hashable or mapping, optional
        The recording each episode was cut from (:attr:`Dataset.groups
        <mtshapelets.Dataset>`): the name of a column holding one value per
        episode (on every row, or on some rows, missing elsewhere), or a
        mapping from episode id to group.  ``None``: no groups.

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
    >>> from_dataframe(df, episode="run", channels=["fx"], group={"r1": "a", "r2": "a"}).groups
    ('a', 'a')
    """
    pd = _require_pandas("from_dataframe")
    if not isinstance(df, pd.DataFrame):
        raise DataError(f"from_dataframe: df must be a pandas DataFrame, got {type(df).__name__}")
    label_col = None if labels is None or _is_mapping(pd, labels) else labels
    group_col = None if group is None or _is_mapping(pd, group) else group
    roles = [c for c in (episode, time, label_col, events, group_col) if c is not None]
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
    groups = None
    if group_col is not None:
        groups = _column_groups(pd, df[group_col], codes, uniques.tolist(), group_col)
    elif group is not None:
        groups = _mapping_groups(group, uniques.tolist())
    return Dataset(
        episodes, dim_names=[str(c) for c in chans], rate=_check_rate(rate), groups=groups
    )


def _column_groups(pd: Any, col: Any, codes: np.ndarray, ids: list, name: object) -> list:
    """One group per episode from a column: its one value over the episode's rows."""
    out: list[object] = [None] * len(ids)
    for code, value in zip(codes, col.to_numpy(dtype=object), strict=True):
        if value is None or (isinstance(value, float) and np.isnan(value)) or value is pd.NA:
            continue
        if out[code] is None:
            out[code] = value
        elif out[code] != value:
            raise DataError(
                f"from_dataframe: group column {name!r} has {out[code]!r} and {value!r} in "
                f"episode {ids[code]!r}; an episode belongs to one group"
            )
    for code, value in enumerate(out):
        if value is None:
            raise DataError(
                f"from_dataframe: group column {name!r} has no value for episode {ids[code]!r}"
            )
    return out


def _mapping_groups(mapping: object, ids: list) -> list:
    """Look each episode id up in a group mapping (a dict or a pandas Series)."""
    table = dict(mapping.items())  # type: ignore[attr-defined]
    missing = [i for i in ids if i not in table]
    if missing:
        raise DataError(
            f"from_dataframe: the group mapping has no entry for episode(s) {missing[:5]!r}"
        )
    return [table[i] for i in ids]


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
