r"""Training-set scores of a learner: the ceiling of its model (docs/decisions/hard-ceiling.md).

For each scenario, data-set seed and parameter set: simulate the data set,
fit one detector on **all** its episodes (with ``supervision="timestamps"``
the episodes' event times go to ``fit``) and score it on the same episodes
(resubstitution: Alg. 7's matching, class-averaged precision and recall, as
``evaluate``).  A learner cannot be expected to score better on episodes it
has not seen than on those it was fitted on, so these numbers bound what
10-fold cross-validation of the same learner can reach on the data set.
Each row is appended as one JSON line to ``--out``; ``--table`` prints the
Markdown tables of a file.

Usage::

    PYTHONPATH=src python scripts/measure_ceiling.py --scenario hard --seeds 0 1 2 3 4 \
        --params method=default --params method=default,supervision=timestamps \
        --out ceiling.jsonl
    PYTHONPATH=src python scripts/measure_ceiling.py --table ceiling.jsonl
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from _jsonl import read_rows, timed_row
from measure_scenarios import _label, param_set

from mtshapelets import ShapeletEventDetector
from mtshapelets.evaluation import evaluate_detector
from mtshapelets.simulation import SCENARIOS, simulate_wiping


def measure(scenario: str, seed: int, params: dict) -> dict:
    """Fit on every episode of one simulated data set, score on the same episodes."""
    ds = simulate_wiping(460, seed=seed, scenario=scenario)
    det = ShapeletEventDetector(**params)
    times = {"events": ds.events} if params.get("supervision") == "timestamps" else {}
    det.fit(ds.series, ds.labels, **times)
    res = evaluate_detector(det, ds)
    classes = {c: [m.precision, m.recall] for c, m in res.classes.items()}
    return {
        "scenario": scenario,
        "seed": seed,
        "params": _label(params),
        "precision": res.average["precision"],
        "recall": res.average["recall"],
        "classes": classes,
        "fit_seconds": det.fit_seconds_,
    }


def _worst(row: dict) -> float:
    return min(v for pr in row["classes"].values() for v in pr if v is not None)


def table(rows: list[dict]) -> str:
    """Markdown: one line per row, then the means over seeds with the lowest class mean."""
    out = [
        "| scenario | params | seed | precision | recall | worst class | fit s |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        out.append(
            f"| {r['scenario']} | {r['params']} | {r['seed']} | {r['precision']:.3f} "
            f"| {r['recall']:.3f} | {_worst(r):.2f} | {r['fit_seconds']:.1f} |"
        )
    for key in dict.fromkeys((r["scenario"], r["params"]) for r in rows):
        sel = [r for r in rows if (r["scenario"], r["params"]) == key]
        labels = sorted({c for r in sel for c in r["classes"]})
        lows = []
        for i in (0, 1):  # the lowest per-class mean of precision, of recall
            means = [np.mean([r["classes"][c][i] for r in sel if c in r["classes"]
                              and r["classes"][c][i] is not None]) for c in labels]  # fmt: skip
            lows.append(min(means))
        seeds = ",".join(str(r["seed"]) for r in sel)
        out.append(
            f"| **{key[0]}** | {key[1]} | mean {seeds} "
            f"| **{np.mean([r['precision'] for r in sel]):.3f}** "
            f"| **{np.mean([r['recall'] for r in sel]):.3f}** "
            f"| min class {lows[0]:.2f} / {lows[1]:.2f} | |"
        )
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    """Measure, or print the tables of a file of measurements."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["hard"], choices=SCENARIOS)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    ap.add_argument(
        "--params",
        action="append",
        type=param_set,
        metavar="NAME=VALUE,...",
        help="a parameter set to fit (repeatable; default method=default)",
    )
    ap.add_argument("--out", type=Path)
    ap.add_argument("--table", type=Path)
    args = ap.parse_args(argv)
    if args.table is not None:
        print(table(read_rows(args.table)))
        return 0
    if args.out is None:
        ap.error("--out is needed to measure")
    for scenario in args.scenario:
        for seed in args.seeds:
            for params in args.params or [{"method": "default"}]:
                row = timed_row(args.out, measure, scenario, seed, params)
                print(
                    f"{scenario} seed {seed} {row['params']}: P {row['precision']:.3f} "
                    f"R {row['recall']:.3f} worst {_worst(row):.2f} ({row['seconds']:.0f} s)",
                    file=sys.stderr,
                    flush=True,
                )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
