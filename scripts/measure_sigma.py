r"""Score the paper's learner with the old and the per-channel σ_min estimate.

docs/decisions/sigma-min-per-channel.md.  For each scenario, data-set seed and
estimate: simulate the data set, run 10-fold cross-validation of
:class:`~mtshapelets.ShapeletEventDetector` with its defaults and
``sigma_min`` = ``None`` (the old estimate: the largest window std of the
free-space episodes) or ``"per-channel"`` (the median over those episodes
of each episode's largest window std, per channel), and report the
class-averaged precision and recall, the worst class and the estimates.
One JSON line per row is appended to ``--out`` as soon as it is measured.

Usage::

    PYTHONPATH=src python scripts/measure_sigma.py --scenario default hard --seeds 0 1 2 \\
        --out sigma.jsonl
    PYTHONPATH=src python scripts/measure_sigma.py --scenario hard --dims 6 --seeds 0 \\
        --out sigma.jsonl
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from _jsonl import append_row

from mtshapelets.evaluation import cross_validate
from mtshapelets.simulation import simulate_wiping

ESTIMATES = {"old": None, "per-channel": "per-channel"}


def measure(ds, scenario: str, seed: int, dims: int, estimate: str, folds: int) -> dict:
    """One cross-validation: the numbers of one table row."""
    t0 = time.perf_counter()
    params = {} if ESTIMATES[estimate] is None else {"sigma_min": ESTIMATES[estimate]}
    cv = cross_validate(ds, params, folds=folds, seed=0)
    sig = np.array([np.atleast_1d(f.sigma_min) for f in cv.folds])
    classes = {lab: {"precision": m.precision, "recall": m.recall} for lab, m in cv.classes.items()}
    return {
        "scenario": scenario,
        "seed": seed,
        "dims": dims,
        "estimate": estimate,
        "precision": cv.average["precision"],
        "recall": cv.average["recall"],
        "min_precision": min(c["precision"] for c in classes.values()),
        "min_recall": min(c["recall"] for c in classes.values()),
        "classes": classes,
        "sigma_min_lo": sig.min(axis=0).tolist(),
        "sigma_min_hi": sig.max(axis=0).tolist(),
        "mean_fit_s": cv.mean_fit_seconds,
        "candidates": cv.candidates,
        "cv_s": time.perf_counter() - t0,
    }


def main() -> None:
    """Measure every (scenario, seed, estimate) and append JSON lines."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["default", "hard"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--dims", type=int, default=3)
    ap.add_argument("--episodes", type=int, default=460)
    ap.add_argument("--folds", type=int, default=10)
    ap.add_argument("--estimates", nargs="+", default=list(ESTIMATES))
    ap.add_argument("--out", default="sigma.jsonl")
    args = ap.parse_args()
    for scenario in args.scenario:
        for seed in args.seeds:
            ds = simulate_wiping(args.episodes, seed=seed, scenario=scenario, dims=args.dims)
            for estimate in args.estimates:
                row = measure(ds, scenario, seed, args.dims, estimate, args.folds)
                append_row(args.out, row)
                print(
                    f"{scenario} d{args.dims} seed {seed} {estimate:12s} "
                    f"P {row['precision']:.3f} R {row['recall']:.3f} "
                    f"min P {row['min_precision']:.2f} min R {row['min_recall']:.2f} "
                    f"sigma {np.round(row['sigma_min_lo'], 3).tolist()}.."
                    f"{np.round(row['sigma_min_hi'], 3).tolist()} "
                    f"fit {row['mean_fit_s']:.2f} s cand {row['candidates']:.0f} "
                    f"cv {row['cv_s']:.0f} s",
                    flush=True,
                )


if __name__ == "__main__":
    main()
