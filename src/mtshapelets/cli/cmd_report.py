"""``mtshapelets report DATA --out DIR``: what was learned, as HTML and Markdown.

Writes ``DIR/index.html`` (self-contained: images embedded, opens offline),
``DIR/report.md`` (referencing ``DIR/figures/*.png``), ``DIR/results.json``
and ``DIR/model.json``: the data-set summary, Table I from k-fold
cross-validation, with ``--table2`` the pruning comparison of Table II, and
the figures (Fig. 3-5, Fig. 6 with ``--sweep``), with ``--compare`` the paper's
method and the default learner side by side, and the provenance (version,
command line, SHA-256 of DATA, parameters, date).  A Table II row that cannot
run on DATA (a training split too small for every class) is shown as not run,
with the reason; the report is written all the same.  Progress on stderr.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from mtshapelets.cli._common import command_line, load_dataset
from mtshapelets.cli._params import (
    add_learning_arguments,
    folds_arg,
    learning_params,
    nonnegative_int,
)
from mtshapelets.cli._progress import ProgressDisplay

HELP = "write an HTML/Markdown report: data summary, Table I, Table II, figures"

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``report``."""
    parser.add_argument("data", metavar="DATA", help="data set (db.csv) with event times")
    parser.add_argument("--out", required=True, metavar="DIR", help="output directory")
    parser.add_argument(
        "--folds",
        type=folds_arg,
        default=10,
        metavar="K",
        help="folds of the cross-validation of Table I (default 10)",
    )
    parser.add_argument(
        "--seed",
        type=nonnegative_int,
        default=0,
        metavar="S",
        help="seed of the splits (default 0)",
    )
    parser.add_argument(
        "--table2",
        action="store_true",
        help="add Table II: the four pruning combinations at 10%% and 90%% "
        "training (slow: the rows without clustering take minutes to hours)",
    )
    parser.add_argument(
        "--compare",
        action="store_true",
        help="add a table of the paper's method and the default learner side by side, "
        "cross-validated on the folds of Table I (the other learning options apply to both)",
    )
    parser.add_argument(
        "--full",
        action="store_true",
        help="with --table2: also the no-pruning row at 90%% training "
        "(every window is a candidate; hours)",
    )
    parser.add_argument(
        "--model",
        metavar="MODEL.json",
        help="show this fitted model in the figures instead of fitting one on all episodes",
    )
    parser.add_argument(
        "--sweep", metavar="SWEEP.json", help="add Fig. 6 from a 'mtshapelets sweep' result"
    )
    parser.add_argument(
        "--label-curve",
        action="store_true",
        help="add precision and recall against the share of training episodes with time "
        "stamps (supervision=auto on the folds of Table I, 0/10/25/50/100%%: five more "
        "cross-validations)",
    )
    parser.add_argument("--title", default="mtshapelets report", help="title of the report")
    add_learning_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Build the report; print where it is."""
    if args.full and not args.table2:
        raise ValueError("--full needs --table2")
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"--out is not a directory: {out}")
    model = None
    if args.model is not None:
        from mtshapelets.detector import ShapeletEventDetector

        model = ShapeletEventDetector.load(args.model)
    sweep = None
    if args.sweep is not None:
        with open(args.sweep, encoding="utf-8") as fh:
            try:
                sweep = json.load(fh)
            except json.JSONDecodeError as exc:
                raise ValueError(f"{args.sweep}: not valid JSON ({exc})") from None
        if not isinstance(sweep, dict) or "grid" not in sweep or "points" not in sweep:
            raise ValueError(f"{args.sweep}: not a sweep result (written by 'mtshapelets sweep')")
    with ProgressDisplay(quiet=args.quiet) as display:
        return _build(args, out, model, sweep, display.callback)


def _build(args: argparse.Namespace, out: Path, model, sweep, progress) -> int:
    from mtshapelets.report import build_report

    dataset = load_dataset(args.data)
    if model is not None and model.n_dims_ != dataset.n_dims:
        raise ValueError(
            f"{args.data} has {dataset.n_dims} dimensions, the model was fitted on {model.n_dims_}"
        )
    if progress:
        progress(f"loaded {len(dataset)} episodes from {args.data}")
    rep = build_report(
        dataset,
        out,
        params=learning_params(args),
        folds=args.folds,
        seed=args.seed,
        model=model,
        table2=args.table2,
        compare=args.compare,
        full=args.full,
        sweep=sweep,
        label_curve=args.label_curve,
        title=args.title,
        intro=[f"Data: {args.data}."],
        command=command_line(args),
        data_path=args.data,
        progress=progress,
    )
    sys.stdout.write(rep.cv.table() + "\n")
    sys.stdout.write(f"report: {rep.html.resolve()}\n")
    return 0
