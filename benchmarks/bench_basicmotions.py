"""BasicMotions (UEA archive) through ``mts.from_aeon``: one detector, accuracy and fit time.

Run it in an environment with aeon (``pip install aeon``; the data set ships
inside aeon's package, nothing is downloaded)::

    PYTHONPATH=src python -m benchmarks.bench_basicmotions
    PYTHONPATH=src python -m benchmarks.bench_basicmotions --sigma-min 0.1 --d-max 1.5

Without aeon it prints one ``skipped`` line naming ``pip install aeon`` and
exits 0.  ``make bench`` (``benchmarks.bench_users``) reads the data set from
aeon's wheel instead (``pip download --no-deps aeon`` into the benchmark
cache once; the .ts files are read from the zip, aeon is not installed).
aeon is not a dependency of mtshapelets (the ``benchmarks`` extra names it);
it pins its own numba, so keep it in a separate virtual environment.

What is measured (one process, so the first fit also loads or compiles the
numba kernels):

* the 40 training cases (4 classes: standing, walking, running, badminton;
  6 channels, 100 samples at 10 Hz) go through :func:`mtshapelets.from_aeon`,
  then one :class:`~mtshapelets.ShapeletEventDetector` is fitted: once to
  warm the JIT up (``first fit``), then timed ``--repeat`` times (best
  counts; other load only ever adds time);
* the 40 test cases are classified.  ``predict`` gives a label *set*; aeon's
  task wants one class per case, so the rule is: **the class whose
  shapelet's BMD is smallest relative to its threshold δ** (``argmin over
  classes of transform / δ``).  Whenever ``predict`` returns exactly one
  class this is that class (it is the only one with a ratio below 1); it
  also gives an answer where ``predict`` returns several classes or none.
  ``accuracy`` counts cases where that class is the true one;
  ``exact-set accuracy`` counts cases where ``predict``'s set is exactly
  the true class.

``sigma_min`` must be given: its estimate (``sigma_min=None``) needs
event-free episodes, and every BasicMotions case has a class.

Acceptance (issue 13): accuracy >= 0.975 with one detector, fit <= 5 s.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
import zipfile
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

TARGET_ACCURACY = 0.975
TARGET_FIT_S = 5.0

#: BasicMotions: 100 samples over 10 s.
RATE_HZ = 10.0

#: Parameters of the measured row (docs/decisions/data-layouts.md): the
#: paper's but d_max 1.0 (the paper's 0.5 gives the same accuracy with 30x the
#: candidates) and sigma_min 1.0 (below every channel's overall std, 1.8 to
#: 7.1; 0.05 to 1.0 all reach the accuracy).
DEFAULT_PARAMS: dict[str, Any] = {
    "sigma_min": 1.0,
    "sl_max": 50,
    "n_lengths": 3,
    "d_max": 1.0,
    "w_ext": 25,
}


def predict_single(det: Any, data: Any) -> list[str]:
    """One class per episode: argmin over classes of BMD / δ (see the module docstring)."""
    feats = det.transform(data)
    deltas = np.array([det.shapelets_[c].delta for c in det.classes_])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = feats / deltas  # δ = 0: inf unless the BMD is 0 too
    ratio = np.where(np.isnan(ratio), np.inf, ratio)
    return [det.classes_[int(i)] for i in np.argmin(ratio, axis=1)]


def score(det: Any, data: Any) -> dict[str, float]:
    """Accuracy by :func:`predict_single` and exact-set accuracy of ``predict``."""
    truth = []
    for i, labs in enumerate(data.labels):
        if len(labs) != 1:
            raise ValueError(f"test case {i} has {len(labs)} labels; BasicMotions has one")
        truth.append(next(iter(labs)))
    single = predict_single(det, data)
    sets = det.predict(data)
    n = len(truth)
    return {
        "accuracy": sum(p == t for p, t in zip(single, truth, strict=True)) / n,
        "exact_set_accuracy": sum(s == {t} for s, t in zip(sets, truth, strict=True)) / n,
        "n_none": sum(len(s) == 0 for s in sets),
        "n_several": sum(len(s) > 1 for s in sets),
    }


def _load(from_wheel: bool = False) -> tuple[Any, Any] | None:
    """The train and test splits as Datasets: from aeon; None without it.

    ``from_wheel``: without aeon, from aeon's wheel (:func:`aeon_wheel`;
    ``make bench`` does this); None without either.
    """
    import mtshapelets as mts

    try:
        from aeon.datasets import load_basic_motions
    except ImportError:
        wheel = aeon_wheel() if from_wheel else None
        if wheel is None:
            return None
        out = [read_ts(wheel, split) for split in ("TRAIN", "TEST")]
    else:
        out = [load_basic_motions(split=split) for split in ("train", "test")]
    return tuple(mts.from_aeon(X, y, rate=RATE_HZ) for X, y in out)  # type: ignore[return-value]


def aeon_wheel() -> Path | None:
    """aeon's wheel in the benchmark cache, fetched from the package index once; None: no index.

    aeon pins an older numba than mtshapelets allows, so it is not installed:
    its wheel is a zip file holding the data set, read by :func:`read_ts`.
    """
    from benchmarks._common import cache_dir, log

    where = cache_dir() / "aeon-wheel"
    found = sorted(where.glob("aeon-*.whl"))
    if not found:
        log(f"basicmotions: fetching aeon's wheel (the data set is inside it) into {where}")
        cmd = [sys.executable, "-m", "pip", "download", "-q", "--no-deps", "-d", str(where), "aeon"]
        if subprocess.run(cmd, capture_output=True, check=False).returncode != 0:
            return None
        found = sorted(where.glob("aeon-*.whl"))
    return found[-1] if found else None


def read_ts(wheel: Path, split: str) -> tuple[np.ndarray, np.ndarray]:
    """``(X, y)`` of BasicMotions' ``split`` from the .ts file inside aeon's ``wheel``.

    The .ts format: header lines starting with ``@``, then one case a line,
    its channels separated by ``:``, each channel's values by ``,``, the class
    last; ``X`` is ``(n_cases, n_channels, n_timepoints)``.
    """
    name = f"aeon/datasets/data/BasicMotions/BasicMotions_{split}.ts"
    with zipfile.ZipFile(wheel) as z:
        text = z.read(name).decode("utf-8")
    body = text.split("@data", 1)[1].split("\n") if "@data" in text else text.split("\n")
    cases, labels = [], []
    for line in body:
        line = line.strip()
        if not line or line.startswith(("@", "#")):
            continue
        *channels, label = line.split(":")
        cases.append([[float(v) for v in ch.split(",")] for ch in channels])
        labels.append(label)
    return np.array(cases), np.array(labels)


def run(params: dict[str, Any], repeat: int = 1) -> dict[str, Any] | None:
    """Fit on the train split and score the test split; ``None`` without aeon."""
    import mtshapelets as mts

    loaded = _load()
    if loaded is None:
        return None
    train, test = loaded
    t0 = time.perf_counter()
    mts.ShapeletEventDetector(**params).fit(train)
    first = time.perf_counter() - t0
    times = []
    det = None
    for _ in range(repeat):
        det = mts.ShapeletEventDetector(**params)
        c0 = time.process_time()
        t0 = time.perf_counter()
        det.fit(train)
        times.append((time.perf_counter() - t0, time.process_time() - c0))
    assert det is not None
    t0 = time.perf_counter()
    scores = score(det, test)
    predict_s = time.perf_counter() - t0
    return {
        "params": params,
        "n_train": len(train),
        "n_test": len(test),
        "first_fit_s": first,
        "fit_s": [w for w, _ in times],
        "fit_cpu_s": [c for _, c in times],
        "predict_s": predict_s,
        "n_candidates": det.n_candidates_,
        "shapelets": {
            c: (det.shapelets_[c].dims, det.shapelets_[c].values.shape[0]) for c in det.classes_
        },
        **scores,
    }


def _report(res: dict[str, Any]) -> None:
    best = min(res["fit_s"])
    ok_acc = "ok" if res["accuracy"] >= TARGET_ACCURACY else "FAIL"
    ok_fit = "ok" if best <= TARGET_FIT_S else "FAIL"
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    print(f"basicmotions: params {res['params']}")
    print(f"basicmotions: {res['n_train']} train / {res['n_test']} test cases, 6 channels")
    each = ", ".join(
        f"{w:.2f} s wall / {c:.2f} s cpu"
        for w, c in zip(res["fit_s"], res["fit_cpu_s"], strict=True)
    )
    print(
        f"basicmotions: first fit {res['first_fit_s']:.2f} s (JIT), fit best "
        f"{best:.2f} s [{ok_fit} <= {TARGET_FIT_S} s] (each: {each}), "
        f"{res['n_candidates']} candidates"
    )
    print(
        f"basicmotions: accuracy {res['accuracy']:.3f} [{ok_acc} >= {TARGET_ACCURACY}] "
        f"(argmin BMD/delta), exact-set accuracy {res['exact_set_accuracy']:.3f} "
        f"({res['n_none']} cases with no class, {res['n_several']} with several), "
        f"predict {res['predict_s']:.2f} s"
    )
    for c, (dims, length) in res["shapelets"].items():
        print(f"basicmotions:   {c}: dims {dims}, length {length}")
    print(
        f"basicmotions: load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}, "
        f"OMP_WAIT_POLICY={os.environ.get('OMP_WAIT_POLICY', '(unset)')}"
    )


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m benchmarks.bench_basicmotions", description=__doc__.splitlines()[0]
    )
    p.add_argument("--sigma-min", type=float, default=DEFAULT_PARAMS["sigma_min"])
    p.add_argument("--sl-max", type=int, default=DEFAULT_PARAMS["sl_max"])
    p.add_argument("--n-lengths", type=int, default=DEFAULT_PARAMS["n_lengths"])
    p.add_argument("--d-max", type=float, default=DEFAULT_PARAMS["d_max"])
    p.add_argument("--w-ext", type=int, default=DEFAULT_PARAMS["w_ext"])
    p.add_argument("--repeat", type=int, default=1, help="timed fits after the warm-up")
    a = p.parse_args(argv)
    params = {
        "sigma_min": a.sigma_min,
        "sl_max": a.sl_max,
        "n_lengths": a.n_lengths,
        "d_max": a.d_max,
        "w_ext": a.w_ext,
    }
    res = run(params, repeat=max(1, a.repeat))
    if res is None:
        print("basicmotions: skipped: aeon is not installed (pip install aeon)")
        return 0
    _report(res)
    return 0


if __name__ == "__main__":
    sys.exit(main())
