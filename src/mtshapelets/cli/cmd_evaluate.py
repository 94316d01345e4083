"""``mtshapelets evaluate``: cross-validated event detection (Table I).

Prints the per-class table on stdout, one progress line per fold on stderr
(none with ``-q``), and with ``--json OUT`` writes the evaluation JSON of
``docs/formats.md`` (only when everything succeeded; the file appears whole
or not at all).  ``--compare`` cross-validates the paper's method and the
default learner on the same folds and prints them side by side in one table.
``--group-by group`` keeps the episodes of one recording (db.csv ``group``
column) in one fold (the default where the file has the column);
``--label-curve`` prints quality against the share of training episodes
with time stamps (``supervision="auto"``).  A warning on stderr says when
episodes of different folds share a run of identical samples.
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from typing import Any

from mtshapelets.cli._common import check_output_path
from mtshapelets.cli._params import (
    add_learning_arguments,
    folds_arg,
    fraction_arg,
    learning_params,
    nonnegative_int,
)
from mtshapelets.cli._progress import ProgressDisplay

HELP = "cross-validate event detection on a data set and print Table I"

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``evaluate``."""
    parser.add_argument("data", metavar="DATA", help="data set (db.csv) with event times")
    split = parser.add_mutually_exclusive_group()
    split.add_argument(
        "--folds",
        type=folds_arg,
        metavar="K",
        help="k-fold cross-validation over shuffled episodes (default 10)",
    )
    split.add_argument(
        "--train-fraction",
        type=fraction_arg,
        metavar="F",
        help="instead of folds: one split with this share of episodes for training",
    )
    parser.add_argument(
        "--seed",
        type=nonnegative_int,
        default=0,
        metavar="S",
        help="seed of the shuffle (default 0)",
    )
    parser.add_argument(
        "--min-class-episodes",
        type=nonnegative_int,
        default=3,
        metavar="N",
        help="with --train-fraction: each class is in at least N training episodes "
        "(or all of its episodes) (default 3; 0: plain random split)",
    )
    parser.add_argument(
        "--format",
        choices=("text", "markdown"),
        default="text",
        help="table format on stdout (default text)",
    )
    parser.add_argument(
        "--json", metavar="OUT", help="also write the results as JSON (see docs/formats.md) to OUT"
    )
    parser.add_argument(
        "--compare",
        action="store_true",
        help="cross-validate the paper's method and the default learner on the same folds "
        "and print one table of both (the other learning options apply to both)",
    )
    parser.add_argument(
        "--group-by",
        choices=("group", "episode"),
        help="group: every group (db.csv column group, one recording) in one fold, the "
        "default where the file has the column; episode: folds over episodes",
    )
    parser.add_argument(
        "--label-curve",
        nargs="?",
        const=",".join(f"{s:g}" for s in LABEL_SHARES),
        type=_shares_arg,
        metavar="SHARES",
        help="instead of Table I: precision and recall against the share of training "
        "episodes with time stamps, supervision=auto (default shares "
        + ",".join(f"{s:g}" for s in LABEL_SHARES)
        + ")",
    )
    add_learning_arguments(parser)


#: the shares of a label curve (mtshapelets.evaluation.curves.LABEL_SHARES, kept here so
#: that parsing the options imports no numpy)
LABEL_SHARES = (0.0, 0.1, 0.25, 0.5, 1.0)


def _shares_arg(text: str) -> tuple[float, ...]:
    """Parse ``0,0.25,1``: shares in 0..1."""
    try:
        shares = tuple(float(v) for v in text.split(","))
    except ValueError:
        shares = ()
    if not shares or not all(0.0 <= s <= 1.0 for s in shares):
        raise argparse.ArgumentTypeError(
            f"expected shares between 0 and 1 separated by commas, like 0,0.25,1; got {text!r}"
        )
    return shares


def _load_dataset(path: str) -> Any:
    from mtshapelets.io.dbcsv import load_db_csv

    return load_db_csv(path)


def _detector_factory() -> Any:
    from mtshapelets.detector import ShapeletEventDetector

    return ShapeletEventDetector


