"""The default learner's rules (issue 12): count-aware selection, excursions, the count cap."""

from __future__ import annotations

import json

import numpy as np
import pytest

import naive
from mtshapelets import ShapeletEventDetector
from mtshapelets._bank import SeriesBank
from mtshapelets._kernels.matches import excursion_offsets, minima_offsets
from mtshapelets.detection import apply_cap, detect_shapelet, merge_gap
from mtshapelets.errors import ModelError
from mtshapelets.learning.rules import METHODS
from mtshapelets.learning.selection import _count_score, match_counts
from mtshapelets.learning.state import MatchRule
from mtshapelets.model_io import model_from_dict
from mtshapelets.shapelet import Event, Shapelet
from mtshapelets.streaming import StreamingDetector, StreamRules


def naive_excursions(prof, delta, gap):
    """Independent twin: runs below delta, merged across gaps of at most ``gap``."""
    below = np.flatnonzero(np.asarray(prof) < delta)
    if below.shape[0] == 0:
        return []
    groups = [[below[0]]]
    for i in below[1:]:
        if i - groups[-1][-1] - 1 <= gap:
            groups[-1].append(i)
        else:
            groups.append([i])
    return [int(g[int(np.argmin(np.asarray(prof)[g]))]) for g in groups]


# ------------------------------------------------------------ excursions


def test_excursion_one_event_per_run_with_wiggles():
    # one excursion below 1.0 with wiggles: minima give two events, excursion one
    prof = np.array([2.0, 1.5, 0.5, 0.7, 0.4, 0.6, 0.3, 0.8, 2.0, 2.0, 2.0, 2.0])
    assert excursion_offsets(prof, 1.0, 0).tolist() == [6]
    # two runs 2 offsets apart: merged with gap >= 2, apart with gap <= 1
    prof2 = np.array([2.0, 0.5, 2.0, 2.0, 0.2, 2.0])
    assert excursion_offsets(prof2, 1.0, 1).tolist() == [1, 4]
    assert excursion_offsets(prof2, 1.0, 2).tolist() == [4]
    assert excursion_offsets(np.full(5, 2.0), 1.0, 3).tolist() == []


def test_excursion_matches_twin_on_random_profiles():
    rng = np.random.default_rng(0)
    for _ in range(300):
        prof = rng.uniform(0, 2, size=int(rng.integers(1, 60)))
        prof[rng.random(prof.shape[0]) < 0.1] = 0.5  # ties
        delta, gap = float(rng.uniform(0.2, 1.5)), int(rng.integers(0, 6))
        assert excursion_offsets(prof, delta, gap).tolist() == naive_excursions(prof, delta, gap)


@pytest.mark.twin
def test_minima_offsets_match_argrelmin_on_random_profiles():
    # the one minima rule of detection, count_bank and place_bank
    rng = np.random.default_rng(1)
    for _ in range(naive.rounds(300)):
        d = np.round(rng.uniform(0, 2, size=int(rng.integers(1, 60))), 1)  # ties
        order = int(rng.integers(1, 6))
        assert minima_offsets(d, order).tolist() == naive.relative_minima(d, order).tolist()


def test_detect_excursion_vs_minima_on_a_wiggly_match():
    x = np.zeros((120, 1))
    x[40:70, 0] = np.hanning(30) * 3 + 0.4 * np.sin(np.arange(30) * 1.3)
    s = Shapelet("b", x[38:72], (0,), delta=0.5, info_gain=1.0, density=0.0)
    exc = detect_shapelet(s, x, 0.1, rule="excursion", merge_window=0.5)
    assert len(exc) == 1 and exc[0].distance == 0.0
    raw = detect_shapelet(s, x, 0.1, rule="excursion", merge_window=0.0)
    assert len(raw) >= len(exc)
    with pytest.raises(ValueError, match="rule must be one of"):
        detect_shapelet(s, x, 0.1, rule="runs")
    with pytest.raises(ValueError, match="merge_window"):
        merge_gap(10, -1.0)


# ------------------------------------------------------------ counts kernel


