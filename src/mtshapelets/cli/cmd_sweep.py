"""``mtshapelets sweep DATA --param NAME=V1,V2,...``: parameter study (Fig. 6).

Every (grid point, fold) is an independent task, run on local worker
processes (``--backend loky``, default) or on a Dask cluster (``--backend
dask``: the scheduler at ``--scheduler``, or a ``LocalCluster`` started and
stopped here).  The same grid gives the same numbers on either backend.
Prints one row per grid point, writes ``DIR/sweep.json`` and the Fig. 6 plot
``DIR/sweep.png``; progress per task on stderr.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from mtshapelets.cli._common import load_dataset, write_json
from mtshapelets.cli._params import (
    add_learning_arguments,
    folds_arg,
    learning_params,
    nonnegative_int,
    positive_int,
)
from mtshapelets.cli._progress import ProgressDisplay

HELP = "cross-validate a grid of learning parameters (in parallel, locally or on Dask)"

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True


def _param(text: str):
    from mtshapelets.sweep import parse_param

    try:
        return parse_param(text)
    except ValueError as exc:
        raise argparse.ArgumentTypeError(str(exc)) from None


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``sweep``."""
    parser.add_argument("data", metavar="DATA", help="data set (db.csv) with event times")
    parser.add_argument(
        "--param",
        type=_param,
        action="append",
        required=True,
        metavar="NAME=V1,V2,...",
        help="a parameter and its values, e.g. d_max=0.3,0.5,0.7 (repeatable; "
        "names: sl_max, n_lengths or N_max, d_max, sigma_min, w_ext, pruning, "
        "metric, minima_window)",
    )
    parser.add_argument(
        "--design",
        choices=("grid", "one-at-a-time"),
        default="grid",
        help="grid: every combination (default); one-at-a-time: each "
        "parameter varied alone, the others at the learning options (Fig. 6)",
    )
    parser.add_argument(
        "--folds",
        type=folds_arg,
        default=10,
        metavar="K",
        help="folds of the cross-validation (default 10)",
    )
    parser.add_argument(
        "--seed", type=nonnegative_int, default=0, metavar="S", help="seed of the split (default 0)"
    )
    parser.add_argument(
        "--backend",
        choices=("loky", "dask"),
        default="loky",
        help="where the tasks run: local processes (default) or Dask",
    )
    parser.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="with --backend dask: a running scheduler, e.g. tcp://host:8786 "
        "(default: start a LocalCluster)",
    )
    parser.add_argument(
        "--workers",
        type=positive_int,
        metavar="N",
        help="parallel workers (loky default: one per core; LocalCluster "
        "default 2; 1 with loky: run here, one task after another)",
    )
    parser.add_argument(
        "--out",
        default="sweep-output",
        metavar="DIR",
        help="where to write sweep.json and sweep.png (default sweep-output)",
    )
    add_learning_arguments(parser)


def run(args: argparse.Namespace) -> int:
    """Run the sweep; print the table, write JSON and the plot."""
    if args.scheduler is not None and args.backend != "dask":
        raise ValueError("--scheduler needs --backend dask")
    grid: dict[str, list] = {}
    for name, values in args.param:
        if name in grid:
            raise ValueError(f"--param {name} is given twice")
        grid[name] = values
    base = learning_params(args)
    if args.design == "grid":
        both = sorted(set(base) & set(grid))
        if both:
            raise ValueError(
                f"{', '.join(both)} is both swept (--param) and fixed (learning option)"
            )
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"--out is not a directory: {out}")
    with ProgressDisplay(quiet=args.quiet) as display:
        return _sweep(args, grid, base, out, display.callback)


def _sweep(args: argparse.Namespace, grid: dict, base: dict, out: Path, progress) -> int:
    from mtshapelets.sweep import SweepRunner, sweep

    dataset = load_dataset(args.data)
    if progress:
        progress(f"loaded {len(dataset)} episodes from {args.data}")
    result = sweep(
        dataset,
        grid,
        base_params=base,
        design=args.design,
        folds=args.folds,
        seed=args.seed,
        progress=progress,
        runner=SweepRunner(backend=args.backend, n_workers=args.workers, scheduler=args.scheduler),
    )
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "sweep.json", result.to_json_dict())
    from mtshapelets.report import publish

    publish(out / "sweep.json")
    plot = out / "sweep.png"
    from mtshapelets.plotting import plot_parameter_influence

    plot_parameter_influence(result, path=plot)
    sys.stdout.write(result.table() + "\n")
    sys.stdout.write(f"wrote {out / 'sweep.json'} and {plot}\n")
    return 0
