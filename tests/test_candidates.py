"""Candidate extraction (Alg. 5) and leader clustering (Alg. 6)."""

import numpy as np
import pytest

import mtshapelets as mts
import naive
from conftest import random_series
from mtshapelets._bank import SeriesBank
from mtshapelets.learning.candidates import (
    bank_extrema,
    class_candidates,
    extrema_indices,
    leader_cluster,
)


@pytest.mark.twin
def test_extrema_match_scipy_twin(rng):
    for _ in range(20):
        x = random_series(rng, int(rng.integers(2, 300)), 1)[:, 0]
        w = int(rng.integers(1, 30))
        assert extrema_indices(x, w).tolist() == naive.extrema(x, w)


@pytest.mark.twin
def test_bank_extrema_match_scipy_twin_per_series_and_dimension(rng):
    # the parallel CSR builder: many series of every length from 1 on, three
    # dimensions, flat stretches (ties are never extrema), and a view of the
    # bank that repeats and reorders series (they share samples, not marks)
    series = [random_series(rng, int(rng.integers(1, 120)), 3) for _ in range(25)]
    series[3][10:40] = 1.5
    bank = SeriesBank(series, 0.2)
    order = [4, 4, 0, 24, 3, 3, 17]
    for b, members in ((bank, list(range(25))), (bank.subset(order), order)):
        for w in (1, 6):
            ptr, idx = bank_extrema(b, w)
            assert ptr.shape == (len(members) * 3 + 1,) and ptr[-1] == idx.shape[0]
            for k, e in enumerate(members):
                for x in range(3):
                    got = idx[ptr[k * 3 + x] : ptr[k * 3 + x + 1]].tolist()
                    assert got == naive.extrema(series[e][:, x], w), (e, x, w)


@pytest.mark.twin
def test_extrema_of_known_signal():
    x = np.zeros(40)
    x[20] = 5.0  # a spike: max of x at 20; diff max at 20 (rise), diff min at 21 (fall)
    assert extrema_indices(x, 5).tolist() == [20, 21]


@pytest.mark.twin
def test_clustering_finds_constructed_clusters(rng):
    tt = np.linspace(0, 2 * np.pi, 20)
    base = [np.sin(tt), -np.sin(tt), np.cos(2 * tt)]
    zb = [mts.znorm(b, 0.1) for b in base]
    assert min(np.abs(zb[i] - zb[j]).mean() for i in range(3) for j in range(i)) > 1.0
    cands, truth = [], []
    for _ in range(30):
        c = int(rng.integers(0, 3))
        w = base[c] + rng.normal(0, 0.05, 20)
        cands.append(mts.znorm(w, 0.1)[None, :])
        truth.append(c)
    cands = np.array(cands)
    kept = leader_cluster(cands, d_max=0.5, sigma_min=0.1)
    assert sorted(truth[i] for i in kept) == sorted(set(truth))  # one per cluster
    assert kept.tolist() == naive.leader_cluster(list(cands), 0.5, 0.1)


@pytest.mark.twin
def test_clustering_keeps_the_1nn_of_the_mean_not_the_leader():
    # members: a shape with a bump of -0.6, 0 and +0.6 on it; the leader is the
    # first (an edge) one, the 1-NN of the mean is the bump-free middle one.
    tt = np.linspace(0, 2 * np.pi, 12)
    bump = np.exp(-((tt - 2.0) ** 2))
    members = [np.sin(tt) + e * bump for e in (0.6, 0.0, -0.6)]
    cands = np.array([[mts.znorm(m, 0.01)] for m in members])
    kept = leader_cluster(cands, d_max=2.0, sigma_min=0.01)
    centre = mts.znorm(np.mean(cands[:, 0], axis=0), 0.01)
    dists = [np.abs(c[0] - centre).mean() for c in cands]
    assert dists[1] < min(dists[0], dists[2]) - 0.01  # a clear nearest, no tie
    assert kept.tolist() == [1]


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_clustering_matches_naive_on_random(rng, metric):
    for _ in range(5):
        k, length = int(rng.integers(1, 4)), int(rng.integers(2, 12))
        raw = rng.normal(size=(int(rng.integers(1, 40)), k, length)).cumsum(axis=2)
        cands = np.array([[mts.znorm(ch, 0.3) for ch in c] for c in raw])
        d_max = float(rng.uniform(0.2, 1.2))
        assert leader_cluster(cands, d_max, 0.3, metric).tolist() == naive.leader_cluster(
            list(cands), d_max, 0.3, metric
        )


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_clustering_matches_naive_on_tight_clusters_with_duplicates(rng, metric):
    # many rounds, most candidates already out of the pool when later centres
    # look for their 1-NN (the triangle-inequality skip), exact duplicates
    # (ties: lowest index) and flat windows (std below sigma_min)
    for _ in range(naive.rounds(3)):
        k, length = int(rng.integers(1, 4)), int(rng.integers(3, 15))
        shapes = rng.normal(size=(8, k, length)).cumsum(axis=2)
        shapes[0] = 0.01 * rng.normal(size=(k, length))  # flat
        raw = shapes[rng.integers(0, 8, 150)] + rng.normal(0, 0.15, (150, k, length))
        raw[100:110] = raw[20:30]  # duplicates
        cands = np.array([[mts.znorm(ch, 0.3) for ch in c] for c in raw])
        for d_max in (0.1, 0.35, 0.8):
            assert leader_cluster(cands, d_max, 0.3, metric).tolist() == naive.leader_cluster(
                list(cands), d_max, 0.3, metric
            )


