r"""Measure time-stamp supervision (docs/decisions/timestamp-supervision.md).

For each scenario and data-set seed: simulate the data set and run
``cross_validate(ds, params, folds=10, seed=0)`` with the default learner
under ``supervision="presence"`` and ``supervision="timestamps"`` (the
training folds' event times go to ``fit``; the test folds are scored as
always).  Each finished (scenario, seed, supervision) is appended as one JSON
line to ``--out``: class-averaged precision and recall, per-class figures and
the mean fit time; ``--table`` prints the Markdown table of a file.

Usage::

    PYTHONPATH=src python scripts/measure_supervision.py --scenario hard \
        --seeds 0 1 2 --out supervision.jsonl
    PYTHONPATH=src python scripts/measure_supervision.py --table supervision.jsonl
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from _jsonl import append_row, read_rows

from mtshapelets.evaluation import cross_validate
from mtshapelets.learning import timestamps
from mtshapelets.simulation import simulate_wiping

#: what is measured: the two supervisions, and ``timestamps+extrema``: time-stamp
#: supervision with the extrema candidates kept beside those at the labelled times
SUPERVISION = ("presence", "timestamps", "timestamps+extrema")


def _run(scenario: str, seed: int, supervision: str) -> dict:
    ds = simulate_wiping(460, seed=seed, scenario=scenario)
    t0 = time.perf_counter()
    build = timestamps.Stamps.build
    if supervision == "timestamps+extrema":

        def both(cls, events, classes):
            return dataclasses.replace(build(events, classes), extrema=True)

        timestamps.Stamps.build = classmethod(both)  # type: ignore[method-assign]
    try:
        sup = supervision.removesuffix("+extrema")
        cv = cross_validate(ds, {"supervision": sup}, folds=10, seed=0)
    finally:
        timestamps.Stamps.build = build  # type: ignore[method-assign]
    avg = cv.average
    classes = {c: [m.precision, m.recall] for c, m in cv.classes.items()}
    worst = min(min(v for v in pr if v is not None) for pr in classes.values())
    return {
        "scenario": scenario,
        "seed": seed,
        "supervision": supervision,
        "precision": avg["precision"],
        "recall": avg["recall"],
        "worst_class": worst,
        "classes": classes,
        "mean_fit_seconds": cv.mean_fit_seconds,
        "wall_seconds": time.perf_counter() - t0,
    }


def _table(path: Path) -> str:
    rows = read_rows(path)
    out = [
        "| scenario | seed | supervision | precision | recall | worst class | fit s |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['scenario']} | {r['seed']} | {r['supervision']} | {r['precision']:.3f} "
            f"| {r['recall']:.3f} | {r['worst_class']:.2f} | {r['mean_fit_seconds']:.1f} |"
        )
    for scenario in dict.fromkeys(r["scenario"] for r in rows):
        for sup in SUPERVISION:
            got = [r for r in rows if r["scenario"] == scenario and r["supervision"] == sup]
            if got:
                p = np.mean([r["precision"] for r in got])
                rc = np.mean([r["recall"] for r in got])
                seeds = ",".join(str(r["seed"]) for r in got)
                out.append(f"| {scenario} | mean {seeds} | {sup} | {p:.3f} | {rc:.3f} | | |")
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Measure, or print the table of a file of measurements."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["hard"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--supervision", nargs="+", default=list(SUPERVISION), choices=SUPERVISION)
    ap.add_argument("--out", type=Path)
    ap.add_argument("--table", type=Path)
    args = ap.parse_args(argv)
    if args.table is not None:
        print(_table(args.table))
        return 0
    if args.out is None:
        ap.error("--out is needed to measure")
    for scenario in args.scenario:
        for seed in args.seeds:
            for sup in args.supervision:
                row = _run(scenario, seed, sup)
                append_row(args.out, row)
                print(
                    f"{scenario} seed {seed} {sup}: P {row['precision']:.3f} "
                    f"R {row['recall']:.3f} worst {row['worst_class']:.2f} "
                    f"({row['wall_seconds']:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
