"""ShapeletEventDetector: learning (Alg. 1-3), detection (Alg. 4), persistence."""

import json

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets._bank import SeriesBank
from mtshapelets.errors import DataError, ModelError, NotFittedError
from toydata import toy_dataset

PARAMS = {"sl_max": 20, "n_lengths": 2, "w_ext": 8}


@pytest.fixture(scope="module")
def toy():
    return toy_dataset(seed=3)


@pytest.fixture(scope="module")
def fitted(toy):
    series, labels, _ = toy
    return mts.ShapeletEventDetector(**PARAMS).fit(series, labels)


def test_fit_returns_self_and_learns_every_class(toy):
    series, labels, _ = toy
    det = mts.ShapeletEventDetector(**PARAMS)
    assert det.fit(series, labels) is det
    assert set(det.shapelets_) == {"rise", "bump", "dip"}
    assert det.classes_ == ("bump", "dip", "rise")
    for c, s in det.shapelets_.items():
        assert s.label == c
        assert s.length in det.lengths_
        assert s.values.shape == (s.length, len(s.dims))
        p = np.mean([c in lab for lab in labels])
        h = -(p * np.log2(p) + (1 - p) * np.log2(1 - p))
        assert s.info_gain == pytest.approx(h)  # the toy classes separate perfectly
    assert det.n_candidates_ > 0 and det.n_windows_ > det.n_candidates_


def test_sigma_min_estimated_from_empty_episodes_of_this_fit(toy, fitted):
    series, labels, _ = toy
    empty = [s for s, lab in zip(series, labels, strict=True) if not lab]
    length = fitted.lengths_[0]
    expected = max(
        np.std(s[i : i + length, x])
        for s in empty
        for x in range(3)
        for i in range(len(s) - length + 1)
    )
    assert fitted.sigma_min_ == pytest.approx(expected, rel=1e-12)
    # a different training subset gives its own estimate (no leakage across folds)
    sub = mts.ShapeletEventDetector(**PARAMS).fit(series[1:], labels[1:])
    empty_sub = [s for s, lab in zip(series[1:], labels[1:], strict=True) if not lab]
    assert sub.sigma_min_ == pytest.approx(
        max(
            np.std(s[i : i + length, x])
            for s in empty_sub
            for x in range(3)
            for i in range(len(s) - length + 1)
        ),
        rel=1e-12,
    )


def test_detect_finds_the_events(toy, fitted):
    series, _, events = toy
    hits = misses = extra = 0
    for s, ev in zip(series, events, strict=True):
        found = fitted.detect(s)
        for c, idx in ev.items():
            for e in idx:
                if any(
                    f.label == c and abs(f.index - e) < fitted.shapelets_[c].length for f in found
                ):
                    hits += 1
                else:
                    misses += 1
        extra += sum(1 for f in found if f.label not in ev)
    assert misses <= 1 and extra <= 2 and hits > 30


def test_detected_distance_below_delta_and_sorted(toy, fitted):
    for s in toy[0][:10]:
        found = fitted.detect(s)
        assert found == sorted(found, key=lambda e: (e.index, e.label))
        for e in found:
            assert e.distance < fitted.shapelets_[e.label].delta
            assert 0 <= e.index < len(s)


def test_predict_and_transform_agree(toy, fitted):
    series, labels, _ = toy
    feats = fitted.transform(series)
    assert feats.shape == (len(series), 3)
    pred = fitted.predict(series)
    for row, p in zip(feats, pred, strict=True):
        assert p == {
            c for c, v in zip(fitted.classes_, row, strict=True) if v < fitted.shapelets_[c].delta
        }
    acc = np.mean([p == lab for p, lab in zip(pred, labels, strict=True)])
    assert acc > 0.9
    s = fitted.shapelets_["bump"]
    assert feats[5, 0] == pytest.approx(
        mts.bmd(s.values, series[5], dims=s.dims, sigma_min=fitted.sigma_min_), abs=1e-12
    )


def test_learned_shapelet_is_best_by_information_gain(toy, fitted):
    """No candidate of the winning (dims, length) beats the learned shapelet."""
    from mtshapelets.learning.thresholds import train_threshold

    series, labels, _ = toy
    s = fitted.shapelets_["dip"]
    y = np.array(["dip" in lab for lab in labels])
    bmds = mts.bmd_matrix(s.values[None], series, dims=s.dims, sigma_min=fitted.sigma_min_)[0]
    t = train_threshold(bmds, y)
    assert t.delta == pytest.approx(s.delta, abs=1e-9)
    assert t.info_gain == pytest.approx(s.info_gain, abs=1e-12)


