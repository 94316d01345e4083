"""CPU time of one 90 % fit, 3-D and 6-D, in this process; and the models' hashes.

For comparing two versions on a loaded machine (``docs/decisions/six-d-speed.md``):
run it with ``NUMBA_NUM_THREADS=1`` in fresh processes, the versions
alternating (``PYTHONPATH=<other checkout>/src`` for the other one); CPU time
is the work, whatever the load, and the hashes (``scripts/paper_fingerprints.py``'s
``model_hash``, first 8 hex digits) say whether the models stayed the same::

    NUMBA_NUM_THREADS=1 python -m benchmarks.fit_cpu --method paper

One JSON line: per data set (3 and 6 dimensions) the CPU and wall seconds of
the best of ``--repeat`` fits after a warm-up, the hash, the candidates
reaching Alg. 2 and the process's peak RSS so far.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import time
from collections.abc import Sequence
from typing import Any

from benchmarks._common import dataset_file, learning_params, maxrss_mb, warm_up_fit
from benchmarks.bench_fit import _split


def model_hash(det: Any) -> str:
    """First 8 hex digits of ``scripts/paper_fingerprints.py``'s ``model_hash``."""
    data = det.to_dict()
    data.pop("library_version", None)
    data["training"].pop("fit_seconds", None)
    text = json.dumps(data, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()[:8]


def main(argv: Sequence[str] | None = None) -> int:
    from mtshapelets.detector import ShapeletEventDetector

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--dims", default="36", help="data sets, in order: 3, 6 or 36 (default)")
    p.add_argument("--method", default=None, help="e.g. paper (default: the detector's)")
    p.add_argument("--repeat", type=int, default=1)
    args = p.parse_args(argv)
    params = learning_params(False)
    if args.method:
        params["method"] = args.method
    out = {}
    for d in args.dims:
        train, _ = _split(dataset_file(False, 460, 0, dims=int(d)).load(), 0.9, 0, 3)
        warm_up_fit(train, params)
        best = None
        for _ in range(args.repeat):
            det = ShapeletEventDetector(**params)
            c0, w0 = time.process_time(), time.perf_counter()
            det.fit(train.series, train.labels)
            got = (time.process_time() - c0, time.perf_counter() - w0)
            best = got if best is None or got[0] < best[0] else best
        out[d] = {
            "cpu_s": round(best[0], 3),
            "wall_s": round(best[1], 3),
            "hash": model_hash(det),
            "n_candidates": int(det.n_candidates_),
            "peak_rss_mb": round(maxrss_mb()),
        }
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
