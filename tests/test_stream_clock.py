"""Streams that lose samples keep their clock: sample times in StreamingDetector and resampling."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from conftest import random_series
from mtshapelets.detection import detect_shapelet
from mtshapelets.errors import DataError, TimeStampWarning
from mtshapelets.preprocessing import resample, resample_stamped
from mtshapelets.shapelet import Event, Shapelet
from mtshapelets.streaming import MAX_GAP_SHAPELETS, Gap, StreamingDetector, TimedEvent

RATE = 25.0


def offline(shapelets, series, sigma_min=0.3):
    events = [e for s in shapelets for e in detect_shapelet(s, series, sigma_min, "manhattan")]
    return sorted(events, key=lambda e: (e.index, e.label))


def shapelets_from(rng, series, n=4, lengths=(8, 16, 24)):
    """Shapelets cut from the series, delta at the 30 % quantile of their profile."""
    from mtshapelets.distance import distance_profile

    out = []
    for c in range(n):
        length = int(rng.choice(lengths))
        dims = (int(rng.integers(0, series.shape[1])),)
        a = int(rng.integers(0, series.shape[0] - length))
        values = series[a : a + length, list(dims)] + 0.05 * rng.normal(size=(length, 1))
        delta = float(np.quantile(distance_profile(values, series, dims, 0.3, "manhattan"), 0.3))
        out.append(Shapelet(f"c{c}", values, dims, delta, info_gain=1.0, density=0.0))
    return out


def key(events, shift=0):
    return sorted((e.index + shift, e.label) for e in events)


def assert_same(got, ref, shift=0):
    assert key(got) == key(ref, shift)
    gd = {(e.index, e.label): e.distance for e in got}
    for e in ref:
        assert gd[(e.index + shift, e.label)] == pytest.approx(e.distance, abs=1e-9)


def feed_timed(stream, series, times, blocks=None, rng=None):
    out = []
    if blocks is None:
        for x, t in zip(series, times, strict=True):
            out += stream.update(x, t)
    else:
        i = 0
        while i < series.shape[0]:
            b = int(rng.integers(1, 40))
            out += stream.update(series[i : i + b], times[i : i + b])
            i += b
    return out + stream.finish()


def linear_fill(series, keep):
    """The series with every dropped sample replaced by linear interpolation (the reference)."""
    idx = np.flatnonzero(keep)
    full = np.arange(series.shape[0])
    return np.column_stack([np.interp(full, idx, series[idx, c]) for c in range(series.shape[1])])


@pytest.fixture
def setup(rng):
    series = random_series(rng, 500, 3)
    shps = shapelets_from(rng, series)
    return series, shps


# ------------------------------------------------------------------ the clock


def test_times_on_the_grid_change_nothing(rng, setup):
    series, shps = setup
    ref = offline(shps, series)
    assert len(ref) >= 5
    # stamps jittered by up to 0.3 periods move no sample; a clock 0.5 % fast neither
    clock = 1000.0 + np.arange(500) / RATE * 1.005
    t = clock + rng.uniform(-0.3, 0.3, 500) / RATE
    for blocks in (None, "random"):
        stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE, max_gap=1.0)
        got = feed_timed(stream, series, t, blocks, rng)
        assert_same(got, ref)
        assert all(isinstance(e, TimedEvent) for e in got)
        # the event time is the grid time: the jitter smoothed out
        err = np.array([e.time - clock[e.index] for e in got])
        assert np.abs(err).max() < 0.15 / RATE
        assert all(e.latency >= 0 for e in got)
    # on an exact grid the time is the stamp itself
    t = 7.0 + np.arange(500) / RATE
    got = feed_timed(StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE), series, t)
    assert all(e.time == pytest.approx(t[e.index], abs=1e-9) for e in got)


def test_short_gaps_are_filled_linearly(rng, setup):
    series, shps = setup
    keep = rng.random(500) >= 0.05
    keep[:2] = True
    keep[-1] = True
    keep[200:203] = False  # a run of three lost samples
    t = 50.0 + np.arange(500) / RATE
    ref = offline(shps, linear_fill(series, keep))
    for blocks in (None, "random"):
        stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE, max_gap=1.0)
        got = feed_timed(stream, series[keep], t[keep], blocks, rng)
        assert_same(got, ref)
        # filled samples get interpolated times, real ones their own
        for e in got:
            assert e.time == pytest.approx(t[e.index], abs=1e-9)
        assert stream.gaps == ()


def test_long_gap_resets_and_is_reported(rng, setup):
    series, shps = setup
    a, b = series[:260], series[260:]
    t_a = 10.0 + np.arange(260) / RATE
    t_b = t_a[-1] + 2.0 + np.arange(240) / RATE  # 2 s without samples
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE, max_gap=1.0)
    got = stream.update(a, t_a)
    got += stream.update(b[:1], t_b[:1])
    (gap,) = stream.gaps
    assert gap == Gap(start=t_a[-1], end=t_b[0], index=259 + 50, missing=49)
    assert gap.duration == pytest.approx(2.0)
    got += stream.update(b[1:], t_b[1:])
    assert len(stream.gaps) == 1
    got += stream.finish()
    assert stream.gaps == ()  # finish() forgets the stream
    before = [e for e in got if e.index < gap.index]
    after = [e for e in got if e.index >= gap.index]
    # the first series ends at the gap (its last offsets decided as by finish)
    assert_same(before, offline(shps, a))
    assert_same(after, offline(shps, b), shift=gap.index)
    for e in before:
        assert e.time == pytest.approx(t_a[e.index])
    for e in after:
        assert e.time == pytest.approx(t_b[e.index - gap.index])
    assert before and after


def test_default_max_gap_and_from_model(setup):
    _, shps = setup
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE)
    longest = max(s.length for s in shps)
    assert stream.max_gap == pytest.approx(MAX_GAP_SHAPELETS * longest / RATE)
    assert StreamingDetector(shps, sigma_min=0.3, n_dims=3).max_gap is None


def test_duplicate_and_out_of_order_times_warn_and_skip(rng, setup):
    series, shps = setup
    t = (np.arange(500) / RATE).tolist()
    ref = offline(shps, series)
    xs, ts = list(series), list(t)
    # a duplicate of sample 100, a stale sample between 300 and 301, a too-early one
    xs.insert(101, series[100] + 5.0)
    ts.insert(101, t[100])
    xs.insert(302, series[50])
    ts.insert(302, t[50])
    xs.insert(403, series[3])
    ts.insert(403, t[400] + 0.1 / RATE)
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE, max_gap=1.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        got = feed_timed(stream, np.array(xs), np.array(ts))
    msgs = [str(w.message) for w in caught]
    assert all(w.category is TimeStampWarning for w in caught)
    assert msgs == [
        f"time {t[100]!r} repeats the time of the previous sample: sample skipped",
        f"time {t[50]!r} is before the previous sample's time {t[300]!r} (out of order): "
        "sample skipped",
        f"time {ts[403]!r} is only 0.004 s after the previous sample and falls on its grid "
        "sample (the model's sampling period is 0.04 s): sample skipped",
    ]
    assert_same(got, ref)


def test_block_with_bad_times_skips_only_those(rng, setup):
    series, shps = setup
    t = np.arange(500) / RATE
    t_bad = t.copy()
    t_bad[[40, 41]] = t[39]  # two repeats inside one block
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE, max_gap=1.0)
    with pytest.warns(TimeStampWarning, match="repeats"):
        got = stream.update(series, t_bad) + stream.finish()
    keep = np.ones(500, dtype=bool)
    keep[[40, 41]] = False
    # dropped, then the gap they leave (40, 41 missing before t[42]) is filled
    assert_same(got, offline(shps, linear_fill(series, keep)))


def test_timed_input_errors_leave_the_state(setup):
    series, shps = setup
    plain = StreamingDetector(shps, sigma_min=0.3, n_dims=3)
    with pytest.raises(DataError, match=r"needs the model's sampling rate: .*rate=HZ"):
        plain.update(series[0], 0.0)
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE)
    stream.update(series[:10], np.arange(10) / RATE)
    with pytest.raises(DataError, match="pass t= on every update"):
        stream.update(series[10])
    with pytest.raises(DataError, match=r"time nan of row 2 is not finite"):
        stream.update(series[10:13], [0.5, 0.54, math.nan])
    with pytest.raises(DataError, match=r"needs times of shape \(3,\)"):
        stream.update(series[10:13], [0.5, 0.54])
    with pytest.raises(DataError, match="one sample needs one time"):
        stream.update(series[10], [0.5])
    with pytest.raises(DataError, match=r"sample 10, dimension 1: value nan"):
        stream.update([1.0, math.nan, 0.0], 0.5)
    assert stream.n_seen == 10
    stream.reset()
    stream.update(series[:5])
    with pytest.raises(DataError, match="fed 5 samples without times; call reset"):
        stream.update(series[5], 1.0)
    for bad in ({"rate": 0.0}, {"rate": math.nan}, {"rate": "25"}, {"max_gap": 0.0}):
        with pytest.raises(ValueError, match=r"rate|max_gap"):
            StreamingDetector(shps, sigma_min=0.3, n_dims=3, **bad)


def test_untimed_stream_is_unchanged(setup):
    series, shps = setup
    stream = StreamingDetector(shps, sigma_min=0.3, n_dims=3, rate=RATE)
    got = stream.update(series) + stream.finish()
    assert all(type(e) is Event for e in got)
    assert_same(got, offline(shps, series))


# -------------------------------------------------------- resample_stamped


def test_resample_stamped_uniform_equals_resample(rng):
    x = np.cumsum(rng.normal(size=(800, 3)), axis=0)
    t = 1.7e9 + np.arange(800) / 100.0
    (seg,) = resample_stamped(t, x, 25.0)
    assert seg.index == 0
    assert np.array_equal(seg.values, resample(x, 100.0, 25.0))
    assert np.allclose(seg.times - t[0], np.arange(200) / 25.0, atol=1e-6)
    (same,) = resample_stamped(t, x, 100.0)
    assert np.array_equal(same.values, x)


def test_resample_stamped_counts_lost_samples(rng):
    n = 2000
    t = np.arange(n) / 100.0
    x = np.sin(2 * np.pi * 0.7 * t)[:, None]
    keep = rng.random(n) >= 0.05
    keep[[0, 899, 950, n - 1]] = True
    keep[900:950] = False  # a 0.5 s burst
    (seg,) = resample_stamped(t[keep], x[keep], 25.0)  # max_gap inf: filled
    assert seg.values.shape == (500, 1)  # the rate estimate counts lost messages: 100 Hz
    err = np.abs(seg.values[:, 0] - np.sin(2 * np.pi * 0.7 * seg.times))
    outside = (seg.times < 8.8) | (seg.times > 9.7)  # the burst itself is a straight line
    assert err[outside].max() < 0.01
    assert np.allclose(seg.times, np.arange(500) / 25.0, atol=1e-9)
    segs = resample_stamped(t[keep], x[keep], 25.0, max_gap=0.2)
    assert [s.index for s in segs] == [0, 238]
    assert segs[1].times[0] == pytest.approx(9.5)


def test_resample_stamped_order_and_duplicates():
    t = np.array([0.0, 0.01, 0.03, 0.02, 0.03, 0.04])
    x = np.arange(6.0)[:, None]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        (seg,) = resample_stamped(t, x, 100.0)
    assert [str(w.message) for w in caught] == [
        "sample 3: time 0.02 is before an earlier sample's (out of order): sorted into place",
        "time 0.03 repeats the time of the sample before: sample dropped",
    ]
    assert seg.values[:, 0].tolist() == [0.0, 1.0, 3.0, 2.0, 5.0]
    with pytest.raises(DataError, match="one time stamp gives no rate"):
        resample_stamped([0.0], [[1.0]], 25.0)
    with pytest.raises(DataError, match="max_gap"):
        resample_stamped(t, x, 25.0, max_gap=0)
    with pytest.raises(DataError, match=r"times: non-finite value at sample 1"):
        resample_stamped([0.0, math.nan], [[1.0], [2.0]], 25.0)
