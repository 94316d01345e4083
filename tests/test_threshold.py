"""Alg. 3 (KDE threshold, information gain) against brute force and by hand."""

import math

import numpy as np
import pytest

import naive
from mtshapelets.learning.thresholds import information_gain, train_threshold


def test_separable_threshold_lies_between_classes_with_full_gain():
    d = [0.10, 0.12, 0.15, 0.11, 0.80, 0.90, 0.85, 1.00]
    y = [1, 1, 1, 1, 0, 0, 0, 0]
    t = train_threshold(d, y)
    assert t.kind == "kde"
    assert 0.15 < t.delta < 0.80
    assert t.info_gain == pytest.approx(1.0)
    # at delta the two weighted densities are equal (P_c = 0.5)
    from scipy.stats import gaussian_kde

    fp, fn = gaussian_kde(np.array(d[:4])), gaussian_kde(np.array(d[4:]))
    assert fp(t.delta)[0] == pytest.approx(fn(t.delta)[0], rel=1e-6)
    assert t.density == pytest.approx(fp(t.delta)[0], rel=1e-9)


def test_negative_density_option():
    d = [0.10, 0.12, 0.15, 0.11, 0.80, 0.90, 0.85, 1.00]
    y = [1, 1, 1, 1, 0, 0, 0, 0]
    from scipy.stats import gaussian_kde

    t = train_threshold(d, y, tie_density="negative")
    assert t.density == pytest.approx(gaussian_kde(np.array(d[4:]))(t.delta)[0], rel=1e-9)


@pytest.mark.twin
def test_information_gain_by_hand():
    # 2 pos + 2 neg, split puts (pos, pos, neg) left: H = 1 - 3/4 * H(2/3)
    h23 = -(2 / 3 * math.log2(2 / 3) + 1 / 3 * math.log2(1 / 3))
    assert information_gain([0.1, 0.2, 0.3, 0.9], [1, 1, 0, 0], 0.5) == pytest.approx(
        1 - 0.75 * h23
    )
    assert information_gain([0.1, 0.2], [1, 1], 0.15) == 0.0


@pytest.mark.twin
@pytest.mark.parametrize("seed", range(25))
def test_matches_brute_force_on_overlapping_data(seed):
    rng = np.random.default_rng(seed)
    n_pos, n_neg = int(rng.integers(3, 40)), int(rng.integers(3, 80))
    pos = rng.normal(rng.uniform(0.2, 0.5), rng.uniform(0.02, 0.2), n_pos)
    neg = rng.normal(rng.uniform(0.3, 0.9), rng.uniform(0.02, 0.3), n_neg)
    d = np.abs(np.r_[pos, neg])
    y = np.r_[np.ones(n_pos, bool), np.zeros(n_neg, bool)]
    perm = rng.permutation(len(d))
    d, y = d[perm], y[perm]
    ref = naive.threshold(d, y)
    got = train_threshold(d, y)
    if ref is None:
        assert got.kind == "no-crossing"
        return
    assert got.kind == "kde"
    assert got.info_gain == pytest.approx(ref[1], abs=1e-12)
    assert naive.info_gain(d, y, got.delta) == pytest.approx(got.info_gain, abs=1e-12)
    if not np.isclose(got.delta, ref[0], atol=1e-7):
        # several crossings with the same gain: the lower density must win
        assert got.density <= ref[2] + 1e-12


def test_one_positive_episode_still_gives_threshold():
    d = [0.05, 0.7, 0.8, 0.9, 0.75]
    y = [1, 0, 0, 0, 0]
    t = train_threshold(d, y)
    assert t.kind == "degenerate"
    assert t.delta == pytest.approx((0.05 + 0.7) / 2)
    assert t.info_gain == pytest.approx(information_gain(d, y, t.delta))
    assert t.info_gain > 0.7


def test_all_distances_equal():
    t = train_threshold([0.3] * 6, [1, 1, 1, 0, 0, 0])
    assert t.kind == "degenerate"
    assert t.info_gain == 0.0
    assert math.isfinite(t.delta)


def test_no_negatives_and_no_positives():
    t = train_threshold([0.1, 0.2, 0.3], [1, 1, 1])
    assert math.isfinite(t.delta) and t.info_gain == 0.0
    t = train_threshold([0.1, 0.2, 0.3], [0, 0, 0])
    assert math.isfinite(t.delta) and t.info_gain == 0.0


def test_infinite_distances_count_as_far():
    d = [0.1, 0.12, 0.11, np.inf, 0.9, 0.95, 0.92]
    y = [1, 1, 1, 1, 0, 0, 0]
    t = train_threshold(d, y)
    assert 0.12 < t.delta < 0.9
    assert t.info_gain == pytest.approx(information_gain(d, y, t.delta))


def test_bad_input():
    with pytest.raises(ValueError, match="equal"):
        train_threshold([0.1, 0.2], [1])
    with pytest.raises(ValueError, match="NaN"):
        train_threshold([0.1, np.nan], [1, 0])


