"""Reading and writing the ``db.csv`` format of the paper's data set (docs/formats.md).

One episode per row, ``;``-separated, header ``t;x;y;z;label;time_stamps``
(or ``t;<dim1>;...;<dimD>;label;time_stamps`` for other dimensions, e.g. a
6-D wrench).  ``t`` and the dimension columns are Python list literals of
floats, ``label`` a list literal of strings and ``time_stamps`` a list literal
of lists of sample indices, parallel to ``label``.

Nothing in a file is ever executed: float cells go through a strict
tokenizer, the label and time-stamp cells through a guarded
:func:`ast.literal_eval` and explicit type checks.  Every problem is reported
as one :class:`~mtshapelets.errors.DataError` line naming the file, the data
row (``row 1`` is the first row after the header) and the field.
"""

from __future__ import annotations

import ast
import contextlib
import csv
import io
import math
import os
import re
import sys
import threading
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from mtshapelets._atomic import atomic_open
from mtshapelets._config import DEFAULT_RATE_HZ
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.errors import DataError
from mtshapelets.io.labels import label_entries

__all__ = ["load_db_csv", "save_db_csv"]

#: Column names with a fixed meaning; no dimension may use them.
_RESERVED = ("t", "label", "time_stamps", "group")
#: the optional last column: the recording (group) each episode was cut from
GROUP_COLUMN = "group"

#: Bytes a float-list cell may contain between its brackets.  Everything else
#: (letters of ``nan``/``inf``, ``_`` that :func:`float` accepts, non-ASCII
#: digits, names, parentheses) is refused before any conversion runs.
_FLOAT_CHARS = b"0123456789eE+-.,\t\n\r\x0b\x0c "

#: Significant digits the inferred sampling rate is rounded to.
_RATE_DIGITS = 6

#: ``csv.field_size_limit`` is process-wide state of the C ``_csv`` module.
#: It is raised only while a file is being split into fields and restored
#: afterwards; the lock keeps two concurrent loads from restoring it under
#: each other's feet.  (Other csv users in the process can at worst see a
#: *higher* limit for a moment, which only makes them more permissive.)
_FIELD_LIMIT_LOCK = threading.Lock()

_PREVIEW = 40

#: Everything but brackets, for the nesting-depth pre-check.
_NOT_BRACKET = re.compile(r"[^\[\](){}]+")


def _preview(text: str) -> str:
    """Return ``repr(text)``, shortened to one readable line."""
    text = text.strip()
    if len(text) > _PREVIEW:
        text = text[: _PREVIEW - 3] + "..."
    return repr(text)


@contextlib.contextmanager
def _large_fields() -> Iterator[None]:
    """Allow csv fields of any size for the duration of the block."""
    with _FIELD_LIMIT_LOCK:
        old = csv.field_size_limit()
        limit = sys.maxsize
        while True:
            try:
                csv.field_size_limit(limit)
                break
            except OverflowError:  # C long is 32 bits on some platforms
                limit //= 2
        try:
            yield
        finally:
            csv.field_size_limit(old)


def _read_text(path: Path) -> str:
    """Return the text of ``path`` (UTF-8, a byte-order mark dropped)."""
    data = path.read_bytes()
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise DataError(
            f"{path}: not a UTF-8 text file (byte {exc.start}, line {line}: "
            f"{data[exc.start : exc.start + 1]!r}); db.csv must be UTF-8 text"
        ) from None


def _split_lines(text: str) -> Iterator[list[str]]:
    """Yield the rows of plain text (no quotes, newlines only) split into fields.

    One row at a time: a file of a few hundred long episodes is never held
    twice more in memory as lines and fields (the peak of a load).
    """
    start, end = 0, len(text)
    if text.endswith("\n"):
        end -= 1  # the final newline ends the last row; it starts none
    while start <= end:
        stop = text.find("\n", start, end)
        stop = end if stop < 0 else stop
        line = text[start:stop]
        yield line.split(";") if line else []  # blank lines become empty rows, as in csv
        start = stop + 1


