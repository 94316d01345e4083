"""The threads behind numba's parallel kernels wait without spinning (issue 22).

A spinning OpenMP thread holds a core another process needs; with every core
busy the fit collapsed (docs/decisions/thread-wait-policy.md).  The policy is
set in the environment before numba starts its threads, unless the user set
one; the models never depend on the number of threads.
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets._config import THREAD_ENVIRONMENT

_PROBE = """
import os, json
import mtshapelets._kernels
print(json.dumps({k: os.environ.get(k) for k in %r}))
"""


def _environment_after_import(**env):
    base = {k: v for k, v in os.environ.items() if k not in THREAD_ENVIRONMENT}
    out = subprocess.run(
        [sys.executable, "-c", _PROBE % (list(THREAD_ENVIRONMENT),)],
        env={**base, **env},
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    return json.loads(out.stdout)


def test_importing_the_kernels_sets_a_passive_wait_policy():
    assert _environment_after_import() == {"OMP_WAIT_POLICY": "PASSIVE", "KMP_BLOCKTIME": "0"}


def test_a_policy_the_user_set_is_kept():
    got = _environment_after_import(OMP_WAIT_POLICY="ACTIVE")
    assert got["OMP_WAIT_POLICY"] == "ACTIVE"


@pytest.mark.slow
def test_models_do_not_depend_on_the_thread_count():
    ds = mts.simulate_wiping(n_episodes=40, seed=4)
    one = mts.ShapeletEventDetector(n_jobs=1).fit(ds)
    every = mts.ShapeletEventDetector(n_jobs=None).fit(ds)
    assert one.classes_ == every.classes_
    for c in one.classes_:
        a, b = one.shapelets_[c], every.shapelets_[c]
        assert (a.dims, a.delta, a.info_gain) == (b.dims, b.delta, b.info_gain)
        np.testing.assert_array_equal(a.values, b.values)
