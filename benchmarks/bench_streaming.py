"""Cost of online detection: the streaming detector against re-running offline detect.

Measures, in one run on this machine:

* the cost of one single-sample :meth:`StreamingDetector.update` for a model
  of 10 classes (lengths 16/33/50, 1-3 of 3 dimensions), including the Python
  call, as the median and 99th percentile over 10^4 (quick) or 10^5 updates
  timed one by one with ``time.perf_counter_ns``; the same for a worst case
  (10 shapelets of length 50 on all 3 dimensions), timed in rounds
  interleaved with the first so both see the same machine load;
* sustained throughput (samples/s) sample by sample and in blocks of 1000;
* the naive online approach: on every new sample, re-run offline detection
  (``detect_shapelet`` for every class, i.e. ``det.detect``) over a sliding
  buffer of the last ``L = max(l + 2 k)`` samples (the shortest buffer in
  which every event can be confirmed), timed on fewer samples, and the ratio
  of its median per-sample cost to the streaming median.

``run(quick=False)`` also checks that streaming equals offline detection on
every episode of the default simulated data set with a model fitted on it
(minutes: the fit is the paper's full learning run).

Run alone with ``python -m benchmarks.bench_streaming [--full]``.
"""

from __future__ import annotations

import argparse
import gc
import os
import sys
import time
from typing import Any

import numpy as np

from mtshapelets._estimator import numba_threads
from mtshapelets.detection import detect_shapelet, minima_order
from mtshapelets.shapelet import Shapelet
from mtshapelets.streaming import StreamingDetector

SUBSETS = [(0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2)]
SIGMA_MIN = 0.3


def model(rng: np.random.Generator, worst: bool = False) -> list[Shapelet]:
    """Ten shapelets: lengths 16/33/50 and every dimension subset (or all 50 x 3)."""
    out = []
    for c in range(10):
        length = 50 if worst else (16, 33, 50)[c % 3]
        dims = (0, 1, 2) if worst else SUBSETS[c % len(SUBSETS)]
        values = np.cumsum(rng.normal(size=(length, len(dims))), axis=0)
        out.append(Shapelet(f"class{c}", values, dims, 0.6, info_gain=1.0, density=0.0))
    return out


def signal(rng: np.random.Generator, n: int, shapelets: list[Shapelet]) -> np.ndarray:
    """A force-like random walk with the shapelets pasted in now and then (events occur)."""
    x = np.cumsum(rng.normal(0, 0.3, size=(n, 3)), axis=0)
    pos = 100
    while pos < n - 60:
        s = shapelets[int(rng.integers(len(shapelets)))]
        seg = s.values * rng.uniform(0.5, 2.0) + rng.normal(0, 0.05, size=s.values.shape)
        for j, d in enumerate(s.dims):
            x[pos : pos + s.length, d] = x[pos, d] + seg[:, j] - seg[0, j]
        pos += s.length + int(rng.integers(50, 300))
    return x


def _timed_updates(stream: StreamingDetector, series: np.ndarray) -> tuple[np.ndarray, int]:
    pc = time.perf_counter_ns
    upd = stream.update
    out = np.empty(series.shape[0], dtype=np.int64)
    rows = list(series)  # (D,) views, as a sensor driver would hand them over
    n_events = 0
    gc.disable()
    try:
        for i, row in enumerate(rows):
            t0 = pc()
            ev = upd(row)
            out[i] = pc() - t0
            n_events += len(ev)
    finally:
        gc.enable()
    return out, n_events


def _throughput(stream: StreamingDetector, series: np.ndarray, block: int | None) -> float:
    stream.reset()
    upd = stream.update
    t0 = time.perf_counter()
    if block is None:
        for row in list(series):
            upd(row)
    else:
        for a in range(0, series.shape[0], block):
            upd(series[a : a + block])
    dt = time.perf_counter() - t0
    stream.reset()
    return series.shape[0] / dt


def _naive_per_sample(
    shapelets: list[Shapelet], series: np.ndarray, buffer_len: int, n_samples: int
) -> np.ndarray:
    pc = time.perf_counter_ns
    out = np.empty(n_samples, dtype=np.int64)
    start = buffer_len  # buffer already full
    for j in range(n_samples):
        t = start + j
        t0 = pc()
        buf = series[t - buffer_len + 1 : t + 1]
        events = [e for s in shapelets for e in detect_shapelet(s, buf, SIGMA_MIN)]
        events.sort(key=lambda e: (e.index, e.label))
        out[j] = pc() - t0
    return out


