"""The paper's method stays exact: fold models and demo tables match the recorded reference.

The reference ``tests/data/paper_fingerprints.json`` was recorded by
``scripts/paper_fingerprints.py --write`` on main before the thin-estimator
refactoring (issue 14), and again from that commit's code (1451b0f) when
the environment changed (numpy 2.4.6); every later change must leave it
unchanged.
"""

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location(
        "paper_fingerprints", ROOT / "scripts" / "paper_fingerprints.py"
    )
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.slow
def test_paper_method_fingerprints_unchanged():
    mod = _script()
    want = json.loads(mod.REFERENCE.read_text())
    if want.get("environment") != mod.environment():
        pytest.skip(
            f"reference recorded under {want.get('environment')}, this is {mod.environment()} "
            "(see scripts/paper_fingerprints.py)"
        )
    got = mod.fingerprints(extra=mod.PAPER)
    assert got["demo"]["table1"] == want["demo"]["table1"]
    for key in ("evaluate", "demo", "table2"):
        assert got[key] == want[key], f"{key} fingerprints changed"


def test_model_hash_ignores_run_dependent_fields():
    import numpy as np

    from mtshapelets import ShapeletEventDetector

    rng = np.random.default_rng(0)
    series = [rng.normal(size=(60, 2)) for _ in range(8)]
    for s in series[::2]:
        s[20:32, 0] += 4 * np.hanning(12)
    labels = [{"bump"} if i % 2 == 0 else set() for i in range(8)]
    det = ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, method="paper").fit(series, labels)
    mod = _script()
    h = mod.model_hash(det)
    det.fit_seconds_ += 1.0
    assert mod.model_hash(det) == h
    det.shapelets_["bump"].values[0, 0] += 1e-12
    assert mod.model_hash(det) != h
