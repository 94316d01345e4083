"""Selection against the nearest other class (issue 12.3, ``selection="nearest"``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

import naive
from mtshapelets import ShapeletEventDetector
from mtshapelets._bank import SeriesBank
from mtshapelets.learning.nearest import nearest_class, pair_gain, pool_distances
from mtshapelets.model_io import model_from_dict
from mtshapelets.shapelet import Shapelet

COMMON = {"sl_max": 12, "n_lengths": 2, "w_ext": 4, "sigma_min": 0.2, "count_cap": False}


def shared_step_data(n_a=12, n_b=2, n_neg=60, n_bumps=3, seed=0):
    """Class ``a``: a step up and, 40 samples later, a bump; class ``b``: the step alone.

    ``n_bumps`` unlabelled episodes hold a bump too.  A shapelet of the step
    fires in every ``a`` and ``b`` episode (``n_b`` false episodes), one of the
    bump in every ``a`` and bump episode (``n_bumps`` false episodes): on all
    negatives the step has the higher gain, against ``b`` the bump.
    """
    rng = np.random.default_rng(seed)
    bump = np.hanning(8) * 2.0
    series, labels = [], []
    for i in range(n_a + n_b + n_neg):
        x = rng.normal(0, 0.05, size=(100, 1))
        if i < n_a + n_b:
            t0 = int(rng.integers(15, 30))
            x[t0:, 0] += 2.0
            if i < n_a:
                x[t0 + 40 : t0 + 48, 0] += bump
        elif i < n_a + n_b + n_bumps:
            t0 = int(rng.integers(30, 80))
            x[t0 : t0 + 8, 0] += bump
        series.append(x)
        labels.append({"a"} if i < n_a else ({"b"} if i < n_a + n_b else set()))
    return series, labels


def _fired(det, series, c):
    return np.array([any(e.label == c for e in det.detect(x)) for x in series])


def test_nearest_picks_the_distinguishing_shape():
    series, labels = shared_step_data()
    is_a = np.array(["a" in lab for lab in labels])
    is_b = np.array(["b" in lab for lab in labels])
    gain = ShapeletEventDetector(method="paper", **COMMON).fit(series, labels)
    near = ShapeletEventDetector(method="paper", selection="nearest", **COMMON)
    near.fit(series, labels)
    # information gain takes the shared step: it fires in every episode of b
    fired = _fired(gain, series, "a")
    assert fired[is_a].all() and fired[is_b].all()
    # the nearest class of a is b, and the bump separates them
    prov = near.shapelets_["a"].provenance
    assert prov["selection"] == "nearest" and prov["nearest_class"] == "b"
    assert prov["pair_gain"] == pytest.approx(naive.entropy(2, 14))  # a perfect split
    fired = _fired(near, series, "a")
    assert fired[is_a].all() and not fired[is_b].any()
    assert near.shapelets_["a"].info_gain < gain.shapelets_["a"].info_gain
    assert "selection" not in gain.shapelets_["a"].provenance


def test_without_a_nearest_class_the_gain_selection_wins():
    # no b and no unlabelled bumps: the gain-best shapelet fires in no other class
    series, labels = shared_step_data(n_b=0, n_bumps=0)
    gain = ShapeletEventDetector(method="paper", **COMMON).fit(series, labels)
    near = ShapeletEventDetector(method="paper", selection="nearest", **COMMON)
    near.fit(series, labels)
    g, n = gain.shapelets_["a"], near.shapelets_["a"]
    assert n.provenance["nearest_class"] is None and n.provenance["pair_gain"] is None
    assert np.array_equal(g.values, n.values) and g.delta == n.delta and g.dims == n.dims


def test_nearest_class_by_rate_and_pair_gain_twin():
    y = {
        "c": np.array([1, 1, 1, 0, 0, 0, 0, 0, 0, 0], bool),
        # a big class: more fired episodes, lower rate
        "big": np.array([1, 0, 0, 1, 1, 1, 1, 1, 1, 0], bool),
        "small": np.array([0, 0, 0, 0, 0, 0, 0, 0, 1, 1], bool),
    }
    fired = np.array([1, 1, 1, 1, 1, 0, 0, 0, 1, 0], bool)
    # big: 3 of 6 episodes without c, small: 1 of 2; equal rates, more hits wins
    assert nearest_class(fired, y, "c") == ("big", 0.5)
    fired[3] = False  # big: 2 of 6
    assert nearest_class(fired, y, "c") == ("small", 0.5)
    assert nearest_class(fired, y, "c", min_rate=0.6) == (None, 0.5)
    assert nearest_class(np.array([1, 1, 1] + [0] * 7, bool), y, "c") == (None, 0.0)
    rng = np.random.default_rng(0)
    for _ in range(50):
        d = rng.uniform(0, 1, 10)
        pos, neg = rng.random(10) < 0.4, rng.random(10) < 0.4
        neg &= ~pos
        delta = float(rng.uniform(0, 1))
        keep = pos | neg
        want = naive.info_gain(d[keep], pos[keep], delta) if keep.any() else 0.0
        assert pair_gain(d, delta, pos, neg) == pytest.approx(want, abs=1e-12)


@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_pool_distances_equal_naive_bmd(metric):
    rng = np.random.default_rng(3)
    series = [np.cumsum(rng.normal(size=(int(rng.integers(20, 80)), 2)), axis=0) for _ in range(6)]
    series.append(np.zeros((4, 2)))  # shorter than every shapelet
    shps = []
    for k, (dims, length) in enumerate((((0,), 6), ((0, 1), 9), ((0,), 6), ((1,), 12))):
        w = series[k][3 : 3 + length][:, list(dims)]
        z = (w - w.mean(axis=0)) / np.maximum(w.std(axis=0), 0.2)
        shps.append(Shapelet("a", z, dims, 1.0, 0.1, 0.0))
    got = pool_distances(SeriesBank(series, 0.2), shps, metric == "euclidean")
    for k, s in enumerate(shps):
        want = [naive.bmd(s.values, t, s.dims, 0.2, metric) for t in series]
        np.testing.assert_allclose(got[k], want, rtol=1e-9, atol=1e-9)


def test_nearest_stream_equals_offline_and_model_round_trip():
    series, labels = shared_step_data(n_neg=30)
    det = ShapeletEventDetector(selection="nearest", **COMMON).fit(series, labels)
    assert det.rules()["selection"] == "nearest"
    for x in series[:20]:
        stream = det.stream()
        got = []
        for i in range(0, x.shape[0], 7):
            got += stream.update(x[i : i + 7])
        got += stream.finish()
        key = sorted((e.index, e.label, e.distance) for e in got)
        assert key == sorted((e.index, e.label, e.distance) for e in det.detect(x))
    data = json.loads(json.dumps(det.to_dict()))
    assert data["params"]["selection"] == "nearest"
    back = model_from_dict(data, ShapeletEventDetector)
    assert back.shapelets_["a"].provenance["nearest_class"] == "b"
    for x in series:
        assert back.detect(x) == det.detect(x)


def test_nearest_runs_as_one_search_whatever_n_jobs():
    series, labels = shared_step_data(n_neg=30)
    one = ShapeletEventDetector(selection="nearest", **COMMON).fit(series, labels)
    two = ShapeletEventDetector(selection="nearest", n_jobs=2, **COMMON).fit(series, labels)
    for c in one.shapelets_:
        assert np.array_equal(one.shapelets_[c].values, two.shapelets_[c].values)
        assert one.shapelets_[c].provenance == two.shapelets_[c].provenance
