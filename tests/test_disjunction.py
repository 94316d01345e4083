"""More than one shapelet per class (``max_shapelets``, docs/decisions/disjunction.md)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mtshapelets import ShapeletEventDetector
from mtshapelets.detection import detect_shapelet, union_events, union_gap
from mtshapelets.errors import ModelError
from mtshapelets.model_io import model_from_dict
from mtshapelets.shapelet import Event, Shapelet
from mtshapelets.streaming import StreamingDetector

BUMP = np.hanning(12) * 5
STEP = np.r_[np.zeros(6), np.ones(6)] * -4


def _episode(rng, kind: str | None, n: int = 90) -> tuple[np.ndarray, int | None]:
    """Noise; ``"bump"``: a bump on channel 0; ``"step"``: a step down on channel 1."""
    x = rng.normal(0, 0.05, size=(n, 2))
    if kind is None:
        return x, None
    a = int(rng.integers(15, n - 30))
    if kind == "bump":
        x[a : a + 12, 0] += BUMP
    else:
        x[a : a + 12, 1] += STEP
        x[a + 12 :, 1] += STEP[-1]
    return x, a + 6


def _two_shapes(seed: int, n_eps: int = 36):
    """One class ``hit`` whose episodes hold one of two unrelated shapes; a third are empty."""
    rng = np.random.default_rng(seed)
    series, labels, times = [], [], []
    for i in range(n_eps):
        kind = (None, "bump", "step")[i % 3]
        x, t = _episode(rng, kind)
        series.append(x)
        labels.append(set() if kind is None else {"hit"})
        times.append({} if t is None else {"hit": [t]})
    return series, labels, times


def _fit(max_shapelets: int, **kw) -> tuple[ShapeletEventDetector, list, list]:
    series, labels, times = _two_shapes(0)
    det = ShapeletEventDetector(
        sl_max=12, n_lengths=1, w_ext=5, sigma_min=0.2, max_shapelets=max_shapelets, **kw
    )
    det.fit(series, labels, events=times if kw.get("supervision") == "timestamps" else None)
    return det, series, times


def _recall(det: ShapeletEventDetector, seed: int) -> float:
    series, _, times = _two_shapes(seed)
    hit = total = 0
    for x, t in zip(series, times, strict=True):
        for true in t.get("hit", []):
            total += 1
            hit += any(abs(e.index - true) < 12 for e in det.detect(x))
    return hit / total


@pytest.fixture(scope="module")
def two():
    return _fit(2)


def test_one_shapelet_cannot_cover_two_shapes_two_can(two):
    one, _, _ = _fit(1)
    assert one.more_shapelets_ == {}
    det = two[0]
    (extra,) = det.more_shapelets_["hit"]
    assert {det.shapelets_["hit"].dims, extra.dims} == {(0,), (1,)}  # one per shape
    assert extra.provenance["disjunct"] == 1 and extra.provenance["covers"] >= 2
    assert _recall(one, 5) < 0.7
    assert _recall(det, 5) > 0.95
    series, _, _ = _two_shapes(5)
    empty = [x for i, x in enumerate(series) if i % 3 == 0]
    assert sum(len(det.detect(x)) for x in empty) <= 1  # the second one is not a free match


def test_paper_method_keeps_one_shapelet_and_leaves_the_key_out():
    det, _, _ = _fit(None, method="paper")
    assert det.rules()["max_shapelets"] == 1 and det.more_shapelets_ == {}
    data = det.to_dict()
    assert "max_shapelets" not in data["params"]
    assert all("more" not in spec for spec in data["classes"].values())


def test_union_model_round_trip(two, tmp_path):
    det, series, _ = two
    p = tmp_path / "m.json"
    det.save(p)
    data = json.loads(p.read_text())
    assert data["params"]["max_shapelets"] == 2 and len(data["classes"]["hit"]["more"]) == 1
    back = ShapeletEventDetector.load(p)
    (a,), (b,) = det.more_shapelets_["hit"], back.more_shapelets_["hit"]
    assert np.array_equal(a.values, b.values) and a.delta == b.delta and a.dims == b.dims
    for x in series[:9]:
        assert back.detect(x) == det.detect(x)
    assert back.to_dict() == det.to_dict()


@pytest.mark.parametrize(
    ("more", "message"),
    [([], "non-empty list"), ({"dims": [0]}, "non-empty list"), ([{"dims": [5]}], "out of range")],
)
def test_load_checks_the_further_shapelets(two, more, message):
    data = two[0].to_dict()
    data["classes"]["hit"]["more"] = more
    with pytest.raises(ModelError, match=message):
        model_from_dict(data, ShapeletEventDetector)


def test_detection_is_the_merged_union(two):
    det, series, _ = two
    shps = (det.shapelets_["hit"], *det.more_shapelets_["hit"])
    det.set_params(count_cap=False)
    for x in series:
        parts = [detect_shapelet(s, x, det.sigma_min_) for s in shps]
        assert det.detect(x) == union_events(parts, union_gap(shps))
    det.set_params(count_cap=None)


def test_union_events_merges_near_coincident_events_causally():
    a = [Event("c", 10, 0.5), Event("c", 40, 0.1)]
    b = [Event("c", 10, 0.0), Event("c", 17, 0.0), Event("c", 19, 0.0), Event("c", 60, 0.2)]
    got = union_events([a, b], gap=8)
    # equal index: the earlier-ranked shapelet; 17 is within 8 of 10; 19 is 9 after the last kept
    assert [(e.index, e.distance) for e in got] == [(10, 0.5), (19, 0.0), (40, 0.1), (60, 0.2)]
    assert union_events([a], gap=0) == a


def test_transform_and_predict_see_every_shapelet(two):
    det, series, _ = two
    feats = det.transform(series[:6])
    assert feats.shape == (6, 1)
    assert det.predict(series[:6]) == [frozenset(), *[frozenset({"hit"})] * 2] * 2


@pytest.mark.parametrize("detection", ["minima", "excursion"])
def test_stream_equals_offline_for_the_union(detection):
    det, series, _ = _fit(2, count_cap=False, detection=detection)
    assert det.more_shapelets_
    rng = np.random.default_rng(9)
    x = np.concatenate([series[i] for i in rng.permutation(len(series))[:12]])
    want = [(e.label, e.index, e.distance) for e in det.detect(x)]
    assert len(want) >= 6
    stream = det.stream()
    for block in (1, 7, 40, x.shape[0]):
        got = []
        for i in range(0, x.shape[0], block):
            got += stream.update(x[i : i + block] if block > 1 else x[i])
        got += stream.finish()
        assert sorted((e.label, e.index, e.distance) for e in got) == sorted(want), block
        assert all(e.latency >= 0 for e in got)


def test_stream_from_model_keeps_the_union(two):
    det = two[0]
    det.set_params(count_cap=False)
    try:
        stream = StreamingDetector.from_model(det, rate=25.0)
        x = np.concatenate(two[1][:9])
        got = stream.update(x, t=np.arange(x.shape[0]) / 25.0) + stream.finish()
        assert [(e.label, e.index) for e in sorted(got, key=lambda e: e.index)] == [
            (e.label, e.index) for e in det.detect(x)
        ]
    finally:
        det.set_params(count_cap=None)


def test_timestamps_supervision_adds_a_shapelet_for_the_missed_events():
    det, _, _ = _fit(2, supervision="timestamps")
    assert len(det.more_shapelets_.get("hit", ())) == 1
    assert _recall(det, 5) > 0.95


def test_bad_max_shapelets():
    with pytest.raises(ValueError, match="max_shapelets"):
        ShapeletEventDetector(max_shapelets=0)._validate_params()


def test_a_shapelet_of_another_label_in_the_union_is_refused():
    s = Shapelet("a", np.arange(4.0)[:, None], (0,), 0.5, 1.0, 0.0)
    from mtshapelets.streaming import StreamRules

    with pytest.raises(ValueError, match="unions"):
        StreamingDetector([s], sigma_min=0.1, n_dims=1, rules=StreamRules(unions={"b": 2}))


def test_evaluation_matches_a_union_within_its_longest_shapelet():
    """Alg. 7's len(s) for a class of several shapelets is the longest one's."""
    from mtshapelets.dataset import Dataset, Episode
    from mtshapelets.evaluation import evaluate_detector
    from mtshapelets.learning.tuning import event_counts

    short, long_ = (Shapelet("hit", np.zeros((n, 1)), (0,), 1.0, 1.0, 0.0) for n in (16, 40))

    class Union:  # a fitted stand-in: the union of a short and a long shapelet
        def __init__(self, more):
            self.shapelets_ = {"hit": short}
            self.more_shapelets_ = {"hit": more} if more else {}

        def detect(self, series):
            return [Event("hit", 80, 0.0)]

    ds = Dataset([Episode(np.zeros((200, 1)), events={"hit": [50]})], rate=25.0)
    m = evaluate_detector(Union((long_,)), ds).classes["hit"]
    assert (m.tp, m.fp, m.fn) == (1, 0, 0)  # 30 samples off: inside 40, outside 16
    assert event_counts(Union((long_,)), ds) == {"hit": [1, 0, 0]}
    m = evaluate_detector(Union(()), ds).classes["hit"]
    assert (m.tp, m.fp, m.fn) == (0, 1, 1)


def test_report_figures_say_a_union_is_drawn_by_its_first_shapelet(two, tmp_path):
    pytest.importorskip("matplotlib")
    from mtshapelets.dataset import Dataset, Episode
    from mtshapelets.report.figures import FigureJob, make_figures

    det, series, times = two
    ds = Dataset([Episode(x, events=t) for x, t in zip(series, times, strict=True)])
    job = FigureJob(ds, det, tmp_path, None, 50, {"shapelets", "detections"})
    figs = {f.key: f for f in make_figures(job)}
    shown = "Classes with several shapelets (hit) show their first."
    assert figs["shapelets"].caption.endswith(shown)
    assert "The first of the class's 2 shapelets alone; the model detects their union." in (
        figs["detection_hit"].caption
    )
