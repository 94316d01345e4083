"""JSON-lines files of the measurement scripts: one row (a JSON object) per line.

Rows are appended as they are measured, so a long run that stops keeps what
it measured; ``--table`` reads them back.
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any


def read_rows(*paths: str | Path) -> list[dict]:
    """Return the rows of every file in ``paths``, in order (blank lines skipped)."""
    return [
        json.loads(line)
        for path in paths
        for line in Path(path).read_text(encoding="utf-8").splitlines()
        if line.strip()
    ]


def append_row(path: str | Path, row: dict) -> None:
    """Append ``row`` to ``path`` as one line."""
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(json.dumps(row) + "\n")


def timed_row(path: str | Path, measure: Callable[..., dict], *args: Any) -> dict:
    """Return ``measure(*args)`` with its wall time as ``seconds``, appended to ``path``."""
    t0 = time.perf_counter()
    row = measure(*args)
    row["seconds"] = time.perf_counter() - t0
    append_row(path, row)
    return row