def test_fits_are_deterministic_and_thread_independent(toy):
    series, labels, _ = toy
    a = mts.ShapeletEventDetector(**PARAMS, n_jobs=1).fit(series, labels)
    b = mts.ShapeletEventDetector(**PARAMS, n_jobs=2).fit(series, labels)
    c = mts.ShapeletEventDetector(**PARAMS, n_jobs=1).fit(series, labels)
    assert a.shapelets_ == b.shapelets_ == c.shapelets_
    assert a.sigma_min_ == b.sigma_min_


@pytest.mark.parametrize("pruning", ["both", "extrema", "cluster", "none"])
def test_every_pruning_mode_learns(toy, pruning):
    series, labels, _ = toy
    series, labels = series[:24], labels[:24]
    det = mts.ShapeletEventDetector(sl_max=14, n_lengths=1, w_ext=8, pruning=pruning)
    det.fit(series, labels)
    assert set(det.shapelets_) == set().union(*labels)
    counts = {}
    for p in ("both", "extrema", "cluster", "none"):
        counts[p] = (
            mts.ShapeletEventDetector(sl_max=14, n_lengths=1, w_ext=8, pruning=p)
            .fit(series, labels)
            .n_candidates_
        )
    assert counts["both"] <= counts["extrema"] < counts["none"]
    assert counts["cluster"] < counts["none"]
    assert counts["none"] == det.n_windows_


def test_variable_lengths_and_short_episodes():
    series, labels, _ = toy_dataset(seed=5, n=24, length=(30, 160))
    series = [*series, np.zeros((4, 3))]  # shorter than every candidate: BMD inf
    labels = [*labels, frozenset({"bump"})]
    det = mts.ShapeletEventDetector(**PARAMS).fit(series, labels)
    assert "bump" in det.shapelets_
    assert np.isinf(det.transform([np.zeros((4, 3))])).all()
    assert det.detect(np.zeros((4, 3))) == []


@pytest.mark.parametrize("d", [1, 6])
def test_any_number_of_dimensions(d):
    series, labels, _ = toy_dataset(seed=1, n=20, d=d)
    det = mts.ShapeletEventDetector(sl_max=14, n_lengths=1, w_ext=8).fit(series, labels)
    assert det.n_dims_ == d
    for s in det.shapelets_.values():
        assert all(0 <= x < d for x in s.dims)


def test_class_present_in_one_episode_only():
    series, labels, _ = toy_dataset(seed=2, n=20)
    rng = np.random.default_rng(0)
    x = rng.normal(0, 0.08, size=(100, 3))
    x[40:54, 0] += np.r_[np.linspace(0, 5, 7), np.linspace(5, 0, 7)]
    det = mts.ShapeletEventDetector(**PARAMS).fit([*series, x], [*labels, frozenset({"once"})])
    assert "once" in det.shapelets_
    assert np.isfinite(det.shapelets_["once"].delta)


def test_given_sigma_min_is_used(toy):
    series, labels, _ = toy
    det = mts.ShapeletEventDetector(**PARAMS, sigma_min=0.4).fit(series, labels)
    assert det.sigma_min_ == 0.4


def test_errors_name_the_problem(toy):
    series, labels, _ = toy
    with pytest.raises(DataError, match="empty label set"):
        mts.ShapeletEventDetector(**PARAMS).fit(series[6:], labels[6:])
    with pytest.raises(DataError, match="nothing to learn"):
        mts.ShapeletEventDetector(**PARAMS).fit(series[:6], labels[:6])
    with pytest.raises(DataError, match="shorter than the shortest shapelet"):
        mts.ShapeletEventDetector(**PARAMS).fit([np.zeros((5, 3))] * 3, [{"a"}, set(), {"a"}])
    with pytest.raises(DataError, match="pair up"):
        mts.ShapeletEventDetector(**PARAMS).fit(series, labels[:-1])
    bad = [s.copy() for s in series]
    bad[2][7, 1] = np.nan
    with pytest.raises(DataError, match="series 2: non-finite value at sample 7"):
        mts.ShapeletEventDetector(**PARAMS).fit(bad, labels)
    with pytest.raises(DataError, match="dimensions"):
        mts.ShapeletEventDetector(**PARAMS).fit([series[0], series[1][:, :2]], labels[:2])
    with pytest.raises(DataError, match="string"):
        mts.ShapeletEventDetector(**PARAMS).fit(series[:2], ["abc", set()])