def test_class_candidates_windows_centred_and_clipped(rng):
    series = [random_series(rng, 60, 2), random_series(rng, 30, 2)]
    bank = SeriesBank(series, 0.2)
    dims = np.array([0, 1])
    ex = {(e, x): extrema_indices(series[e][:, x], 4) for e in range(2) for x in range(2)}
    ptr, idx = bank_extrema(bank, 4)
    for e in range(2):
        for x in range(2):
            assert idx[ptr[e * 2 + x] : ptr[e * 2 + x + 1]].tolist() == ex[(e, x)].tolist()
    cs = class_candidates(bank, np.array([0, 1]), dims, 11, (ptr, idx), None, False)
    for e in range(2):
        centres = sorted(set(ex[(e, 0)].tolist()) | set(ex[(e, 1)].tolist()))
        starts = sorted({min(max(c - 5, 0), len(series[e]) - 11) for c in centres})
        assert cs.starts[cs.episodes == e].tolist() == starts
    i = 3
    e, s = cs.episodes[i], cs.starts[i]
    values = cs.values(bank)
    for xi in range(2):
        np.testing.assert_allclose(values[i, xi], mts.znorm(series[e][s : s + 11, xi], 0.2))


def test_no_pruning_gives_every_window(rng):
    series = [random_series(rng, 25, 1), random_series(rng, 8, 1), random_series(rng, 5, 1)]
    bank = SeriesBank(series, 0.2)
    cs = class_candidates(bank, np.array([0, 1, 2]), np.array([0]), 6, None, None, False)
    assert len(cs) == 20 + 3 + 0
    assert cs.values(bank).shape == (23, 1, 6)


def test_clustered_candidates_are_members(rng):
    series = [random_series(rng, 80, 2) for _ in range(4)]
    bank = SeriesBank(series, 0.2)
    full = class_candidates(
        bank, np.arange(4), np.array([1]), 12, bank_extrema(bank, 5), None, False
    )
    pruned = class_candidates(
        bank, np.arange(4), np.array([1]), 12, bank_extrema(bank, 5), 0.5, False
    )
    assert 0 < len(pruned) < len(full) and pruned.n_before_clustering == len(full)
    members = set(zip(full.episodes.tolist(), full.starts.tolist(), strict=True))
    assert set(zip(pruned.episodes.tolist(), pruned.starts.tolist(), strict=True)) <= members
    expected = leader_cluster(full.values(bank), 0.5, 0.2)
    assert pruned.starts.tolist() == full.starts[expected].tolist()


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_window_distance_read_from_the_bank_matches_the_gathered_window(rng, metric):
    # the clustering never materialises a candidate: it z-normalises each cell
    # as it reads it; that must be the distance between the gathered windows
    # (windows on a large offset and flat ones, std below sigma_min, included)
    from mtshapelets._kernels.cluster import dist_one, dist_window

    series = [random_series(rng, 70, 3) + 50.0, np.full((30, 3), 2.0), random_series(rng, 12, 3)]
    bank = SeriesBank(series, 0.3)
    euclid = metric == "euclidean"
    for dims, length in (((0,), 1), ((1, 2), 7), ((0, 1, 2), 12)):
        d = np.array(dims, dtype=np.int64)
        mean, inv = bank.stats(length)
        starts = [bank.offsets[e] + s for e in range(3) for s in (0, bank.lengths[e] - length)]
        vals = [
            class_candidates(bank, np.array([e]), d, length, None, None, euclid).values(bank)
            for e in range(3)
        ]
        flat = np.concatenate([v[[0, -1]] for v in vals]).reshape(len(starts), -1)
        for a, p in enumerate(starts):
            for b in range(len(starts)):
                got = dist_window(bank.data, mean, inv, d, int(p), length, flat[b], euclid)
                assert got == pytest.approx(dist_one(flat[a], flat[b], euclid), abs=1e-12)


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_clustering_matches_naive_on_near_flat_windows_and_edge_lengths(rng, metric):
    # mostly near-flat windows (std below sigma_min, so tiny z values: one big
    # cluster, whose members the triangle bound through the leader decides
    # without their distance), some shapes and exact constants; lengths 1-9
    for _ in range(naive.rounds(2)):
        for length in (1, 2, 3, 4, 5, 8, 9):
            k, n = int(rng.integers(1, 4)), 60
            raw = 0.05 * rng.normal(size=(n, k, length))
            shaped = rng.random(n) < 0.25
            raw[shaped] = rng.normal(size=(int(shaped.sum()), k, length)).cumsum(axis=2)
            raw[5:8] = 1.0  # constant windows
            cands = np.array([[mts.znorm(ch, 0.3) for ch in c] for c in raw])
            for d_max in (0.05, 0.3, 0.8):
                assert leader_cluster(cands, d_max, 0.3, metric).tolist() == naive.leader_cluster(
                    list(cands), d_max, 0.3, metric
                )


