r"""Score learners on simulated scenarios (docs/decisions/hard-scenario.md, default-pruning.md).

For each scenario, data-set seed and parameter set: simulate the data set,
run 10-fold cross-validation (``cross_validate(ds, params, folds=10,
seed=0)``; by default the paper's learner, ``{"method": "paper"}``), and
report the class-averaged precision and recall, the per-class scores and
the mean fit time.  ``--params`` (repeatable) gives the parameter sets, each
as ``name=value,...`` (numbers are read as numbers).  Results go to stdout
as a Markdown table and, with ``--json``, to a file (rewritten after every
row, so a stopped run keeps what it finished).

Usage::

    PYTHONPATH=src python scripts/measure_scenarios.py --scenario default hard \\
        --seeds 0 1 2 3 4 --json scenarios.json
    PYTHONPATH=src python scripts/measure_scenarios.py --scenario default --dims 6 --seeds 0
    PYTHONPATH=src python scripts/measure_scenarios.py --scenario hard --seeds 0 1 \\
        --params method=default --params method=default,d_max=0.3,w_ext=15
"""

from __future__ import annotations

import argparse
import json
import sys
import time

import numpy as np

from mtshapelets.evaluation import cross_validate
from mtshapelets.simulation import SCENARIOS, simulate_wiping


def param_set(text: str) -> dict:
    """Parse ``name=value,...`` into detector parameters (numbers as numbers).

    >>> param_set("method=default,d_max=0.3,w_ext=15")
    {'method': 'default', 'd_max': 0.3, 'w_ext': 15}
    """
    out: dict = {}
    for item in filter(None, text.split(",")):
        name, sep, value = item.partition("=")
        if not sep:
            raise argparse.ArgumentTypeError(f"not name=value: {item!r}")
        try:
            out[name.strip()] = json.loads(value)
        except json.JSONDecodeError:
            out[name.strip()] = value.strip()
    return out


def _label(params: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in params.items())


def measure(scenario: str, seed: int, episodes: int, dims: int, folds: int, params=None) -> dict:
    """One data set, one cross-validation: the numbers of one table row."""
    params = {"method": "paper"} if params is None else params
    t0 = time.perf_counter()
    ds = simulate_wiping(episodes, seed=seed, scenario=scenario, dims=dims)
    t_sim = time.perf_counter() - t0
    t0 = time.perf_counter()
    cv = cross_validate(ds, params, folds=folds, seed=0)
    t_cv = time.perf_counter() - t0
    classes = {
        lab: {"precision": m.precision, "recall": m.recall, "events": m.events}
        for lab, m in cv.classes.items()
    }
    sig = [f.sigma_min for f in cv.folds if f.sigma_min is not None]
    return {
        "scenario": scenario,
        "params": _label(params),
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


def _min_class(sel: list[dict], key: str) -> float:
    """Return the lowest per-class mean over the rows' seeds."""
    labels = sorted({lab for r in sel for lab in r["classes"]})
    means = []
    for lab in labels:
        vals = [r["classes"][lab][key] for r in sel if lab in r["classes"]]
        vals = [v for v in vals if v is not None]
        if vals:
            means.append(float(np.mean(vals)))
    return min(means) if means else float("nan")


def _summary(rows: list[dict]) -> str:
    lines = ["| scenario | dims | params | seed | precision | recall | fit [s] | sigma_min |",
             "|---|---|---|---|---|---|---|---|"]  # fmt: skip
    for r in rows:
        sig = "-" if r["sigma_min"] is None else f"{r['sigma_min'][0]:.3g}..{r['sigma_min'][1]:.3g}"
        lines.append(
            f"| {r['scenario']} | {r['dims']} | {r.get('params', 'method=paper')} | {r['seed']} | "
            f"{r['precision']:.3f} | {r['recall']:.3f} | {r['mean_fit_s']:.2f} | {sig} |"
        )
    keys = dict.fromkeys((r["scenario"], r["dims"], r.get("params", "method=paper")) for r in rows)
    for sc, dims, label in keys:
        sel = [r for r in rows if (r["scenario"], r["dims"], r.get("params", "method=paper"))
               == (sc, dims, label)]  # fmt: skip
        p = np.array([r["precision"] for r in sel])
        q = np.array([r["recall"] for r in sel])
        lines.append(
            f"| **{sc}** | {dims} | {label} | mean of {len(sel)} | **{p.mean():.3f}** "
            f"(sd {p.std():.3f}) | **{q.mean():.3f}** (sd {q.std():.3f}) | | min class "
            f"{_min_class(sel, 'precision'):.3f} / {_min_class(sel, 'recall'):.3f} |"
        )
    return "\n".join(lines)


def _per_class(rows: list[dict], scenario: str, params: str) -> str:
    sel = [r for r in rows if r["scenario"] == scenario and r.get("params") == params]
    if not sel:
        return ""
    labels = sorted(sel[0]["classes"])
    lines = [f"per class, {scenario}, {params}, mean over {len(sel)} seeds:", "",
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
    ap.add_argument(
        "--params",
        action="append",
        type=param_set,
        metavar="NAME=VALUE,...",
        help="a parameter set to cross-validate (repeatable; default method=paper)",
    )
    ap.add_argument("--json", help="also write every row (with per-class scores) here")
    ap.add_argument("--table", metavar="JSON", help="only print the tables of an earlier --json")
    args = ap.parse_args(argv)
    if args.table:
        with open(args.table) as fh:
            rows = json.load(fh)
        sys.stdout.write(_summary(rows) + "\n")
        return 0
    rows = []
    for sc in args.scenario:
        for seed in args.seeds:
            for params in args.params or [None]:
                r = measure(sc, seed, args.episodes, args.dims, args.folds, params)
                rows.append(r)
                sys.stderr.write(
                    f"{sc} dims={args.dims} seed={seed} {r['params']}: precision "
                    f"{r['precision']:.3f} recall {r['recall']:.3f} "
                    f"(fit {r['mean_fit_s']:.2f} s, cv {r['cv_s']:.0f} s)\n"
                )
                if args.json:
                    with open(args.json, "w") as fh:
                        json.dump(rows, fh, indent=1)
    sys.stdout.write(_summary(rows) + "\n")
    for sc in args.scenario:
        for label in dict.fromkeys(r["params"] for r in rows if r["scenario"] == sc):
            sys.stdout.write("\n" + _per_class(rows, sc, label) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