@pytest.mark.parametrize("rule", ["minima", "excursion"])
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
def test_match_counts_equal_detection(rule, metric):
    rng = np.random.default_rng(1)
    series = [np.cumsum(rng.normal(size=(int(rng.integers(20, 120)), 3)), axis=0) for _ in range(9)]
    series.append(np.zeros((5, 3)))  # shorter than the shapelets
    src = series[0]
    shps = [
        Shapelet("a", src[5 + i : 17 + i, [0, 2]], (0, 2), 0.3 + 0.1 * i, 1.0, 0.0)
        for i in range(6)
    ]
    bank = SeriesBank(series, 0.2)
    got = match_counts(bank, shps, MatchRule(rule, 0.5, 0.5), metric == "euclidean")
    for k, s in enumerate(shps):
        want = [
            len(detect_shapelet(s, x, 0.2, metric, 0.5, rule=rule, merge_window=0.5))
            for x in series
        ]
        assert got[k].tolist() == want
    assert got.sum() > 0


def test_count_score_punishes_extra_matches():
    y = np.array([True, True, False, False])
    counts = np.array([[1, 1, 0, 0], [3, 1, 0, 0], [1, 0, 0, 0], [1, 1, 1, 0]])
    score = _count_score(counts, y)
    assert score[0] == 1.0
    assert score[1] == pytest.approx(2 * 2 / (2 * 2 + 2))  # one episode, three matches
    assert score[1] < 1.0 and score[2] < 1.0 and score[3] < 1.0


# ------------------------------------------------------------ count selection


def double_dip_data(n=24, seed=0):
    """Positives hold two equal dips 14 samples apart; a short shapelet of one dip
    matches twice per positive episode, a long one of both once."""
    rng = np.random.default_rng(seed)
    series, labels = [], []
    dip = -np.hanning(8) * 3
    for i in range(n):
        x = rng.normal(0, 0.05, size=(100, 1))
        if i % 2 == 0:
            a = int(rng.integers(10, 60))
            x[a : a + 8, 0] += dip
            x[a + 14 : a + 22, 0] += dip
        series.append(x)
        labels.append({"w"} if i % 2 == 0 else set())
    return series, labels


def test_count_selection_prefers_one_match_per_episode():
    series, labels = double_dip_data()
    common = {"sl_max": 24, "n_lengths": 3, "w_ext": 4, "sigma_min": 0.2, "count_cap": False}
    gain = ShapeletEventDetector(method="paper", detection="excursion", **common)
    gain.fit(series, labels)
    count = ShapeletEventDetector(method="paper", selection="count", detection="excursion")
    count.set_params(**common).fit(series, labels)
    pos = [x for x, lab in zip(series, labels, strict=True) if lab]
    n_gain = [len(gain.detect(x)) for x in pos]
    n_count = [len(count.detect(x)) for x in pos]
    # the data make the selections differ: information gain picks a one-dip shapelet
    assert max(n_gain) >= 2, n_gain
    assert n_count == [1] * len(pos)
    assert count.shapelets_["w"].provenance["selection"] == "count"
    assert count.shapelets_["w"].provenance["count_score"] == 1.0
    assert "selection" not in gain.shapelets_["w"].provenance


# ------------------------------------------------------------ count cap


def test_apply_cap_keeps_smallest_distances_in_index_order():
    ev = [Event("a", 3, 0.5), Event("a", 7, 0.2), Event("a", 9, 0.2), Event("a", 20, 0.1)]
    assert [e.index for e in apply_cap(ev, 2)] == [7, 20]
    assert [e.index for e in apply_cap(ev, 3)] == [7, 9, 20]
    assert apply_cap(ev, 10) == ev


def test_count_cap_from_training_limits_detection():
    rng = np.random.default_rng(2)
    series, labels = [], []
    for i in range(16):
        x = rng.normal(0, 0.05, size=(90, 1))
        if i % 2 == 0:
            a = int(rng.integers(10, 60))
            x[a : a + 10, 0] += np.hanning(10) * 4
        series.append(x)
        labels.append({"bump"} if i % 2 == 0 else set())
    det = ShapeletEventDetector(sl_max=10, n_lengths=1, w_ext=4, sigma_min=0.2)
    det.fit(series, labels)
    assert det.rules() == {
        "selection": "gain",
        "detection": "minima",
        "count_cap": True,
        "max_shapelets": METHODS["default"]["max_shapelets"],
        "d_max": METHODS["default"]["d_max"],
    }
    assert det.count_caps_ == {"bump": 1}
    test = rng.normal(0, 0.05, size=(200, 1))
    for a in (20, 80, 140):
        test[a : a + 10, 0] += np.hanning(10) * 4 * (1 + a / 1000)
    assert len(det.detect(test)) == 1
    det.set_params(count_cap=False)
    assert len(det.detect(test)) == 3  # fails if the cap were silently on
    det.set_params(count_cap=True)
    # causal counterpart: the first event since the last reset
    stream = det.stream()
    got = stream.update(test) + stream.finish()
    assert [e.index for e in got] == [
        min(e.index for e in det.set_params(count_cap=False).detect(test))
    ]
    # the cap is counted anew after reset()
    got2 = stream.update(test) + stream.finish()
    assert len(got2) == 1


