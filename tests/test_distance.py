"""Fast distance kernels against their naive twins (Eq. 1-2)."""

import math

import numpy as np
import pytest

import mtshapelets as mts
import naive
from conftest import random_series


@pytest.mark.twin
def test_znorm_divides_when_std_reaches_sigma_min():
    w = np.array([1.0, 2.0, 3.0])
    sd = math.sqrt(2 / 3)
    np.testing.assert_allclose(mts.znorm(w, sigma_min=sd), [-1 / sd, 0, 1 / sd])


@pytest.mark.twin
def test_znorm_only_centres_below_sigma_min():
    w = np.array([1.0, 2.0, 3.0])
    sd = math.sqrt(2 / 3)
    np.testing.assert_allclose(mts.znorm(w, sigma_min=sd + 1e-9), [-1, 0, 1])


@pytest.mark.twin
def test_znorm_constant_window_is_zero():
    np.testing.assert_array_equal(mts.znorm(np.full(7, 4.2), sigma_min=0.0), np.zeros(7))


@pytest.mark.twin
def test_bmd_tiny_known_pair():
    # shapelet [0, 2] -> z = [-1, 1]; series windows: [1,1] flat -> z=[0,0]; [1,3] -> [-1,1]
    s = np.array([[0.0], [2.0]])
    t = np.array([[1.0], [1.0], [3.0]])
    prof = mts.distance_profile(s, t, dims=(0,), sigma_min=0.5)
    np.testing.assert_allclose(prof, [1.0, 0.0])  # (|−1−0| + |1−0|) / 2 = 1
    assert mts.bmd(s, t, dims=(0,), sigma_min=0.5) == 0.0
    # Euclidean: sqrt((1 + 1) / 2) = 1
    np.testing.assert_allclose(
        mts.distance_profile(s, t, dims=(0,), sigma_min=0.5, metric="euclidean"), [1.0, 0.0]
    )


@pytest.mark.twin
def test_bmd_two_dims_averages_over_cells():
    s = np.array([[0.0, 0.0], [2.0, 2.0]])
    t = np.array([[0.0, 5.0], [2.0, 5.0]])  # dim 0 matches, dim 1 flat
    # dim0: 0; dim1: z(s)=[-1,1], z(u)=[0,0] -> 2; total 2 / (2*2) = 0.5
    assert mts.bmd(s, t, dims=(0, 1), sigma_min=0.1) == pytest.approx(0.5)


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
@pytest.mark.parametrize("d", [1, 2, 3, 6])
def test_distance_profile_matches_naive(rng, d, metric):
    for _ in range(6):
        n = int(rng.integers(1, 40))
        length = int(rng.integers(1, n + 1))
        t = random_series(rng, n, d)
        k = int(rng.integers(1, d + 1))
        dims = tuple(sorted(rng.choice(d, size=k, replace=False).tolist()))
        src = random_series(rng, length, k)
        sigma_min = float(rng.choice([0.0, rng.uniform(0.01, 2.0)]))
        fast = mts.distance_profile(src, t, dims=dims, sigma_min=sigma_min, metric=metric)
        slow = naive.distance_profile(src, t, dims, sigma_min, metric)
        np.testing.assert_allclose(fast, slow, rtol=0, atol=1e-8)


def test_series_of_exactly_shapelet_length(rng):
    t = random_series(rng, 9, 3)
    s = t[:, [0, 2]] * 2 + 1
    prof = mts.distance_profile(s, t, dims=(0, 2), sigma_min=0.1)
    assert prof.shape == (1,)
    assert prof[0] == pytest.approx(0.0, abs=1e-12)


def test_shorter_series_raises(rng):
    with pytest.raises(ValueError, match="shorter than the shapelet"):
        mts.distance_profile(np.zeros((5, 1)), np.zeros((4, 1)), dims=(0,), sigma_min=0.1)


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_bmd_matrix_matches_naive(rng, metric):
    for d in (1, 3, 6):
        series = [random_series(rng, int(rng.integers(3, 45)), d) for _ in range(7)]
        length = int(rng.integers(1, 12))
        k = int(rng.integers(1, d + 1))
        dims = tuple(sorted(rng.choice(d, size=k, replace=False).tolist()))
        shapelets = np.stack(
            [random_series(rng, length, k) for _ in range(int(rng.integers(1, 11)))]
        )
        sigma_min = float(rng.uniform(0.0, 1.5))
        fast = mts.bmd_matrix(shapelets, series, dims=dims, sigma_min=sigma_min, metric=metric)
        slow = naive.bmd_matrix(shapelets, series, dims, sigma_min, metric)
        assert fast.shape == (len(shapelets), len(series))
        np.testing.assert_array_equal(np.isinf(fast), np.isinf(slow))
        fin = np.isfinite(slow)
        np.testing.assert_allclose(fast[fin], slow[fin], rtol=0, atol=1e-8)


