"""Which inputs make numba compile a kernel again?  (docs/decisions/compile-time.md)

Fits, detects, predicts and streams on 12 short synthetic 3-D episodes, then
on float32, Fortran-ordered, strided, int64, read-only and 6-D versions of
the same data, in one process; for each it prints the CPU seconds and the
kernels numba compiled (its ``numba:compile`` event fires only on a real
compilation, never on a cache load), and at the end every kernel with more
than one signature.  Run it on an empty cache to see the first compilation::

    NUMBA_CACHE_DIR=$(mktemp -d) PYTHONPATH=src python -m benchmarks.compile_probe

It uses only public entry points, so the same script measures any revision.
"""

from __future__ import annotations

import sys
import time
from typing import Any

import numpy as np
from numba.core import event
from numba.core.registry import CPUDispatcher


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _data(seed: int = 0) -> tuple[list[np.ndarray], list[frozenset[str]]]:
    rng = np.random.default_rng(seed)
    series, labels = [], []
    for i in range(12):
        x = rng.normal(0, 0.05, size=(40, 3))
        lab: set[str] = set()
        if i % 3 == 0:
            x[12:20, 0] += np.hanning(8) * 3
            lab.add("bump")
        elif i % 3 == 1:
            x[18:26, 2] -= np.hanning(8) * 3
            lab.add("dip")
        series.append(x)
        labels.append(frozenset(lab))
    return series, labels


def _work(series: list[np.ndarray], labels: list[frozenset[str]]) -> None:
    from mtshapelets.candidates import extrema_indices
    from mtshapelets.detector import ShapeletEventDetector
    from mtshapelets.distance import znorm
    from mtshapelets.threshold import train_threshold

    det = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(series, labels)
    det.detect(series[0])
    det.predict(series[:2])
    det.transform(series[:2])
    stream = det.stream()
    stream.update(series[1][:20])
    for row in series[1][20:25]:
        stream.update(row)
    stream.finish()
    znorm(series[0][:, 0], 0.1)
    extrema_indices(series[0][:, 0], 3)
    train_threshold(_read_only(np.arange(6.0)), _read_only(np.array([1, 1, 1, 0, 0, 0], bool)))


def main() -> int:
    """Print the compilations of each input variant; return 0."""
    names: list[str] = []
    depth = [0]

    class _Listener(event.Listener):
        def on_start(self, ev: Any) -> None:
            depth[0] += 1

        def on_end(self, ev: Any) -> None:
            depth[0] -= 1
            if depth[0] == 0:
                args = str(ev.data["args"])
                names.append(f"{ev.data['dispatcher'].py_func.__qualname__}{args[:60]}")

    event.register("numba:compile", _Listener())
    base, labels = _data()
    variants = {
        "float64 C": base,
        "float32": [s.astype(np.float32) for s in base],
        "F-order": [np.asfortranarray(s) for s in base],
        "strided": [np.hstack([s, s])[:, ::2] for s in base],
        "int": [np.round(s * 10).astype(np.int64) for s in base],
        "read-only": [_read_only(s) for s in base],
        "6-D": [np.hstack([s, s[::-1]]) for s in base],
    }
    for name, series in variants.items():
        n0, c0 = len(names), time.process_time()
        _work(series, labels)
        new = names[n0:]
        shown = "..." if name == "float64 C" else new
        print(f"{name:10s}: {time.process_time() - c0:6.1f} s CPU, compiled {len(new)}: {shown}")
    multi = {}
    for modname, mod in list(sys.modules.items()):
        if modname.startswith("mtshapelets"):
            for v in vars(mod).values():
                if isinstance(v, CPUDispatcher) and len(v.signatures) > 1:
                    multi[v.py_func.__qualname__] = len(v.signatures)
    print("kernels with more than one signature:", multi or "none")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