def _read_rows(path: Path) -> Iterator[list[str]]:
    """Yield the rows of ``path`` split into fields (header included)."""
    text = _read_text(path)
    if not text:
        return iter(())
    if '"' not in text and "\r" not in text:
        # Nothing quoted and plain newlines: csv would split exactly like this
        # (blank lines become empty rows), at a fraction of the cost.
        return _split_lines(text)
    reader = csv.reader(io.StringIO(text, newline=""), delimiter=";", strict=True)
    with _large_fields():
        try:
            return iter(list(reader))
        except csv.Error as exc:
            raise DataError(f"{path}: line {reader.line_num}: malformed CSV ({exc})") from None


def _bad_token(tokens: list[str], where: str) -> DataError:
    """Describe the first token of a float list that is not a finite float."""
    for i, raw in enumerate(tokens):
        tok = raw.strip()
        if not tok:
            return DataError(f"{where}: empty value at sample {i} (two commas in a row?)")
        ok_chars = tok.isascii() and not tok.encode("ascii").translate(None, _FLOAT_CHARS)
        try:
            value = float(tok)
        except ValueError:
            ok_chars = False
            value = 0.0
        if not ok_chars:
            # float() also reads "nan", "inf" and "infinity": say what they are
            if tok.lower().lstrip("+-") in ("nan", "inf", "infinity"):
                return DataError(
                    f"{where}: non-finite value {tok!r} at sample {i}; NaN and infinity "
                    "are not allowed (drop or interpolate the sample)"
                )
            return DataError(
                f"{where}: value {_preview(tok)} at sample {i} is not a number "
                "(expected a float literal such as -0.25 or 1e-3)"
            )
        if not np.isfinite(value):
            return DataError(
                f"{where}: non-finite value {tok!r} at sample {i} (overflows to {value}); "
                "NaN and infinity are not allowed"
            )
    return DataError(f"{where}: malformed list of floats")  # pragma: no cover


def _parse_floats(cell: str, where: str) -> np.ndarray:
    """Parse a list literal of finite floats, e.g. ``[0.0, -1.5, 2e-3]``.

    Strict: only decimal float/int literals with an optional sign are
    accepted; ``nan``, ``inf``, values that overflow (``1e999``), names,
    calls and nested lists are refused with the sample index.
    """
    s = cell.strip()
    if len(s) < 2 or s[0] != "[" or s[-1] != "]":
        raise DataError(f"{where}: expected a list literal like [0.1, 0.2], got {_preview(s)}")
    inner = s[1:-1].strip()
    if not inner:
        return np.empty(0, dtype=np.float64)
    if inner.endswith(",") and inner[:-1].strip():
        inner = inner[:-1]  # a trailing comma is valid in a Python list literal
    tokens = inner.split(",")
    if not inner.isascii() or inner.encode("ascii").translate(None, _FLOAT_CHARS):
        raise _bad_token(tokens, where)
    try:
        values = np.array(tokens, dtype=np.float64)
    except ValueError:
        raise _bad_token(tokens, where) from None
    if not np.isfinite(values).all():
        raise _bad_token(tokens, where)
    return values


def _bracket_depth(cell: str, limit: int) -> int:
    """Nesting depth of ``[``/``(``/``{`` (strings not skipped), capped just above ``limit``."""
    depth = deepest = 0
    for ch in _NOT_BRACKET.sub("", cell):
        if ch in "[({":
            depth += 1
            if depth > deepest:
                deepest = depth
                if deepest > limit:
                    break
        else:
            depth -= 1
    return deepest


def _literal(cell: str, where: str, example: str) -> object:
    """Evaluate a Python literal cell safely; refuse anything else."""
    s = cell.strip()
    if len(s) < 2 or s[0] != "[" or s[-1] != "]":
        raise DataError(f"{where}: expected a list literal like {example}, got {_preview(s)}")
    try:
        return ast.literal_eval(s)
    except (ValueError, TypeError, SyntaxError, MemoryError, RecursionError) as exc:
        reason = type(exc).__name__
        if isinstance(exc, SyntaxError) and exc.msg:
            reason = exc.msg
        elif isinstance(exc, MemoryError | RecursionError):
            reason = "nested too deeply"
        elif isinstance(exc, ValueError):
            reason = "only literals are allowed"
        raise DataError(
            f"{where}: not a valid list literal ({reason}); expected e.g. {example}, "
            f"got {_preview(s)}"
        ) from None


