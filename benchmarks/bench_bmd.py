"""``bmd_matrix`` against the paper's way of computing best match distances.

The reference does what the paper's released code does: materialise every
z-normalised window of every series and dimension (``sliding_window_view``,
Eq. 2 with ``sigma_min`` and the population std), compare with
``scipy.spatial.distance.cdist(metric="cityblock")`` per dimension, sum over
dimensions, take the minimum over windows and divide by ``l * k``.  The fast
path is the public :func:`mtshapelets.bmd_matrix`.  Both start from the same
raw inputs (shapelets ``(C, l, k)``, series ``(n_i, D)``) and are timed
interleaved in the same run, so the ratio is not skewed by the load drifting.

Acceptance (issue 4): >= 4x on 500 candidates x 414 episodes, ``l = 33``,
2 dimensions, float64, results equal to 1e-8.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.lib.stride_tricks import sliding_window_view
from scipy.spatial.distance import cdist

from benchmarks._common import Timing, fmt_s, log, numba_threads, row

NAME = "bmd"

#: Acceptance figures of issue 4.
TARGET_RATIO = 4.0
TARGET_MAX_DIFF = 1e-8

FULL = {"n_candidates": 500, "n_series": 414, "length": 33, "dims": (0, 2), "repeat": 3}
QUICK = {"n_candidates": 24, "n_series": 12, "length": 33, "dims": (0, 2), "repeat": 2}
SIGMA_MIN = 0.4  # Table II's sigma_min


def make_inputs(
    n_candidates: int,
    n_series: int,
    length: int,
    dims: Sequence[int],
    seed: int = 0,
    n_range: tuple[int, int] = (200, 400),
    n_dims: int = 3,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Random-walk series and candidates cut from them.

    Series have ``n_range`` samples and a per-series step size between 0.03
    and 0.3, so that, with ``sigma_min = 0.4``, both branches of Eq. 2
    (divide by the std / only centre) occur.  Candidates are windows of the
    series on ``dims`` plus a little noise (realistic: the learner's
    candidates are windows of training series).
    """
    rng = np.random.default_rng(seed)
    series = []
    for _ in range(n_series):
        n = int(rng.integers(n_range[0], n_range[1] + 1))
        step = rng.uniform(0.03, 0.3)
        series.append(np.cumsum(rng.normal(0, step, size=(n, n_dims)), axis=0))
    dims_a = np.asarray(dims)
    cand = np.empty((n_candidates, length, len(dims_a)))
    for c in range(n_candidates):
        s = series[int(rng.integers(n_series))]
        a = int(rng.integers(0, s.shape[0] - length + 1))
        cand[c] = s[a : a + length][:, dims_a] + rng.normal(0, 0.01, size=(length, len(dims_a)))
    return cand, series


def znorm_windows(x: np.ndarray, length: int, sigma_min: float) -> np.ndarray:
    """Every z-normalised window of a 1-D series, materialised: ``(n - l + 1, l)``."""
    w = sliding_window_view(x, length)
    mu = w.mean(axis=1, keepdims=True)
    sd = w.std(axis=1, keepdims=True)  # population std (ddof=0)
    centred = w - mu
    big = sd >= sigma_min
    return np.where(big & (sd > 0), centred / np.where(big & (sd > 0), sd, 1.0), centred)


def reference_bmd_matrix(
    shapelets: np.ndarray, series_list: Sequence[np.ndarray], dims: Sequence[int], sigma_min: float
) -> np.ndarray:
    """BMD ``(C, N)`` the paper's way: materialised windows + ``cdist`` per dimension."""
    c, length, k = shapelets.shape
    # the candidates are z-normalised the same way, one dimension at a time
    zq = [
        np.stack([znorm_windows(shapelets[i, :, x], length, sigma_min)[0] for i in range(c)])
        for x in range(k)
    ]
    out = np.full((c, len(series_list)), np.inf)
    for e, t in enumerate(series_list):
        if t.shape[0] < length:
            continue
        acc = None
        for x, d in enumerate(dims):
            zw = znorm_windows(t[:, d], length, sigma_min)
            dist = cdist(zq[x], zw, metric="cityblock")
            acc = dist if acc is None else acc + dist
        out[:, e] = acc.min(axis=1) / (length * k)
    return out


