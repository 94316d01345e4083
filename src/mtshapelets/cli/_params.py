"""The learning-parameter options shared by ``fit`` and ``evaluate``.

The options are made from the parameter table :data:`mtshapelets._params.PARAMS`
(flag, type, domain, help text and default all come from there).  Options left
out on the command line are left out of the parameters too, so the detector's
own defaults apply.  Values are checked while parsing, so a bad one ends the
command with one line before any data is read.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from mtshapelets._params import PARAMS, Domain, FloatRange, IntRange

__all__ = ["add_learning_arguments", "learning_params"]


def arg_type(domain: Domain) -> Callable[[str], Any]:
    """Return an argparse ``type`` that parses with ``domain`` (errors: one usage line).

    Examples
    --------
    >>> arg_type(IntRange(1))("7")
    7
    """

    def parse(text: str) -> Any:
        try:
            return domain.parse(text)
        except ValueError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    parse.__name__ = type(domain).__name__
    return parse


#: an integer >= 1 (an argparse ``type``)
positive_int = arg_type(IntRange(1))
#: an integer >= 0, e.g. a seed (an argparse ``type``)
nonnegative_int = arg_type(IntRange(0))
#: a finite number > 0 (an argparse ``type``)
positive_float = arg_type(FloatRange(0.0, strict=True))
#: a finite number >= 0 (an argparse ``type``)
nonnegative_float = arg_type(FloatRange(0.0))


def folds_arg(text: str) -> int:
    """Parse a number of folds >= 2 (an argparse ``type``)."""
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"needs at least 2 folds, got {text!r}")
    return value


def fraction_arg(text: str) -> float:
    """Parse a number strictly between 0 and 1 (an argparse ``type``)."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not 0.0 < value < 1.0:
        raise argparse.ArgumentTypeError(f"expected a number between 0 and 1, got {text!r}")
    return value


def add_quiet_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``-q/--quiet`` (no progress lines on stderr; results and errors still print)."""
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")


def add_learning_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--sl-max --n-lengths --d-max --sigma-min --w-ext --pruning`` and friends.

    Examples
    --------
    >>> import argparse
    >>> p = argparse.ArgumentParser()
    >>> add_learning_arguments(p)
    >>> learning_params(p.parse_args(["--sl-max", "40", "--pruning", "none"]))
    {'sl_max': 40, 'pruning': 'none'}
    >>> learning_params(p.parse_args(["--sl-max", "1.6s", "--tune"]))
    {'sl_max': '1.6s', 'tune': 'auto'}
    """
    g = parser.add_argument_group("learning parameters (default: the detector's defaults)")
    for p in PARAMS:
        if p.flag is None:
            continue
        choices = p.domain.choices
        if choices is not None:
            g.add_argument(p.flag, dest=p.name, choices=choices, help=p.cli_help())
            continue
        # a const: the flag alone means p.const (--tune: auto)
        alone = {} if p.const is None else {"nargs": "?", "const": p.const}
        g.add_argument(
            p.flag,
            dest=p.name,
            type=arg_type(p.domain),
            metavar=p.cli_metavar,
            help=p.cli_help(),
            **alone,
        )


def learning_params(args: argparse.Namespace) -> dict[str, Any]:
    """Return the detector parameters given on the command line (others omitted)."""
    out = {}
    for p in PARAMS:
        value = getattr(args, p.name, None) if p.flag else None
        if value is not None:
            out[p.name] = value
    return out
