"""Small helpers shared by the subcommands."""

from __future__ import annotations

import contextlib
import json
import os
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TextIO

from mtshapelets._atomic import atomic_open


def command_line(args: Any) -> str:
    """Return the command line that ran (for provenance), its arguments quoted.

    Examples
    --------
    >>> import argparse
    >>> command_line(argparse.Namespace(argv=["report", "my data.csv", "--out", "r"]))
    "mtshapelets report 'my data.csv' --out r"
    """
    import shlex

    return shlex.join(["mtshapelets", *getattr(args, "argv", [])])


@contextlib.contextmanager
def compile_notice(stream: TextIO | None = None) -> Iterator[dict[str, float]]:
    """Say on ``stream`` (stderr) when numba compiles instead of loading its cache.

    The first run after installing or upgrading compiles the kernels (about
    a minute); without a word it looks like a hang.  numba's
    ``"numba:compile"`` event fires only on a cache miss, so a cached run
    prints nothing.  Prints one line when the first kernel starts compiling
    and one with the count and time when the block ends.  Yields the tally
    ``{"kernels": n, "seconds": s}`` (top-level compilations only).

    Examples
    --------
    >>> import io
    >>> out = io.StringIO()
    >>> with compile_notice(out) as tally:
    ...     pass
    >>> tally["kernels"], out.getvalue()
    (0, '')
    """
    from numba.core import event

    stream = sys.stderr if stream is None else stream
    tally = {"kernels": 0, "seconds": 0.0}
    state = {"depth": 0, "t0": 0.0}

    class _Notice(event.Listener):
        def on_start(self, ev: Any) -> None:
            if state["depth"] == 0:
                if tally["kernels"] == 0:
                    stream.write(
                        "compiling the numba kernels (first run after installing or "
                        "upgrading: about a minute; cached for later runs; "
                        "`mtshapelets warmup` does it up front) ...\n"
                    )
                    stream.flush()
                state["t0"] = time.perf_counter()
            state["depth"] += 1

        def on_end(self, ev: Any) -> None:
            state["depth"] -= 1
            if state["depth"] == 0:
                tally["kernels"] += 1
                tally["seconds"] += time.perf_counter() - state["t0"]

    with event.install_listener("numba:compile", _Notice()):
        yield tally
    if tally["kernels"]:
        n = tally["kernels"]
        stream.write(f"compiled {n} kernel{'s' if n > 1 else ''} in {tally['seconds']:.1f} s\n")
        stream.flush()


def silence_stdout() -> None:
    """Point standard output at the null device (after a broken pipe).

    The reader of a pipe went away (``mtshapelets detect ... | head``); the
    interpreter would otherwise fail again flushing ``sys.stdout`` at exit.
    """
    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        pass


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
