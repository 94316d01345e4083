"""Streams that lose samples: linear fill vs hold, and the gap limit.

Figures for ``docs/decisions/streaming-clock.md``.

Run: ``PYTHONPATH=src python -m benchmarks.stream_clock`` (about a minute on 2 cores).

A model fitted on 90 % of ``simulate_wiping(460, seed=0)`` streams the other
10 % as one recording (episodes back to back, 25 Hz).  The reference is the
events of the complete stream.  Each lossy stream is fed with its time
stamps; an event counts as kept when the reference has one of the same label
within one sample.  Printed: missed and extra events per 100 reference events,
means over 5 seeds, for

* random loss of 2, 5 and 10 % of the samples, filled linearly or held;
* bursts of L samples (30 per stream, 400 samples or more apart), every gap filled
  (``max_gap=inf``) or every one of them resetting the detector;

and, for the grid placement alone (no model), the samples put on a wrong
grid sample out of 100 000 whose stamps carry uniform jitter of +-a periods on
a clock 0.5 % fast, with the phase gain of ``_clock.grid_step`` at 1 (each
sample placed relative to the previous stamp) and at the default 0.1.
"""

from __future__ import annotations

import math
import time
import warnings

import numpy as np

import mtshapelets as mts
from mtshapelets._clock import grid_step
from mtshapelets.evaluation.splits import train_test_split
from mtshapelets.streaming import StreamingDetector

SEEDS = range(5)
RATE = 25.0


def _model():
    ds = mts.simulate_wiping(n_episodes=460, seed=0)
    train, test = train_test_split(ds, 0.9, seed=0)
    det = mts.ShapeletEventDetector().fit(train.series, train.labels, rate=ds.rate)
    series = np.concatenate(list(test.series))
    return det, series


def _events(det, series, keep, *, fill, max_gap):
    stream = StreamingDetector.from_model(det, max_gap=max_gap)
    stream._fill = fill
    t = np.arange(series.shape[0]) / RATE
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ev = stream.update(series[keep], t=t[keep]) + stream.finish()
    return [(e.label, e.index) for e in ev]


def _score(ref, got):
    """(missed, extra) per 100 reference events; matches within one sample, one-to-one."""
    left = list(got)
    missed = 0
    for lab, idx in ref:
        hit = next((g for g in left if g[0] == lab and abs(g[1] - idx) <= 1), None)
        if hit is None:
            missed += 1
        else:
            left.remove(hit)
    return 100.0 * missed / len(ref), 100.0 * len(left) / len(ref)


def _misplaced(amplitude: float, gain: float, seed: int = 0) -> int:
    rng = np.random.default_rng(seed)
    period = 1.0 / RATE
    n = 100_000
    true = np.arange(n) * period * 1.005
    stamps = (true + rng.uniform(-amplitude, amplitude, n) * period).tolist()
    phase, slot, wrong = stamps[0], 0, 0
    for k in range(1, n):
        steps, phase = grid_step(phase, stamps[k], period, gain)
        slot += max(steps, 0)
        wrong += slot != k
        slot = k if slot != k else slot  # count each misplacement once, then resynchronise
        if steps < 1:
            phase += period
    return wrong


def main() -> None:
    print("jitter +-a periods   misplaced of 100000: gain 1.0   gain 0.1")
    for a in (0.1, 0.2, 0.25, 0.3, 0.4, 0.45):
        print(f"{a:>17.2f}   {_misplaced(a, 1.0):>26d}   {_misplaced(a, 0.1):>8d}")
    t0 = time.perf_counter()
    det, series = _model()
    n = series.shape[0]
    longest = max(s.length for s in det.shapelets_.values())
    fit_s = time.perf_counter() - t0
    print(f"stream: {n} samples, {longest}-sample longest shapelet, fit {fit_s:.1f} s")
    ref = _events(det, series, np.ones(n, dtype=bool), fill="linear", max_gap=math.inf)
    print(f"reference events: {len(ref)}")
    print("\nrandom loss      fill    missed/100  extra/100")
    for p in (0.02, 0.05, 0.10):
        for fill in ("linear", "hold"):
            scores = []
            for seed in SEEDS:
                keep = np.random.default_rng(seed).random(n) >= p
                keep[0] = True
                scores.append(_score(ref, _events(det, series, keep, fill=fill, max_gap=math.inf)))
            m, e = np.mean(scores, axis=0)
            print(f"{p:>10.0%}   {fill:>7}   {m:9.2f}  {e:9.2f}")
    print("\nburst L (s)   fill missed/extra     reset missed/extra   (linear fill)")
    for length in (2, 5, 10, 15, 25, 35, 50, 75, 100, 150, 200):
        out = {}
        for mode, gap in (("fill", math.inf), ("reset", 0.5 / RATE)):
            scores = []
            for seed in SEEDS:
                rng = np.random.default_rng(100 + seed)
                keep = np.ones(n, dtype=bool)
                starts = np.sort(rng.choice(np.arange(200, n - 400, 400), 30, replace=False))
                for a in starts:
                    keep[a : a + length] = False
                if mode == "reset":
                    # only the bursts reset: a limit just under the shortest burst
                    gap = (length + 0.5) / RATE
                scores.append(_score(ref, _events(det, series, keep, fill="linear", max_gap=gap)))
            out[mode] = np.mean(scores, axis=0)
        f, r = out["fill"], out["reset"]
        print(
            f"{length:>4} ({length / RATE:4.2f})   {f[0]:6.2f} / {f[1]:6.2f}      "
            f"{r[0]:6.2f} / {r[1]:6.2f}"
        )
    print(f"\n{time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