def _parse_labels(cell: str, where: str) -> list[str]:
    """Parse the ``label`` cell: a list literal of strings."""
    value = _literal(cell, where, "['wipe', 'push']")
    if not isinstance(value, list):
        raise DataError(f"{where}: expected a list of strings, got a {type(value).__name__}")
    for i, lab in enumerate(value):
        if not isinstance(lab, str):
            raise DataError(
                f"{where}: label[{i}] is {_preview(repr(lab))} ({type(lab).__name__}), "
                "expected a quoted string"
            )
    return value


def _parse_time_stamps(cell: str, where: str, n: int) -> list[list[int]]:
    """Parse the ``time_stamps`` cell: a list of lists of indices in ``0..n-1``."""
    example = "[[3, 17], []]"
    depth = _bracket_depth(cell, 2)
    if depth > 2:
        raise DataError(
            f"{where}: nested {depth} levels deep; expected a list of lists of sample "
            f"indices like {example}"
        )
    value = _literal(cell, where, example)
    if not isinstance(value, list):
        raise DataError(f"{where}: expected a list of lists, got a {type(value).__name__}")
    out: list[list[int]] = []
    for i, occ in enumerate(value):
        if not isinstance(occ, list):
            raise DataError(
                f"{where}: time_stamps[{i}] is {_preview(repr(occ))}, expected a list of "
                f"sample indices like {example}"
            )
        for j, v in enumerate(occ):
            if isinstance(v, float) and math.isfinite(v) and v.is_integer():
                v = int(v)  # 12.0: a whole number written by a float-minded tool
                occ[j] = v
            if isinstance(v, bool) or not isinstance(v, int):
                raise DataError(
                    f"{where}: time_stamps[{i}][{j}] is {_preview(repr(v))} "
                    f"({type(v).__name__}); sample indices must be whole numbers"
                )
            if v < 0:
                raise DataError(
                    f"{where}: time_stamps[{i}][{j}] is {v}; sample indices must not be negative"
                )
            if v >= n:
                raise DataError(
                    f"{where}: time_stamps[{i}][{j}] is {v}, past the end of the episode "
                    f"({n} samples, indices 0..{n - 1})"
                )
        out.append(list(occ))
    return out


def _parse_header(
    header: list[str], path: Path, dim_names: Sequence[str] | None
) -> tuple[tuple[str, ...], list[int]]:
    """Return the dimension names and the column indices to load."""
    names = [h.strip() for h in header]
    where = f"{path}: header"
    expected = "t;<dimension names>;label;time_stamps, e.g. t;x;y;z;label;time_stamps"
    if names and names[-1] == GROUP_COLUMN:
        names = names[:-1]  # the optional group column (read by _parse_row)
    if len(names) < 4 or names[0] != "t" or names[-2:] != ["label", "time_stamps"]:
        raise DataError(
            f"{where} is {';'.join(names)!r}; expected {expected} (and optionally ;group)"
        )
    dims = names[1:-2]
    for name in dims:
        if not name:
            raise DataError(f"{where} has a column without a name; expected {expected}")
        if name in _RESERVED:
            raise DataError(
                f"{where} has column {name!r} in the middle; expected {expected} "
                f"(extra or misplaced column?)"
            )
    if len(set(dims)) != len(dims):
        dup = next(d for d in dims if dims.count(d) > 1)
        raise DataError(f"{where} has column {dup!r} twice")
    if dim_names is None:
        return tuple(dims), [1 + k for k in range(len(dims))]
    if isinstance(dim_names, str):
        raise DataError(
            f"dim_names must be a sequence of column names, not the string {dim_names!r}"
        )
    wanted = tuple(str(d) for d in dim_names)
    if not wanted:
        raise DataError("dim_names is empty: name at least one column to load")
    cols = []
    for d in wanted:
        if d not in dims:
            raise DataError(
                f"{path}: no column {d!r} (dim_names); the file has dimensions {', '.join(dims)}"
            )
        cols.append(1 + dims.index(d))
    return wanted, cols