# ------------------------------------------------------------ streaming


@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
@pytest.mark.parametrize("merge_window", [0.0, 0.5, 2.0])
def test_stream_equals_offline_excursion(metric, merge_window):
    rng = np.random.default_rng(4)
    for _ in range(4):
        x = np.cumsum(rng.normal(size=(int(rng.integers(60, 300)), 2)), axis=0)
        shps = []
        for c, length in enumerate((5, 16, 33)):
            a = int(rng.integers(0, x.shape[0] - length))
            v = x[a : a + length] + 0.05 * rng.normal(size=(length, 2))
            shps.append(Shapelet(f"c{c}", v, (0, 1), 0.6, 1.0, 0.0))
        ref = sorted(
            (e.index, e.label, e.distance)
            for s in shps
            for e in detect_shapelet(s, x, 0.3, metric, rule="excursion", merge_window=merge_window)
        )
        stream = StreamingDetector(
            shps,
            sigma_min=0.3,
            metric=metric,
            n_dims=2,
            rules=StreamRules("excursion", merge_window),
        )
        for blocks in (1, 7, x.shape[0]):
            got = []
            for i in range(0, x.shape[0], blocks):
                got += stream.update(x[i : i + blocks] if blocks > 1 else x[i])
            got += stream.finish()
            assert sorted((e.index, e.label, e.distance) for e in got) == ref
            assert all(e.latency >= 0 for e in got)
        assert ref


def test_stream_bad_rule_and_caps():
    s = Shapelet("a", np.arange(4.0)[:, None], (0,), 0.5, 1.0, 0.0)
    with pytest.raises(ValueError, match="rule must be one of"):
        StreamingDetector([s], sigma_min=0.1, n_dims=1, rules=StreamRules("peaks"))
    with pytest.raises(ValueError, match="one entry per shapelet"):
        StreamingDetector([s], sigma_min=0.1, n_dims=1, rules=StreamRules(count_caps=[1, 2]))
    with pytest.raises(ValueError, match="count_caps entries"):
        StreamingDetector([s], sigma_min=0.1, n_dims=1, rules=StreamRules(count_caps=[0]))


# ------------------------------------------------------------ parameters, JSON


@pytest.mark.parametrize(
    ("params", "message"),
    [
        ({"method": "best"}, "method must be one of"),
        ({"selection": "ig"}, "selection must be one of"),
        ({"detection": "runs"}, "detection must be one of"),
        ({"count_cap": 1}, "count_cap must be True or False"),
        ({"merge_window": -0.5}, "merge_window must be a finite number >= 0"),
        ({"gain_slack": -1}, "gain_slack must be a finite number >= 0"),
        ({"pool_size": 0}, "pool_size"),
    ],
)
def test_bad_rule_params(params, message):
    det = ShapeletEventDetector(**params)
    with pytest.raises(ValueError, match=message):
        det._validate_params()


def test_method_rules_and_overrides():
    assert ShapeletEventDetector(method="paper").rules() == {
        "selection": "gain",
        "detection": "minima",
        "count_cap": False,
        "max_shapelets": 1,
        "d_max": 0.5,
    }
    default = ShapeletEventDetector().rules()
    assert default["d_max"] == 0.3
    det = ShapeletEventDetector(method="paper", detection="excursion")
    assert det.rules()["detection"] == "excursion"


