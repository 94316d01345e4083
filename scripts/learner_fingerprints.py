"""Fingerprints of the default learner and its rules: fold models as SHA-256 hashes.

The companion of ``scripts/paper_fingerprints.py`` (whose :func:`model_hash`
and cross-validation it reuses) for everything that is *not* the paper's
method: the default learner on the default, hard and 6-D scenarios, and
each rule the estimator offers (count and nearest selections, the excursion
rule, time-stamp supervision, further shapelets per class, tuning).  A change
meant to be purely structural leaves every hash unchanged.

``python scripts/learner_fingerprints.py --write`` records the hashes of the
code it imports (into :data:`REFERENCE`, or ``--file``), ``python
scripts/learner_fingerprints.py`` compares against them (exit 1 on a change,
2 when the reference was recorded in another environment: the versions and
CPU of ``paper_fingerprints.environment``).  After an upgrade, record the
reference with the code before the change (``git worktree add``,
``PYTHONPATH=<worktree>/src``), then compare with the code after it.  The
comparison takes about 10 minutes on 2 cores, so it is not part of the test
suite; run it for every change meant to keep the learner's models.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
REFERENCE = HERE.parent / "tests" / "data" / "learner_fingerprints.json"

#: (name, data set, detector parameters, cross-validation) of every check;
#: the data sets are ``simulate_wiping`` keywords
CASES: tuple[tuple[str, dict[str, Any], dict[str, Any], dict[str, Any]], ...] = (
    ("default", {"n_episodes": 460, "seed": 1}, {}, {"folds": 10, "seed": 0}),
    ("hard", {"n_episodes": 460, "seed": 0, "scenario": "hard"}, {}, {"folds": 10, "seed": 0}),
    ("6d", {"n_episodes": 200, "seed": 0, "dims": 6}, {}, {"folds": 5, "seed": 0}),
    ("count", {"n_episodes": 200, "seed": 2}, {"selection": "count"}, {"folds": 5, "seed": 0}),
    ("nearest", {"n_episodes": 200, "seed": 2}, {"selection": "nearest"}, {"folds": 5, "seed": 0}),
    (
        "excursion",
        {"n_episodes": 200, "seed": 2},
        {"detection": "excursion"},
        {"folds": 5, "seed": 0},
    ),
    (
        "timestamps",
        {"n_episodes": 200, "seed": 3, "scenario": "hard"},
        {"supervision": "timestamps"},
        {"folds": 5, "seed": 0},
    ),
    (
        "more",
        {"n_episodes": 200, "seed": 3, "scenario": "hard"},
        {"max_shapelets": 2},
        {"folds": 5, "seed": 0},
    ),
    (
        "more-timestamps",
        {"n_episodes": 200, "seed": 4, "scenario": "hard"},
        {"max_shapelets": 2, "supervision": "timestamps"},
        {"folds": 5, "seed": 0},
    ),
    (
        "tune",
        {"n_episodes": 200, "seed": 5},
        {"tune": "auto", "n_jobs": 1},
        {"folds": 3, "seed": 0},
    ),
    (
        "per-channel",
        {"n_episodes": 200, "seed": 6},
        {"sigma_min": "per-channel", "pruning": "extrema"},
        {"folds": 5, "seed": 0},
    ),
)


def _paper_script() -> Any:
    spec = importlib.util.spec_from_file_location(
        "paper_fingerprints", HERE / "paper_fingerprints.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def fingerprints(names: list[str] | None = None) -> dict[str, list[str]]:
    """Return per case the hashes of its fold models, in fold order."""
    from mtshapelets.simulation import simulate_wiping

    paper = _paper_script()
    out = {}
    for name, data, params, split in CASES:
        if names and name not in names:
            continue
        sink: list[str] = []
        paper._cv(simulate_wiping(**data), params, sink, {}, **split)
        out[name] = sink
        print(f"{name}: {len(sink)} models", file=sys.stderr)
    return out


def main(argv: list[str] | None = None) -> int:
    """Write or compare the hashes."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--file", type=Path, default=REFERENCE, help="the recorded hashes")
    parser.add_argument("--write", action="store_true", help="record the hashes into FILE")
    parser.add_argument("--only", nargs="*", help="run only these cases")
    args = parser.parse_args(argv)
    env = _paper_script().environment()
    old = json.loads(args.file.read_text()) if args.file.exists() else {}
    if not args.write and old.get("environment") != env:
        print(
            f"learner fingerprints: recorded under {old.get('environment')}, this is {env}; "
            "record them again from the code before the change",
            file=sys.stderr,
        )
        return 2
    got = fingerprints(args.only)
    if args.write:  # the cases run are recorded; others already in FILE are kept
        args.file.write_text(
            json.dumps({**old, **got, "environment": env}, indent=1, sort_keys=True) + "\n"
        )
        print(f"wrote {args.file}")
        return 0
    changed = [k for k in got if got[k] != old.get(k)]
    for k in changed:
        print(f"learner fingerprints CHANGED: {k}", file=sys.stderr)
    if not changed:
        print(f"learner fingerprints: unchanged ({', '.join(got)})")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.exit(main())
