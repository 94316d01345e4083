"""Online detection: the streaming detector equals the offline one, exactly."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.signal import argrelmin

import naive
from conftest import random_series
from mtshapelets.detection import detect_shapelet, minima_order
from mtshapelets.distance import distance_profile
from mtshapelets.errors import DataError
from mtshapelets.shapelet import Event, Shapelet
from mtshapelets.streaming import StreamingDetector, confirmation_latency

# ----------------------------------------------------------------- helpers


def offline(shapelets, series, sigma_min, metric="manhattan", minima_window=0.5):
    """The reference: det.detect(series) = union of Alg. 4 over the shapelets."""
    events = [
        e for s in shapelets for e in detect_shapelet(s, series, sigma_min, metric, minima_window)
    ]
    return sorted(events, key=lambda e: (e.index, e.label))


def feed(stream, series, blocks=None, rng=None):
    """Feed ``series`` sample by sample (blocks=None), in random blocks, or as given."""
    out = []
    n = series.shape[0]
    if blocks is None:
        for row in series:
            out += stream.update(row)
    elif blocks == "random":
        i = 0
        while i < n:
            b = int(rng.integers(1, 40))
            out += stream.update(series[i : i + b])
            i += b
    else:
        i = 0
        for b in blocks:
            out += stream.update(series[i : i + b])
            i += b
        assert i >= n
    out += stream.finish()
    return out


def key(events):
    return sorted((e.index, e.label) for e in events)


def assert_same(got, ref):
    assert key(got) == key(ref)
    gd = {(e.index, e.label): e.distance for e in got}
    for e in ref:
        assert abs(gd[(e.index, e.label)] - e.distance) <= 1e-9
    assert all(e.latency is not None and e.latency >= 0 for e in got)


def cut_shapelets(rng, series, n_shapelets, lengths, sigma_min, metric, hit_quantile=0.3):
    """Shapelets cut from the series (so matches exist), delta at a profile quantile."""
    n, d = series.shape
    out = []
    for c in range(n_shapelets):
        length = int(rng.choice(lengths))
        k = int(rng.integers(1, d + 1))
        dims = tuple(sorted(rng.choice(d, size=k, replace=False).tolist()))
        if n >= length and rng.random() < 0.7:
            a = int(rng.integers(0, n - length + 1))
            values = series[a : a + length, list(dims)] + 0.05 * rng.normal(size=(length, k))
        else:
            values = np.cumsum(rng.normal(size=(length, k)), axis=0)
        if n >= length:
            prof = distance_profile(values, series, dims, sigma_min, metric)
            delta = float(np.quantile(prof, hit_quantile))
        else:
            delta = 1.0
        out.append(Shapelet(f"class{c}", values, dims, delta, info_gain=1.0, density=0.0))
    return out


def naive_detect(shapelet, series, sigma_min, metric, minima_window):
    """Independent twin of Alg. 4: pure-Python profile (tests/naive.py) + scipy argrelmin."""
    length = shapelet.length
    if series.shape[0] < length:
        return []
    prof = naive.distance_profile(shapelet.values, series, shapelet.dims, sigma_min, metric)
    clipped = np.minimum(prof, shapelet.delta)
    idx = argrelmin(clipped, order=minima_order(length, minima_window), mode="clip")[0]
    return [Event(shapelet.label, int(i) + length // 2, float(prof[i])) for i in idx]


# ------------------------------------------------------------ equivalence


@pytest.mark.twin
@pytest.mark.parametrize("n_dims", [1, 3, 6])
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
@pytest.mark.parametrize("minima_window", [0.5, 1.0, 0.1])
def test_equals_offline_sample_by_sample_and_blocks(rng, n_dims, metric, minima_window):
    for _ in range(naive.rounds(3)):
        n = int(rng.integers(80, 400))
        series = random_series(rng, n, n_dims)
        sigma_min = float(rng.choice([0.0, 0.3, 2.0]))
        shps = cut_shapelets(rng, series, 5, [1, 2, 3, 16, 33, 50, 90], sigma_min, metric)
        ref = offline(shps, series, sigma_min, metric, minima_window)
        stream = StreamingDetector(
            shps, sigma_min=sigma_min, metric=metric, minima_window=minima_window, n_dims=n_dims
        )
        assert_same(feed(stream, series), ref)
        assert_same(feed(stream, series, "random", rng), ref)  # finish() reset the stream
        assert_same(feed(stream, series, [n]), ref)


def test_distances_bit_identical_and_events_exist(rng):
    series = random_series(rng, 600, 3)
    shps = cut_shapelets(rng, series, 8, [5, 16, 33, 50], 0.3, "manhattan")
    ref = offline(shps, series, 0.3)
    assert len(ref) >= 8  # the quantile thresholds do produce events
    got = feed(StreamingDetector(shps, sigma_min=0.3, n_dims=3), series, "random", rng)
    assert sorted((e.index, e.label, e.distance) for e in got) == sorted(
        (e.index, e.label, e.distance) for e in ref
    )


@pytest.mark.twin
def test_independent_twin_scipy_argrelmin(rng):
    for metric in ("manhattan", "euclidean"):
        series = random_series(rng, 150, 3)
        shps = cut_shapelets(rng, series, 3, [1, 2, 7, 20], 0.3, metric)
        ref = sorted(
            (e for s in shps for e in naive_detect(s, series, 0.3, metric, 0.5)),
            key=lambda e: (e.index, e.label),
        )
        got = feed(StreamingDetector(shps, sigma_min=0.3, metric=metric, n_dims=3), series)
        assert key(got) == key(ref)
        gd = {(e.index, e.label): e.distance for e in got}
        for e in ref:
            assert gd[(e.index, e.label)] == pytest.approx(e.distance, abs=1e-9)


@settings(
    max_examples=100,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)
@given(
    seed=st.integers(0, 2**32 - 1),
    n=st.integers(0, 260),
    n_dims=st.sampled_from([1, 2, 3, 6]),
    n_shapelets=st.integers(1, 5),
    metric=st.sampled_from(["manhattan", "euclidean"]),
    minima_window=st.sampled_from([0.05, 0.3, 0.5, 1.0, 2.0]),
    sigma_min=st.sampled_from([0.0, 0.1, 0.5, 5.0]),
    quantile=st.sampled_from([0.0, 0.1, 0.5, 1.0]),
)
def test_property_any_series_any_blocks(
    seed, n, n_dims, n_shapelets, metric, minima_window, sigma_min, quantile
):
    rng = np.random.default_rng(seed)
    series = random_series(rng, n, n_dims) if n else np.empty((0, n_dims))
    shps = cut_shapelets(
        rng, series, n_shapelets, [1, 2, 3, 8, 16, 40], sigma_min, metric, quantile
    )
    ref = offline(shps, series, sigma_min, metric, minima_window)
    stream = StreamingDetector(
        shps, sigma_min=sigma_min, metric=metric, minima_window=minima_window, n_dims=n_dims
    )
    assert_same(feed(stream, series, "random", rng), ref)
    assert_same(feed(stream, series), ref)


# ------------------------------------------------------------- edge cases


def test_series_shorter_than_shapelets(rng):
    series = random_series(rng, 30, 3)
    long = Shapelet("long", rng.normal(size=(40, 2)), (0, 2), 10.0, 1.0, 0.0)
    short = Shapelet("short", series[10:16, :1], (0,), 0.5, 1.0, 0.0)
    stream = StreamingDetector([long, short], sigma_min=0.1, n_dims=3)
    got = feed(stream, series)
    assert all(e.label == "short" for e in got)
    assert_same(got, offline([long, short], series, 0.1))
    # nothing at all from fewer samples than the shortest window
    assert feed(stream, series[:5]) == []
    assert stream.finish() == []  # finishing an empty stream is harmless


@pytest.mark.twin
def test_flat_stretches_and_exact_ties():
    # periodic signal: identical windows give bit-identical profile values (ties),
    # which a strict minimum must reject exactly as offline does
    period = np.r_[np.zeros(12), np.hanning(10) * 3, np.zeros(8)]
    series = np.c_[np.tile(period, 6), np.full(180, 0.7), np.tile(period[::-1], 6) * 0.01]
    shps = [
        Shapelet("flat", np.full((16, 1), 0.7), (1,), 0.5, 1.0, 0.0),  # everything ties
        Shapelet("bump", period[9:25, None], (0,), 0.4, 1.0, 0.0),
        Shapelet("tiny", period[::-1][5:25, None] * 0.01, (2,), 0.2, 1.0, 0.0),
        Shapelet("both", np.c_[period[5:21], period[::-1][5:21] * 0.01], (0, 2), 0.5, 1.0, 0.0),
    ]
    for sigma_min in (0.0, 0.05, 1.0):
        for metric in ("manhattan", "euclidean"):
            ref = offline(shps, series, sigma_min, metric)
            stream = StreamingDetector(shps, sigma_min=sigma_min, metric=metric, n_dims=3)
            got = feed(stream, series)
            assert_same(got, ref)
            assert not any(e.label == "flat" for e in got)
    assert any(e.label == "bump" for e in offline(shps, series, 0.05))


@pytest.mark.twin
def test_offset_zero_and_last_offset_never_reported():
    # the best match is the very first window (and, reversed, the very last)
    s = Shapelet("edge", np.array([[0.0], [5.0], [0.0], [1.0]]), (0,), 10.0, 1.0, 0.0)
    series = np.r_[[0.0, 5.0, 0.0, 1.0], np.linspace(1, 3, 20)][:, None]
    for x in (series, series[::-1].copy()):
        ref = offline([s], x, 0.1)
        got = feed(StreamingDetector([s], sigma_min=0.1, n_dims=1), x)
        assert_same(got, ref)
        assert all(0 < e.index - 2 < x.shape[0] - 4 for e in got)


def test_reset_and_mid_contact_start(rng):
    series = random_series(rng, 400, 3)
    shps = cut_shapelets(rng, series, 4, [16, 33], 0.3, "manhattan")
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3)
    stream.update(rng.normal(size=(123, 3)) * 50)
    assert stream.n_seen == 123
    stream.reset()
    assert stream.n_seen == 0
    assert_same(feed(stream, series), offline(shps, series, 0.3))
    # a stream that starts in the middle of a contact sees a series starting there
    for start in (7, 150, 333):
        tail = series[start:]
        got = feed(stream, tail, "random", rng)
        assert_same(got, offline(shps, tail, 0.3))
        assert stream.n_seen == 0  # finish() resets


def test_input_forms_give_the_same_events(rng):
    series = random_series(rng, 200, 3)
    shps = cut_shapelets(rng, series, 3, [10, 20], 0.3, "euclidean")
    ref = offline(shps, series, 0.3, "euclidean")
    stream = StreamingDetector(shps, sigma_min=0.3, metric="euclidean", n_dims=3)
    fortran = np.asfortranarray(series)
    wide = np.c_[series, np.zeros((200, 2))][:, :3]  # non-contiguous rows
    ro = series.copy()
    ro.flags.writeable = False
    forms = [
        lambda i: series[i].tolist(),  # lists
        lambda i: tuple(series[i]),
        lambda i: fortran[i],  # strided 1-D
        lambda i: wide[i],
        lambda i: ro[i],
        lambda i: series[i : i + 1],  # (1, D) block
        lambda i: fortran[i : i + 1],
    ]
    for form in forms:
        got = []
        for i in range(200):
            got += stream.update(form(i))
        got += stream.finish()
        assert_same(got, ref)
    ints = np.round(series * 10).astype(np.int64)  # integer input is converted
    got = stream.update(ints) + stream.finish()
    assert_same(got, offline(shps, ints.astype(np.float64), 0.3, "euclidean"))
    got = stream.update(fortran) + stream.finish()
    assert_same(got, ref)
    assert stream.update(np.empty((0, 3))) == []


def test_events_sorted_by_confirmation_then_index(rng):
    series = random_series(rng, 500, 3)
    shps = cut_shapelets(rng, series, 6, [4, 16, 50], 0.3, "manhattan", 0.4)
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3)
    got = stream.update(series)
    confirmed = [(e.index + e.latency, e.index, e.label) for e in got]
    assert confirmed == sorted(confirmed)
    assert len(got) > 3


def test_empty_model():
    stream = StreamingDetector([], sigma_min=0.1, n_dims=3)
    assert stream.update(np.ones(3)) == []
    assert stream.update(np.ones((10, 3))) == []
    assert stream.finish() == []
    assert stream.max_latency == 0


# ---------------------------------------------------------------- latency


@pytest.mark.parametrize("minima_window", [0.5, 1.0, 0.2])
def test_latency_formula_and_arrival(rng, minima_window):
    series = random_series(rng, 500, 3)
    shps = cut_shapelets(rng, series, 6, [1, 2, 5, 16, 33, 50], 0.3, "manhattan", 0.4)
    stream = StreamingDetector(shps, sigma_min=0.3, minima_window=minima_window, n_dims=3)
    by_label = {s.label: s for s in shps}
    arrivals = []
    for t, row in enumerate(series):
        arrivals += [(t, e) for e in stream.update(row)]
    tail = stream.finish()
    assert arrivals
    for t, e in arrivals:
        length = by_label[e.label].length
        k = minima_order(length, minima_window)
        # the formula of the docs, written out again: k + l - 1 - l // 2
        assert e.latency == k + length - 1 - length // 2
        assert e.latency == confirmation_latency(length, minima_window)
        assert e.latency == stream.latency[e.label]
        assert t == e.index + e.latency  # reported by the sample that confirmed it
        # and not earlier: the last sample it depends on is the confirming one
        offset = e.index - length // 2
        assert t == offset + k + length - 1
    for e in tail:
        assert e.latency == series.shape[0] - 1 - e.index
        assert 0 <= e.latency < stream.latency[e.label]
    assert stream.max_latency == max(stream.latency.values())
    assert_same(
        [e for _, e in arrivals] + tail, offline(shps, series, 0.3, "manhattan", minima_window)
    )


def test_latency_is_tight(rng):
    # one sample fewer than index + latency never confirms the event (its decision
    # depends on the profile at offset i + k, which needs that last sample); with
    # that sample it is confirmed
    series = random_series(rng, 300, 2)
    shps = cut_shapelets(rng, series, 3, [8, 20], 0.3, "manhattan", 0.3)
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=2)
    events = stream.update(series)
    stream.reset()
    assert events
    for e in events:
        upto = e.index + e.latency
        early = stream.update(series[:upto])
        assert (e.index, e.label) not in {(f.index, f.label) for f in early}
        now = stream.update(series[upto])
        assert (e.index, e.label) in {(f.index, f.label) for f in now}
        stream.reset()


def test_confirmation_latency_values():
    assert confirmation_latency(16) == 8 + 15 - 8
    assert confirmation_latency(50, 1.0) == 50 + 49 - 25
    assert confirmation_latency(2) == 1 + 1 - 1
    with pytest.raises(ValueError):
        confirmation_latency(0)


# ------------------------------------------------------------- validation


def test_nonfinite_sample_raises_and_leaves_state(rng):
    series = random_series(rng, 300, 3)
    shps = cut_shapelets(rng, series, 3, [10, 30], 0.3, "manhattan")
    ref = offline(shps, series, 0.3)
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3)
    got = []
    for t, row in enumerate(series):
        if t in (40, 170):
            bad = row.copy()
            bad[1] = np.nan
            with pytest.raises(DataError, match=rf"sample {t}, dimension 1: value nan"):
                stream.update(bad)
            with pytest.raises(DataError, match="not finite"):
                stream.update([1.0, np.inf, 0.0])
            block = series[t : t + 5].copy()
            block[3, 2] = -np.inf
            with pytest.raises(DataError, match=rf"sample {t + 3} \(row 3 of the block\)"):
                stream.update(block)
            assert stream.n_seen == t
        got += stream.update(row)
    got += stream.finish()
    assert_same(got, ref)


def test_bad_shapes_and_values():
    s = Shapelet("a", np.ones((4, 1)), (2,), 0.5, 1.0, 0.0)
    stream = StreamingDetector([s], sigma_min=0.1, n_dims=3)
    for bad in (np.ones(2), np.ones((4, 2)), np.ones((2, 2, 3)), 3.0, np.ones(4)):
        with pytest.raises(DataError, match=r"n_dims=3|shape"):
            stream.update(bad)
    with pytest.raises(DataError, match="numbers"):
        stream.update(["a", "b", "c"])
    assert stream.n_seen == 0
    with pytest.raises(ValueError, match="out of range"):
        StreamingDetector([s], sigma_min=0.1, n_dims=2)
    with pytest.raises(ValueError, match="metric"):
        StreamingDetector([s], sigma_min=0.1, metric="cosine", n_dims=3)
    with pytest.raises(ValueError, match="sigma_min"):
        StreamingDetector([s], sigma_min=-1.0, n_dims=3)
    with pytest.raises(ValueError, match="minima_window"):
        StreamingDetector([s], sigma_min=0.1, minima_window=0.0, n_dims=3)
    with pytest.raises(ValueError, match="n_dims"):
        StreamingDetector([s], sigma_min=0.1, n_dims=0)
    with pytest.raises(TypeError, match="Shapelet"):
        StreamingDetector([np.ones((4, 1))], sigma_min=0.1, n_dims=3)
    assert "1 shapelets" in repr(stream)


def test_properties():
    s = Shapelet("a", np.ones((10, 2)), (0, 1), 0.5, 1.0, 0.0)
    t = Shapelet("b", np.ones((33, 1)), (1,), 0.5, 1.0, 0.0)
    stream = StreamingDetector([s, t], sigma_min=0.2, metric="euclidean", n_dims=2)
    assert stream.shapelets == (s, t)
    assert (stream.n_dims, stream.sigma_min, stream.metric, stream.minima_window) == (
        2,
        0.2,
        "euclidean",
        0.5,
    )
    assert stream.latency == {"a": 5 + 9 - 5, "b": 16 + 32 - 16}
    assert stream.max_latency == 32


# ------------------------------------------------------------ pure Python


def test_kernels_without_jit(tmp_path):
    """numba does not bounds-check: run a small case with NUMBA_DISABLE_JIT=1."""
    code = textwrap.dedent(
        """
        import numba
        import numpy as np
        assert numba.config.DISABLE_JIT
        from mtshapelets.detection import detect_shapelet
        from mtshapelets.shapelet import Shapelet
        from mtshapelets.streaming import StreamingDetector
        rng = np.random.default_rng(3)
        x = np.cumsum(rng.normal(size=(70, 3)), axis=0)
        shps = [Shapelet("a", x[10:18, :2], (0, 1), 0.6, 1, 0),
                Shapelet("b", x[30:33, 2:], (2,), 0.8, 1, 0)]
        ref = sorted((e.index, e.label, e.distance) for s in shps
                     for e in detect_shapelet(s, x, 0.3, "euclidean"))
        st = StreamingDetector(shps, sigma_min=0.3, metric="euclidean", n_dims=3)
        got = [e for r in x[:40] for e in st.update(r)] + st.update(x[40:]) + st.finish()
        got = sorted((e.index, e.label, e.distance) for e in got)
        assert len(ref) > 0 and [g[:2] for g in got] == [r[:2] for r in ref], (got, ref)
        assert all(abs(g[2] - r[2]) < 1e-9 for g, r in zip(got, ref))
        print("ok")
        """
    )
    env = {**os.environ, "NUMBA_DISABLE_JIT": "1"}
    res = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120
    )
    assert res.returncode == 0, res.stderr[-2000:]
    assert res.stdout.strip() == "ok"


# ------------------------------------------------------- fitted detectors


@pytest.mark.parametrize(
    ("metric", "method"), [("manhattan", "paper"), ("euclidean", "paper"), ("manhattan", "default")]
)
def test_det_stream_equals_det_detect(metric, method):
    import mtshapelets as mts
    from toydata import toy_dataset

    series, labels, _ = toy_dataset(seed=5, n=30)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=5, metric=metric, method=method)
    det.fit(series, labels)
    stream = det.stream()
    assert isinstance(stream, StreamingDetector)
    rng = np.random.default_rng(1)
    total = 0
    for i, x in enumerate(series):
        ref = det.detect(x)
        assert_same(feed(stream, x, "random" if i % 2 else None, rng), ref)
        total += len(ref)
    # and on one long recording made of all episodes back to back (the count
    # cap is per series offline and since the last reset online: off here)
    det.count_caps_ = {}
    stream = det.stream()
    long = np.concatenate(series)
    assert_same(feed(stream, long, "random", rng), det.detect(long))
    assert total > 10


# ------------------------------------------------------- simulated data set


def _simulator():
    """``mts.simulate_wiping`` once the simulator exists, else None."""
    import mtshapelets as mts

    try:
        return mts.simulate_wiping
    except (ImportError, AttributeError):
        return None


@pytest.mark.slow
@pytest.mark.skipif(_simulator() is None, reason="simulator not available yet")
def test_equivalence_on_every_simulated_episode():
    """Online == offline on every episode of a simulated set, model fitted on it.

    The default set (460 episodes, default learning parameters) takes minutes
    to fit on 2 cores; it runs with ``MTSHAPELETS_FULL_CHECKS=1`` and in
    ``python -m benchmarks.bench_streaming --full``.  By default: the default
    simulator, 40 episodes, lengths 15/30.
    """
    import mtshapelets as mts

    full = os.environ.get("MTSHAPELETS_FULL_CHECKS") == "1"
    ds = _simulator()(seed=0) if full else _simulator()(n_episodes=40, seed=0)
    params = {} if full else {"sl_max": 30, "n_lengths": 2}
    det = mts.ShapeletEventDetector(**params).fit(ds.series, ds.labels)
    assert len(det.classes_) >= 5
    stream = det.stream()
    rng = np.random.default_rng(0)
    n_events = 0
    for i, series in enumerate(ds.series):
        ref = det.detect(series)
        got = feed(stream, series, "random" if i % 2 else None, rng)
        assert_same(got, ref)
        n_events += len(ref)
    assert n_events > len(ds.series) // 2
