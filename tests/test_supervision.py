"""Time-stamp supervision (issue 12, item 5): candidates at the labelled times, place F1."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mtshapelets import Dataset, Episode, ShapeletEventDetector
from mtshapelets._bank import SeriesBank
from mtshapelets._kernels.matches import matched_count
from mtshapelets.cli import main
from mtshapelets.detection import apply_cap, detect_shapelet
from mtshapelets.errors import DataError
from mtshapelets.evaluation import cross_validate
from mtshapelets.evaluation.matching import match_events
from mtshapelets.io import save_db_csv
from mtshapelets.learning.state import MatchRule
from mtshapelets.learning.timestamps import Stamps, check_events, place_f1, place_matches
from mtshapelets.model_io import model_from_dict
from mtshapelets.shapelet import Shapelet


def toy(seed=0, n=24):
    """Class ``a``: a bump of varying shape at its labelled time; every positive
    episode also holds the same dip, unlabelled, later on (presence cannot tell
    them apart; the dip is the cleaner shapelet)."""
    rng = np.random.default_rng(seed)
    eps = []
    for i in range(n):
        x = rng.normal(0, 0.05, size=(120, 1))
        ev = {}
        if i % 2 == 0:
            t = int(rng.integers(20, 45))
            w = int(rng.integers(8, 13))
            x[t - w // 2 : t - w // 2 + w, 0] += rng.uniform(1.5, 3) * np.hanning(w)
            u = int(rng.integers(75, 100))
            x[u - 6 : u + 6, 0] -= 2.0 * np.hanning(12)
            ev = {"a": [t]}
        eps.append(Episode(x, events=ev))
    return Dataset(eps, dim_names=("x",))


PARAMS = {"sl_max": 12, "n_lengths": 1, "w_ext": 5, "sigma_min": 0.1}


def hits(det, ds):
    """Labelled events of ``a`` with a detection within ``len(s)`` samples."""
    w = det.shapelets_["a"].length
    return sum(
        match_events([e.index for e in det.detect(s)], ev.get("a", []), w).tp
        for s, ev in zip(ds.series, ds.events, strict=True)
    )


def test_only_time_supervision_finds_the_right_place():
    ds = toy()
    n_true = sum(len(ev.get("a", [])) for ev in ds.events)
    presence = ShapeletEventDetector(**PARAMS).fit(ds)
    stamps = ShapeletEventDetector(**PARAMS, supervision="timestamps").fit(ds)
    assert hits(presence, ds) == 0  # the unlabelled dip: right episode, wrong place
    assert hits(stamps, ds) == n_true
    prov = stamps.shapelets_["a"].provenance
    assert prov["selection"] == "place" and prov["place_f1"] == 1.0
    # held-out episodes of the same kind
    test = toy(seed=1)
    assert hits(stamps, test) == sum(len(ev.get("a", [])) for ev in test.events)


def test_events_argument_equals_dataset_events():
    ds = toy()
    a = ShapeletEventDetector(**PARAMS, supervision="timestamps").fit(ds)
    b = ShapeletEventDetector(**PARAMS, supervision="timestamps").fit(
        ds.series, ds.labels, events=ds.events
    )
    assert a.to_dict()["classes"] == b.to_dict()["classes"]


def test_presence_ignores_events_and_model_json_keys():
    ds = toy()
    a = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    b = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels, events=ds.events)
    da, db = a.to_dict(), b.to_dict()
    da["training"].pop("fit_seconds")
    db["training"].pop("fit_seconds")
    assert json.dumps(da) == json.dumps(db)
    assert "supervision" not in a.to_dict()["params"]
    c = ShapeletEventDetector(**PARAMS, supervision="timestamps").fit(ds)
    d = c.to_dict()
    assert d["params"]["supervision"] == "timestamps"
    back = model_from_dict(json.loads(json.dumps(d)), ShapeletEventDetector)
    assert back.supervision == "timestamps"
    assert [e.index for e in back.detect(ds.series[0])] == [e.index for e in c.detect(ds.series[0])]


def test_cross_validate_passes_training_times():
    ds = toy(n=30)
    cv = cross_validate(ds, {**PARAMS, "supervision": "timestamps"}, folds=3)
    assert cv.classes["a"].recall == 1.0
    assert cv.params["supervision"] == "timestamps"


@pytest.mark.parametrize(
    ("events", "message"),
    [
        (
            [{"a": [130]}, {}],
            "events of episode 0: index 130 of 'a' is outside the episode (0..119)",
        ),
        ([{"a": [-1]}, {}], "events of episode 0: index -1 of 'a' is outside the episode"),
        ([{"a": [3]}, {"a": [5]}], "events of episode 1: times for 'a', a label the episode lacks"),
        ([{}, {}], "events of episode 0: class 'a' is labelled but has no event times"),
        ([{"a": [2.5]}, {}], "events of episode 0: index 2.5 of 'a' is not an integer"),
        ([{"a": [3]}], "events has 1 entries for 2 episodes"),
    ],
)
def test_bad_events_get_one_line(events, message):
    series = [np.zeros((120, 1)), np.zeros((120, 1))]
    det = ShapeletEventDetector(**PARAMS, supervision="timestamps")
    with pytest.raises(DataError) as info:
        det.fit(series, [{"a"}, set()], events=events)
    text = str(info.value)
    assert message in text and "\n" not in text


def test_timestamps_without_any_events():
    with pytest.raises(DataError, match="needs event times"):
        ShapeletEventDetector(**PARAMS, supervision="timestamps").fit([np.zeros((50, 1))], [{"a"}])


def test_bad_supervision_value():
    with pytest.raises(ValueError, match="supervision must be one of"):
        ShapeletEventDetector(supervision="times").fit([np.zeros((50, 1))], [{"a"}])


def test_check_events_sorts_and_dedups():
    got = check_events([{"a": [7, 3, 7]}], [10], [frozenset({"a"})])
    assert got[0]["a"].tolist() == [3, 7]


# ---------------------------------------------------------------- twins


@pytest.mark.twin
def test_matched_count_matches_alg7_twin():
    rng = np.random.default_rng(0)
    for _ in range(500):
        preds = np.unique(rng.integers(0, 80, size=int(rng.integers(0, 8))))
        trues = np.unique(rng.integers(0, 80, size=int(rng.integers(0, 8))))
        w = float(rng.integers(1, 15))
        want = match_events(preds.tolist(), trues.tolist(), w).tp
        assert matched_count(preds.astype(np.int64), trues.astype(np.int64), w) == want


@pytest.mark.twin
@pytest.mark.parametrize("rule", ["excursion", "minima"])
@pytest.mark.parametrize("metric", ["manhattan", "euclidean"])
@pytest.mark.parametrize("cap", [0, 1, 2])
def test_place_matches_twin(rule, metric, cap):
    """The kernel against detect_shapelet + match_events, episode by episode."""
    rng = np.random.default_rng(1)
    series = [rng.normal(0, 1, size=(int(rng.integers(5, 70)), 2)) for _ in range(9)]
    series = [np.cumsum(s, axis=0) for s in [rng.normal(0, 1, size=(70, 2)), *series]]
    events = [{"a": np.unique(rng.integers(0, s.shape[0], size=3))} for s in series]
    stamps = Stamps.build(events, ["a"])
    bank = SeriesBank(series, 0.3)
    shps = [
        Shapelet("a", series[0][k : k + 8], (0, 1), delta=float(d), info_gain=0.0, density=0.0)
        for k, d in [(0, 0.6), (3, 0.9), (10, 1.3), (20, 0.4), (30, 1.0)]
    ]
    euclid = metric == "euclidean"
    kernel_rule = MatchRule(rule, 0.5, 0.5).kernel_rule(8, euclid)
    found = place_matches(bank, shps, kernel_rule, stamps.csr["a"], cap)
    for c, shp in enumerate(shps):
        for e, s in enumerate(series):
            got = detect_shapelet(shp, s, 0.3, metric, 0.5, rule=rule, merge_window=0.5)
            got = apply_cap(got, cap or None)
            m = match_events([x.index for x in got], events[e]["a"].tolist(), shp.length)
            assert found[c, e].tolist() == [len(got), m.tp]
    f1 = place_f1(found, stamps.n_true("a"))
    assert f1.shape == (len(shps),) and ((f1 >= 0) & (f1 <= 1)).all()


# ------------------------------------------------------------ command line


def _one_line_error(capsys, rc):
    err = capsys.readouterr().err.strip().splitlines()
    assert rc != 0 and len(err) == 1, err
    assert "Traceback" not in err[0]
    return err[0]


def test_cli_fit_and_evaluate_with_timestamps(tmp_path, capsys):
    path = tmp_path / "toy.csv"
    save_db_csv(toy(n=18), path)
    out = tmp_path / "model.json"
    small = ["--sl-max", "12", "--n-lengths", "1", "--w-ext", "5", "--sigma-min", "0.1"]
    assert (
        main(["fit", str(path), "-o", str(out), "-q", *small, "--supervision", "timestamps"]) == 0
    )
    model = json.loads(out.read_text())
    assert model["params"]["supervision"] == "timestamps"
    assert model["classes"]["a"]["provenance"]["selection"] == "place"
    rc = main(["evaluate", str(path), "--folds", "3", "-q", *small, "--supervision", "timestamps"])
    assert rc == 0
    assert "supervision=timestamps" in capsys.readouterr().out
    with pytest.raises(SystemExit) as exc:
        main(["fit", str(path), "-o", str(out), "--supervision", "times"])
    err = capsys.readouterr().err.strip().splitlines()
    assert exc.value.code != 0 and "unknown supervision 'times'" in err[-1]


def test_cli_labelled_class_without_times(tmp_path, capsys):
    path = tmp_path / "bad.csv"
    x = "[" + ", ".join("0.0" for _ in range(60)) + "]"
    noisy = "[" + ", ".join(f"{v:.3f}" for v in np.sin(np.arange(60))) + "]"
    rows = [f"{x};{noisy};{x};{x};['a'];[[]]", f"{x};{x};{x};{x};[];[]"]
    path.write_text("t;x;y;z;label;time_stamps\n" + "\n".join(rows) + "\n")
    rc = main(
        [
            "fit",
            str(path),
            "-o",
            str(tmp_path / "m.json"),
            "--sl-max",
            "8",
            "--sigma-min",
            "0.1",
            "--supervision",
            "timestamps",
            "-q",
        ]
    )
    line = _one_line_error(capsys, rc)
    assert "events of episode 0: class 'a' is labelled but has no event times" in line