@pytest.mark.twin
def test_windowed_log_kde_matches_scipy_far_and_near():
    from scipy.stats import gaussian_kde

    from mtshapelets._kernels.threshold import log_kde, log_kde_sorted, scott_bandwidth

    rng = np.random.default_rng(7)
    for n in (2, 5, 60, 400):
        data = np.sort(np.r_[rng.normal(0.3, 0.05, n // 2), rng.normal(1.5, 0.2, n - n // 2)])
        h = scott_bandwidth(data)
        ref = gaussian_kde(data)
        for x in (-3.0, 0.0, 0.31, 0.9, 1.5, 40.0):
            assert log_kde_sorted(x, data, h) == pytest.approx(log_kde(x, data, h), rel=1e-12)
            if x < 5:
                assert log_kde(x, data, h) == pytest.approx(ref.logpdf(x)[0], rel=1e-9)


@pytest.mark.twin
def test_gain_upper_bound_bounds_every_completion():
    """The optimistic gain is >= the best split gain of any completed data set."""
    from mtshapelets._kernels.threshold import gain_upper_bound

    rng = np.random.default_rng(3)
    for _ in range(400):
        n, m = int(rng.integers(1, 10)), int(rng.integers(0, 6))
        d = rng.integers(0, 5, n + m).astype(float)
        y = rng.random(n + m) < rng.random()
        if rng.random() < 0.2:
            d[rng.integers(0, n + m)] = np.inf
        full = max(naive.info_gain(d, y, t) for t in [*np.unique(d), np.inf])
        ub = gain_upper_bound(d[:n], y[:n], float(y[n:].sum()), float((~y[n:]).sum()))
        assert full <= ub + 1e-12
        if m == 0:
            assert ub == pytest.approx(full, abs=1e-12)  # nothing unknown: exact


@pytest.mark.twin
def test_gain_upper_bounds_owned_uses_each_rows_class():
    from mtshapelets._kernels.threshold import gain_upper_bound, gain_upper_bounds_owned

    rng = np.random.default_rng(4)
    d = rng.integers(0, 6, (25, 9)).astype(float)
    owner = rng.integers(0, 3, 25)
    ys = rng.random((3, 9)) < 0.4
    pos, neg = np.array([0.0, 2.0, 5.0]), np.array([3.0, 0.0, 1.0])
    got = gain_upper_bounds_owned(d, owner, ys, pos, neg, np.full(3, np.inf))
    for i in range(25):
        k = owner[i]
        assert got[i] == gain_upper_bound(d[i], ys[k], pos[k], neg[k])
    # an early stop answers "does the bound reach it?" the same, for every row
    stop = np.array([0.2, 0.5, 0.05])
    early = gain_upper_bounds_owned(d, owner, ys, pos, neg, stop)
    for i in range(25):
        k = owner[i]
        assert (early[i] >= stop[k]) == (got[i] >= stop[k])
        assert early[i] <= got[i]
        if got[i] < stop[k]:
            assert early[i] == got[i]  # below the stop: the exact bound


@pytest.mark.twin
def test_gain_upper_bound_equals_every_split_and_corner():
    """Skipping splits inside a run of one label loses nothing (the gain is convex).

    The twin evaluates all four corners at every split between distinct
    distances; ties, groups with both labels, infinities and no known series
    at all included.
    """
    from mtshapelets._kernels.threshold import gain_upper_bound, info_gain

    def every_split(d, y, pos_rest, neg_rest):
        order = np.argsort(d, kind="mergesort")
        ds, ys = d[order], y[order]
        pos_all, n_all = ys.sum() + pos_rest, len(d) + pos_rest + neg_rest
        best = 0.0
        for k in range(len(d) + 1):
            if 0 < k < len(d) and ds[k] == ds[k - 1]:
                continue
            pl, nl = float(ys[:k].sum()), float(k - ys[:k].sum())
            for a in (0.0, pos_rest):
                for b in (0.0, neg_rest):
                    best = max(best, info_gain(pl + a, pl + nl + a + b, pos_all, n_all))
        return best

    rng = np.random.default_rng(5)
    for _ in range(500):
        n = int(rng.integers(0, 40))
        d = rng.integers(0, int(rng.integers(1, 12)), n).astype(float)
        if n and rng.random() < 0.2:
            d[rng.integers(0, n)] = np.inf
        y = rng.random(n) < rng.random()
        pos_rest, neg_rest = float(rng.integers(0, 8)), float(rng.integers(0, 8))
        ub = gain_upper_bound(d, y, pos_rest, neg_rest)
        assert ub == pytest.approx(every_split(d, y, pos_rest, neg_rest), abs=1e-12)


@pytest.mark.twin
def test_serial_and_parallel_row_kernels_agree_bit_for_bit():
    # the dispatchers run small calls in the calling thread: every row must be
    # the parallel kernel's, whichever runs (ties, inf and equal rows included)
    from mtshapelets._kernels import threshold as kt

    rng = np.random.default_rng(5)
    for rows, n in ((1, 2), (7, 9), (40, 30), (150, 60)):
        d = rng.integers(0, 6, (rows, n)).astype(float) + rng.random((rows, n)) * (
            rng.random() < 0.5
        )
        d[0] = 1.0  # all distances equal
        d[rng.random((rows, n)) < 0.05] = np.inf
        y = rng.random(n) < 0.4
        y[:2] = [True, False]
        owner = rng.integers(0, 3, rows)
        ys = rng.random((3, n)) < 0.4
        pos, neg = np.array([0.0, 2.0, 5.0]), np.array([3.0, 0.0, 1.0])
        for stop in (np.full(3, np.inf), np.array([0.2, 0.5, 0.05])):
            par = kt.gain_upper_bounds_owned(d, owner, ys, pos, neg, stop)
            assert (
                kt.gain_upper_bounds_serial(d, owner, ys, pos, neg, stop).tolist() == par.tolist()
            )
            assert kt.gain_upper_bounds(d, owner, ys, pos, neg, stop).tolist() == par.tolist()
        for neg_dens, floor in ((False, -np.inf), (True, 0.1)):
            par = kt.train_many(d, y, neg_dens, floor)
            for got in (
                kt.train_many_serial(d, y, neg_dens, floor),
                kt.train_rows(d, y, neg_dens, floor),
            ):
                for a, b in zip(got, par, strict=True):
                    np.testing.assert_array_equal(a, b)