def _infer_rate(times: list[np.ndarray]) -> float:
    """Infer the sampling rate from the ``t`` column (docs/decisions/dbcsv-rate-and-times.md)."""
    diffs = [d[d > 0] for d in (np.diff(t) for t in times if t.size >= 2)]
    diffs = [d for d in diffs if d.size]
    if not diffs:
        return DEFAULT_RATE_HZ
    rounded = float(f"{1.0 / _median(np.concatenate(diffs)):.{_RATE_DIGITS}g}")
    if all(_is_uniform(t, rounded) for t in times):
        return rounded
    # Times written as arange(n) / rate for a rate with more digits than the
    # rounding keeps: recover that exact rate, so load(save(ds)) == ds.
    first = next(t for t in times if t.size >= 2)
    guess = 1.0 / (first[1] - first[0])
    for cand in (guess, *np.nextafter(guess, [0.0, np.inf])):
        cand = float(cand)
        if abs(cand - rounded) <= 1e-5 * rounded and all(_is_uniform(t, cand) for t in times):
            return cand
    return rounded


def _median(x: np.ndarray) -> float:
    """Return ``np.median(x)`` of a 1-d array without NaNs.

    ``np.median``'s NaN check imports ``numpy.ma``: 20 ms of every command's start-up.
    """
    s = np.sort(x)
    m = s.size // 2
    return float(s[m]) if s.size % 2 else float((s[m - 1] + s[m]) / 2)


def _is_uniform(t: np.ndarray, rate: float) -> bool:
    """Tell whether ``t`` is exactly ``arange(n) / rate`` (the implicit time base)."""
    return bool(np.array_equal(t, np.arange(t.size) / rate))


def _parse_row(
    row: list[str], header: list[str], cols: Sequence[int], where: str
) -> tuple[np.ndarray, np.ndarray, tuple[set[str], dict[str, int]], dict[str, list[int]]]:
    """Parse one data row: times, series (n, D), (label set, counts), event indices per label."""
    n_fields = len(header)
    if len(row) != n_fields:
        raise DataError(
            f"{where}: has {len(row)} fields, the header has {n_fields} "
            f"({';'.join(h.strip() for h in header)})"
        )
    t = _parse_floats(row[0], f"{where}, field 't'")
    n = t.size
    if n == 0:
        raise DataError(f"{where}, field 't': the episode has no samples")
    columns = []
    for c in cols:
        name = header[c].strip()
        values = _parse_floats(row[c], f"{where}, field {name!r}")
        if values.size != n:
            raise DataError(
                f"{where}, field {name!r}: has {values.size} values but 't' has {n} "
                "(all columns of an episode must have the same length)"
            )
        columns.append(values)
    last = len(header) - (1 if header[-1].strip() == GROUP_COLUMN else 0)
    labels = _parse_labels(row[last - 2], f"{where}, field 'label'")
    cell = row[last - 1]
    if cell.strip():
        stamps = _parse_time_stamps(cell, f"{where}, field 'time_stamps'", n)
    else:  # an empty cell: the labels say which (and with repeats how often), not when
        stamps = [[] for _ in labels]
    if len(labels) != len(stamps):
        raise DataError(
            f"{where}: 'label' has {len(labels)} entries but 'time_stamps' has "
            f"{len(stamps)}; time_stamps[i] lists the occurrences of label[i]"
        )
    labs, counts, events = label_entries(labels, stamps, where)
    series = np.ascontiguousarray(np.stack(columns, axis=1))
    return t, series, (labs, counts), events


def _check_rate(rate: float) -> float:
    """Return a given sampling rate as a float, refusing what is not a positive number."""
    try:
        value = float(rate)
    except (TypeError, ValueError):
        raise DataError(f"rate must be a positive number of Hz, got {rate!r}") from None
    if not np.isfinite(value) or value <= 0:
        raise DataError(f"rate must be a positive number of Hz, got {rate!r}")
    return value


