r"""Floors for the torque channels of the 6-D wrench (docs/decisions/torque-floor.md).

The default learner on ``simulate_wiping(460, seed, scenario, dims=6)``,
per fold of ``kfold_indices(460, 10, seed=0)``, with ``sigma_min`` chosen
per fold from the training episodes without labels (windows of the
shortest candidate length, 16 samples), by the library's own estimates:

* ``scalar``: ``sigma_min=None``, the one estimate of today (the largest
  window std of any channel, which is a force);
* ``unit``: the same estimate taken over the forces and over the torques
  apart, ``[F, F, F, T, T, T]``;
* ``ratio:R``: ``[S, S, S, R*S, R*S, R*S]``, ``S`` the scalar estimate
  (``R = 0.03`` is the simulator's torque-to-force scale of its sensor
  errors, which a user does not know);
* ``scaled``: ``[S, S, S, r*S, r*S, r*S]`` with ``r`` measured: the ratio of
  the torques' to the forces' largest robust per-channel estimate
  (``sigma_min="per-channel"``'s statistic: the median over the episodes of
  each one's largest window std).

``--max-subset-size K`` searches only dimension subsets of at most ``K``
channels (the rows' floor then reads ``... subsets<=K``).  Each fit is
scored on its test fold by Alg. 7 (window ``len(s)``).  One JSON
line per (seed, fold, floor) goes to ``--out`` with the per-class TP / FP /
FN counts, the floors, the fit time and the dimensions of every shapelet;
``--table`` prints, per scenario and floor, class-averaged precision / recall of the
counts summed over each seed's folds, their mean over the seeds and the fit
time, over the (seed, fold) pairs that every floor has.

Usage::

    PYTHONPATH=src NUMBA_NUM_THREADS=1 python scripts/measure_torque_floor.py \
        --seeds 0 1 2 3 4 --folds 0 1 2 --floors scalar unit ratio:0.03 scaled --out floor6.jsonl
    python scripts/measure_torque_floor.py --table floor6.jsonl
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
from _jsonl import append_row, read_rows

from mtshapelets import ShapeletEventDetector
from mtshapelets.evaluation.metrics import ClassMetrics, _score, average_metrics
from mtshapelets.evaluation.splits import kfold_indices
from mtshapelets.learning.lengths import fit_lengths, per_channel_estimate, resolve_sigma_min
from mtshapelets.simulation import simulate_wiping


def floors(name: str, empty: list[np.ndarray], length: int) -> list[float] | None:
    """Return ``sigma_min`` of floor ``name`` from the episodes without labels.

    The library's own estimates over windows of ``length`` samples: that of
    ``sigma_min=None`` (over all channels, the forces' or the torques'
    alone) and the ``"per-channel"`` floors.
    """
    if name == "scalar":
        return None
    free = [frozenset()] * len(empty)

    def largest(channels: slice) -> float:
        return float(resolve_sigma_min(None, [e[:, channels] for e in empty], free, length))

    if name == "unit":
        return [largest(slice(0, 3))] * 3 + [largest(slice(3, 6))] * 3
    s = largest(slice(0, 6))
    if name == "scaled":
        robust = per_channel_estimate(empty, length)
        ratio = max(robust[3:]) / max(robust[:3])
    else:
        ratio = float(name.split(":", 1)[1])
    return [s] * 3 + [ratio * s] * 3


def measure(ds, scenario: str, seed: int, fold: int, name: str, max_subset: int | None) -> dict:
    """Fit and score one fold with one floor; return its row."""
    train, test = kfold_indices(len(ds), 10, 0)[fold]
    trd, ted = ds.subset(train), ds.subset(test)
    empty = [s for s, lab in zip(trd.series, trd.labels, strict=True) if not lab]
    default = ShapeletEventDetector()
    shortest = fit_lengths(default.sl_max, default.n_lengths, trd.series)[0]
    det = ShapeletEventDetector(
        method="default", sigma_min=floors(name, empty, shortest), max_subset_size=max_subset
    )
    t0 = time.perf_counter()
    det.fit(trd.series, trd.labels, rate=ds.rate)
    fit_s = time.perf_counter() - t0
    r = _score(det, ted)
    sm = det.sigma_min_
    return {
        "scenario": scenario,
        "seed": seed,
        "fold": fold,
        "floor": name if max_subset is None else f"{name} subsets<={max_subset}",
        "fit_s": round(fit_s, 1),
        "n_candidates": int(det.n_candidates_),
        "sigma_min": [float(v) for v in sm] if isinstance(sm, tuple | list) else float(sm),
        "dims": {c: list(det.shapelets_[c].dims) for c in det.classes_},
        "counts": {c: [m.tp, m.fp, m.fn] for c, m in r.classes.items()},
    }


def _average(counts: dict[str, list[int]]) -> tuple[float, float]:
    """Class-averaged precision / recall of summed counts, as Table I averages them."""
    classes = [ClassMetrics(c, tp, fp, fn, 0, 0, 25.0) for c, (tp, fp, fn) in counts.items()]
    avg = average_metrics(classes)
    return avg["precision"], avg["recall"]


def table(rows: list[dict]) -> None:
    """Print per scenario and floor the per-seed and mean class-averaged precision / recall."""
    for scenario in sorted({row["scenario"] for row in rows}):
        _scenario_table(scenario, [row for row in rows if row["scenario"] == scenario])


def _scenario_table(scenario: str, rows: list[dict]) -> None:
    by_pair: dict[tuple, dict[str, dict]] = defaultdict(dict)
    for row in rows:
        by_pair[(row["seed"], row["fold"])][row["floor"]] = row
    names = sorted({row["floor"] for row in rows})
    pairs = [v for v in by_pair.values() if len(v) == len(names)]
    print(f"{scenario}: {len(pairs)} (seed, fold) pairs with every floor of {names}")
    for name in names:
        per_seed: dict[int, dict] = defaultdict(lambda: defaultdict(lambda: [0, 0, 0]))
        for v in pairs:
            for c, x in v[name]["counts"].items():
                acc = per_seed[v[name]["seed"]][c]
                for i in range(3):
                    acc[i] += x[i]
        scores = {s: _average(c) for s, c in sorted(per_seed.items())}
        mp = sum(p for p, _ in scores.values()) / len(scores)
        mr = sum(r for _, r in scores.values()) / len(scores)
        fit = [v[name]["fit_s"] for v in pairs]
        seeds = ", ".join(f"{s}: {p:.3f} / {r:.3f}" for s, (p, r) in scores.items())
        print(
            f"{name:>22}: mean over seeds {mp:.3f} / {mr:.3f}; fit {min(fit):.0f}-{max(fit):.0f} s "
            f"(mean {sum(fit) / len(fit):.0f}); per seed {seeds}"
        )


def main(argv: list[str] | None = None) -> int:
    """Measure, or print the table of measured rows."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="hard", choices=["default", "hard"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[0])
    ap.add_argument("--folds", nargs="+", type=int, default=[0, 1, 2])
    ap.add_argument("--floors", nargs="+", default=["scalar", "unit"])
    ap.add_argument("--max-subset-size", type=int, help="search subsets of at most this many")
    ap.add_argument("--out", type=Path)
    ap.add_argument("--table", nargs="+", type=Path, help="print the table of these files")
    args = ap.parse_args(argv)
    if args.table:
        table(read_rows(*args.table))
        return 0
    if args.out is None:
        ap.error("--out is required to measure")
    for seed in args.seeds:
        ds = simulate_wiping(460, seed=seed, scenario=args.scenario, dims=6)
        for fold in args.folds:
            for name in args.floors:
                row = measure(ds, args.scenario, seed, fold, name, args.max_subset_size)
                append_row(args.out, row)
                print(f"seed {seed} fold {fold} {name}: fit {row['fit_s']} s", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
