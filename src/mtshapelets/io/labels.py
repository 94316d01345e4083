"""Labels as every layout reads them, and the checks all the loaders share.

Labels
------
Every label comes back as a ``str``, whatever its type was: a value of any
hashable type becomes ``str(value)``, except that a float with a whole value
loses its ``.0`` (pandas turns an integer column with gaps into floats, so
``3.0`` comes back as ``"3"``) and ``bytes`` are decoded as UTF-8.  A
``set``, ``frozenset``, ``list``, ``tuple`` or 1-D array is a *set* of labels
(so the episode had several events); a missing value (``None``, NaN,
``pd.NA``, an empty string) or an empty collection means no event.

Besides the labels, this module holds two checks that the loaders make the
same way: a sampling rate must be a positive number of Hz (every loader),
and a time stamp must not occur twice within an episode (the loaders that
read a time column).

See Also
--------
mtshapelets.io.layouts : The layouts these labels come in.
"""

from __future__ import annotations

import math
from collections.abc import Hashable, Iterable, Sequence

import numpy as np

from mtshapelets.errors import DataError

__all__ = ["LABEL_SEPARATOR", "label_entries", "label_set"]

#: Python and numpy types read as a collection of several labels.
_LABEL_COLLECTIONS = (set, frozenset, list, tuple, np.ndarray)

#: Separator of several labels inside one cell of a ``labels.csv`` file.
LABEL_SEPARATOR = ";"

_MISSING_TYPES = ("NAType", "NaTType")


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


def label_entries(
    labels: Sequence[str], stamps: Sequence[Sequence[int]], where: str
) -> tuple[set[str], dict[str, int], dict[str, list[int]]]:
    """Read label entries with their time stamps: ``(label set, counts, events)``.

    ``labels[i]`` occurred at the sample indices ``stamps[i]`` (empty: when
    is unknown): a db.csv row's ``label`` and ``time_stamps`` lists, or the
    rows of one episode in a ``labels.csv``.  A class listed ``k > 1`` times
    occurred ``k`` times (its count), unless every entry has stamps and they
    are more than ``k`` (the older spelling: stamps merged, no count); a
    count with more stamps than ``k`` is refused.

    Examples
    --------
    >>> labs, counts, events = label_entries(["a", "a", "b"], [[4], [], []], "row 1")
    >>> sorted(labs), counts, events
    (['a', 'b'], {'a': 2}, {'a': [4]})
    >>> label_entries(["a", "a"], [[4, 9], [12]], "row 2")[1:]
    ({}, {'a': [4, 9, 12]})
    >>> label_entries(["a", "a"], [[4, 9, 12], []], "row 3")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: row 3: 'a' is listed 2 times (its count) but has 3 ...
    """
    events: dict[str, list[int]] = {}
    listed: dict[str, list[bool]] = {}
    for lab, occ in zip(labels, stamps, strict=True):
        listed.setdefault(lab, []).append(bool(occ))
        if occ:
            events.setdefault(lab, []).extend(occ)
    counts = {}
    for lab, stamped in listed.items():
        have = len(events.get(lab, ()))
        if len(stamped) < 2 or (all(stamped) and have > len(stamped)):
            continue
        if have > len(stamped):
            raise DataError(
                f"{where}: {lab!r} is listed {len(stamped)} times (its count) but has "
                f"{have} time stamps; list it once per occurrence, or give every entry "
                "its stamps"
            )
        counts[lab] = len(stamped)
    return set(listed), counts, events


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


def _time_order(t: np.ndarray, where: str) -> np.ndarray:
    """Return the order that sorts ``t``; refuse a time stamp that occurs twice."""
    order = np.argsort(t, kind="stable")
    ts = t[order]
    dup = np.flatnonzero(np.diff(ts) == 0)
    if dup.size:
        raise DataError(f"{where}: time {float(ts[dup[0]])!r} occurs twice")
    return order
