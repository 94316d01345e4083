"""Entry point of the ``mtshapelets`` command.

Each subcommand lives in its own module ``mtshapelets.cli.cmd_<name>``
defining ``HELP`` (one line), ``add_arguments(parser)`` and
``run(args) -> int``; one with ``PROGRESS = True`` reports progress on
stderr and gets ``-q/--quiet`` here.  Errors the user can fix print one line on stderr and
exit with status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import sys
from collections.abc import Sequence

# subcommand name -> module; a module that is not there yet is skipped.
SUBCOMMANDS: dict[str, str] = {
    "simulate": "mtshapelets.cli.cmd_simulate",
    "fit": "mtshapelets.cli.cmd_fit",
    "detect": "mtshapelets.cli.cmd_detect",
    "evaluate": "mtshapelets.cli.cmd_evaluate",
    "stream": "mtshapelets.cli.cmd_stream",
    "report": "mtshapelets.cli.cmd_report",
    "sweep": "mtshapelets.cli.cmd_sweep",
    "demo": "mtshapelets.cli.cmd_demo",
    "warmup": "mtshapelets.cli.cmd_warmup",
    "ros2": "mtshapelets.cli.cmd_ros2",
    "ros2-play": "mtshapelets.cli.cmd_ros2_play",
}

EXIT_USAGE = 2


class _Parser(argparse.ArgumentParser):
    """argparse that reports errors as one line (no usage dump)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(EXIT_USAGE)


def build_parser() -> argparse.ArgumentParser:
    """Build the argument parser with every available subcommand."""
    parser = _Parser(
        prog="mtshapelets",
        description="Learn and apply multidimensional time-series shapelets "
        "for contact events in force measurements.",
    )
    from mtshapelets import __version__
    from mtshapelets.cli._params import add_quiet_argument

    parser.add_argument("--version", action="version", version=f"mtshapelets {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    for name, modname in SUBCOMMANDS.items():
        try:
            mod = importlib.import_module(modname)
        except ModuleNotFoundError as exc:
            if exc.name == modname:
                continue
            raise
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        if getattr(mod, "PROGRESS", False):
            add_quiet_argument(p)
        p.set_defaults(_run=mod.run)
    return parser


def _compile_notice() -> contextlib.AbstractContextManager:
    from mtshapelets.cli._common import compile_notice

    return compile_notice()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit status."""
    from mtshapelets.errors import MtsError

    parser = build_parser()
    args = parser.parse_args(argv)
    args.argv = list(sys.argv[1:] if argv is None else argv)  # for the reports' provenance
    try:
        # an interactive user is told why the first run after an install
        # pauses; logs, pipes and -q stay as they are
        quiet = getattr(args, "quiet", False) or not sys.stderr.isatty()
        with contextlib.nullcontext() if quiet else _compile_notice():
            return int(args._run(args) or 0)
    except KeyboardInterrupt:
        sys.stderr.write("mtshapelets: interrupted\n")
        return 130
    except BrokenPipeError:
        # the reader of stdout went away (`| head`): what it wanted was printed
        from mtshapelets.cli._common import silence_stdout

        silence_stdout()
        return 0
    except (MtsError, ValueError, OSError, MemoryError, RecursionError) as exc:
        msg = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
        if isinstance(exc, OSError) and exc.filename is not None and str(exc.filename) not in msg:
            msg = f"{msg}: {exc.filename}"
        sys.stderr.write(f"mtshapelets {args.command}: error: {msg}\n")
        return EXIT_USAGE


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
