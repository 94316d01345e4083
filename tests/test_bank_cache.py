"""A bank holding one length's window statistics: the same model, each length computed few times."""

import dataclasses

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets import _bank
from mtshapelets._bank import SeriesBank
from mtshapelets.learning.lengths import candidate_lengths
from mtshapelets.learning.search import search
from mtshapelets.learning.state import MatchRule, SearchParams


@pytest.fixture(scope="module")
def data():
    ds = mts.simulate_wiping(n_episodes=60, seed=4)
    labels = [frozenset(lab) for lab in ds.labels]
    classes = tuple(sorted(set().union(*labels)))
    return [np.asarray(s) for s in ds.series], labels, classes


GAIN = SearchParams(candidate_lengths(36, 3), 0.5, 10, "both", False, False)
COUNT = dataclasses.replace(
    GAIN, selection="count", gain_slack=0.05, pool_size=8, match_rule=MatchRule()
)


def counting(monkeypatch):
    """Count the calls of the statistics kernel (and the lengths asked for)."""
    asked = []
    real = _bank._ks.bank_stats

    def spy(data, offsets, lengths, length, sigma_min):
        asked.append(int(length))
        return real(data, offsets, lengths, length, sigma_min)

    monkeypatch.setattr(_bank._ks, "bank_stats", spy)
    return asked


def test_stats_cache_evicts_the_oldest_length_and_recomputes_the_same_numbers():
    rng = np.random.default_rng(0)
    series = [rng.normal(size=(n, 3)) for n in (40, 7, 25)]
    free = SeriesBank(series, 0.3)
    one = SeriesBank(series, 0.3, max_lengths=1)
    two = SeriesBank(series, 0.3, max_lengths=2)
    for length in (7, 5, 7, 3, 5):
        for bank in (one, two):
            got = bank.stats(length)
            want = free.stats(length)
            np.testing.assert_array_equal(got[0], want[0])
            np.testing.assert_array_equal(got[1], want[1])
    assert sorted(free._stats) == [3, 5, 7]
    assert list(one._stats) == [5]
    assert list(two._stats) == [3, 5]
    # a view reads and fills its owner's cache
    view = one.subset(np.array([2, 0]))
    view.stats(3)
    assert list(one._stats) == [3] and view._stats == {}


@pytest.mark.parametrize("params", [GAIN, COUNT], ids=["gain", "count"])
def test_search_on_a_one_length_bank_finds_the_same_model(data, params, monkeypatch):
    series, labels, classes = data
    free = search(SeriesBank(series, 0.3), labels, classes, params)
    asked = counting(monkeypatch)
    one = search(SeriesBank(series, 0.3, max_lengths=1), labels, classes, params)
    assert one.keys == free.keys
    assert one.n_candidates == free.n_candidates and one.n_windows == free.n_windows
    for c in free.shapelets:
        a, b = free.shapelets[c], one.shapelets[c]
        np.testing.assert_array_equal(a.values, b.values)
        assert (a.dims, a.delta, a.provenance) == (b.dims, b.delta, b.provenance)
    for c in free.counts:
        np.testing.assert_array_equal(free.counts[c], one.counts[c])
    # the search goes length by length: each length's statistics are computed
    # a few times (once per phase), not once per (dimension subset, length) step
    n_steps = 7 * len(params.lengths)
    assert len(asked) <= 5 * len(params.lengths) < n_steps
    assert set(asked) == set(params.lengths)


def test_fit_holds_one_length_and_keeps_the_model(data, monkeypatch):
    series, labels, _ = data
    asked = counting(monkeypatch)
    det = mts.ShapeletEventDetector(sl_max=36, n_lengths=3, w_ext=10).fit(series, labels)
    assert len(asked) <= 5 * 3
    monkeypatch.setattr(_bank.SeriesBank, "__init__", _unlimited_init(_bank.SeriesBank.__init__))
    again = mts.ShapeletEventDetector(sl_max=36, n_lengths=3, w_ext=10).fit(series, labels)
    for c in det.classes_:
        a, b = det.shapelets_[c], again.shapelets_[c]
        np.testing.assert_array_equal(a.values, b.values)
        assert (a.dims, a.delta) == (b.dims, b.delta)


def _unlimited_init(init):
    def unlimited(self, series, sigma_min, max_lengths=None):
        init(self, series, sigma_min, None)

    return unlimited
