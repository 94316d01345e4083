"""Tests of mtshapelets.evaluation: Alg. 7, metrics, splits, cross-validation, tables."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from mtshapelets.dataset import Dataset, Episode
from mtshapelets.detector import ShapeletEventDetector
from mtshapelets.errors import DataError
from mtshapelets.evaluation import (
    ClassMetrics,
    CrossValidationResult,
    EvaluationResult,
    FoldRunner,
    average_metrics,
    cross_validate,
    evaluate_detections,
    evaluate_detector,
    format_table,
    kfold_indices,
    match_events,
    metrics_table,
    pruning_table,
    table2_data,
    table2_rows,
    train_test_indices,
    train_test_split,
)
from mtshapelets.evaluation.table2 import Table2Row
from mtshapelets.evaluation.tables import Table
from mtshapelets.shapelet import Event, Shapelet

# --------------------------------------------------------------------------
# a fake detector: class c is "detected" wherever its marker column is 1
# --------------------------------------------------------------------------

COLUMNS = {"a": 0, "b": 1, "c": 2}


class MarkerDetector:
    """Stand-in for ShapeletEventDetector with fully controlled predictions.

    ``fit`` learns a shapelet (of ``lengths[label]`` samples) for every label
    that occurs in the training labels; ``detect`` reports an event of a known
    class at every sample where the class's marker column is 1.
    ``n_candidates_`` is the number of training samples.
    """

    def __init__(self, lengths=None, sigma_min=None, n_jobs=None, fail=False):
        self.lengths = lengths
        self.sigma_min = sigma_min
        self.n_jobs = n_jobs
        self.fail = fail

    def get_params(self):
        return {
            "lengths": self.lengths,
            "sigma_min": self.sigma_min,
            "n_jobs": self.n_jobs,
            "fail": self.fail,
        }

    def fit(self, series_list, labels):
        if self.fail:
            raise ValueError("no episodes without events to estimate sigma_min from")
        lengths = self.lengths or {}
        known = sorted(set().union(*labels))
        self.shapelets_ = {
            lab: Shapelet(lab, np.zeros((lengths.get(lab, 10), 1)), (0,), 0.5, 1.0, 0.0)
            for lab in known
        }
        self.n_candidates_ = int(sum(len(s) for s in series_list))
        self.sigma_min_ = self.sigma_min if self.sigma_min is not None else 0.1 * len(labels)
        return self

    def detect(self, series):
        out = []
        for lab in sorted(self.shapelets_):
            idx = np.flatnonzero(series[:, COLUMNS[lab]] == 1.0)
            out += [Event(lab, int(i), 0.0) for i in idx]
        return out


def episode(n, events=None, predictions=None, labels=()):
    """An episode of ``n`` samples whose marker columns encode ``predictions``."""
    x = np.zeros((n, 3))
    for lab, idx in (predictions or {}).items():
        x[list(idx), COLUMNS[lab]] = 1.0
    return Episode(x, labels=set(labels), events=events or {})


def random_dataset(n_episodes, seed, rate=25.0):
    rng = np.random.default_rng(seed)
    eps = []
    for _ in range(n_episodes):
        n = int(rng.integers(60, 120))
        events, preds = {}, {}
        for lab in ("a", "b"):
            if rng.random() < 0.5:
                true = sorted(rng.choice(n, size=int(rng.integers(1, 4)), replace=False).tolist())
                events[lab] = true
                jitter = rng.integers(-12, 13, size=len(true))
                preds[lab] = sorted(
                    {int(np.clip(t + j, 0, n - 1)) for t, j in zip(true, jitter, strict=True)}
                )
            if rng.random() < 0.2:
                preds.setdefault(lab, []).append(int(rng.integers(n)))
        eps.append(episode(n, events, preds))
    return Dataset(eps, rate=rate)


# --------------------------------------------------------------------------
# Alg. 7
# --------------------------------------------------------------------------


def naive_match(predicted, true, window):
    """Obvious O(n*m) twin of match_events: nearest (earliest on ties), then claims."""
    preds = sorted(predicted)
    trues = sorted(true)
    claims = {}
    for j, e in enumerate(trues):
        if not preds:
            break
        best = min(range(len(preds)), key=lambda i: (abs(preds[i] - e), preds[i], i))
        d = abs(preds[best] - e)
        if d < window:
            claims.setdefault(best, []).append((d, j))
    pairs = []
    kept = set()
    for i, claimants in claims.items():
        d, j = min(claimants)
        pairs.append((preds[i], trues[j]))
        kept.add(j)
    fps = [p for i, p in enumerate(preds) if i not in claims]
    fns = [e for j, e in enumerate(trues) if j not in kept]
    return sorted(pairs), fps, fns


def test_prediction_claimed_by_two_true_events_keeps_the_closer():
    # 18 and 21 both have 20 as nearest prediction; 21 is closer and keeps it.
    # 18 is NOT re-matched to 30 although |30 - 18| = 12 < 16 (original code).
    r = match_events([20, 30], [18, 21], window=16)
    assert r.pairs == ((20, 21),)
    assert (r.tp, r.fp, r.fn) == (1, 1, 1)
    assert r.unmatched_true == (18,)
    assert r.unmatched_predicted == (30,)


def test_window_is_strict():
    for offset in (16, -16):
        r = match_events([50 + offset], [50], window=16)
        assert (r.tp, r.fp, r.fn) == (0, 1, 1)
    for offset in (15, -15):
        r = match_events([50 + offset], [50], window=16)
        assert r.pairs == ((50 + offset, 50),)
        assert r.abs_delta == 15


def test_no_predictions():
    r = match_events([], [3, 9, 40], window=16)
    assert (r.tp, r.fp, r.fn) == (0, 0, 3)
    assert r.tn(100) == 97


def test_no_true_events():
    r = match_events([5, 70], [], window=16)
    assert (r.tp, r.fp, r.fn) == (0, 2, 0)
    assert r.tn(100) == 98
    empty = match_events([], [], window=16)
    assert (empty.tp, empty.fp, empty.fn, empty.tn(10)) == (0, 0, 0, 10)


def test_interleaved_events_and_predictions():
    # true:  10      40          80       120
    # pred:     14        55  60     95        200
    # 10 -> 14 (4) ok; 40 -> 55 (15 < 16) ok; 80 -> 95? nearest of 80 is 60 (20) vs 95 (15):
    # 95, ok; 120 -> 95 (25) no match.  Predictions 60 and 200 are false positives.
    r = match_events([200, 14, 55, 60, 95], [120, 10, 80, 40], window=16)
    assert r.pairs == ((14, 10), (55, 40), (95, 80))
    assert (r.tp, r.fp, r.fn) == (3, 2, 1)
    assert r.unmatched_predicted == (60, 200)
    assert r.unmatched_true == (120,)
    assert r.abs_delta == 4 + 15 + 15
    assert r.tn(300) == 300 - 4 - 2


def test_ties_choose_the_earlier_index():
    # one true event exactly between two predictions: the earlier prediction
    r = match_events([45, 55], [50], window=16)
    assert r.pairs == ((45, 50),)
    # one prediction exactly between two true events: the earlier true event
    r = match_events([50], [45, 55], window=16)
    assert r.pairs == ((50, 45),)
    assert r.unmatched_true == (55,)


def test_duplicate_predictions_count_separately():
    r = match_events([30, 30], [31], window=16)
    assert (r.tp, r.fp, r.fn) == (1, 1, 0)
    # both true events look at the first of the equal predictions; 109 keeps it
    r = match_events([109, 109], [109, 113], window=9)
    assert r.pairs == ((109, 109),)
    assert (r.fp, r.unmatched_true) == (1, (113,))


def test_match_events_equals_naive_twin_on_random_inputs():
    rng = np.random.default_rng(1)
    for _ in range(500):
        n_p, n_t = rng.integers(0, 12, size=2)
        preds = rng.integers(0, 120, size=n_p).tolist()
        trues = rng.integers(0, 120, size=n_t).tolist()
        window = int(rng.integers(1, 30))
        r = match_events(preds, trues, window)
        pairs, fps, fns = naive_match(preds, trues, window)
        assert list(r.pairs) == pairs
        assert list(r.unmatched_predicted) == fps
        assert list(r.unmatched_true) == fns
        assert r.tp + r.fp == len(preds) and r.tp + r.fn == len(trues)


def test_match_events_rejects_bad_input():
    with pytest.raises(ValueError, match="window"):
        match_events([1], [1], window=0)
    with pytest.raises(TypeError, match="integer"):
        match_events([1.5], [1], window=5)
    with pytest.raises(TypeError, match="bool"):
        match_events([True], [1], window=5)
    assert match_events(np.array([3]), np.array([4]), window=np.int64(5)).tp == 1


# --------------------------------------------------------------------------
# metrics
# --------------------------------------------------------------------------


def test_counts_are_summed_over_episodes_before_precision_and_recall():
    # episode 1: 1 TP, 0 FP (precision 1.0); episode 2: 1 TP, 3 FP (precision 0.25).
    # Eq. 8 over the data set: 2 / 5 = 0.4, not the mean 0.625 of the episodes.
    ds = Dataset(
        [
            episode(100, {"a": [20]}, {"a": [22]}),
            episode(100, {"a": [50, 90]}, {"a": [10, 30, 52, 70]}),
        ]
    )
    r = evaluate_detections(
        [MarkerDetector().fit([], [{"a"}]).detect(s) for s in ds.series], ds, {"a": 16}
    )
    a = r.classes["a"]
    assert (a.tp, a.fp, a.fn, a.events) == (2, 3, 1, 3)
    assert a.precision == pytest.approx(2 / 5)
    assert a.recall == pytest.approx(2 / 3)
    assert a.tn == (100 - 1 - 0) + (100 - 2 - 3)
    assert a.delta_time_s == pytest.approx((2 + 2) / 2 / 25.0)


@pytest.mark.parametrize("rate", [25.0, 100.0])
def test_delta_time_uses_the_data_sets_rate(rate):
    eps = [episode(200, {"a": [40, 120]}, {"a": [45, 118]})]
    det = MarkerDetector(lengths={"a": 16}).fit([], [{"a"}])
    r = evaluate_detector(det, Dataset(eps, rate=rate))
    assert r.rate == rate
    # |45 - 40| = 5 and |118 - 120| = 2 samples: mean 3.5 samples
    assert r.classes["a"].delta_time_s == pytest.approx(3.5 / rate)


def test_window_is_the_shapelet_length_of_the_class():
    eps = [episode(200, {"a": [40], "b": [40]}, {"a": [52], "b": [52]})]
    det = MarkerDetector(lengths={"a": 12, "b": 13}).fit([], [{"a", "b"}])
    r = evaluate_detector(det, Dataset(eps))
    assert r.classes["a"].tp == 0  # 12 away, window 12: no match
    assert r.classes["b"].tp == 1  # 12 away, window 13: match


def test_class_without_shapelet_counts_its_events_as_false_negatives():
    ds = Dataset([episode(100, {"a": [20], "b": [30, 60]}, {"a": [20], "b": [30]})])
    det = MarkerDetector().fit([], [{"a"}])  # knows only "a"
    r = evaluate_detector(det, ds)
    b = r.classes["b"]
    assert not b.has_shapelet and r.classes["a"].has_shapelet
    assert (b.tp, b.fp, b.fn, b.tn) == (0, 0, 2, 98)
    assert math.isnan(b.precision) and b.recall == 0.0 and math.isnan(b.delta_time_s)
    # average: precision over defined values only, recall includes the 0
    assert r.average["precision"] == 1.0
    assert r.average["recall"] == pytest.approx(0.5)
    assert r.to_dict()["classes"]["b"]["precision"] is None


def test_model_classes_are_evaluated_even_without_test_events():
    ds = Dataset([episode(100, {}, {"a": [20, 70]})])
    r = evaluate_detector(MarkerDetector().fit([], [{"a"}]), ds)
    a = r.classes["a"]
    assert (a.events, a.fp, a.precision) == (0, 2, 0.0)
    assert math.isnan(a.recall)
    assert math.isnan(r.average["recall"])


def test_labels_without_any_event_times_are_an_error():
    ds = Dataset([episode(100, {}, {"a": [5]}, labels={"a"}), episode(50)])
    with pytest.raises(DataError, match=r"labels but no event times .*'a'"):
        evaluate_detector(MarkerDetector().fit([], [{"a"}]), ds)


def test_episodes_without_event_times_for_a_class_are_not_scored():
    # episode 2 is labelled "a" without times: its prediction is neither TP nor FP
    ds = Dataset(
        [
            episode(100, {"a": [20]}, {"a": [21]}),
            episode(100, {}, {"a": [50]}, labels={"a"}),
            episode(100, {"b": [30]}, {"a": [70]}, labels={"a", "b"}),
        ]
    )
    r = evaluate_detector(MarkerDetector().fit([], [{"a", "b"}]), ds)
    a, b = r.classes["a"], r.classes["b"]
    assert (a.tp, a.fp, a.fn, a.unscored, a.tn) == (1, 0, 0, 2, 99)
    assert (b.tp, b.fn, b.unscored) == (0, 1, 0)
    lines = r.table().splitlines()
    assert lines[1].split()[:2] == ["a", "†"]
    assert "(a in 2)" in lines[-1]


def test_detections_of_unknown_class_are_rejected():
    ds = Dataset([episode(100)])
    with pytest.raises(ValueError, match="no shapelet"):
        evaluate_detections([[Event("zzz", 3, 0.0)]], ds, {"a": 10})
    with pytest.raises(ValueError, match="2 episodes"):
        evaluate_detections([[], []], ds, {"a": 10})


def test_average_is_unweighted_mean_over_classes():
    ms = [
        ClassMetrics("big", tp=90, fp=10, fn=0, tn=0, abs_delta=90, rate=25.0),
        ClassMetrics("small", tp=1, fp=1, fn=1, tn=0, abs_delta=3, rate=25.0),
    ]
    avg = average_metrics(ms)
    assert avg["precision"] == pytest.approx((0.9 + 0.5) / 2)
    assert avg["recall"] == pytest.approx((1.0 + 0.5) / 2)
    assert avg["delta_time_s"] == pytest.approx((1 / 25 + 3 / 25) / 2)
    assert all(math.isnan(v) for v in average_metrics([]).values())


def test_adding_results_sums_counts_and_tracks_missing_shapelets():
    x = EvaluationResult({"a": ClassMetrics("a", 2, 1, 0, 50, 4, 25.0)}, 25.0, 3)
    y = EvaluationResult(
        {
            "a": ClassMetrics("a", 1, 0, 1, 40, 1, 25.0),
            "b": ClassMetrics("b", 0, 0, 2, 40, 0, 25.0, no_shapelet=1),
        },
        25.0,
        2,
    )
    s = EvaluationResult.sum([x, y])
    assert s.n_episodes == 5
    a, b = s.classes["a"], s.classes["b"]
    assert (a.tp, a.fp, a.fn, a.tn, a.abs_delta, a.evaluations) == (3, 1, 1, 90, 5, 2)
    assert (b.fn, b.evaluations, b.no_shapelet) == (2, 2, 2)
    with pytest.raises(ValueError, match="Hz"):
        x + EvaluationResult({}, 100.0, 1)


# --------------------------------------------------------------------------
# splits
# --------------------------------------------------------------------------


@pytest.mark.parametrize(("n", "k"), [(10, 10), (23, 5), (460, 10), (7, 2)])
def test_kfold_covers_every_episode_once(n, k):
    splits = kfold_indices(n, k, seed=3)
    assert len(splits) == k
    tests = np.concatenate([te for _, te in splits])
    assert sorted(tests.tolist()) == list(range(n))
    sizes = [len(te) for _, te in splits]
    assert max(sizes) - min(sizes) <= 1
    for tr, te in splits:
        assert not set(tr.tolist()) & set(te.tolist())
        assert len(tr) + len(te) == n
        assert np.all(np.diff(tr) > 0) and np.all(np.diff(te) > 0)


def test_kfold_is_seeded():
    a = kfold_indices(50, 5, seed=7)
    b = kfold_indices(50, 5, seed=7)
    c = kfold_indices(50, 5, seed=8)
    assert all(np.array_equal(x[1], y[1]) for x, y in zip(a, b, strict=True))
    assert not all(np.array_equal(x[1], y[1]) for x, y in zip(a, c, strict=True))
    # the folds are shuffled, not consecutive blocks
    assert any(np.any(np.diff(te) > 1) for _, te in a)


def test_kfold_rejects_bad_folds():
    with pytest.raises(ValueError, match=">= 2"):
        kfold_indices(10, 1)
    with pytest.raises(ValueError, match="at most 4 folds"):
        kfold_indices(4, 5)
    with pytest.raises(ValueError, match="seed"):
        kfold_indices(10, 2, seed=-1)


@pytest.mark.parametrize(("fraction", "n_train"), [(0.1, 46), (0.9, 414), (0.5, 230)])
def test_train_fraction_sizes(fraction, n_train):
    labels = [frozenset()] * 460
    train, test = train_test_indices(labels, fraction, seed=0)
    assert len(train) == n_train and len(test) == 460 - n_train
    assert sorted([*train.tolist(), *test.tolist()]) == list(range(460))


def test_train_fraction_guarantees_classes_in_training():
    # 3 rare classes in 4 episodes each among 200: a plain 10 % split misses some
    labels = [frozenset()] * 200
    for j, c in enumerate("xyz"):
        for i in range(4):
            labels[10 * j + i] = frozenset({c})
    plain_missing = 0
    for seed in range(20):
        tr, _ = train_test_indices(labels, 0.1, seed, min_class_episodes=0)
        counts = [sum(c in labels[i] for i in tr) for c in "xyz"]
        plain_missing += min(counts) < 3
        tr3, te3 = train_test_indices(labels, 0.1, seed, min_class_episodes=3)
        assert len(tr3) == 20 and len(te3) == 180
        assert all(sum(c in labels[i] for i in tr3) >= 3 for c in "xyz")
        # seeded
        assert np.array_equal(tr3, train_test_indices(labels, 0.1, seed)[0])
    assert plain_missing > 0  # so the guarantee is doing something


def test_train_fraction_puts_episodes_without_events_into_training():
    # 2 of 100 episodes have no events: sigma_min=None needs them in training
    labels = [frozenset({"a"})] * 98 + [frozenset()] * 2
    for seed in range(10):
        tr, _ = train_test_indices(labels, 0.1, seed)
        assert {98, 99} <= set(tr.tolist()) and len(tr) == 10


def test_train_fraction_keeps_the_plain_split_when_it_already_satisfies_classes():
    labels = [frozenset({"a"}) if i % 2 else frozenset() for i in range(100)]
    for seed in range(5):
        plain = train_test_indices(labels, 0.3, seed, min_class_episodes=0)
        strat = train_test_indices(labels, 0.3, seed, min_class_episodes=3)
        assert np.array_equal(plain[0], strat[0])


def test_train_fraction_errors():
    labels = [frozenset({c}) for c in "abcdefghij"] + [frozenset()] * 10
    with pytest.raises(ValueError, match="11 are needed"):
        train_test_indices(labels, 0.1, 0, min_class_episodes=1)
    for bad in (0.0, 1.0, 1.5, -0.1):
        with pytest.raises(ValueError, match="between 0 and 1"):
            train_test_indices(labels, bad, 0)
    with pytest.raises(ValueError, match="at least 2 episodes"):
        train_test_indices([frozenset()], 0.5, 0)


def test_train_test_split_returns_datasets():
    ds = random_dataset(20, seed=0, rate=50.0)
    train, test = train_test_split(ds, 0.5, seed=2)
    tr, te = train_test_indices(ds.labels, 0.5, 2)
    assert len(train) == 10 and len(test) == 10 and train.rate == 50.0
    assert train == ds.subset(tr) and test == ds.subset(te)


# --------------------------------------------------------------------------
# cross-validation
# --------------------------------------------------------------------------


def _without_timing(cv: CrossValidationResult) -> dict:
    d = cv.to_json_dict()
    d.pop("fit_seconds")
    folds = [
        (f.index, f.train, f.test, f.n_candidates, f.sigma_min, f.evaluation) for f in cv.folds
    ]
    return {"json": d, "folds": folds}


def test_cross_validate_sums_the_folds():
    ds = random_dataset(30, seed=4)
    cv = cross_validate(
        ds,
        {"lengths": {"a": 16, "b": 20}},
        folds=5,
        seed=1,
        runner=FoldRunner(detector_factory=MarkerDetector),
    )
    assert len(cv.folds) == 5 and len(cv.fit_seconds) == 5
    assert all(s >= 0 for s in cv.fit_seconds)
    # recompute every fold by hand
    total = None
    for (tr, te), fold in zip(kfold_indices(len(ds), 5, 1), cv.folds, strict=True):
        assert fold.train == tuple(tr.tolist()) and fold.test == tuple(te.tolist())
        det = MarkerDetector(lengths={"a": 16, "b": 20}).fit(
            ds.subset(tr).series, ds.subset(tr).labels
        )
        assert fold.n_candidates == det.n_candidates_
        ev = evaluate_detector(det, ds.subset(te))
        assert fold.evaluation == ev
        total = ev if total is None else total + ev
    assert cv.classes == total.classes
    expected_cand = np.mean([sum(ds[i].n_samples for i in tr) for tr, _ in kfold_indices(30, 5, 1)])
    assert cv.candidates == pytest.approx(expected_cand)
    # every episode was tested once, so the sums equal one pass over the data set
    everything = MarkerDetector(lengths={"a": 16, "b": 20}).fit(ds.series, ds.labels)
    once = evaluate_detector(everything, ds).classes
    assert set(cv.classes) == set(once)
    for label, m in once.items():
        c = cv.classes[label]
        assert (c.tp, c.fp, c.fn, c.tn, c.abs_delta) == (m.tp, m.fp, m.fn, m.tn, m.abs_delta)
        assert c.evaluations == 5


JSON_CLASS_KEYS = {"events", "tp", "fp", "fn", "precision", "recall", "delta_time_s"}


def test_json_schema_is_exactly_spec_5_1():
    ds = random_dataset(24, seed=5)
    ds = Dataset([*ds, episode(80, {"c": [40]}, {"c": [40]})])  # "c" in one test episode only
    cv = cross_validate(
        ds,
        {"sigma_min": 0.3, "n_jobs": 2},
        folds=4,
        seed=0,
        runner=FoldRunner(detector_factory=MarkerDetector),
    )
    doc = json.loads(json.dumps(cv.to_json_dict(), allow_nan=False))
    assert list(doc) == [
        "params",
        "split",
        "fit_seconds",
        "candidates",
        "classes",
        "average",
    ]
    assert doc["params"] == {"lengths": None, "sigma_min": 0.3, "fail": False}  # no n_jobs
    assert doc["split"] == {"folds": 4, "seed": 0}
    assert isinstance(doc["fit_seconds"], list) and len(doc["fit_seconds"]) == 4
    assert all(isinstance(s, float) for s in doc["fit_seconds"])
    assert isinstance(doc["candidates"], float)
    assert set(doc["classes"]) == {"a", "b", "c"}
    for label, entry in doc["classes"].items():
        assert set(entry) == JSON_CLASS_KEYS, label
        for key in ("events", "tp", "fp", "fn"):
            assert isinstance(entry[key], int)
        assert entry["events"] == entry["tp"] + entry["fn"]
        for key in ("precision", "recall", "delta_time_s"):
            assert entry[key] is None or isinstance(entry[key], float)
    # "c" is never in a training fold: no shapelet, its event is a false negative
    assert doc["classes"]["c"] == {
        "events": 1,
        "tp": 0,
        "fp": 0,
        "fn": 1,
        "precision": None,
        "recall": 0.0,
        "delta_time_s": None,
    }
    assert set(doc["average"]) == {"precision", "recall", "delta_time_s"}
    assert doc["average"]["recall"] == pytest.approx(
        np.mean([doc["classes"][c]["recall"] for c in "abc"])
    )


def test_train_fraction_split_in_json():
    ds = random_dataset(20, seed=6)
    cv = cross_validate(
        ds, train_fraction=0.5, seed=3, runner=FoldRunner(detector_factory=MarkerDetector)
    )
    doc = cv.to_json_dict()
    assert doc["split"] == {"train_fraction": 0.5, "seed": 3}
    assert len(doc["fit_seconds"]) == 1
    tr, _ = train_test_indices(ds.labels, 0.5, 3)
    assert cv.folds[0].train == tuple(tr.tolist())


def test_results_identical_for_n_jobs_1_and_2():
    ds = random_dataset(16, seed=7)
    kw = {"folds": 4, "seed": 2}
    one = cross_validate(ds, {"lengths": {"a": 12}}, runner=FoldRunner(MarkerDetector, 1), **kw)
    two = cross_validate(ds, {"lengths": {"a": 12}}, runner=FoldRunner(MarkerDetector, 2), **kw)
    assert _without_timing(one) == _without_timing(two)


def test_progress_is_called_once_per_fold_and_nothing_is_printed(capsys):
    lines = []
    cross_validate(
        random_dataset(12, seed=8),
        folds=3,
        progress=lines.append,
        runner=FoldRunner(detector_factory=MarkerDetector),
    )
    assert [ln.split(":")[0] for ln in lines] == ["fold 1/3", "fold 2/3", "fold 3/3"]
    assert capsys.readouterr() == ("", "")


def test_fit_errors_name_the_fold():
    with pytest.raises(ValueError, match=r"^fold 1/3: no episodes without events"):
        cross_validate(
            random_dataset(12, seed=8),
            {"fail": True},
            folds=3,
            runner=FoldRunner(detector_factory=MarkerDetector),
        )


def test_cross_validate_argument_errors():
    ds = random_dataset(12, seed=8)
    with pytest.raises(ValueError, match="not both"):
        cross_validate(
            ds, folds=3, train_fraction=0.5, runner=FoldRunner(detector_factory=MarkerDetector)
        )
    with pytest.raises(ValueError, match="n_jobs"):
        cross_validate(ds, folds=3, runner=FoldRunner(detector_factory=MarkerDetector, n_jobs=0))
    with pytest.raises(ValueError, match="at most 12 folds"):
        cross_validate(ds, folds=13, runner=FoldRunner(detector_factory=MarkerDetector))
    with pytest.raises(DataError, match="no event times"):
        cross_validate(
            Dataset([episode(50, labels={"a"}) for _ in range(4)]),
            folds=3,
            runner=FoldRunner(detector_factory=MarkerDetector),
        )


def test_folds_whose_test_part_cannot_be_scored_do_not_fail():
    # leave-one-out: one fold tests only the episode labelled "a" without times
    eps = [episode(60, {"a": [30]}, {"a": [31]}), episode(60, {}, {"a": [10]}, labels={"a"})]
    ds = Dataset(eps + [episode(60) for _ in range(4)])
    cv = cross_validate(ds, folds=6, runner=FoldRunner(detector_factory=MarkerDetector))
    a = cv.classes["a"]
    assert (a.tp, a.fp, a.fn, a.unscored) == (1, 0, 0, 1)


def test_default_is_ten_folds():
    cv = cross_validate(
        random_dataset(20, seed=9), runner=FoldRunner(detector_factory=MarkerDetector)
    )
    assert cv.split == {"folds": 10, "seed": 0} and len(cv.folds) == 10


# --------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------


def _table_i_metrics():
    return [
        ClassMetrics("wipe_start", 370, 13, 0, 0, 2405, 25.0),
        ClassMetrics("slide_left_end", 30, 5, 0, 0, 77, 25.0),
        ClassMetrics("fixed_screw", 0, 0, 4, 0, 0, 25.0, evaluations=2, no_shapelet=1),
    ]


def test_table_text_layout():
    ms = _table_i_metrics()
    text = metrics_table(ms, average_metrics(ms))
    lines = text.splitlines()
    assert lines[0].split() == ["label", "number", "prec", "recall", "Δ", "time", "[s]"]
    assert lines[1].split() == ["wipe_start", "370", "0.966", "1.000", "0.260"]
    assert lines[2].split() == ["slide_left_end", "30", "0.857", "1.000", "0.103"]
    assert lines[3].split() == ["fixed_screw", "*", "4", "n/a", "0.000", "n/a"]
    assert lines[4].split() == ["average", "-", "0.912", "0.667", "0.181"]
    assert "fixed_screw in 1 of 2 folds" in lines[5]
    # numbers are right-aligned: all rows of the table have the same width
    assert len({len(ln) for ln in lines[:5]}) == 1


def test_table_markdown_layout():
    ms = _table_i_metrics()[:2]
    md = metrics_table(ms, average_metrics(ms), fmt="markdown").splitlines()
    assert md[0] == "| label | number | prec | recall | Δ time [s] |"
    assert md[1] == "|:--|--:|--:|--:|--:|"
    assert md[2] == "| wipe_start | 370 | 0.966 | 1.000 | 0.260 |"
    assert md[-1].startswith("| average | - |")
    assert len(md) == 5
    with pytest.raises(ValueError, match="fmt"):
        metrics_table(ms, average_metrics(ms), fmt="html")


def test_result_tables_use_the_summed_counts():
    ds = random_dataset(12, seed=10)
    cv = cross_validate(ds, folds=3, runner=FoldRunner(detector_factory=MarkerDetector))
    text = cv.table()
    assert text.splitlines()[0].startswith("label")
    assert "3-fold cross-validation (seed 0)" in text.splitlines()[-1]
    a = cv.classes["a"]
    row = next(ln for ln in text.splitlines() if ln.startswith("a "))
    assert row.split()[1:3] == [str(a.events), f"{a.precision:.3f}"]
    assert cv.evaluation.table("markdown").startswith("| label |")
    assert "cross-validation" not in cv.table(caption=False)


def test_pruning_table_layout():
    class R:  # the attributes of a CrossValidationResult the table reads
        def __init__(self, cand, secs, p, r):
            self.candidates, self.mean_fit_seconds = cand, secs
            self.average = {"precision": p, "recall": r}

    rows = [
        Table2Row(0.1, "none", 641361, R(641361, 736.4, 0.932, 0.967)),
        Table2Row(0.1, "extrema", 641361, R(69895, 90.1, 0.926, 0.967)),
        Table2Row(0.1, "cluster", 641361, R(2678, 7.6, 0.984, 0.998)),
        Table2Row(0.1, "both", 641361, R(1695, 3.4, 0.988, 0.965)),
        Table2Row(0.9, "none", 5788041, None, "only with --full"),
    ]
    lines = pruning_table(rows).splitlines()
    assert (
        lines[0].split() == "train extrema cluster S left runtime [s] avg prec avg recall".split()
    )
    assert lines[1].split() == ["10%", "100%", "(641,361)", "736.4", "0.932", "0.967"]
    assert lines[2].split() == ["10%", "x", "10.9%", "(69,895)", "90.1", "0.926", "0.967"]
    assert lines[3].split()[:3] == ["10%", "x", "0.418%"]
    assert lines[4].split()[:4] == ["10%", "x", "x", "0.264%"]
    assert lines[5].split() == "90% n/a (5,788,041 windows) n/a (only with --full) n/a n/a".split()
    assert len(lines) == 6
    md = pruning_table(rows, fmt="markdown", caption="made by a test").splitlines()
    assert md[1] == "|:--|:--|:--|--:|--:|--:|--:|"
    assert md[2] == "| 10% |  |  | 100% (641,361) | 736.4 | 0.932 | 0.967 |"
    assert md[-2:] == ["", "made by a test"]


def test_pruning_table_marks_rows_that_could_not_run_with_the_reason():
    reason = "train_fraction 0.1 gives 3 training episodes, but 9 are needed"
    rows = [Table2Row(0.1, m, None, None, reason, failed=True) for m in ("cluster", "both")]
    rows.append(Table2Row(0.9, "both", 100, None, "fit refused", failed=True))
    assert [r.status for r in rows] == ["not run"] * 3
    table = table2_data(rows, ["caption"])
    assert [r[3:5] for r in table.rows] == [
        ("n/a", "not run"),
        ("n/a", "not run"),
        ("n/a (100 windows)", "not run"),
    ]
    assert table.notes == (
        f"Not run at 10% training (pruning cluster, both): {reason}",
        "Not run at 90% training (pruning both): fit refused",
        "caption",
    )
    text = pruning_table(rows)
    assert text.splitlines()[-2:] == list(table.notes[:2])
    assert rows[0].to_json_dict()["status"] == "not run"
    assert rows[0].to_json_dict()["skipped"] == reason
    assert Table2Row(0.9, "none", 5, None, "only with --full").status == "skipped"


def test_table2_rows_run_what_they_can_and_mark_the_rest():
    ds = random_dataset(12, seed=4)  # 10 % of 12 episodes cannot hold every class 3 times
    rows = table2_rows(ds, {"sl_max": 10}, fractions=(0.1,), modes=("cluster", "both"))
    assert [(r.pruning, r.status) for r in rows] == [("cluster", "not run"), ("both", "not run")]
    assert all("training episodes" in r.skipped and r.windows is None for r in rows)


def test_table_checks_its_cells():
    with pytest.raises(ValueError, match="cells"):
        Table(("a", "b"), (("1",),))
    with pytest.raises(ValueError, match="align"):
        Table(("a", "b"), (("1", "2"),), align="lx")
    t = Table(("a", "b"), (("1", "2"),), notes=("", "n"))
    assert t.align == "lr" and t.notes == ("n",)


def test_format_table_rejects_ragged_rows():
    with pytest.raises(ValueError, match="cells"):
        format_table(["a", "b"], [["1"]])
    assert format_table(["a|b"], [["x"]], fmt="markdown").splitlines()[0] == r"| a\|b |"


# --------------------------------------------------------------------------
# with the real detector
# --------------------------------------------------------------------------


def test_cross_validate_with_the_real_detector():
    from toydata import toy_dataset

    series, labels, events = toy_dataset(seed=3)
    ds = Dataset(
        [
            Episode(x, labels=lab, events=ev)
            for x, lab, ev in zip(series, labels, events, strict=True)
        ]
    )
    progress = []
    cv = cross_validate(
        ds,
        {"sl_max": 20, "n_lengths": 2, "w_ext": 8},
        folds=2,
        seed=0,
        progress=progress.append,
        runner=FoldRunner(detector_factory=ShapeletEventDetector),
    )
    doc = json.loads(json.dumps(cv.to_json_dict(), allow_nan=False))
    assert doc["params"]["sl_max"] == 20 and "n_jobs" not in doc["params"]
    assert set(doc["classes"]) == {"rise", "bump", "dip"}
    for label, entry in doc["classes"].items():
        assert entry["events"] == sum(len(ev.get(label, [])) for ev in events)
    assert doc["average"]["recall"] >= 0.8 and doc["average"]["precision"] >= 0.8
    assert doc["candidates"] > 0 and len(progress) == 2
    assert all(f.sigma_min > 0 for f in cv.folds)  # estimated on each training part


def test_dataset_names_the_dimensions_of_its_episodes():
    """Without dim_names a data set of other than three dimensions is d0, d1, ...; not refused."""
    six = Dataset([Episode(np.zeros((5, 6)), labels={"a"})])
    assert six.dim_names == ("d0", "d1", "d2", "d3", "d4", "d5") and six.n_dims == 6
    assert Dataset([Episode(np.zeros((5, 3)))]).dim_names == ("x", "y", "z")
    with pytest.raises(DataError, match="episode 1: has 2 dimensions, the data set has 3"):
        Dataset([Episode(np.zeros((5, 3))), Episode(np.zeros((5, 2)))])
