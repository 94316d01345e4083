r"""Measure what labels buy (issue 23, docs/decisions/mixed-supervision.md).

Two measurements, each row one (scenario, data-set seed, variant) run of
``cross_validate(simulate_wiping(460, seed, scenario), params, folds=10,
seed=0)`` with the default learner, appended as one JSON line to ``--out``:

* ``--shares``: mixed supervision, ``supervision="auto"`` with the event times
  of a share of each training fold only (``cross_validate(..., stamped=share)``,
  drawn per fold); variant ``fill`` (the extrema candidates of the episodes
  without times join those at the labelled times; near-ties and ``delta``
  scored by place where times are known, by count elsewhere),
  ``stamped-only`` (candidates at the labelled times alone) or ``place``
  (as ``fill``, but near-ties and ``delta`` scored on the episodes with
  known times alone).
* ``--counts``: label multisets, every episode labelled with how often each
  class occurred and no times (``supervision="presence"``); variant
  ``counts`` (the count cap from the counts, ``selection="gain"``) or
  ``counts+count`` (also ``selection="count"``, scored by the counts: the
  default learner's choice where counts are present).  The presence-only baseline
  is the ``--shares 0`` row.

``--table`` prints the Markdown tables of a file.

Usage::

    PYTHONPATH=src python scripts/measure_labels.py --scenario hard --seeds 0 1 2 3 4 \
        --shares 0 0.25 1 --out labels.jsonl
    PYTHONPATH=src python scripts/measure_labels.py --scenario hard --seeds 0 1 2 3 4 \
        --counts counts counts+count --out labels.jsonl
    PYTHONPATH=src python scripts/measure_labels.py --table labels.jsonl
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
import time
from pathlib import Path

import numpy as np
from _jsonl import append_row, read_rows

from mtshapelets.dataset import Dataset, Episode
from mtshapelets.evaluation import cross_validate
from mtshapelets.learning import timestamps
from mtshapelets.simulation import simulate_wiping

SHARE_VARIANTS = ("fill", "fill-strict", "stamped-only", "place", "cap", "hybrid")
COUNT_VARIANTS = ("counts", "counts+count")


def with_counts(ds: Dataset) -> Dataset:
    """Every episode labelled with how often each class occurred (its times kept to score)."""
    eps = [
        Episode(
            ep.series,
            labels={c: len(ep.events[c]) for c in ep.labels},
            events=ep.events,
            times=ep.times,
            name=ep.name,
        )
        for ep in ds
    ]
    return Dataset(eps, dim_names=ds.dim_names, rate=ds.rate)


def _row(cv, **what) -> dict:
    classes = {c: [m.precision, m.recall] for c, m in cv.classes.items()}
    return {
        **what,
        "precision": cv.average["precision"],
        "recall": cv.average["recall"],
        "classes": classes,
        "mean_fit_seconds": cv.mean_fit_seconds,
    }


def run_share(scenario: str, seed: int, share: float, variant: str) -> dict:
    """One mixed-supervision run."""
    ds = simulate_wiping(460, seed=seed, scenario=scenario)
    counted = timestamps.counted
    change = {
        "fill-strict": {"extra_free": False},
        "stamped-only": {"fill": False, "extra_free": False},
        "place": {"by_count": False, "extra_free": False},
        "cap": {"place": False},
        "hybrid": {"min_timed": 20, "extra_free": False},
    }.get(variant)
    if change is not None:

        def changed(*args, **kwargs):
            return dataclasses.replace(counted(*args, **kwargs), **change)

        timestamps.counted = changed  # type: ignore[assignment]
    try:
        cv = cross_validate(ds, {"supervision": "auto"}, folds=10, seed=0, stamped=share)
    finally:
        timestamps.counted = counted  # type: ignore[assignment]
    return _row(cv, scenario=scenario, seed=seed, what="share", share=share, variant=variant)


def run_counts(scenario: str, seed: int, variant: str) -> dict:
    """One label-multiset run."""
    ds = with_counts(simulate_wiping(460, seed=seed, scenario=scenario))
    params = {"selection": "count" if variant == "counts+count" else "gain"}
    cv = cross_validate(ds, params, folds=10, seed=0)
    return _row(cv, scenario=scenario, seed=seed, what="counts", variant=variant)


def _mean(rows: list[dict], key: str) -> float:
    return float(np.mean([r[key] for r in rows]))


def _table(path: Path) -> str:
    rows = read_rows(path)
    out = [
        "| scenario | labels | variant | seeds | precision | recall | fit s |",
        "|---|---|---|---|---|---|---|",
    ]
    keys = dict.fromkeys((r["scenario"], r["what"], r.get("share"), r["variant"]) for r in rows)
    for key in sorted(keys, key=lambda k: (k[0], k[1], k[2] or 0, k[3])):
        sc, what, share, variant = key
        got = [r for r in rows if (r["scenario"], r["what"], r.get("share"), r["variant"]) == key]
        seeds = ",".join(str(r["seed"]) for r in sorted(got, key=lambda r: r["seed"]))
        labels = f"{share:.0%} stamped" if what == "share" else "counts"
        out.append(
            f"| {sc} | {labels} | {variant} | {seeds} | {_mean(got, 'precision'):.3f} "
            f"| {_mean(got, 'recall'):.3f} | {_mean(got, 'mean_fit_seconds'):.1f} |"
        )
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Measure, or print the table of a file of measurements."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["hard"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    ap.add_argument("--shares", nargs="+", type=float, default=[])
    ap.add_argument("--variant", default="fill", choices=SHARE_VARIANTS)
    ap.add_argument("--counts", nargs="+", default=[], choices=COUNT_VARIANTS)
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
            runs = [(run_share, (scenario, seed, s, args.variant)) for s in args.shares]
            runs += [(run_counts, (scenario, seed, v)) for v in args.counts]
            for fn, fargs in runs:
                t0 = time.perf_counter()
                row = fn(*fargs)
                row["wall_seconds"] = time.perf_counter() - t0
                append_row(args.out, row)
                print(
                    f"{fargs}: P {row['precision']:.3f} R {row['recall']:.3f} "
                    f"({row['wall_seconds']:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
