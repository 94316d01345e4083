r"""Score the paper's learner on simulated scenarios (docs/decisions/hard-scenario.md).

For each scenario and data-set seed: simulate the data set, run 10-fold
cross-validation of the paper's learner (:class:`~mtshapelets.ShapeletEventDetector`
with its defaults and ``method="paper"``: ``cross_validate(ds, {"method":
"paper"}, folds=10, seed=0)``), and report the
class-averaged precision and recall, the per-class scores and the mean fit
time.  Results go to stdout as a Markdown table and, with ``--json``, to a
file.

Usage::

    PYTHONPATH=src python scripts/measure_scenarios.py --scenario default hard \\
        --seeds 0 1 2 3 4 --json scenarios.json
    PYTHONPATH=src python scripts/measure_scenarios.py --scenario default --dims 6 --seeds 0
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from mtshapelets.evaluation import cross_validate
from mtshapelets.simulation import SCENARIOS, simulate_wiping


def measure(scenario: str, seed: int, episodes: int, dims: int, folds: int) -> dict:
    """One data set, one cross-validation: the numbers of one table row."""
    t0 = time.perf_counter()
    ds = simulate_wiping(episodes, seed=seed, scenario=scenario, dims=dims)
    t_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    cv = cross_validate(ds, {"method": "paper"}, folds=folds, seed=0)
    t_cv = time.perf_counter() - t0
    classes = {
        lab: {"precision": m.precision, "recall": m.recall, "events": m.events}
        for lab, m in cv.classes.items()
    }
    sig = [f.sigma_min for f in cv.folds if f.sigma_min is not None]
    return {
        "scenario": scenario,
        "seed": seed,
        "dims": dims,
        "episodes": episodes,
        "precision": cv.average["precision"],
        "recall": cv.average["recall"],
        "classes": classes,
        "mean_fit_s": cv.mean_fit_seconds,
        "candidates": cv.candidates,
        "sigma_min": [min(sig), max(sig)] if sig else None,
        "simulate_s": t_sim,
        "cv_s": t_cv,
    }


def _summary(rows: list[dict]) -> str:
    lines = ["| scenario | dims | seed | precision | recall | fit [s] | sigma_min |",
             "|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        sig = "-" if r["sigma_min"] is None else f"{r['sigma_min'][0]:.3g}..{r['sigma_min'][1]:.3g}"
        lines.append(
            f"| {r['scenario']} | {r['dims']} | {r['seed']} | {r['precision']:.3f} | "
            f"{r['recall']:.3f} | {r['mean_fit_s']:.2f} | {sig} |"
        )
    for sc in dict.fromkeys(r["scenario"] for r in rows):
        for dims in sorted({r["dims"] for r in rows if r["scenario"] == sc}):
            sel = [r for r in rows if r["scenario"] == sc and r["dims"] == dims]
            p = np.array([r["precision"] for r in sel])
            q = np.array([r["recall"] for r in sel])
            lines.append(
                f"| **{sc}** | {dims} | mean of {len(sel)} | **{p.mean():.3f}** "
                f"(sd {p.std():.3f}) | **{q.mean():.3f}** (sd {q.std():.3f}) | | |"
            )
    return "\n".join(lines)


def _per_class(rows: list[dict], scenario: str) -> str:
    sel = [r for r in rows if r["scenario"] == scenario]
    if not sel:
        return ""
    labels = sorted(sel[0]["classes"])
    lines = [f"per class, {scenario}, mean over {len(sel)} seeds:", "",
             "| class | precision | recall |", "|---|---|---|"]  # fmt: skip
    for lab in labels:
        p = [r["classes"][lab]["precision"] for r in sel if lab in r["classes"]]
        q = [r["classes"][lab]["recall"] for r in sel if lab in r["classes"]]
        p = [v for v in p if v is not None]
        q = [v for v in q if v is not None]
        lines.append(f"| {lab} | {np.mean(p):.3f} | {np.mean(q):.3f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the measurement; print the tables."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=list(SCENARIOS), choices=SCENARIOS)
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    ap.add_argument("--episodes", type=int, default=460)
    ap.add_argument("--dims", type=int, choices=(3, 6), default=3)
    ap.add_argument("--folds", type=int, default=10)
    ap.add_argument("--json", help="also write every row (with per-class scores) here")
    args = ap.parse_args(argv)
    rows = []
    for sc in args.scenario:
        for seed in args.seeds:
            r = measure(sc, seed, args.episodes, args.dims, args.folds)
            rows.append(r)
            sys.stderr.write(
                f"{sc} dims={args.dims} seed={seed}: precision {r['precision']:.3f} "
                f"recall {r['recall']:.3f} (fit {r['mean_fit_s']:.2f} s, cv {r['cv_s']:.0f} s)\n"
            )
            if args.json:
                with open(args.json, "w") as fh:
                    json.dump(rows, fh, indent=1)
    sys.stdout.write(_summary(rows) + "\n")
    for sc in args.scenario:
        sys.stdout.write("\n" + _per_class(rows, sc) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
