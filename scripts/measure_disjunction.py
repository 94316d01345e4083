r"""Measure more than one shapelet per class (``max_shapelets``, docs/decisions/disjunction.md).

For each scenario, data-set seed and supervision: simulate the data set, split
it into the 10 folds of ``cross_validate(ds, folds=10, seed=0)`` and, per
fold, fit the default learner once with ``max_shapelets=K`` (``--max``).  The
further shapelets are added greedily, so the model of every ``k <= K`` is the
fitted one with only the first ``k - 1`` further shapelets per class; each is
scored on the test episodes with its own count caps (computed from the
training episodes as ``fit`` does: the most union events of the class in one
training episode of the class; with time stamps the most labelled events,
which do not depend on ``k``).  Counts are summed over folds per class, as
``cross_validate`` does.  Each finished (scenario, seed, supervision) is one
JSON line of ``--out``; ``--table`` prints the Markdown tables of a file.

Usage::

    PYTHONPATH=src python scripts/measure_disjunction.py --scenario hard --seeds 0 1 2 3 4 \
        --max 3 --out disjunction.jsonl
    PYTHONPATH=src python scripts/measure_disjunction.py --table disjunction.jsonl
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from _jsonl import read_rows, timed_row

from mtshapelets import ShapeletEventDetector
from mtshapelets.evaluation.metrics import EvaluationResult, _score
from mtshapelets.evaluation.splits import kfold_indices
from mtshapelets.simulation import simulate_wiping


def _union_caps(det: ShapeletEventDetector, train) -> dict[str, int]:
    """Return the caps ``fit`` computes (presence): most events of a class in a training episode."""
    caps, saved = {}, det.count_caps_
    det.count_caps_ = {}
    try:
        found = [det.detect(s) for s in train.series]
    finally:
        det.count_caps_ = saved
    for c in det.classes_:
        n = [
            sum(e.label == c for e in evs)
            for evs, lab in zip(found, train.labels, strict=True)
            if c in lab
        ]
        caps[c] = max(1, max(n, default=1))
    return caps


def measure(scenario: str, seed: int, supervision: str, k_max: int, folds: int) -> dict:
    """One data set: summed counts per ``k``."""
    ds = simulate_wiping(460, seed=seed, scenario=scenario)
    parts: dict[int, list[EvaluationResult]] = {}
    fit_s, n_more = [], {}
    splits = list(kfold_indices(len(ds), 10, seed=0))[:folds]
    for train_idx, test_idx in splits:
        train, test = ds.subset(train_idx), ds.subset(test_idx)
        det = ShapeletEventDetector(n_jobs=1, supervision=supervision, max_shapelets=k_max)
        t0 = time.perf_counter()
        det.fit(train)
        fit_s.append(time.perf_counter() - t0)
        more, caps = dict(det.more_shapelets_), dict(det.count_caps_)
        for c, m in more.items():
            n_more[c] = n_more.get(c, 0) + len(m)
        for k in range(1, k_max + 1):
            det.more_shapelets_ = {c: m[: k - 1] for c, m in more.items() if m[: k - 1]}
            if supervision == "presence":
                det.count_caps_ = caps if k == k_max else _union_caps(det, train)
            parts.setdefault(k, []).append(_score(det, test))
        det.more_shapelets_, det.count_caps_ = more, caps
    out = {
        "scenario": scenario,
        "seed": seed,
        "supervision": supervision,
        "folds": len(splits),
        "variants": {},
        "further_shapelets": n_more,
        "fit_seconds": float(np.mean(fit_s)),
    }
    for k, evs in parts.items():
        ev = EvaluationResult.sum(evs)
        out["variants"][str(k)] = {
            "precision": ev.average["precision"],
            "recall": ev.average["recall"],
            "classes": {
                c: {"precision": m.precision, "recall": m.recall} for c, m in ev.classes.items()
            },
        }
    return out


def _mean(vals: list) -> float:
    vals = [v for v in vals if v is not None and v == v]
    return float(np.mean(vals)) if vals else float("nan")


def table(rows: list[dict]) -> str:
    """Markdown: per scenario, supervision and k, means (sd) over seeds and per-class minima."""
    lines = [
        "| scenario | supervision | max_shapelets | precision (sd) | recall (sd) | "
        "min class P | min class R | fit [s] | seeds |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    groups = dict.fromkeys((r["scenario"], r["supervision"]) for r in rows)
    for sc, sup in groups:
        sel = [r for r in rows if (r["scenario"], r["supervision"]) == (sc, sup)]
        for k in sel[0]["variants"]:
            vs = [r["variants"][k] for r in sel]
            p = np.array([v["precision"] for v in vs])
            q = np.array([v["recall"] for v in vs])
            classes = vs[0]["classes"]
            minp = min(_mean([v["classes"][c]["precision"] for v in vs]) for c in classes)
            minr = min(_mean([v["classes"][c]["recall"] for v in vs]) for c in classes)
            fit = np.mean([r["fit_seconds"] for r in sel])
            seeds = ",".join(str(r["seed"]) for r in sel)
            lines.append(
                f"| {sc} | {sup} | {k} | {p.mean():.3f} ({p.std():.3f}) | {q.mean():.3f} "
                f"({q.std():.3f}) | {minp:.3f} | {minr:.3f} | {fit:.1f} | {seeds} |"
            )
    return "\n".join(lines)


def per_class(rows: list[dict], scenario: str, supervision: str) -> str:
    """Markdown: per class, precision / recall of every k, mean over seeds."""
    sel = [r for r in rows if (r["scenario"], r["supervision"]) == (scenario, supervision)]
    ks = list(sel[0]["variants"])
    head = " | ".join(f"k={k} P | R" for k in ks)
    lines = [f"| class | {head} | further shapelets / fold |", "|---|" + "---|---|" * len(ks)]
    lines[-1] += "---|"
    for c in sorted(sel[0]["variants"][ks[0]]["classes"]):
        cells = []
        for k in ks:
            vs = [r["variants"][k]["classes"][c] for r in sel]
            cells += [f"{_mean([v[w] for v in vs]):.3f}" for w in ("precision", "recall")]
        more = np.mean([r["further_shapelets"].get(c, 0) / r["folds"] for r in sel])
        lines.append(f"| {c} | " + " | ".join(cells) + f" | {more:.1f} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the measurement or print the tables of a results file."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", nargs="+", default=["hard"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4])
    ap.add_argument("--supervision", nargs="+", default=["presence"])
    ap.add_argument("--max", type=int, default=3, help="largest max_shapelets measured")
    ap.add_argument("--folds", type=int, default=10, help="the first FOLDS of the 10 folds")
    ap.add_argument("--out", type=Path, default=Path("disjunction.jsonl"))
    ap.add_argument("--table", type=Path, default=None, help="print the tables of this file")
    args = ap.parse_args(argv)
    if args.table is not None:
        rows = read_rows(args.table)
        print(table(rows))
        for sc, sup in dict.fromkeys((r["scenario"], r["supervision"]) for r in rows):
            print(f"\nper class, {sc}, {sup}, mean over seeds:\n")
            print(per_class(rows, sc, sup))
        return 0
    for seed in args.seeds:
        for sc in args.scenario:
            for sup in args.supervision:
                row = timed_row(args.out, measure, sc, seed, sup, args.max, args.folds)
                print(f"{sc} {sup} seed {seed}: {row['seconds']:.0f} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
