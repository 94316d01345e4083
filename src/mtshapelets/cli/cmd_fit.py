"""``mtshapelets fit DATA -o MODEL.json``: learn a model from a db.csv file."""

from __future__ import annotations

import argparse
import sys

from mtshapelets.cli._common import check_output_path, load_dataset
from mtshapelets.cli._params import add_learning_arguments, learning_params
from mtshapelets.cli._progress import ProgressDisplay

HELP = "learn one shapelet per event class from a db.csv file and save the model as JSON"

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``fit``."""
    parser.add_argument("data", metavar="DATA", help="training data (db.csv format)")
    parser.add_argument(
        "-o",
        "--output",
        required=True,
        metavar="MODEL.json",
        help="where to write the fitted model",
    )
    add_learning_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Fit and save; print a one-line summary per class."""
    check_output_path(args.output)
    with ProgressDisplay(quiet=args.quiet) as display:
        return _fit(args, display.callback)


def _fit(args: argparse.Namespace, progress) -> int:
    from mtshapelets._bank import sigma_text
    from mtshapelets.detector import ShapeletEventDetector

    ds = load_dataset(args.data)
    if progress:
        progress(f"loaded {len(ds)} episodes, classes {', '.join(ds.classes)}")
    det = ShapeletEventDetector(**learning_params(args))
    det.fit(ds, progress=progress)  # the Dataset: labels, rate, names, event times (tune)
    det.save(args.output)
    for c in det.classes_:
        for k, s in enumerate((det.shapelets_[c], *det.more_shapelets_.get(c, ()))):
            dims = ",".join(ds.dim_names[d] for d in s.dims)
            name = c if k == 0 else f"  or ({k + 1})"  # a further shapelet of the class
            print(
                f"{name:20s} length {s.length:3d}  dims {dims:8s} delta {s.delta:.4f}  "
                f"IG {s.info_gain:.4f}"
            )
    for c in det.unlearned_classes_:
        print(f"{c:20s} not learned (its episodes are shorter than every candidate length)")
    sys.stderr.write(
        f"fitted {len(det.classes_)} classes from {det.n_candidates_} candidates in "
        f"{det.fit_seconds_:.2f} s (sigma_min {sigma_text(det.sigma_min_)}); wrote {args.output}\n"
    )
    return 0
