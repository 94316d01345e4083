"""Fingerprints of the paper's method: fold models and the tables of ``make demo``.

Every model the paper's method learns in the checks below is written as its
model JSON (``fit_seconds`` and ``library_version`` left out: they change
from run to run and release to release), hashed with SHA-256, and listed
with the text of Table I.  A refactoring or a new learner that keeps
``method="paper"`` exact leaves every fingerprint unchanged.

The checks:

- ``evaluate``: 10-fold cross-validation of ``simulate_wiping(460, seed=0)``
  with the detector's defaults (``mtshapelets evaluate wiping.csv``);
- ``demo``: the same folds with the paper's Table I parameters, and the
  Table I text that ``make demo`` prints;
- ``table2``: the quick Table II rows of the demo (10 % split, pruning
  ``cluster`` and ``both``, the paper's Table II parameters).

Every fit runs with ``method="paper"`` (:data:`PAPER`).  Run ``python
scripts/paper_fingerprints.py --write`` to record the reference
(``tests/data/paper_fingerprints.json``) and ``python
scripts/paper_fingerprints.py`` to compare against it (exit 1 on a change);
``tests/test_paper_exact.py`` runs the comparison in the suite.

The simulated data, and so every model, depend on the last bits of numpy's
and scipy's floating point, and the reduction kernels on the CPU that numba
compiles them for (the vector width changes the order of additions): the
reference holds the versions and the host CPU it was recorded under
(``environment``), and a comparison under another environment says so and
is not made.  After an upgrade, record the reference again *with the code
before the change under test* (``git worktree add`` of that commit, then
``PYTHONPATH=<worktree>/src python scripts/paper_fingerprints.py --write``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys
from pathlib import Path
from typing import Any

REFERENCE = Path(__file__).resolve().parents[1] / "tests" / "data" / "paper_fingerprints.json"

#: the paper's Table I and Table II parameters (their captions)
TABLE1 = {"d_max": 0.5, "sigma_min": 0.325, "w_ext": 25, "n_lengths": 3, "sl_max": 50}
TABLE2 = {"d_max": 0.5, "sigma_min": 0.4, "n_lengths": 3, "w_ext": 25, "sl_max": 50}


#: the parameters that select the paper's method (its models leave them out)
PAPER = {"method": "paper"}


def model_hash(det: Any) -> str:
    """SHA-256 of a fitted detector's model JSON without the run-dependent fields (times)."""
    data = det.to_dict()
    data.pop("library_version", None)
    data["training"].pop("fit_seconds", None)
    for score in (data.get("tuning") or {}).get("scores", []):
        score.pop("seconds", None)  # a tuned model's inner fits, timed
    text = json.dumps(data, sort_keys=True, allow_nan=False)
    return hashlib.sha256(text.encode()).hexdigest()


def timeless(text: str) -> str:
    """Table text with its wall times (``fit 0.316 s``) replaced by ``fit <t> s``."""
    return re.sub(r"fit [0-9.,]+ s", "fit <t> s", text)


def _recording_factory(params_extra: dict[str, Any], sink: list[str]):
    from mtshapelets import ShapeletEventDetector

    class _Recorder(ShapeletEventDetector):
        def fit(self, *args: Any, **kwargs: Any):
            super().fit(*args, **kwargs)
            sink.append(model_hash(self))
            return self

    def factory(**params: Any):
        return _Recorder(**params, **params_extra)

    return factory


def _cv(dataset, params, sink, extra, **split):
    from mtshapelets.evaluation import FoldRunner, cross_validate

    factory = _recording_factory(extra, sink)
    return cross_validate(dataset, params, runner=FoldRunner(detector_factory=factory), **split)


def fingerprints(extra: dict[str, Any] | None = None) -> dict[str, Any]:
    """Compute every fingerprint; ``extra`` are detector parameters added to each fit."""
    from mtshapelets.simulation import simulate_wiping

    extra = dict(extra or {})
    ds = simulate_wiping(n_episodes=460, seed=0)
    out: dict[str, Any] = {}
    sink: list[str] = []
    _cv(ds, {}, sink, extra, folds=10, seed=0)
    out["evaluate"] = sink
    sink = []
    cv = _cv(ds, TABLE1, sink, extra, folds=10, seed=0)
    out["demo"] = {"models": sink, "table1": timeless(cv.table())}
    rows = {}
    for mode in ("cluster", "both"):
        sink = []
        res = _cv(ds, {**TABLE2, "pruning": mode}, sink, extra, train_fraction=0.1, seed=0)
        avg = res.evaluation.average
        rows[mode] = {"models": sink, "precision": avg["precision"], "recall": avg["recall"]}
    out["table2"] = rows
    return out


def environment() -> dict[str, str]:
    """Return the versions that the fingerprints depend on."""
    import llvmlite.binding
    import numba
    import numpy
    import scipy

    return {
        "python": ".".join(map(str, sys.version_info[:2])),
        "numpy": numpy.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        # the reduction kernels are vectorised for the host CPU (NJIT_REDUCE_FLAGS):
        # their last bits, and so a near-tie of two candidates, depend on it
        "cpu": llvmlite.binding.get_host_cpu_name(),
    }


def main(argv: list[str] | None = None) -> int:
    """Write or compare the reference."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="record the reference")
    args = parser.parse_args(argv)
    if not args.write:
        recorded = json.loads(REFERENCE.read_text()).get("environment")
        if recorded != environment():
            print(
                f"paper fingerprints: recorded under {recorded}, this is {environment()}; "
                "record them again from the code before the change",
                file=sys.stderr,
            )
            return 2
    got = fingerprints(extra=PAPER)
    got["environment"] = environment()
    if args.write:
        REFERENCE.parent.mkdir(parents=True, exist_ok=True)
        REFERENCE.write_text(json.dumps(got, indent=1, sort_keys=True) + "\n")
        print(f"wrote {REFERENCE}")
        return 0
    want = json.loads(REFERENCE.read_text())
    if got == want:
        print("paper fingerprints: unchanged")
        return 0
    print("paper fingerprints CHANGED:", file=sys.stderr)
    for key in want:
        if got.get(key) != want[key]:
            print(f"  {key}", file=sys.stderr)
            if isinstance(want[key], dict):
                for sub in want[key]:
                    if got[key].get(sub) != want[key][sub]:
                        print(f"    {sub}: {got[key].get(sub)!r}", file=sys.stderr)
    return 1


if __name__ == "__main__":
    sys.exit(main())
