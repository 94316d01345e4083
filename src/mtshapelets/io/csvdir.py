"""A folder of CSV files, one per episode, and a labels file, to a Dataset.

:func:`load_csv_dir` reads every ``*.csv`` of a folder (and of its
sub-folders, one group a sub-folder) as one episode (a header row of column
names, one row per sample, an optional time column) and takes each
episode's labels from ``labels.csv``, whose ``labels`` column separates
several labels with :data:`~mtshapelets.io.labels.LABEL_SEPARATOR` (``;``)
and whose optional ``time_stamps`` column gives their sample indices.

See Also
--------
mtshapelets.io.layouts : Every layout, in one table.
"""

from __future__ import annotations

import csv
import os
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from mtshapelets._config import DEFAULT_RATE_HZ
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.errors import DataError
from mtshapelets.io.dbcsv import _infer_rate
from mtshapelets.io.labels import LABEL_SEPARATOR, _check_rate, _time_order, label_entries

__all__ = ["load_csv_dir"]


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


#: the entries of one episode in the labels file: each label and its sample indices
_Entries = tuple[list[str], list[list[int]]]


def _stamp_cell(cell: str, labels: list[str], where: str) -> list[list[int]]:
    """Parse a ``time_stamps`` cell: per label (``;``-separated) its indices, space-separated."""
    if not cell.strip():
        return [[] for _ in labels]
    parts = cell.split(LABEL_SEPARATOR)
    if len(parts) != len(labels):
        raise DataError(
            f"{where}: time_stamps has {len(parts)} entries for {len(labels)} labels; give "
            "one entry per label (sample indices separated by spaces, entries by ';')"
        )
    out = []
    for part in parts:
        try:
            out.append([int(v) for v in part.split()])
        except ValueError:
            raise DataError(
                f"{where}: time_stamps entry {part.strip()!r} is not sample indices "
                "separated by spaces"
            ) from None
    return out


def _read_labels_file(path: Path, delimiter: str) -> dict[str, _Entries]:
    """Read ``episode,labels[,time_stamps]`` rows: episode id -> its entries, in file order."""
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
    i_ts = header.index("time_stamps") if "time_stamps" in header else None
    out: dict[str, _Entries] = {}
    for line, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue  # blank line
        ep = row[i_ep].strip() if i_ep < len(row) else ""
        if not ep:
            raise DataError(f"{path}: line {line}: empty episode name")
        cell = row[i_lab] if i_lab < len(row) else ""
        labs = [lab.strip() for lab in cell.split(LABEL_SEPARATOR) if lab.strip()]
        stamps = row[i_ts] if i_ts is not None and i_ts < len(row) else ""
        got = out.setdefault(ep.removesuffix(".csv"), ([], []))
        got[0].extend(labs)
        got[1].extend(_stamp_cell(stamps, labs, f"{path}: line {line}"))
    if not out:
        raise DataError(f"{path}: the labels file names no episode")
    return out


def _episode_files(folder: Path, label_path: Path | None) -> dict[str, Path]:
    """Every ``*.csv`` of ``folder`` and of its sub-folders, by ``stem`` or ``sub/stem``."""
    files = {}
    for p in sorted(folder.glob("*.csv")) + sorted(folder.glob("*/*.csv")):
        if p.is_file() and (label_path is None or p.resolve() != label_path.resolve()):
            rel = p.relative_to(folder).with_suffix("")
            files[rel.as_posix()] = p
    return files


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
    labels are joined.  An optional ``time_stamps`` column gives, per label
    (``;``-separated like the labels), its sample indices separated by
    spaces; an empty cell carries presence only.  A label listed ``k > 1``
    times occurred ``k`` times (a count; at most ``k`` stamps).  Other
    columns are ignored.

    Episode files in sub-folders (one level) are episodes too, named
    ``sub/stem``: each sub-folder is one group (``Dataset.groups``: the
    recording its episodes were cut from, kept in one fold by
    cross-validation); a file at the top level is a group of its own.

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
        ``labels=None``), each named by its file name without ``.csv``
        (``sub/stem`` in a sub-folder); ``groups`` set where there are
        sub-folders.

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
    >>> (d / "trial1").mkdir()
    >>> _ = (d / "trial1" / "c.csv").write_text("t,fx,fz\n0.0,1.0,2.0\n0.5,1.5,2.5\n")
    >>> _ = (d / "labels.csv").write_text(
    ...     "episode,labels,time_stamps\nb,push;push,1;\na,,\ntrial1/c,lift,\n")
    >>> ds = load_csv_dir(d)
    >>> ds.groups, ds.events[0], ds.counts[0]
    (('b', 'a', 'trial1'), {'push': [1]}, {'push': 2})
    """
    folder = Path(path)
    if not folder.is_dir():
        raise DataError(f"{folder}: not a folder (load_csv_dir reads a folder of CSV files)")
    label_path = None if labels is None else folder / labels
    files = _episode_files(folder, label_path)
    if not files:
        raise DataError(f"{folder}: no episode files (*.csv) in the folder")
    if label_path is None:
        table: dict[str, _Entries] = {stem: ([], []) for stem in files}
    else:
        table = _read_labels_file(label_path, delimiter)
        _check_pairs(label_path, table, files)
    episodes = []
    first: tuple[Path, list[str]] | None = None
    for stem, (labs, stamps) in table.items():
        names, series, times = _read_episode(files[stem], time, channels, delimiter)
        if first is None:
            first = (files[stem], names)
        elif names != first[1]:
            raise DataError(
                f"{files[stem]}: channels {names} differ from {first[1]} of {first[0].name}"
            )
        where = f"{label_path}: episode {stem!r}"
        label_set, counts, events = label_entries(labs, stamps, where)
        episodes.append(
            Episode(series, labels=label_set, events=events, times=times, name=stem, counts=counts)
        )
    if rate is None:
        stamped = [e.times for e in episodes if e.times is not None]
        rate = _infer_rate(stamped) if stamped else DEFAULT_RATE_HZ  # type: ignore[arg-type]
    groups = None
    if any("/" in stem for stem in table):  # one group per sub-folder; a top-level file alone
        groups = [stem.rpartition("/")[0] or stem for stem in table]
    return Dataset(
        episodes, dim_names=first[1] if first else None, rate=_check_rate(rate), groups=groups
    )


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
