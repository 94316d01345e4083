"""One z-normalisation floor per channel: twins, fit, detection, streaming, files, errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import naive
from conftest import random_series
from mtshapelets import ShapeletEventDetector
from mtshapelets._bank import kernel_floor
from mtshapelets._params import param
from mtshapelets.detection import detect_shapelet
from mtshapelets.distance import bmd_matrix, distance_profile
from mtshapelets.errors import DataError, ModelError
from mtshapelets.learning.lengths import per_channel_estimate, resolve_sigma_min
from mtshapelets.plotting.detection import place_shapelet
from mtshapelets.shapelet import Shapelet
from mtshapelets.streaming import StreamingDetector
from toydata import toy_dataset

# ------------------------------------------------------------------ twins


def znorm_floor(w, floor):
    """The per-channel rule written out: ``(w - mean) / max(std, floor)``."""
    w = [float(v) for v in w]
    n = len(w)
    mu = sum(w) / n
    sd = math.sqrt(sum((v - mu) ** 2 for v in w) / n)
    return [(v - mu) / max(sd, floor) for v in w]


def profile_twin(s, t, dims, floors, metric="manhattan"):
    """Distance profile with a per-channel floor on the series, floor 1 on the shapelet."""
    s = np.asarray(s, dtype=float)
    t = np.asarray(t, dtype=float)
    length = s.shape[0]
    out = []
    for i in range(t.shape[0] - length + 1):
        total = 0.0
        for xi, x in enumerate(dims):
            zs = znorm_floor(s[:, xi], 1.0)
            zu = znorm_floor(t[i : i + length, x], floors[x])
            for a, b in zip(zs, zu, strict=True):
                total += abs(a - b) if metric == "manhattan" else (a - b) ** 2
        total /= length * len(dims)
        out.append(total if metric == "manhattan" else math.sqrt(total))
    return np.array(out)


def series_with_plateaus(rng, n, d):
    x = random_series(rng, n, d, flat_fraction=0.4)
    x[n // 3 : n // 3 + 12, 0] = 2.5  # a constant window in channel 0
    return x * rng.uniform(0.01, 3.0, size=d)  # channels of different units


@pytest.mark.twin
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_profile_equals_twin(rng, metric):
    for _ in range(naive.rounds(8)):
        d = int(rng.integers(1, 5))
        t = series_with_plateaus(rng, int(rng.integers(20, 60)), d)
        length = int(rng.integers(2, 12))
        k = int(rng.integers(1, d + 1))
        dims = tuple(int(v) for v in rng.choice(d, size=k, replace=False))
        a = int(rng.integers(0, t.shape[0] - length + 1))
        s = t[a : a + length, list(dims)] + rng.normal(0, 0.01, size=(length, k))
        floors = tuple(float(v) for v in rng.uniform(0.005, 2.0, size=d))
        got = distance_profile(s, t, dims, floors, metric)
        want = profile_twin(s, t, dims, floors, metric)
        np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


@pytest.mark.twin
def test_bmd_matrix_equals_twin(rng):
    series = [series_with_plateaus(rng, int(rng.integers(15, 40)), 3) for _ in range(4)]
    shapelets = np.stack([series[0][2:10, :2], series[2][5:13, :2]])
    floors = (0.3, 0.02, 1.5)
    got = bmd_matrix(shapelets, series, (0, 1), floors)
    want = np.array([[profile_twin(s, t, (0, 1), floors).min() for t in series] for s in shapelets])
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


def test_floor_one_of_the_rescaled_channel_is_the_channel_floor(rng):
    # the identity the implementation rests on, for windows around the floor too
    for _ in range(200):
        s = float(rng.uniform(0.01, 5.0))
        w = rng.normal(0, s * rng.choice([0.0, 0.5, 0.999, 1.0, 1.001, 2.0]), size=9) + 3.0
        direct = znorm_floor(w, s)
        scaled = naive.znorm(w / s, 1.0)
        np.testing.assert_allclose(scaled, direct, rtol=1e-9, atol=1e-12)


@pytest.mark.twin
def test_per_channel_estimate_equals_twin(rng):
    episodes = [series_with_plateaus(rng, int(rng.integers(8, 40)), 3) for _ in range(7)]
    length = 6
    tops = []
    for e in episodes:
        if e.shape[0] < length:
            continue
        tops.append(
            [
                max(np.std(e[i : i + length, d]) for i in range(e.shape[0] - length + 1))
                for d in range(3)
            ]
        )
    want = np.median(np.array(tops), axis=0)
    np.testing.assert_allclose(per_channel_estimate(episodes, length), want, rtol=1e-12)


def test_per_channel_estimate_ignores_a_minority():
    rng = np.random.default_rng(3)
    quiet = [rng.normal(0, [0.1, 0.01], size=(60, 2)) for _ in range(9)]
    loud = [rng.normal(0, [5.0, 2.0], size=(60, 2)) for _ in range(4)]
    got = per_channel_estimate(quiet + loud, 10)
    alone = per_channel_estimate(quiet, 10)
    assert got[0] < 0.2 and got[1] < 0.02
    assert got[0] < 1.2 * alone[0] and got[1] < 1.2 * alone[1]
    # the old estimate is set by the loud pieces
    assert resolve_sigma_min(None, quiet + loud, [frozenset()] * 13, 10) > 2.0


def test_per_channel_estimate_errors():
    flat = [np.c_[np.zeros(20), np.arange(20.0)]]
    with pytest.raises(DataError, match="channel 0 is constant"):
        per_channel_estimate(flat, 4)
    with pytest.raises(DataError, match="shorter than 30"):
        per_channel_estimate(flat, 30)
    with pytest.raises(DataError, match="'per-channel' needs training episodes"):
        resolve_sigma_min("per-channel", flat, [frozenset({"a"})], 4)


# -------------------------------------------------------------- the model


def _fit(series, labels, sigma_min):
    return ShapeletEventDetector(sl_max=16, n_lengths=2, w_ext=5, sigma_min=sigma_min).fit(
        series, labels
    )


@pytest.fixture(scope="module")
def toy():
    series, labels, _ = toy_dataset(seed=2, n=24, length=(70, 100))
    return series, labels


def test_scalar_path_unchanged(toy):
    series, labels = toy
    a = _fit(series, labels, 0.3)
    assert a.sigma_min_ == 0.3 and isinstance(a.sigma_min_, float)
    assert kernel_floor(0.3) == (0.3, None)


def test_fit_is_unit_invariant(toy):
    # channel d in other units (times c_d) with its floor in those units: same model
    series, labels = toy
    floors = (0.3, 0.2, 0.4)
    c = np.array([1000.0, 0.01, 7.0])
    a = _fit(series, labels, list(floors))
    b = _fit([x * c for x in series], labels, list(np.array(floors) * c))
    assert a.sigma_min_ == floors
    assert a.classes_ == b.classes_
    for k in a.classes_:
        sa, sb = a.shapelets_[k], b.shapelets_[k]
        assert (sa.dims, sa.length, sa.provenance) == (sb.dims, sb.length, sb.provenance)
        np.testing.assert_allclose(sa.values, sb.values, rtol=1e-7, atol=1e-7)
        assert sa.delta == pytest.approx(sb.delta, rel=1e-6, abs=1e-9)
    ea = [(e.label, e.index) for e in a.detect(series[7])]
    eb = [(e.label, e.index) for e in b.detect(series[7] * c)]
    assert ea == eb


def test_per_channel_estimate_in_fit(toy):
    series, labels = toy
    det = _fit(series, labels, "per-channel")
    assert isinstance(det.sigma_min_, tuple) and len(det.sigma_min_) == 3
    empty = [x for x, y in zip(series, labels, strict=True) if not y]
    assert det.sigma_min_ == per_channel_estimate(empty, det.lengths_[0])
    assert det.sigma_min == "per-channel"


def test_detect_transform_and_save_load(toy, tmp_path):
    series, labels = toy
    det = _fit(series, labels, (0.3, 0.02, 0.5))
    path = tmp_path / "m.json"
    det.save(path)
    data = json.loads(path.read_text())
    assert data["sigma_min"] == [0.3, 0.02, 0.5]
    assert data["params"]["sigma_min"] == [0.3, 0.02, 0.5]
    back = ShapeletEventDetector.load(path)
    assert back.sigma_min_ == (0.3, 0.02, 0.5)
    for x in series[:6]:
        assert back.detect(x) == det.detect(x)
    np.testing.assert_array_equal(back.transform(series), det.transform(series))
    # detection = the twin's profile, clipped, minima
    s = det.shapelets_[det.classes_[0]]
    prof = profile_twin(s.values, series[8], s.dims, det.sigma_min_)
    np.testing.assert_allclose(
        distance_profile(s.values, series[8], s.dims, det.sigma_min_), prof, atol=1e-9
    )


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ([0.3, 0.3], "sigma_min has 2 values .one per channel. but n_dims is 3"),
        ([0.3, 0.0, 0.3], "sigma_min values must be finite numbers > 0"),
        ([0.3, -1.0, 0.3], "sigma_min values must be finite numbers > 0"),
        ([0.3, "x", 0.3], "sigma_min: expected a number"),
        (0.0, "sigma_min must be a finite number > 0"),
    ],
)
def test_load_refuses_bad_sigma(toy, tmp_path, value, match):
    series, labels = toy
    det = _fit(series, labels, 0.3)
    data = det.to_dict()
    data["sigma_min"] = value
    path = tmp_path / "m.json"
    path.write_text(json.dumps(data))
    with pytest.raises(ModelError, match=match):
        ShapeletEventDetector.load(path)


def test_load_refuses_non_finite_and_bad_params(toy, tmp_path):
    series, labels = toy
    data = _fit(series, labels, [0.3, 0.3, 0.3]).to_dict()
    path = tmp_path / "m.json"
    data["sigma_min"] = [0.3, math.inf, 0.3]
    path.write_text(json.dumps(data))  # Infinity: JSON that Python reads
    data["sigma_min"] = [0.3, 0.3, 0.3]
    with pytest.raises(ModelError, match="sigma_min: expected a finite number"):
        ShapeletEventDetector.load(path)
    data["params"]["sigma_min"] = [0.3, 0.3]
    path.write_text(json.dumps(data))
    with pytest.raises(ModelError, match="params: sigma_min has 2 values"):
        ShapeletEventDetector.load(path)


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (
            [0.3, 0.3],
            r"^sigma_min has 2 values \(one per channel\) but the data have D=3 channels$",
        ),
        ([0.3, 0.0, 0.3], "sigma_min must be a finite number > 0 or a sequence"),
        ([0.3, math.nan, 0.3], "sigma_min must be a finite number > 0 or a sequence"),
        (-1.0, "sigma_min must be a finite number > 0"),
        ("auto", "sigma_min must be a finite number > 0"),
    ],
)
def test_fit_refuses_bad_sigma(toy, value, match):
    series, labels = toy
    with pytest.raises(ValueError, match=match):
        _fit(series[:8], labels[:8], value)


def test_cli_parse():
    dom = param("sigma_min").domain
    assert dom.parse("0.3,0.3,0.3,0.02,0.02,0.02") == (0.3, 0.3, 0.3, 0.02, 0.02, 0.02)
    assert dom.parse("0.4") == 0.4
    assert dom.parse("per-channel") == "per-channel"
    for bad in ("0.3,0", "0.3,,0.3", "-1", "nan", "x"):
        with pytest.raises(ValueError, match="expected a positive number, one per channel"):
            dom.parse(bad)


def test_place_shapelet_per_channel(rng):
    w = np.c_[np.linspace(0, 1, 9), np.full(9, 2.0) + 0.001 * rng.normal(size=9)]
    floors = np.array([0.1, 0.5])
    z = np.c_[znorm_floor(w[:, 0], 0.1), znorm_floor(w[:, 1], 0.5)]
    np.testing.assert_allclose(place_shapelet(z, w, floors), w, atol=1e-12)


# --------------------------------------------------------------- streaming


def _feed(stream, x, rng, blocks):
    out = []
    if blocks:
        i = 0
        while i < x.shape[0]:
            b = int(rng.integers(1, 30))
            out += stream.update(x[i : i + b])
            i += b
    else:
        for row in x:
            out += stream.update(row)
    return out + stream.finish()


def test_streaming_equals_offline_per_channel(rng):
    for r in range(naive.rounds(6)):
        d = 3
        x = series_with_plateaus(rng, 200, d)
        floors = tuple(float(v) for v in rng.uniform(0.01, 2.0, size=d))
        shps = []
        for c in range(3):
            length = int(rng.integers(4, 20))
            dims = tuple(sorted(int(v) for v in rng.choice(d, size=1 + c % d, replace=False)))
            a = int(rng.integers(0, 200 - length))
            raw = x[a : a + length, list(dims)]
            values = np.column_stack(
                [znorm_floor(raw[:, j], floors[dims[j]]) for j in range(len(dims))]
            )
            prof = distance_profile(values, x, dims, floors)
            shps.append(Shapelet(f"c{c}", values, dims, float(np.quantile(prof, 0.3)), 1.0, 0.0))
        ref = sorted(
            (e for s in shps for e in detect_shapelet(s, x, floors)),
            key=lambda e: (e.index, e.label),
        )
        assert ref
        stream = StreamingDetector(shps, sigma_min=floors, n_dims=d)
        got = _feed(stream, x, rng, blocks=r % 2 == 1)
        assert sorted((e.index, e.label, e.distance) for e in got) == sorted(
            (e.index, e.label, e.distance) for e in ref
        )


def test_model_stream_equals_detect_per_channel(toy):
    series, labels = toy
    # the count cap of the default learner needs the whole series (not causal)
    det = _fit(series, labels, "per-channel").set_params(count_cap=False)
    stream = det.stream()
    assert stream.sigma_min == det.sigma_min_
    rng = np.random.default_rng(0)
    long = np.concatenate(series[:10])
    got = _feed(stream, long, rng, blocks=True)
    ref = det.detect(long)
    assert [
        (e.index, e.label, e.distance) for e in sorted(got, key=lambda e: (e.index, e.label))
    ] == [(e.index, e.label, e.distance) for e in ref]
    # with sample times on the model's grid: the same events
    timed = StreamingDetector(det.stream().shapelets, sigma_min=det.sigma_min_, n_dims=3, rate=25.0)
    got_t = timed.update(long, t=np.arange(long.shape[0]) / 25.0) + timed.finish()
    assert sorted((e.index, e.label) for e in got_t) == [(e.index, e.label) for e in ref]


def test_streaming_refuses_wrong_length():
    s = Shapelet("a", np.arange(4.0)[:, None], (0,), delta=0.5, info_gain=1.0, density=0.0)
    with pytest.raises(ValueError, match="sigma_min has 2 values"):
        StreamingDetector([s], sigma_min=[0.1, 0.1], n_dims=3)


def test_crossval_describes_per_channel_estimates():
    from mtshapelets.evaluation.crossval import _estimated_range

    assert _estimated_range([0.31, 0.35]) == "0.31..0.35"
    assert _estimated_range([(0.3, 0.02), (0.31, 0.02)]) == "per channel 0.3..0.31, 0.02"