def test_model_json_round_trip_caps():
    series, labels = double_dip_data(n=12)
    det = ShapeletEventDetector(sl_max=24, n_lengths=2, w_ext=4, sigma_min=0.2)
    det.fit(series, labels)
    data = json.loads(json.dumps(det.to_dict()))
    assert data["classes"]["w"]["count_cap"] == det.count_caps_["w"]
    assert data["params"]["method"] == "default"
    back = model_from_dict(data, ShapeletEventDetector)
    assert back.count_caps_ == det.count_caps_
    for x in series:
        assert back.detect(x) == det.detect(x)
    paper = ShapeletEventDetector(sl_max=24, n_lengths=2, w_ext=4, sigma_min=0.2, method="paper")
    paper.fit(series, labels)
    assert "count_cap" not in paper.to_dict()["classes"]["w"]
    bad = dict(data)
    bad["params"] = {**data["params"], "method": "nope"}
    with pytest.raises(ModelError, match="method must be one of"):
        model_from_dict(bad, ShapeletEventDetector)
    data["classes"]["w"]["count_cap"] = 0
    with pytest.raises(ModelError, match="count_cap"):
        model_from_dict(data, ShapeletEventDetector)


# ------------------------------------------------------------ command line


def test_cli_method_paper_and_unknown_method(capsys, tmp_path):
    from mtshapelets import Dataset, Episode
    from mtshapelets.cli import main
    from mtshapelets.io import save_db_csv

    series, labels = double_dip_data(n=12)
    ds = Dataset([Episode(x, lab) for x, lab in zip(series, labels, strict=True)], dim_names=None)
    path = tmp_path / "d.csv"
    save_db_csv(ds, path)
    out = tmp_path / "m.json"
    small = ["--sl-max", "16", "--n-lengths", "1", "--w-ext", "4", "--sigma-min", "0.2"]
    assert main(["fit", str(path), "-o", str(out), "-q", "--method", "paper", *small]) == 0
    data = json.loads(out.read_text())
    assert "method" not in data["params"]  # a paper model is the model from before the learner
    assert "count_cap" not in data["classes"]["w"]
    assert ShapeletEventDetector.load(out).method == "paper"
    capsys.readouterr()
    with pytest.raises(SystemExit) as exc:
        main(["fit", str(path), "-o", str(out), "-q", "--method", "best"])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code != 0 and len(err) == 1 and "unknown method 'best'" in err[-1]


def test_model_keeps_the_rules_it_was_fitted_with():
    series, labels = double_dip_data(n=12)
    det = ShapeletEventDetector(sl_max=24, n_lengths=2, w_ext=4, sigma_min=0.2)
    det.fit(series, labels)
    data = json.loads(json.dumps(det.to_dict()))
    assert (
        data["rules"]
        == det.rules()
        == {
            "selection": "gain",
            "detection": "minima",
            "count_cap": True,
            "max_shapelets": 1,
            "d_max": 0.3,
        }
    )
    # the same file read by a library whose method stands for other rules:
    # the stored rules become overrides and the model detects as it did
    back = model_from_dict(data, ShapeletEventDetector)
    assert back.get_params() == det.get_params()
    older = json.loads(json.dumps(data))
    older["rules"]["detection"] = "excursion"
    pinned = model_from_dict(older, ShapeletEventDetector)
    assert pinned.rules()["detection"] == "excursion" and pinned.detection == "excursion"
    excursion = ShapeletEventDetector(**{**det.get_params(), "detection": "excursion"})
    excursion.__dict__.update({k: v for k, v in det.__dict__.items() if k.endswith("_")})
    for x in series:
        assert pinned.detect(x) == excursion.detect(x)
    # a default-learner file from before d_max was the method's: 0.5 written, not in rules
    before = json.loads(json.dumps(data))
    before["params"]["d_max"] = 0.5
    del before["rules"]["d_max"]
    old = model_from_dict(before, ShapeletEventDetector)
    assert old.d_max == 0.5 and old.rules()["d_max"] == 0.5
    assert data["params"]["d_max"] == 0.3 and back.d_max is None  # the method's, read back as such
    paper = ShapeletEventDetector(sl_max=24, n_lengths=2, w_ext=4, sigma_min=0.2, method="paper")
    assert "rules" not in paper.fit(series, labels).to_dict()
    for rules, message in (
        ({"shape": "x"}, r"unknown rules \['shape'\]"),
        ({"detection": "peaks"}, "detection must be one of"),
        ({"count_cap": None}, "count_cap must not be null"),
        ([1], "'rules' must be an object"),
    ):
        with pytest.raises(ModelError, match=message):
            model_from_dict({**data, "rules": rules}, ShapeletEventDetector)
