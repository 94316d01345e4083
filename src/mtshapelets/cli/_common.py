"""Small helpers shared by the subcommands."""

from __future__ import annotations

import json
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from mtshapelets._atomic import atomic_open


def stderr_progress(quiet: bool = False) -> Callable[[str], None] | None:
    """Return a callback writing time-stamped progress lines to stderr (None if quiet)."""
    if quiet:
        return None
    t0 = time.perf_counter()

    def report(msg: str) -> None:
        sys.stderr.write(f"[{time.perf_counter() - t0:7.1f}s] {msg}\n")
        sys.stderr.flush()

    return report


def load_dataset(path: str):
    """Load a db.csv data set (errors name the file)."""
    from mtshapelets.io.dbcsv import load_db_csv

    return load_db_csv(path)


def write_json(path: str | Path, data: Any) -> None:
    """Write JSON atomically: the file appears whole or not at all."""
    text = json.dumps(data, indent=1, allow_nan=False)
    with atomic_open(path, "w", encoding="utf-8") as fh:
        fh.write(text + "\n")


def check_output_path(path: str | Path) -> None:
    """Fail early, before any work, if an output file cannot be written there."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise FileNotFoundError(f"output directory does not exist: {parent}")
    if p.is_dir():
        raise IsADirectoryError(f"output path is a directory: {p}")