@pytest.mark.twin
def test_window_sum_adds_each_cell_as_the_plain_loop(rng):
    # add_window reads contiguous slices (so it vectorises); every cell must
    # still be acc + (x - mu) * sc, bit for bit the plain loop over the bank
    from mtshapelets._kernels.cluster import add_window

    series = [random_series(rng, 70, 3) + 50.0, np.full((30, 3), 2.0), random_series(rng, 12, 3)]
    bank = SeriesBank(series, 0.3)
    for dims, length in (((0,), 1), ((2,), 4), ((1, 2), 5), ((0, 1, 2), 12)):
        d = np.array(dims, dtype=np.int64)
        mean, inv = bank.stats(length)
        acc = rng.normal(size=len(dims) * length)
        want = acc.copy()
        for e in range(3):
            for s in (0, int(bank.lengths[e]) - length):
                p = int(bank.offsets[e]) + s
                add_window(bank.data, mean, inv, d, p, length, acc)
                for xi, row in enumerate(dims):
                    for j in range(length):
                        want[xi * length + j] += (bank.data[row, p + j] - mean[row, p]) * inv[
                            row, p
                        ]
        assert acc.tolist() == want.tolist()


def _subset_by_subset(bank, positives, subsets, length, extrema, d_max, euclid):
    """The plain route: candidates and clustering of each subset on its own."""
    from mtshapelets.learning.candidates import cluster_sets

    out = []
    for dims in subsets:
        d = np.array(dims, dtype=np.int64)
        sets = [class_candidates(bank, p, d, length, extrema, None, euclid) for p in positives]
        out.append(cluster_sets(bank, sets, d_max, euclid))
    return out


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_subsets_clustered_together_match_one_at_a_time(rng, metric):
    # the shared first round (per-channel distances to a few leaders, member
    # sums per group of mark bits less the non-members) must keep the same
    # candidates, in the same order, as clustering each subset on its own;
    # near-flat and constant channels (one giant cluster), lengths 1-9,
    # with and without extrema, d_max small (many clusters) to large (one)
    from mtshapelets.learning.candidates import cluster_subsets
    from mtshapelets.learning.lengths import dimension_subsets

    euclid = metric == "euclidean"
    for _ in range(naive.rounds(2)):
        n_dims = int(rng.integers(2, 5))
        series = [random_series(rng, int(rng.integers(20, 70)), n_dims) for _ in range(7)]
        series[2][:, -1] = 3.0  # a constant channel
        for s in series[3:5]:
            s[:, 0] = 0.01 * s[:, 0]  # near flat: std below sigma_min
        bank = SeriesBank(series, 0.3)
        positives = [np.array([0, 1, 2, 3]), np.array([2, 4, 5, 6]), np.array([1])]
        subsets = dimension_subsets(n_dims)
        # without JIT (plain Python, minutes) the edge length and one other
        for length in (1, 5) if naive.NO_JIT else (1, 2, 5, 9):
            for extrema in (bank_extrema(bank, 3), None):
                for d_max in (0.05, 1.5) if naive.NO_JIT else (0.05, 0.4, 1.5):
                    got = cluster_subsets(bank, positives, subsets, length, extrema, d_max, euclid)
                    want = _subset_by_subset(
                        bank, positives, subsets, length, extrema, d_max, euclid
                    )
                    for gs, ws in zip(got, want, strict=True):
                        for g, w in zip(gs, ws, strict=True):
                            assert g.dims.tolist() == w.dims.tolist()
                            assert g.episodes.tolist() == w.episodes.tolist()
                            assert g.starts.tolist() == w.starts.tolist()
                            assert g.n_before_clustering == w.n_before_clustering