def run(args: argparse.Namespace) -> int:
    """Run ``evaluate``; return the exit status."""
    if args.compare and (args.method is not None or args.json is not None):
        flag = "--method" if args.method is not None else "--json"
        sys.stderr.write(
            f"mtshapelets evaluate: error: --compare runs both methods and prints one table; "
            f"leave out {flag} (or run evaluate once per --method)\n"
        )
        return 2
    if args.label_curve is not None and (args.compare or args.train_fraction is not None):
        flag = "--compare" if args.compare else "--train-fraction"
        sys.stderr.write(
            f"mtshapelets evaluate: error: --label-curve cross-validates with folds once per "
            f"share; leave out {flag}\n"
        )
        return 2
    if args.json is not None:
        check_output_path(args.json)  # fail before the long run, not after it
    with ProgressDisplay("evaluate: ", quiet=args.quiet) as display:
        return _evaluate(args, display.callback)


def _evaluate(args: argparse.Namespace, progress) -> int:
    from mtshapelets._atomic import atomic_open
    from mtshapelets.errors import DataError
    from mtshapelets.evaluation import FoldRunner, cross_validate

    dataset = _load_dataset(args.data)
    if progress:
        progress(f"{len(dataset)} episodes, classes {', '.join(dataset.classes) or '(none)'}")
    if args.group_by == "group" and dataset.groups is None:
        raise DataError(f"--group-by group: {args.data} has no group column")
    if args.group_by == "episode":
        dataset = dataset.with_groups(None)
    if dataset.groups is not None and progress:
        progress(f"{len(set(dataset.groups))} groups, each in one fold")

    def run_cv(params: dict[str, Any], note=progress) -> Any:
        return _warned(
            cross_validate,
            dataset,
            params,
            folds=args.folds,
            train_fraction=args.train_fraction,
            seed=args.seed,
            min_class_episodes=args.min_class_episodes,
            progress=note,
            runner=FoldRunner(detector_factory=_detector_factory()),
        )

    if args.label_curve is not None:
        from mtshapelets.evaluation.curves import label_curve

        curve = _warned(
            label_curve,
            dataset,
            learning_params(args),
            shares=args.label_curve,
            folds=args.folds,
            seed=args.seed,
            progress=progress,
            runner=FoldRunner(detector_factory=_detector_factory()),
        )
        sys.stdout.write(curve.table(args.format) + "\n")
        if args.json is not None:
            doc = json.dumps({"label_curve": curve.to_json_dict()}, indent=2, allow_nan=False)
            with atomic_open(args.json, "w", encoding="utf-8") as fh:
                fh.write(doc + "\n")
        return 0

    if args.compare:
        from mtshapelets.evaluation.tables import COMPARED, comparison_data

        results = []
        for method in COMPARED:
            note = (lambda m, tag=method: progress(f"{tag}: {m}")) if progress else None
            results.append((method, run_cv({**learning_params(args), "method": method}, note)))
        sys.stdout.write(comparison_data(results).format(args.format) + "\n")
        return 0
    result = run_cv(learning_params(args))
    sys.stdout.write(result.table(fmt=args.format) + "\n")
    sys.stdout.flush()
    if args.json is not None:
        doc = json.dumps(result.to_json_dict(), indent=2, allow_nan=False)
        with atomic_open(args.json, "w", encoding="utf-8") as fh:
            fh.write(doc + "\n")
        if progress:
            progress(f"wrote {args.json}")
    return 0


def _warned(run, *args: Any, **kwargs: Any) -> Any:
    """Call ``run``; print each shared-samples warning once on stderr, one line."""
    from mtshapelets.evaluation.splits import SharedSamplesWarning

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SharedSamplesWarning)
        out = run(*args, **kwargs)
    for msg in dict.fromkeys(str(w.message) for w in caught if w.category is SharedSamplesWarning):
        sys.stderr.write(f"mtshapelets evaluate: warning: {msg}\n")
    for w in caught:
        if w.category is not SharedSamplesWarning:
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    return out