def _interleaved(fns: dict[str, Any], repeat: int) -> tuple[dict[str, Timing], dict[str, Any]]:
    """Time each function ``repeat`` times, alternating, so drifting load hits all alike."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    values: dict[str, Any] = {}
    for _ in range(max(1, repeat)):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            values[k] = fn()
            times[k].append(time.perf_counter() - t0)
    return {k: Timing(min(v), float(np.median(v)), tuple(v)) for k, v in times.items()}, values


def run(quick: bool = False, **_: Any) -> dict[str, Any]:
    """Measure; return ``{"figures": ..., "rows": [...]}``."""
    import numba

    from mtshapelets import bmd_matrix

    cfg = QUICK if quick else FULL
    length, dims = cfg["length"], cfg["dims"]
    shapelets, series = make_inputs(cfg["n_candidates"], cfg["n_series"], length, dims)
    n_windows = int(sum(max(s.shape[0] - length + 1, 0) for s in series))
    cells = shapelets.shape[0] * n_windows * length * len(dims)
    log(
        f"bmd: {shapelets.shape[0]} candidates x {len(series)} series ({n_windows} windows), "
        f"l={length}, dims={dims}: {cells / 1e9:.2f} G cells per call"
    )

    def fast() -> np.ndarray:
        return bmd_matrix(shapelets, series, dims=dims, sigma_min=SIGMA_MIN, metric="manhattan")

    def ref() -> np.ndarray:
        return reference_bmd_matrix(shapelets, series, dims, SIGMA_MIN)

    t0 = time.perf_counter()
    fast()  # JIT warm-up (compile or load from cache)
    warm = time.perf_counter() - t0

    # thread scaling of the fast path: 1, 2, ..., all threads numba was started
    # with ("default", what a user gets); every variant is timed in the same
    # interleaved rounds as the reference, so a drifting load hits all alike
    top = numba.config.NUMBA_NUM_THREADS
    counts = sorted({1, min(2, top), top})

    def with_threads(n: int) -> Any:
        def call() -> np.ndarray:
            with numba_threads(n):
                return fast()

        return call

    default = numba.get_num_threads()
    counts = sorted({*counts, default})
    fns: dict[str, Any] = {"reference": ref}
    fns.update({f"threads={n}": with_threads(n) for n in counts})
    timings, values = _interleaved(fns, cfg["repeat"])
    timings["fast"], values["fast"] = timings[f"threads={default}"], values[f"threads={default}"]
    diff = float(np.max(np.abs(values["fast"] - values["reference"])))
    # results must not depend on the number of threads (fixed summation order)
    thread_diff = max(
        float(np.max(np.abs(values[f"threads={n}"] - values["fast"]))) for n in counts
    )
    ratio = timings["reference"].best / timings["fast"].best
    scaling = {n: timings[f"threads={n}"] for n in counts}
    ratio_1 = timings["reference"].best / scaling[1].best

    # share of windows that take the "only centre" branch of Eq. 2
    small = sum(
        int((sliding_window_view(s[:, d], length).std(axis=1) < SIGMA_MIN).sum())
        for s in series
        for d in dims
    )
    figures = {
        "n_candidates": int(shapelets.shape[0]),
        "n_series": len(series),
        "n_windows": n_windows,
        "length": length,
        "dims": list(dims),
        "sigma_min": SIGMA_MIN,
        "cells": cells,
        "share_windows_below_sigma_min": small / (n_windows * len(dims)),
        "warmup_s": warm,
        "reference": timings["reference"].to_dict(),
        "fast": timings["fast"].to_dict(),
        "reference_gcells_s": cells / timings["reference"].best / 1e9,
        "fast_gcells_s": cells / timings["fast"].best / 1e9,
        "ratio": ratio,
        "ratio_1_thread": ratio_1,
        "max_abs_diff": diff,
        "max_abs_diff_between_thread_counts": thread_diff,
        "default_threads": default,
        "threads": {str(n): t.to_dict() for n, t in scaling.items()},
        "numba_threads": top,
        "quick": quick,
    }
    size = f"{shapelets.shape[0]} x {len(series)}, l={length}, {len(dims)} dims"
    rows = [
        row(
            NAME,
            f"cdist reference ({size})",
            f"{fmt_s(timings['reference'].best)} ({figures['reference_gcells_s']:.2f} Gcells/s)",
        ),
        row(
            NAME,
            f"bmd_matrix (default: {default} threads)",
            f"{fmt_s(timings['fast'].best)} ({figures['fast_gcells_s']:.2f} Gcells/s)",
        ),
        row(
            NAME,
            "speed-up vs reference (same run)",
            f"{ratio:.1f}x",
            f">= {TARGET_RATIO:g}x",
            ok=None if quick else ratio >= TARGET_RATIO,
        ),
        row(NAME, "speed-up, bmd_matrix on 1 thread", f"{ratio_1:.1f}x"),
        row(
            NAME,
            "max |fast - reference|",
            f"{diff:.1e}",
            f"<= {TARGET_MAX_DIFF:g}",
            ok=diff <= TARGET_MAX_DIFF,
        ),
        row(NAME, "max |1 thread - N threads|", f"{thread_diff:.1e}", "0", ok=thread_diff == 0),
    ]
    for n, t in scaling.items():
        rows.append(
            row(
                NAME,
                f"scaling: bmd_matrix, {n} thread{'s' if n > 1 else ''}",
                f"{fmt_s(t.best)} ({cells / t.best / 1e9:.2f} Gcells/s, "
                f"x{scaling[1].best / t.best:.2f})",
            )
        )
    return {"figures": figures, "rows": rows}