def test_subsets_clustered_together_fall_back_when_the_buffer_is_short(rng):
    # d_max tiny on white noise: every candidate is its own cluster and its
    # own 1-NN, so the kept candidates of all subsets together outgrow the
    # kernel's buffer; that class is then clustered subset by subset, with
    # the same result
    from mtshapelets._kernels import cluster as kc
    from mtshapelets.learning.candidates import cluster_subsets
    from mtshapelets.learning.lengths import dimension_subsets

    series = [rng.normal(size=(60, 2)) for _ in range(3)]
    bank = SeriesBank(series, 0.3)
    positives = [np.array([0, 1, 2])]
    subsets = dimension_subsets(2)
    got = cluster_subsets(bank, positives, subsets, 8, None, 1e-9, False)
    mean, inv = bank.stats(8)
    upos = np.concatenate([bank.offsets[e] + np.arange(53) for e in range(3)]).astype(np.int64)
    bits = np.array([1, 2, 3], dtype=np.int64)
    _, _, _, ok = kc.cluster_subsets(
        bank.data,
        mean,
        inv,
        upos,
        np.full(upos.shape[0], 3, dtype=np.int64),
        np.array([0, upos.shape[0]], dtype=np.int64),
        (bits, np.array([0, 1, 2, 4], dtype=np.int64), np.array([0, 1, 0, 1], dtype=np.int64)),
        np.zeros(1, dtype=np.int64),
        8,
        1e-9,
        0.3,
        False,
    )
    assert not ok[0]
    want = _subset_by_subset(bank, positives, subsets, 8, None, 1e-9, False)
    for gs, ws in zip(got, want, strict=True):
        assert gs[0].starts.tolist() == ws[0].starts.tolist() and len(gs[0]) == 159


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_distance_below_a_limit_is_the_distance_or_certainly_beyond(rng, metric):
    # dist_window_below gives dist_window bit for bit, or inf only where
    # dist_window exceeds the limit (constant and near-flat windows, lengths
    # 1-9, limits around the distance and exactly at it)
    from mtshapelets._kernels.cluster import dist_window, dist_window_below

    euclid = metric == "euclidean"
    series = [random_series(rng, 70, 3) + 50.0, np.full((30, 3), 2.0), random_series(rng, 12, 3)]
    bank = SeriesBank(series, 0.3)
    for dims in ((0,), (1, 2), (0, 1, 2)):
        d = np.array(dims, dtype=np.int64)
        for length in (1, 2, 3, 5, 9):
            mean, inv = bank.stats(length)
            for _ in range(20):
                e = int(rng.integers(0, 3))
                p = int(bank.offsets[e] + rng.integers(0, bank.lengths[e] - length + 1))
                v = rng.normal(size=len(dims) * length) * rng.choice([0.0, 0.05, 1.0])
                full = dist_window(bank.data, mean, inv, d, p, length, v, euclid)
                for limit in (full, full * rng.uniform(0.2, 1.5), 0.0, np.inf):
                    got = dist_window_below(bank.data, mean, inv, d, p, length, v, euclid, limit)
                    if got == np.inf:
                        assert full > limit
                    else:
                        assert got == full


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_clustering_with_d_max_zero_merges_only_exact_duplicates(rng, metric):
    # d_max 0: every leader is its own member (distance exactly 0), so the
    # clusters are the distinct windows; small, as every cluster is a round
    raw = rng.normal(size=(12, 2, 6)).cumsum(axis=2)
    raw[8:12] = raw[0:4]  # exact duplicates join their first copy
    cands = np.array([[mts.znorm(ch, 0.3) for ch in c] for c in raw])
    got = leader_cluster(cands, 0.0, 0.3, metric).tolist()
    assert got == naive.leader_cluster(list(cands), 0.0, 0.3, metric)
    assert sorted(set(got)) == list(range(8))


@pytest.mark.parametrize("dims", [3, 6])
def test_d_max_zero_keeps_every_distinct_candidate(dims):
    # d_max 0 (a legal value): every cluster holds its leader, so a fit runs and
    # keeps no more candidates than the extrema alone give
    ds = mts.simulate_wiping(16, seed=1, dims=dims)
    params = {"sl_max": 20, "n_lengths": 2, "method": "paper", "max_subset_size": 2}
    zero = mts.ShapeletEventDetector(d_max=0.0, **params).fit(ds.series, ds.labels)
    extrema = mts.ShapeletEventDetector(pruning="extrema", **params).fit(ds.series, ds.labels)
    assert 0 < zero.n_candidates_ <= extrema.n_candidates_
    assert zero.classes_