@pytest.mark.parametrize(
    ("param", "value"),
    [
        ("sl_max", 0),
        ("n_lengths", 1.5),
        ("d_max", -1),
        ("sigma_min", -0.1),
        ("w_ext", 0),
        ("pruning", "all"),
        ("metric", "cosine"),
        ("minima_window", 0),
        ("tie_density", "x"),
        ("n_jobs", 0),
    ],
)
def test_bad_hyperparameters(toy, param, value):
    series, labels, _ = toy
    with pytest.raises(ValueError, match=param):
        mts.ShapeletEventDetector(**{**PARAMS, param: value}).fit(series, labels)


def test_not_fitted():
    det = mts.ShapeletEventDetector()
    for call in (
        lambda: det.detect(np.zeros((10, 3))),
        lambda: det.predict([np.zeros((10, 3))]),
        lambda: det.transform([np.zeros((10, 3))]),
        lambda: det.save("x.json"),
    ):
        with pytest.raises(NotFittedError, match="not fitted"):
            call()


def test_wrong_dimensions_at_detect(fitted):
    with pytest.raises(DataError, match="fitted on 3"):
        fitted.detect(np.zeros((50, 2)))


def test_params_contract():
    det = mts.ShapeletEventDetector(d_max=0.3)
    assert det.get_params()["d_max"] == 0.3
    assert det.set_params(w_ext=5) is det and det.w_ext == 5
    clone = type(det)(**det.get_params())
    assert clone.get_params() == det.get_params()
    assert not hasattr(clone, "shapelets_")
    with pytest.raises(ValueError, match="invalid parameter"):
        det.set_params(nope=1)
    assert "d_max=0.3" in repr(det)


def test_save_load_round_trip(tmp_path, toy, fitted):
    p = tmp_path / "model.json"
    fitted.save(p)
    data = json.loads(p.read_text())
    assert data["schema_version"] == 1 and data["sigma_min"] == fitted.sigma_min_
    loaded = mts.ShapeletEventDetector.load(p)
    assert loaded.shapelets_ == fitted.shapelets_
    assert loaded.get_params() == fitted.get_params()
    for s in toy[0][:8]:
        assert loaded.detect(s) == fitted.detect(s)


def _write(tmp_path, text):
    p = tmp_path / "m.json"
    p.write_text(text)
    return p