def test_bmd_matrix_short_series_is_inf(rng):
    series = [random_series(rng, 3, 2), random_series(rng, 20, 2)]
    m = mts.bmd_matrix(np.zeros((2, 5, 1)), series, dims=(1,), sigma_min=0.1)
    assert np.isinf(m[:, 0]).all() and np.isfinite(m[:, 1]).all()


@pytest.mark.twin
def test_bmd_equals_min_profile(rng):
    t = random_series(rng, 50, 3)
    s = random_series(rng, 10, 2)
    assert mts.bmd(s, t, dims=(0, 2), sigma_min=0.3) == pytest.approx(
        mts.distance_profile(s, t, dims=(0, 2), sigma_min=0.3).min(), abs=0
    )
    m = mts.bmd_matrix(s[None], [t], dims=(0, 2), sigma_min=0.3)
    assert m[0, 0] == pytest.approx(mts.bmd(s, t, dims=(0, 2), sigma_min=0.3), abs=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"metric": "cosine"}, "metric"),
        ({"sigma_min": -1}, "sigma_min"),
        ({"sigma_min": float("nan")}, "sigma_min"),
        ({"dims": (0, 5)}, "out of range"),
        ({"dims": (0, 0)}, "duplicates"),
        ({"dims": (0,)}, "columns"),
    ],
)
def test_bad_arguments_are_refused(kwargs, match):
    args = {"dims": (0, 1), "sigma_min": 0.1, **kwargs}
    with pytest.raises(ValueError, match=match):
        mts.distance_profile(np.zeros((3, 2)), np.zeros((10, 3)), **args)


def test_nan_input_is_refused():
    t = np.zeros((10, 2))
    t[3, 1] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        mts.bmd(np.zeros((3, 1)), t, dims=(1,), sigma_min=0.1)


def test_results_do_not_depend_on_threads(rng):
    import numba

    series = [random_series(rng, 200, 3) for _ in range(9)]
    shapelets = np.stack([random_series(rng, 20, 2) for _ in range(13)])
    before = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = mts.bmd_matrix(shapelets, series, dims=(0, 2), sigma_min=0.2)
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
        many = mts.bmd_matrix(shapelets, series, dims=(0, 2), sigma_min=0.2)
    finally:
        numba.set_num_threads(before)
    np.testing.assert_array_equal(one, many)


@pytest.mark.twin
def test_window_statistics_are_bit_for_bit_one_window_at_a_time(rng):
    # the tiled kernel sums windows side by side; each window's sums must still
    # run in sample order (the streaming kernel repeats that arithmetic), so the
    # comparison is exact: lengths 1 and n, tile edges, constant stretches and a
    # large offset
    from mtshapelets._kernels.stats import _TILE, window_mean_std

    cases = [(1, 1), (5, 5), (40, 1), (40, 7), (_TILE + 3, 4), (2 * _TILE + 9, 33), (700, 50)]
    for n, length in cases:
        x = rng.normal(size=n).cumsum() * rng.uniform(0.01, 5.0) + rng.uniform(-1e4, 1e4)
        x[n // 3 : n // 3 + 2 * length] = 2.5  # constant windows
        mean, std = window_mean_std(x, length)
        slow_mean, slow_std = naive.window_mean_std(x, length)
        assert mean.tolist() == slow_mean and std.tolist() == slow_std, (n, length)
    empty = window_mean_std(np.ones(3), 4)
    assert empty[0].shape == (0,) and empty[1].shape == (0,)


@pytest.mark.twin
def test_balanced_groups_partition_the_series_evenly(rng):
    from mtshapelets._kernels.distance import balanced_groups

    for n, groups in [(1, 1), (1, 4), (26, 2), (207, 2), (30, 3), (5, 8)]:
        cost = rng.integers(0, 500, n).astype(np.float64)
        ptr, items = balanced_groups(cost, groups)
        assert ptr.shape == (groups + 1,) and ptr[0] == 0 and ptr[-1] == n
        assert sorted(items.tolist()) == list(range(n))  # every series exactly once
        loads = []
        for g in range(groups):
            part = items[ptr[g] : ptr[g + 1]]
            assert part.tolist() == sorted(part.tolist())
            loads.append(cost[part].sum())
        # largest first to the lightest group: no two groups differ by more than one item
        assert max(loads) - min(loads) <= cost.max()