def _update_figures(
    models: dict[str, list[Shapelet]], series: np.ndarray, n: int, rounds: int = 10
) -> dict[str, Any]:
    """Time ``n`` single-sample updates per model, in rounds interleaved between models.

    Interleaving spreads the load of a shared machine evenly over the models;
    every round starts on a warm stream (1000 updates not timed).  Reported:
    median / p99 / mean over all timed updates, and the best round's median
    (what the machine does when nothing else runs).
    """
    streams = {k: StreamingDetector(v, sigma_min=SIGMA_MIN, n_dims=3) for k, v in models.items()}
    per = max(1, n // rounds)
    warm = list(series[:1000])
    times: dict[str, list[np.ndarray]] = {k: [] for k in models}
    events = dict.fromkeys(models, 0)
    for r in range(rounds):
        chunk = series[1000 + r * per : 1000 + (r + 1) * per]
        for k, stream in streams.items():
            stream.reset()
            for row in warm:
                stream.update(row)
            ns, n_events = _timed_updates(stream, chunk)
            times[k].append(ns)
            events[k] += n_events
    out: dict[str, Any] = {}
    for k, parts in times.items():
        ns = np.concatenate(parts)
        out[f"{k}_update_us_median"] = float(np.median(ns)) / 1e3
        out[f"{k}_update_us_p99"] = float(np.percentile(ns, 99)) / 1e3
        out[f"{k}_update_us_mean"] = float(np.mean(ns)) / 1e3
        out[f"{k}_update_us_best_round_median"] = min(float(np.median(p)) for p in parts) / 1e3
        out[f"{k}_events"] = events[k]
    return out


def check_simulated_equivalence(n_episodes: int = 460, seed: int = 0) -> dict[str, Any]:
    """Fit the default model on the default simulated set; compare online and offline."""
    import mtshapelets as mts

    t0 = time.perf_counter()
    ds = mts.simulate_wiping(n_episodes=n_episodes, seed=seed)
    det = mts.ShapeletEventDetector().fit(ds.series, ds.labels)
    stream = det.stream()
    rng = np.random.default_rng(seed)
    mismatched = []
    n_events = 0
    for i, x in enumerate(ds.series):
        ref = [(e.index, e.label, e.distance) for e in det.detect(x)]
        if i % 2:
            got = []
            for row in x:
                got += stream.update(row)
        else:
            got = []
            a = 0
            while a < x.shape[0]:
                b = int(rng.integers(1, 64))
                got += stream.update(x[a : a + b])
                a += b
        got += stream.finish()
        got_t = sorted((e.index, e.label, e.distance) for e in got)
        ok = [g[:2] for g in got_t] == sorted(r[:2] for r in ref) and all(
            abs(g[2] - r[2]) <= 1e-9 for g, r in zip(got_t, sorted(ref), strict=True)
        )
        if not ok:
            mismatched.append(i)
        n_events += len(ref)
    return {
        "sim_episodes": len(ds.series),
        "sim_events": n_events,
        "sim_mismatched_episodes": len(mismatched),
        "sim_max_latency_samples": stream.max_latency,
        "sim_check_seconds": time.perf_counter() - t0,
    }


def run(quick: bool) -> dict[str, Any]:
    """Measure; return ``{"figures": {...}, "rows": [...], "title": ...}``.

    Each row is a dict with ``measure``, ``value`` (a formatted string) and
    ``unit``, and for the acceptance figures ``target`` and ``status``
    (``ok``/``FAIL``).
    """
    rng = np.random.default_rng(0)
    n_upd = 10_000 if quick else 100_000
    n_naive = 100 if quick else 1_000
    typical = model(rng)
    worst = model(rng, worst=True)
    series = signal(rng, n_upd + 2_000, typical)

    fig: dict[str, Any] = {}
    fig.update(_update_figures({"typical": typical, "worst": worst}, series, n_upd))
    stream = StreamingDetector(typical, sigma_min=SIGMA_MIN, n_dims=3)
    fig["throughput_sps_single"] = _throughput(stream, series[:n_upd], None)
    fig["throughput_sps_block1000"] = _throughput(stream, series[:n_upd], 1000)

    buffer_len = max(s.length + 2 * minima_order(s.length, 0.5) for s in typical)
    _naive_per_sample(typical, series, buffer_len, 3)  # warm up
    # the offline kernels fan out over numba threads; a per-sample loop is far
    # cheaper on one thread (no pool wake-up per call), so that is the baseline
    with numba_threads(1):
        naive_ns = _naive_per_sample(typical, series, buffer_len, n_naive)
    naive_mt_ns = _naive_per_sample(typical, series, buffer_len, max(10, n_naive // 10))
    fig["naive_buffer_samples"] = buffer_len
    fig["naive_us_median"] = float(np.median(naive_ns)) / 1e3
    fig["naive_us_p99"] = float(np.percentile(naive_ns, 99)) / 1e3
    fig["naive_all_threads_us_median"] = float(np.median(naive_mt_ns)) / 1e3
    fig["naive_over_streaming"] = fig["naive_us_median"] / fig["typical_update_us_median"]
    fig["naive_all_threads_over_streaming"] = (
        fig["naive_all_threads_us_median"] / fig["typical_update_us_median"]
    )
    fig["cpu_percent_at_1khz"] = fig["typical_update_us_median"] * 1e3 / 1e6 * 100
    fig["max_latency_samples"] = stream.max_latency
    fig["n_updates_timed"] = n_upd
    fig["n_naive_timed"] = n_naive
    fig["load_average_1min"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    if not quick:
        fig.update(check_simulated_equivalence())

    rows = [
        _row(
            "update, 10 classes (16/33/50, 1-3 dims): median",
            fig["typical_update_us_median"],
            "µs",
            target="<= 10 µs",
            ok=fig["typical_update_us_median"] <= 10.0,
        ),
        _row("update, 10 classes: 99th percentile", fig["typical_update_us_p99"], "µs"),
        _row(
            "update, 10 classes: median of the best round",
            fig["typical_update_us_best_round_median"],
            "µs",
        ),
        _row("update, 10 x (l=50, 3 dims): median", fig["worst_update_us_median"], "µs"),
        _row("update, 10 x (l=50, 3 dims): 99th percentile", fig["worst_update_us_p99"], "µs"),
        _row("throughput, sample by sample", fig["throughput_sps_single"], "samples/s", 0),
        _row("throughput, blocks of 1000", fig["throughput_sps_block1000"], "samples/s", 0),
        _row(
            f"naive: offline detect over last {buffer_len} samples, 1 thread, median",
            fig["naive_us_median"],
            "µs/sample",
        ),
        _row(
            "naive (1 thread) / streaming, median per sample", fig["naive_over_streaming"], "x", 0
        ),
        _row("naive, all numba threads, median", fig["naive_all_threads_us_median"], "µs/sample"),
        _row("one core used by a 1 kHz sensor", fig["cpu_percent_at_1khz"], "%", 2),
        _row("worst-case latency of this model", fig["max_latency_samples"], "samples", 0),
    ]
    if not quick:
        rows.append(
            _row(
                f"simulated set: episodes where online != offline (of {fig['sim_episodes']})",
                fig["sim_mismatched_episodes"],
                "episodes",
                0,
                target="0",
                ok=fig["sim_mismatched_episodes"] == 0,
            )
        )
    return {"title": "Online detection (StreamingDetector)", "figures": fig, "rows": rows}


def _row(
    measure: str, value: float, unit: str, digits: int = 1, target: str = "", ok: bool | None = None
) -> dict[str, str]:
    out = {"measure": measure, "value": f"{value:,.{digits}f}", "unit": unit}
    if target:
        out["target"] = target
    if ok is not None:
        out["status"] = "ok" if ok else "FAIL"
    return out


def format_table(result: dict[str, Any]) -> str:
    """Plain-text table of ``result["rows"]``."""
    rows = result["rows"]
    w0 = max(len(r["measure"]) for r in rows)
    w1 = max(len(r["value"]) for r in rows)
    lines = [result["title"], "-" * (w0 + w1 + 14)]
    lines += [
        f"{r['measure']:<{w0}}  {r['value']:>{w1}}  {r['unit']:<9}  {r.get('status', '')}".rstrip()
        for r in rows
    ]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--full", action="store_true", help="more samples + simulated-set check")
    args = parser.parse_args(argv)
    result = run(quick=not args.full)
    print(format_table(result))
    if result["figures"].get("sim_mismatched_episodes"):
        print("online and offline detection disagree on the simulated set", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