def load_db_csv(
    path: str | os.PathLike[str],
    *,
    rate: float | None = None,
    dim_names: Sequence[str] | None = None,
) -> Dataset:
    r"""Load a ``db.csv`` file (docs/formats.md) into a :class:`~mtshapelets.Dataset`.

    Parameters
    ----------
    path : str or path-like
        The file: UTF-8, ``;``-separated, header
        ``t;<dim1>;...;<dimD>;label;time_stamps`` (the paper's files have
        ``t;x;y;z;label;time_stamps``), one episode per row.
    rate : float, optional
        Sampling rate in Hz.  ``None`` infers it from the ``t`` column:
        ``1 / median(diff(t))`` over all episodes, rounded to 6 significant
        digits (the exact rate when ``t`` is exactly ``arange(n) / rate``);
        25 Hz when no episode has two samples.
    dim_names : sequence of str, optional
        The dimension columns to load, in this order (e.g. ``("fx", "fy",
        "fz")`` from a wrench file).  ``None`` loads all of them in file order.

    Returns
    -------
    Dataset
        One :class:`~mtshapelets.Episode` per data row, named
        ``"<path> row <k>"`` (``k = 1`` is the first row after the header).
        Labels with an empty time-stamp list are in the label set but not in
        ``events``; a label listed twice in a row has its time stamps merged.
        Each episode's ``times`` holds its ``t`` column.

    Raises
    ------
    FileNotFoundError
        If ``path`` does not exist.
    DataError
        If the file is not a valid db.csv: the one-line message names the
        file, the row and the field.  Non-finite values (``nan``, ``inf``,
        ``1e999``), non-numeric tokens, ragged columns, episodes without samples, event indices that
        are not integers in ``0..n-1`` and files without episodes are all
        refused.  No cell is ever executed.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "db.csv"
    >>> _ = f.write_text(
    ...     "t;x;y;z;label;time_stamps\n"
    ...     "[0.0, 0.04, 0.08];[1.0, 2.0, 3.0];[0.0, 0.0, 0.0];[5.0, 5.5, 5.0];"
    ...     "['push'];[[1]]\n"
    ... )
    >>> ds = load_db_csv(f)
    >>> ds.rate, ds.dim_names, ds.events
    (25.0, ('x', 'y', 'z'), [{'push': [1]}])
    >>> ds.series[0][:, 2]
    array([5. , 5.5, 5. ])
    """
    path = Path(path)
    rows = _read_rows(path)
    header = next((row for row in rows if row), None)  # leading blank lines skipped
    if header is None:
        raise DataError(f"{path}: the file is empty; expected the header t;x;y;z;label;time_stamps")
    body = rows  # the rows after the header, read one at a time
    names, cols = _parse_header(header, path, dim_names)

    parsed: list[tuple[np.ndarray, np.ndarray, Any, dict[str, list[int]], str]] = []
    grouped = header[-1].strip() == GROUP_COLUMN
    groups: list[str] = []
    for k, row in enumerate(body, start=1):
        if not row:  # blank line (e.g. a trailing newline pair)
            continue
        where = f"{path}: row {k}"
        t, series, labels, events = _parse_row(row, header, cols, where)
        if grouped:
            groups.append(row[-1].strip())
            if not groups[-1]:
                raise DataError(f"{where}, field 'group': empty; name the recording of every row")
        parsed.append((t, series, labels, events, f"{path} row {k}"))

    if not parsed:
        raise DataError(f"{path}: no episodes (the file has a header but no data rows)")
    rate = _infer_rate([p[0] for p in parsed]) if rate is None else _check_rate(rate)

    episodes = []
    for t, series, (labels, counts), events, name in parsed:
        try:
            episodes.append(
                Episode(series, labels=labels, events=events, times=t, name=name, counts=counts)
            )
        except DataError as exc:  # the one check across fields: stamps against counts
            raise DataError(str(exc).replace(f"{path} row", f"{path}: row", 1)) from None
    return Dataset(episodes, dim_names=names, rate=rate, groups=groups if grouped else None)


def _check_writable(dataset: Dataset) -> None:
    """Refuse what db.csv cannot hold or what load_db_csv would refuse."""
    for name in dataset.dim_names:
        if not name or name != name.strip() or name in _RESERVED:
            raise DataError(
                f"dimension name {name!r} cannot be a db.csv column (it must be non-empty, "
                f"without leading/trailing spaces and none of {', '.join(_RESERVED)})"
            )
    for k, ep in enumerate(dataset):
        label = ep.name or f"episode {k}"
        if ep.n_samples == 0:
            raise DataError(f"{label}: has no samples; db.csv cannot hold an empty episode")


