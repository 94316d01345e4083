"""``mtshapelets demo --out DIR``: the main job on the built-in data set.

Simulates the default wiping data set (:func:`mtshapelets.simulate_wiping`,
460 episodes), cross-validates event detection with the paper's Table I
parameters (10 folds), prints Table I, and writes the report
(:func:`mtshapelets.report.build_report`) with every figure and, by default,
a reduced Table II (the 10 % split with the two clustering rows, the ones
that take seconds, not minutes; ``--table2 all`` runs the seven rows the
paper could run, ``full`` all eight).  On a data set too small for a split
the rows of that split are shown as not run, with the reason.  Ends by
printing where ``index.html`` is.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from mtshapelets.cli._common import command_line
from mtshapelets.cli._params import folds_arg, nonnegative_int, positive_int
from mtshapelets.cli._progress import ProgressDisplay

HELP = "simulate the default data set, cross-validate, print Table I, write the report"

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True

#: The paper's Table I parameters (its caption).
TABLE1_PARAMS = {"d_max": 0.5, "sigma_min": 0.325, "w_ext": 25, "n_lengths": 3, "sl_max": 50}

#: The demo reproduces the paper: every fit runs the paper's method.
PAPER = {"method": "paper"}

#: Table II variants: (fractions, pruning modes, full).
TABLE2_CHOICES = {
    "off": None,
    "quick": ((0.1,), ("cluster", "both"), False),
    "all": ((0.1, 0.9), ("none", "extrema", "cluster", "both"), False),
    "full": ((0.1, 0.9), ("none", "extrema", "cluster", "both"), True),
}


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``demo``."""
    parser.add_argument(
        "--out",
        default="demo-output",
        metavar="DIR",
        help="output directory of the report (default demo-output)",
    )
    parser.add_argument(
        "--episodes",
        type=positive_int,
        default=460,
        metavar="N",
        help="episodes to simulate (default 460, the paper's data set size)",
    )
    parser.add_argument(
        "--seed",
        type=nonnegative_int,
        default=0,
        metavar="S",
        help="seed of the simulation and the splits (default 0)",
    )
    parser.add_argument(
        "--folds",
        type=folds_arg,
        default=10,
        metavar="K",
        help="folds of the cross-validation (default 10)",
    )
    parser.add_argument(
        "--table2",
        choices=tuple(TABLE2_CHOICES),
        default="quick",
        help="Table II: quick (default: 10%% split, the two clustering rows), "
        "all (the seven rows that finish; the no-clustering rows take "
        "minutes to hours), full (all eight), off",
    )


def run(args: argparse.Namespace) -> int:
    """Run the demo; print Table I and the path of the report."""
    with ProgressDisplay(quiet=args.quiet) as display:
        return _run(args, display.callback)


def _run(args: argparse.Namespace, progress) -> int:
    from mtshapelets.evaluation import cross_validate
    from mtshapelets.evaluation.table2 import TABLE2_PARAMS
    from mtshapelets.report import build_report
    from mtshapelets.simulation import simulate_wiping

    t_start = time.perf_counter()
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"--out is not a directory: {out}")
    if progress:
        progress(f"simulating {args.episodes} wiping episodes (seed {args.seed})")
    step = max(1, args.episodes // 10)

    def sim_progress(done: int, total: int) -> None:
        if progress and (done % step == 0 or done == total):
            progress(f"simulated {done}/{total} recordings")

    dataset = simulate_wiping(n_episodes=args.episodes, seed=args.seed, progress=sim_progress)
    t_sim = time.perf_counter() - t_start
    if progress:
        progress(
            f"{len(dataset)} episodes, {dataset.duration_s / 60:.1f} min, classes "
            f"{', '.join(dataset.classes)}"
        )
        progress(f"Table I: {args.folds}-fold cross-validation with the paper's parameters")
    table1 = {**TABLE1_PARAMS, **PAPER}
    cv = cross_validate(dataset, table1, folds=args.folds, seed=args.seed, progress=progress)
    sys.stdout.write(cv.table() + "\n")
    sys.stdout.flush()
    choice = TABLE2_CHOICES[args.table2]
    fractions, modes, full = choice if choice is not None else ((), (), False)
    note = ""
    if args.table2 == "quick":
        note = (
            "Reduced Table II of the demo: only the 10 % training split and the rows with "
            "clustering (the others take minutes to hours; run `mtshapelets demo --table2 "
            "all` or `mtshapelets report DATA --table2` for the seven rows, `--full` for "
            "all eight). "
        )
    if choice is not None:
        note += "Parameters of the paper's Table II."
    intro = [
        f"Demo on the built-in simulator: simulate_wiping(n_episodes={args.episodes}, "
        f"seed={args.seed}); simulated in {t_sim:.0f} s.",
        f"Table I and the figures use the paper's Table I parameters: {_fmt(TABLE1_PARAMS)}.",
    ]
    rep = build_report(
        dataset,
        out,
        params=table1,
        folds=args.folds,
        seed=args.seed,
        cv=cv,
        table2=choice is not None,
        full=full,
        table2_params={**TABLE2_PARAMS, **PAPER},
        table2_fractions=fractions,
        table2_modes=modes,
        table2_note=note,
        title="mtshapelets demo: contact events in simulated wiping",
        intro=intro,
        command=command_line(args),
        progress=progress,
    )
    if rep.table2:
        from mtshapelets.evaluation.tables import pruning_table

        sys.stdout.write("\n" + pruning_table(rep.table2, "text") + "\n")
    total = time.perf_counter() - t_start
    sys.stdout.write(f"\nreport: {rep.html.resolve()}  ({total:.0f} s in all)\n")
    return 0


def _fmt(params: dict) -> str:
    return ", ".join(f"{k}={v}" for k, v in params.items())
