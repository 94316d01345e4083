r"""Detection variants on the default learner's fitted shapelets (docs/decisions/hard-ceiling.md).

Per fold of ``kfold_indices(460, 10, seed=0)`` the default learner is fitted
as ``cross_validate`` fits it; its shapelets are then detected two ways on
the test fold: as fitted (``base``), and with a variant (``variant``):

* ``--scales a,b,...``: uniform-scaling matching. Each class's shapelet is
  resampled (linear interpolation) to ``round(a * len(s))`` samples for
  every factor ``a``; the profile at a window centre is the smallest of the
  versions' distances there; ``delta`` is trained again by Alg. 3 on the
  training episodes' best matches of that profile, and the count cap again
  from their matches;
* ``--delta-scale f``: the same with ``delta`` multiplied by ``f`` (with
  ``--scales 1`` alone: the fitted shapelet with a wider or narrower
  threshold).

Relative minima of order ``minima_window * len(s)`` of the profile clipped
at ``delta`` give the events, as Alg. 4.  Both are scored with Alg. 7
(window ``len(s)``), summed over the folds.  One JSON line per (seed,
variant) goes to ``--out``.

Usage::

    PYTHONPATH=src python scripts/measure_posthoc.py --seeds 0 --folds 0 1 2 \
        --scales 0.7,0.85,1,1.2,1.4 --out posthoc.jsonl
    PYTHONPATH=src python scripts/measure_posthoc.py --seeds 0 --folds 0 1 2 \
        --scales 1 --delta-scale 1.1 --out posthoc.jsonl
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
from _jsonl import timed_row

from mtshapelets import ShapeletEventDetector
from mtshapelets._bank import SeriesBank, znorm_candidates
from mtshapelets.detection import apply_cap, minima_order, relative_minima
from mtshapelets.evaluation.metrics import EvaluationResult, _evaluate
from mtshapelets.evaluation.splits import kfold_indices
from mtshapelets.learning.thresholds import train_threshold
from mtshapelets.shapelet import Event, Shapelet
from mtshapelets.simulation import simulate_wiping


def resampled(values: np.ndarray, factor: float) -> np.ndarray:
    """Return ``values`` ``(l, k)`` linearly resampled to ``round(factor * l)`` rows (>= 3)."""
    n = values.shape[0]
    m = max(3, round(n * factor))
    x = np.linspace(0.0, n - 1.0, m)
    return np.stack([np.interp(x, np.arange(n), values[:, j]) for j in range(values.shape[1])], 1)


def centre_profiles(bank: SeriesBank, s: Shapelet, scales: list[float]) -> list[np.ndarray]:
    """Per series, the smallest distance of any resampled version at each window centre."""
    qs = [znorm_candidates(resampled(s.values, a)[None], bank.sigma_min)[0] for a in scales]
    dims = np.asarray(s.dims, dtype=np.int64)
    out = []
    for e in range(len(bank)):
        n = int(bank.lengths[e])
        best = np.full(n, np.inf)
        for q in qs:
            length = q.shape[1]
            if n >= length:
                p = bank.profile(q, dims, e, False)
                c0 = length // 2
                best[c0 : c0 + len(p)] = np.minimum(best[c0 : c0 + len(p)], p)
        out.append(best)
    return out


def events_of(profile: np.ndarray, delta: float, order: int) -> list[int]:
    """Alg. 4 on a centre profile: relative minima of the profile clipped at ``delta``."""
    clipped = np.minimum(profile, delta)  # no window there (inf): clipped, never a minimum
    return [int(i) for i in relative_minima(clipped, order) if profile[i] < delta]


def _fold(ds, train, test, scales, delta_scale) -> tuple[EvaluationResult, EvaluationResult]:
    trd, ted = ds.subset(train), ds.subset(test)
    det = ShapeletEventDetector().fit(trd.series, trd.labels)
    windows = {c: det.shapelets_[c].length for c in det.classes_}
    base = _evaluate([det.detect(x) for x in ted.series], ted, windows)
    bank_tr = SeriesBank(trd.series, det.sigma_min_)
    bank_te = SeriesBank(ted.series, det.sigma_min_)
    preds: list[list[Event]] = [[] for _ in ted]
    for c in det.classes_:
        s = det.shapelets_[c]
        order = minima_order(s.length, float(det.minima_window))
        prof = centre_profiles(bank_tr, s, scales)
        bmd = np.array([p.min() for p in prof])
        y = np.array([c in labels for labels in trd.labels])
        delta = train_threshold(bmd, y).delta * delta_scale
        cap = None
        if det.count_caps_.get(c) is not None:
            counts = [len(events_of(p, delta, order)) for p, yy in zip(prof, y, strict=True) if yy]
            cap = max(1, *counts)
        for i, p in enumerate(centre_profiles(bank_te, s, scales)):
            found = [Event(c, j, float(p[j])) for j in events_of(p, delta, order)]
            preds[i].extend(apply_cap(found, cap))
    return base, _evaluate(preds, ted, windows)


def measure(seed: int, folds: list[int], scales: list[float], delta_scale: float) -> dict:
    """One data set (hard scenario), the folds asked for: base and variant, summed."""
    ds = simulate_wiping(460, seed=seed, scenario="hard")
    got = [_fold(ds, tr, te, scales, delta_scale)
           for k, (tr, te) in enumerate(kfold_indices(len(ds), 10, 0)) if k in folds]  # fmt: skip
    row = {"seed": seed, "folds": folds, "scales": scales, "delta_scale": delta_scale}
    for name, res in zip(("base", "variant"), zip(*got, strict=True), strict=True):
        total = EvaluationResult.sum(list(res))
        row[name] = {
            "precision": total.average["precision"],
            "recall": total.average["recall"],
            "classes": {c: [m.precision, m.recall] for c, m in total.classes.items()},
        }
    return row


def main(argv: list[str] | None = None) -> int:
    """Measure; print one line per row."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--folds", nargs="+", type=int, default=list(range(10)))
    ap.add_argument("--scales", default="1", help="resampling factors, comma-separated")
    ap.add_argument("--delta-scale", type=float, default=1.0)
    ap.add_argument("--out", type=Path, required=True)
    args = ap.parse_args(argv)
    scales = [float(a) for a in args.scales.split(",")]
    for seed in args.seeds:
        row = timed_row(args.out, measure, seed, args.folds, scales, args.delta_scale)
        b, v = row["base"], row["variant"]
        print(
            f"seed {seed} scales {scales} delta x{args.delta_scale}: base P {b['precision']:.3f} "
            f"R {b['recall']:.3f}; variant P {v['precision']:.3f} R {v['recall']:.3f}",
            file=sys.stderr,
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