def test_malformed_models_are_rejected(tmp_path, fitted):
    good = fitted.to_dict()
    text = json.dumps(good)
    cases = {
        "truncated": text[: len(text) // 2],
        "not json": "hello",
        "list": "[1, 2]",
        "wrong format": json.dumps({**good, "format": "other"}),
        "future version": json.dumps({**good, "schema_version": 99}),
        "bad param": json.dumps({**good, "params": {**good["params"], "pruning": "all"}}),
        "unknown param": json.dumps({**good, "params": {**good["params"], "evil": 1}}),
        "no classes": json.dumps({**good, "classes": {}}),
        "bad dims": json.dumps(
            {**good, "classes": {"a": {**good["classes"]["bump"], "dims": [7]}}}
        ),
        "bad values": json.dumps(
            {**good, "classes": {"a": {**good["classes"]["bump"], "values": [[1]]}}}
        ),
        "string value": json.dumps(
            {**good, "classes": {"a": {**good["classes"]["bump"], "delta": "x"}}}
        ),
        "missing sigma": json.dumps({k: v for k, v in good.items() if k != "sigma_min"}),
        "deep": "[" * 100000 + "]" * 100000,
    }
    for name, body in cases.items():
        with pytest.raises(ModelError):
            mts.ShapeletEventDetector.load(_write(tmp_path, body))
        assert name


def test_bank_stats_match_direct(rng):
    series = [rng.normal(size=(50, 2)) * 5 + 100, rng.normal(size=(20, 2))]
    bank = SeriesBank(series, 0.5)
    mean, inv = bank.stats(7)
    for e, s in enumerate(series):
        o = bank.offsets[e]
        for i in range(len(s) - 6):
            w = s[i : i + 7, 1]
            assert mean[1, o + i] == pytest.approx(w.mean(), rel=1e-14)
            sd = w.std()
            assert inv[1, o + i] == pytest.approx(1 / sd if sd >= 0.5 else 1.0, rel=1e-12)


@pytest.mark.parametrize(
    ("metric", "pruning"), [("manhattan", "both"), ("euclidean", "both"), ("manhattan", "extrema")]
)
def test_model_equals_exhaustive_selection_without_gain_pruning(toy, metric, pruning):
    """Skipping candidates that cannot reach the best gain changes nothing.

    40 series: the probe cascade runs, with the scouted floor when clustering
    (``both``) and with the streamed floor without it (``extrema``).
    """
    from mtshapelets.learning.candidates import bank_extrema, class_candidates, cluster_sets
    from mtshapelets.learning.distances import PROBE_MIN
    from mtshapelets.learning.lengths import dimension_subsets
    from mtshapelets.learning.thresholds import train_threshold

    series, labels, _ = toy
    assert len(series) >= PROBE_MIN
    fitted = mts.ShapeletEventDetector(**PARAMS, metric=metric, pruning=pruning).fit(series, labels)
    euclid = metric == "euclidean"
    bank = SeriesBank(series, fitted.sigma_min_)
    ex = bank_extrema(bank, PARAMS["w_ext"])
    for c in fitted.classes_:
        y = np.array([c in lab for lab in labels])
        best = None
        for di, dims in enumerate(dimension_subsets(3)):
            for li, length in enumerate(fitted.lengths_):
                cs = class_candidates(
                    bank, np.flatnonzero(y), np.array(dims), length, ex, None, euclid
                )
                if pruning == "both":
                    cs = cluster_sets(bank, [cs], fitted.rules()["d_max"], euclid)[0]
                vals = cs.values(bank)
                d = bank.bmd(vals, np.array(dims), euclid)
                for i in range(len(cs)):
                    t = train_threshold(d[i], y)
                    key = (t.info_gain, -t.log_density, -di, -li, -i)
                    if best is None or key > best[0]:
                        best = (key, vals[i].T, dims, t.delta)
        s = fitted.shapelets_[c]
        assert s.dims == best[2]
        np.testing.assert_array_equal(s.values, best[1])
        assert s.delta == best[3]


def test_fit_and_predict_accept_a_dataset(toy):
    series, labels, events = toy
    ds = mts.Dataset(
        [mts.Episode(s, lab, ev) for s, lab, ev in zip(series, labels, events, strict=True)],
        rate=50.0,
    )
    det = mts.ShapeletEventDetector(**PARAMS).fit(ds)
    ref = mts.ShapeletEventDetector(**PARAMS).fit(series, labels)
    assert det.shapelets_ == ref.shapelets_
    assert det.rate_ == 50.0 and det.dim_names_ == ("x", "y", "z")
    assert det.predict(ds) == ref.predict(series)
    with pytest.raises(DataError, match="needs labels"):
        mts.ShapeletEventDetector(**PARAMS).fit(series)


def test_bank_subset_shares_statistics(rng):
    series = [rng.normal(size=(int(rng.integers(20, 60)), 3)) for _ in range(7)]
    bank = SeriesBank(series, 0.4)
    idx = np.array([1, 4, 6])
    sub = bank.subset(idx)
    direct = SeriesBank([series[i] for i in idx], 0.4)
    assert len(sub) == 3 and sub.data is bank.data  # a view, nothing copied
    for length in (5, 17):
        assert sub.stats(length) is bank.stats(length)  # cached once, by the owner
        q = np.stack([mts.znorm(series[2][3 : 3 + length, [0, 2]].T[x], 0.4) for x in (0, 1)])
        q = np.repeat(q[None], 3, axis=0)
        dims = np.array([0, 2])
        # the same BMDs as a bank built from those series alone, bit for bit
        np.testing.assert_array_equal(sub.bmd(q, dims, False), direct.bmd(q, dims, False))
        np.testing.assert_array_equal(sub.bmd(q, dims, True), direct.bmd(q, dims, True))
    one = sub.subset(np.array([2]))  # a view of a view: series 6, the owner's statistics
    assert len(one) == 1 and one.stats(5) is bank.stats(5)


def test_a_3d_array_is_refused_at_once_naming_from_aeon(fitted):
    import time

    from mtshapelets.errors import LayoutError

    det = fitted
    big = np.zeros((200, 6, 5000))  # aeon's numpy3D: (cases, channels, timepoints)
    for call in (
        lambda: mts.ShapeletEventDetector().fit(big, [{"a"}] * 200),
        lambda: det.detect(big),
        lambda: det.predict(big),
        lambda: det.transform(big),
    ):
        t0 = time.perf_counter()
        with pytest.raises(LayoutError, match="from_aeon"):
            call()
        assert time.perf_counter() - t0 < 1.0
