"""Which inputs make numba compile a kernel again?  (docs/decisions/compile-time.md)

Fits, detects, predicts and streams on 12 short synthetic 3-D episodes, then
on float32, Fortran-ordered, strided, int64, read-only and 6-D versions of
the same data, in one process; for each it prints the CPU seconds and the
kernels numba compiled (its ``numba:compile`` event fires only on a real
compilation, never on a cache load), and at the end every kernel with more
than one signature.  Run it on an empty cache to see the first compilation::

    NUMBA_CACHE_DIR=$(mktemp -d) PYTHONPATH=src python -m benchmarks.compile_probe

It uses the warm-up's data, its end-to-end use of the public entry points and
its log of compilations (``mtshapelets._warmup``), plus a few more entry
points.
"""

from __future__ import annotations

import sys
import time

import numpy as np
from numba.core.registry import CPUDispatcher


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.array(a)
    a.setflags(write=False)
    return a


def _work(series: list[np.ndarray], labels: list[frozenset[str]]) -> None:
    from mtshapelets._warmup import _use
    from mtshapelets.distance import znorm
    from mtshapelets.learning.candidates import extrema_indices
    from mtshapelets.learning.thresholds import train_threshold

    _use(series, labels).transform(series[:2])
    znorm(series[0][:, 0], 0.1)
    extrema_indices(series[0][:, 0], 3)
    train_threshold(_read_only(np.arange(6.0)), _read_only(np.array([1, 1, 1, 0, 0, 0], bool)))


def main() -> int:
    """Print the compilations of each input variant; return 0."""
    from mtshapelets._warmup import _check_data, _compile_log

    base, labels = _check_data(3, seed=0)
    variants = {
        "float64 C": base,
        "float32": [s.astype(np.float32) for s in base],
        "F-order": [np.asfortranarray(s) for s in base],
        "strided": [np.hstack([s, s])[:, ::2] for s in base],
        "int": [np.round(s * 10).astype(np.int64) for s in base],
        "read-only": [_read_only(s) for s in base],
        "6-D": [np.hstack([s, s[::-1]]) for s in base],
    }
    with _compile_log(with_args=True) as names:
        for name, series in variants.items():
            n0, c0 = len(names), time.process_time()
            _work(series, labels)
            cpu, new = time.process_time() - c0, names[n0:]
            shown = "..." if name == "float64 C" else new
            print(f"{name:10s}: {cpu:6.1f} s CPU, compiled {len(new)}: {shown}")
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