def save_db_csv(dataset: Dataset, path: str | os.PathLike[str]) -> None:
    """Write ``dataset`` as a ``db.csv`` file that loads back equal.

    Parameters
    ----------
    dataset : Dataset
        The episodes.  The header is ``t;<dim_names>;label;time_stamps``.
    path : str or path-like
        Output file.  Written atomically: on any error the file is left as it
        was (or absent).

    Notes
    -----
    Floats are written with :func:`repr`, so ``load_db_csv(path) ==
    dataset`` exactly.  ``t`` is the episode's ``times`` or ``arange(n) /
    rate``; an episode with ``times=None`` therefore loads back with
    ``times`` equal to ``arange(n) / rate`` (the same time stamps, spelled
    out).  Labels are written in the order of the episode's ``events``,
    then the labels without time stamps, sorted, with an empty list.  A
    label whose ``events`` entry is an empty list is written like a label
    without time stamps (the format cannot tell them apart).

    Raises
    ------
    DataError
        If a dimension name is not a valid column name (``t``, ``label``,
        ``time_stamps``, empty or space-padded), an episode has no samples or
        its times are not strictly increasing.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> import numpy as np
    >>> from mtshapelets import Dataset, Episode
    >>> ds = Dataset([Episode(np.arange(12.0).reshape(4, 3), labels={"push"},
    ...                       events={"push": [2]}, times=np.arange(4) / 25)])
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "copy.csv"
    >>> save_db_csv(ds, f)
    >>> print(f.read_text().splitlines()[0])
    t;x;y;z;label;time_stamps
    >>> load_db_csv(f) == ds
    True
    """
    if not isinstance(dataset, Dataset):
        raise DataError(f"save_db_csv needs a Dataset, got {type(dataset).__name__}")
    _check_writable(dataset)
    groups = dataset.groups
    with atomic_open(path, "w", encoding="utf-8", newline="") as fh:
        extra = [] if groups is None else [GROUP_COLUMN]
        fh.write(_csv_line(["t", *dataset.dim_names, "label", "time_stamps", *extra]))
        for k, (ep, t) in enumerate(zip(dataset, dataset.times, strict=True)):
            labels, stamps = _label_cells(ep)
            # float lists never need quoting; repr() is the shortest exact form
            fields = [
                repr(np.asarray(t, dtype=np.float64).tolist()),
                *(repr(col.tolist()) for col in ep.series.T),
            ]
            cells = [repr(labels), repr(stamps)] + ([] if groups is None else [str(groups[k])])
            fh.write(";".join(fields) + ";" + _csv_line(cells))


def _label_cells(ep: Episode) -> tuple[list[str], list[list[int]]]:
    """Return the ``label`` and ``time_stamps`` lists of one episode (a count: once per event).

    Examples
    --------
    >>> import numpy as np
    >>> _label_cells(Episode(np.zeros((9, 1)), labels={"a": 2, "b": None}, events={"a": [4]}))
    (['a', 'a', 'b'], [[4], [], []])
    >>> _label_cells(Episode(np.zeros((9, 1)), events={"a": [4, 6]}))
    (['a'], [[4, 6]])
    >>> _label_cells(Episode(np.zeros((9, 1)), labels={"a": 2}, events={"a": [4, 6]}))
    (['a', 'a'], [[4], [6]])
    """
    labels: list[str] = []
    stamps: list[list[int]] = []
    for lab in list(ep.events) + sorted(ep.labels - set(ep.events)):
        times = [int(i) for i in ep.events.get(lab, ())]
        n = ep.counts.get(lab, 0)
        if n > 1:  # listed once per occurrence, the stamps in front
            labels += [lab] * n
            stamps += [[i] for i in times] + [[] for _ in range(n - len(times))]
        else:
            labels.append(lab)
            stamps.append(times)
    return labels, stamps


def _csv_line(fields: list[str]) -> str:
    """Join ``fields`` into one ``;``-separated line, quoted like csv.QUOTE_MINIMAL."""
    out = []
    for f in fields:
        if any(c in f for c in ';"\n\r'):
            f = '"' + f.replace('"', '""') + '"'
        out.append(f)
    return ";".join(out) + "\n"
