"""The learning-parameter options shared by ``fit`` and ``evaluate``.

Options left out on the command line are left out of the parameters too, so
the detector's own defaults apply (one place defines them).  Values are
checked while parsing, so a bad one ends the command with one line before any
data is read.
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from typing import Any

__all__ = ["add_learning_arguments", "learning_params"]

#: command-line option -> detector parameter
_OPTIONS: dict[str, str] = {
    "--sl-max": "sl_max",
    "--n-lengths": "n_lengths",
    "--d-max": "d_max",
    "--sigma-min": "sigma_min",
    "--w-ext": "w_ext",
    "--pruning": "pruning",
    "--metric": "metric",
    "--minima-window": "minima_window",
    "--n-jobs": "n_jobs",
    "--method": "method",
    "--selection": "selection",
    "--detection": "detection",
    "--count-cap": "count_cap",
    "--merge-window": "merge_window",
}

#: the learners of ``--method`` (the detector's ``method``)
METHODS = ("default", "paper")


def method_arg(text: str) -> str:
    """Parse ``--method`` (an argparse ``type``): one line names the choices."""
    if text not in METHODS:
        raise argparse.ArgumentTypeError(
            f"unknown method {text!r}: choose 'default' (the default learner) or 'paper' "
            "(the paper's method exactly)"
        )
    return text


def _on_off(text: str) -> bool:
    if text not in ("on", "off"):
        raise argparse.ArgumentTypeError(f"expected 'on' or 'off', got {text!r}")
    return text == "on"


def _int(text: str, minimum: int, what: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if value < minimum:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return value


def positive_int(text: str) -> int:
    """Parse an integer >= 1 (an argparse ``type``)."""
    return _int(text, 1, "a positive integer")


def nonnegative_int(text: str) -> int:
    """Parse an integer >= 0, e.g. a seed (an argparse ``type``)."""
    return _int(text, 0, "a non-negative integer")


def folds_arg(text: str) -> int:
    """Parse a number of folds >= 2 (an argparse ``type``)."""
    value = positive_int(text)
    if value < 2:
        raise argparse.ArgumentTypeError(f"needs at least 2 folds, got {text!r}")
    return value


def fraction_arg(text: str) -> float:
    """Parse a number strictly between 0 and 1 (an argparse ``type``)."""
    return _float(text, lambda v: 0.0 < v < 1.0, "a number between 0 and 1")


def _float(text: str, ok: Callable[[float], bool], what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not math.isfinite(value) or not ok(value):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}")
    return value


def positive_float(text: str) -> float:
    """Parse a finite number > 0 (an argparse ``type``)."""
    return _float(text, lambda v: v > 0, "a positive number")


def nonnegative_float(text: str) -> float:
    """Parse a finite number >= 0 (an argparse ``type``)."""
    return _float(text, lambda v: v >= 0, "a number >= 0")


def _n_jobs(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value == 0 or value < -1:
        raise argparse.ArgumentTypeError(f"expected -1 or a positive integer, got {text!r}")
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
    """
    g = parser.add_argument_group("learning parameters (default: the detector's defaults)")
    g.add_argument(
        "--sl-max",
        type=positive_int,
        metavar="L",
        help="maximum shapelet length in samples (default 50)",
    )
    g.add_argument(
        "--n-lengths",
        type=positive_int,
        metavar="N",
        help="number of candidate lengths N_max: floor(sl_max*i/N), i=1..N (default 3)",
    )
    g.add_argument(
        "--d-max",
        type=nonnegative_float,
        metavar="D",
        help="clustering threshold of the candidate pruning (default 0.5)",
    )
    g.add_argument(
        "--sigma-min",
        type=positive_float,
        metavar="S",
        help="z-normalisation noise floor (default: estimated from the training "
        "episodes without events)",
    )
    g.add_argument(
        "--w-ext",
        type=positive_int,
        metavar="W",
        help="window of the relative extrema for candidates (default 25)",
    )
    g.add_argument(
        "--pruning",
        choices=("both", "extrema", "cluster", "none"),
        help="candidate pruning steps to use (default both)",
    )
    g.add_argument(
        "--metric",
        choices=("manhattan", "euclidean"),
        help="distance of the best-match distance (default manhattan)",
    )
    g.add_argument(
        "--minima-window",
        type=positive_float,
        metavar="F",
        help="relative-minimum window of detection as a fraction of len(s) (default 0.5)",
    )
    g.add_argument(
        "--method",
        type=method_arg,
        metavar="M",
        help="learner: 'default' (count-aware selection, one event per excursion, count "
        "cap) or 'paper' (the paper's method exactly); default: default",
    )
    g.add_argument(
        "--selection",
        choices=("gain", "count"),
        help="override the method's shapelet selection (information gain, or match "
        "counts among near-ties)",
    )
    g.add_argument(
        "--detection",
        choices=("minima", "excursion"),
        help="override the method's detection rule (relative minima, or one event per "
        "below-delta excursion)",
    )
    g.add_argument(
        "--count-cap",
        type=_on_off,
        metavar="on|off",
        help="override the method's per-series count cap",
    )
    g.add_argument(
        "--merge-window",
        type=nonnegative_float,
        metavar="F",
        help="gap the excursion rule bridges, as a fraction of len(s) (default 0.5)",
    )
    g.add_argument(
        "--n-jobs",
        type=_n_jobs,
        metavar="J",
        help="threads for learning (-1: all cores; default: the detector's)",
    )


def learning_params(args: argparse.Namespace) -> dict[str, Any]:
    """Return the detector parameters given on the command line (others omitted)."""
    out = {}
    for param in _OPTIONS.values():
        value = getattr(args, param, None)
        if value is not None:
            out[param] = value
    return out
