"""``mtshapelets warmup``: compile every numba kernel once, so later runs start at once."""

from __future__ import annotations

import argparse
import sys

HELP = (
    "compile every numba kernel once (run after installing or upgrading; later runs "
    "then start at once, on data of any shape)"
)

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``warmup``."""
    parser.add_argument(
        "--no-check",
        action="store_true",
        help="skip the end-to-end check (a tiny fit, detect and stream on 3-D and 6-D data)",
    )


def run(args: argparse.Namespace) -> int:
    """Compile (or load) every kernel; print what was done and how long it took."""
    from mtshapelets._warmup import warmup

    def progress(line: str) -> None:
        sys.stderr.write(f"  {line}\n")
        sys.stderr.flush()

    report = warmup(check=not args.no_check, progress=None if args.quiet else progress)
    print(report.summary())
    if report.check_compiled:
        print(
            "note: the check compiled kernels the warm-up does not list; they are cached "
            "now, but please report this",
        )
    return 0
