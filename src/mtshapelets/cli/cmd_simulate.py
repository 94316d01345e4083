"""``mtshapelets simulate OUT.csv``: write the built-in simulated data set."""

from __future__ import annotations

import argparse
import sys

from mtshapelets.cli._params import nonnegative_int, positive_int

HELP = "simulate robot wiping episodes with labelled contact events and write them as db.csv"

#: reports progress on stderr: the command line gives it ``-q/--quiet``
PROGRESS = True


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Declare the options of ``simulate``."""
    parser.add_argument("output", metavar="OUT.csv", help="where to write the data set (db.csv)")
    parser.add_argument(
        "--episodes",
        type=positive_int,
        default=460,
        metavar="N",
        help="number of episodes (default 460: the composition of the paper's Table I)",
    )
    parser.add_argument(
        "--seed", type=nonnegative_int, default=0, metavar="S", help="random seed (default 0)"
    )
    parser.add_argument(
        "--scenario",
        default="default",
        metavar="NAME",
        help="built-in scenario: default (the paper's lab) or hard (as hard as real "
        "recordings: uneven speed, drift and vibration, stick-slip, tilted tables, repeated "
        "events, unlabelled contact pieces)",
    )
    parser.add_argument(
        "--dims",
        type=int,
        choices=(3, 6),
        default=3,
        help="3: forces (x, y, z); 6: the wrench (fx, fy, fz, tx, ty, tz), torques in N m",
    )
    parser.add_argument(
        "--gallery",
        metavar="PNG",
        help="also write a figure with one episode per event class (needs matplotlib)",
    )


def run(args: argparse.Namespace) -> int:
    """Simulate, write the file, print a one-line summary per class."""
    from mtshapelets.cli._common import check_output_path
    from mtshapelets.io.dbcsv import save_db_csv
    from mtshapelets.simulation import preset, simulate_wiping

    scenario = preset(args.scenario)  # an unknown name: one line, exit 2
    check_output_path(args.output)
    if args.gallery:
        check_output_path(args.gallery)

    def progress(done: int, total: int) -> None:
        if not args.quiet and (done == total or done % 50 == 0):
            sys.stderr.write(f"simulated {done}/{total} recordings\n")
            sys.stderr.flush()

    ds = simulate_wiping(
        n_episodes=args.episodes,
        seed=args.seed,
        scenario=scenario,
        dims=args.dims,
        progress=progress,
    )
    save_db_csv(ds, args.output)
    if args.gallery:
        from mtshapelets.plotting._episodes import plot_episode_gallery

        plot_episode_gallery(ds, args.gallery)
    empty = sum(1 for lab in ds.labels if not lab)
    print(
        f"wrote {len(ds)} episodes ({ds.duration_s / 60:.1f} min at {ds.rate:g} Hz, "
        f"{empty} without events) to {args.output}"
    )
    if args.scenario != "default" or args.dims != 3:
        print(f"  scenario {args.scenario}, dimensions {', '.join(ds.dim_names)}")
    for label, count in ds.event_counts().items():
        print(f"  {label:20s} {count:4d}")
    return 0
