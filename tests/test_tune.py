"""``tune`` (issue 12.4): inner cross-validation of pruning and length parameters; seconds."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets._params import TuneGrid, to_samples, tune_points, validate_params
from mtshapelets.cli.main import main
from mtshapelets.evaluation import cross_validate, evaluate_detector
from mtshapelets.io import save_db_csv
from mtshapelets.learning.tuning import (
    best_point,
    class_scores,
    event_counts,
    needs_dataset,
    stratified_folds,
)
from toydata import toy_dataset

ROOT = Path(__file__).resolve().parents[1]
BASE = {"sl_max": 14, "n_lengths": 1, "w_ext": 5, "n_jobs": 1}  # inner fits here
GRID = {"w_ext": [5, 3]}


def _dataset(seed=0, n=30, rate=25.0):
    series, _, events = toy_dataset(seed=seed, n=n)
    eps = [mts.Episode(s, events=ev) for s, ev in zip(series, events, strict=True)]
    return mts.Dataset(eps, rate=rate)


@pytest.fixture(scope="module")
def data():
    return _dataset()


@pytest.fixture(scope="module")
def tuned(data):
    return mts.ShapeletEventDetector(**BASE, tune=GRID, tune_folds=2).fit(data)


# ------------------------------------------------------------------ lengths in seconds
def test_seconds_become_samples_with_the_rate():
    assert to_samples("sl_max", "0.56s", 25.0) == 14
    assert to_samples("sl_max", "0.56s", 50.0) == 28
    assert to_samples("w_ext", "0.001s", 25.0) == 1  # at least one sample
    assert to_samples("w_ext", 7, None) == 7


def test_a_fit_in_seconds_equals_the_fit_in_samples(data):
    a = mts.ShapeletEventDetector(sl_max="0.56s", n_lengths=1, w_ext="0.2s").fit(data)
    b = mts.ShapeletEventDetector(**BASE).fit(data)
    assert a.lengths_ == b.lengths_ == (14,)
    assert a.shapelets_ == b.shapelets_
    assert a.to_dict()["params"]["sl_max"] == "0.56s"


def test_one_setting_in_seconds_carries_across_rates(data):
    fast = mts.Dataset(
        [mts.Episode(np.repeat(ep.series, 2, axis=0), labels=ep.labels) for ep in data],
        rate=50.0,
    )
    det = mts.ShapeletEventDetector(sl_max="0.56s", n_lengths=1, w_ext="0.2s").fit(fast)
    assert det.lengths_ == (28,)


def test_seconds_without_a_rate_is_one_clear_error(data):
    det = mts.ShapeletEventDetector(sl_max="0.56s", n_lengths=1)
    with pytest.raises(ValueError, match=r"sl_max='0.56s' is in seconds .* rate"):
        det.fit(data.series, data.labels)


@pytest.mark.parametrize("bad", ["2", "-1s", "0s", "s", "1.5.2s", "1 s", 2.5, True, 0])
def test_bad_lengths_are_refused(bad):
    with pytest.raises(ValueError, match="sl_max"):
        validate_params({"sl_max": bad})


# ---------------------------------------------------------------------- the pieces
def test_stratified_folds_partition_and_spread_every_class(data):
    folds = stratified_folds(data.labels, 3, seed=0)
    allidx = np.sort(np.concatenate(folds))
    assert allidx.tolist() == list(range(len(data)))
    assert max(map(len, folds)) - min(map(len, folds)) <= 1
    for test in folds:
        train = set(range(len(data))) - set(test.tolist())
        for c in data.classes:
            assert any(c in data[i].labels for i in train), c
        assert any(not data[i].labels for i in train)  # sigma_min can be estimated
    again = stratified_folds(data.labels, 3, seed=0)
    assert all(np.array_equal(a, b) for a, b in zip(folds, again, strict=True))
    with pytest.raises(mts.DataError, match="inner folds"):
        stratified_folds(data.labels[:2], 3, seed=0)


def test_event_counts_equal_the_evaluation_counts(data):
    det = mts.ShapeletEventDetector(**BASE).fit(data.subset(range(20)))
    test = data.subset(range(20, 30))
    counts = event_counts(det, test)
    ev = evaluate_detector(det, test)
    assert counts == {c: [m.tp, m.fp, m.fn] for c, m in ev.classes.items()}


def test_class_scores_and_ties():
    s = class_scores({"a": (9, 1, 0), "b": (0, 0, 0), "c": (0, 2, 2)})
    assert s["f1"] == pytest.approx((18 / 19 + 0.0) / 2)  # b has no F1
    assert best_point([{"f1": 0.9}, {"f1": 0.9}]) == 0  # the earlier point wins a tie
    assert best_point([{"f1": None, "error": "x"}, {"f1": 0.1}]) == 1
    with pytest.raises(mts.DataError, match="no grid point"):
        best_point([{"f1": None, "error": "too short"}])


def test_grid_points_and_the_auto_grid():
    assert tune_points(True) == tune_points("auto")
    assert tune_points("auto")[0] == {"d_max": 0.5, "w_ext": "1s"}  # the paper's values first
    assert len(tune_points({"d_max": [0.3, 0.5], "n_lengths": [2, 3, 4]})) == 6


@pytest.mark.parametrize(
    ("value", "message"),
    [
        ({"metric": ["euclidean"]}, "cannot tune 'metric'"),
        ({"d_max": []}, "non-empty list"),
        ({"d_max": [-1.0]}, "d_max must be"),
        ({"d_max": [0.3, 0.3]}, "repeats"),
        ({"d_max": 0.3}, "non-empty list"),
        ({"n_lengths": list(range(1, 66))}, "at most 64"),
        ("yes", "must be None, True"),
        (False, "must be None, True"),
    ],
)
def test_bad_grids_are_refused(value, message):
    with pytest.raises(ValueError, match=message):
        validate_params({"tune": value})


def test_cli_grid_syntax():
    assert TuneGrid().parse("auto") == "auto"
    assert TuneGrid().parse("d_max=0.3,0.5 w_ext=15,1s") == {
        "d_max": [0.3, 0.5],
        "w_ext": [15, "1s"],
    }
    with pytest.raises(ValueError):
        TuneGrid().parse("d_max")


def test_needs_dataset():
    assert not needs_dataset({"sl_max": 50, "tune": None})
    assert needs_dataset({"w_ext": "1s"}) and needs_dataset({"tune": True})


# --------------------------------------------------------------------- the fit
def test_tuned_fit_is_the_refit_of_the_best_point(data, tuned):
    assert tuned.tuned_params_ in tune_points(GRID)
    assert [s["params"] for s in tuned.tune_scores_] == tune_points(GRID)
    assert tuned.tuned_params_ == tune_points(GRID)[best_point(tuned.tune_scores_)]
    assert tuned.get_params()["w_ext"] == 5 and tuned.tune == GRID  # params untouched
    plain = mts.ShapeletEventDetector(**{**BASE, **tuned.tuned_params_}).fit(data)
    assert plain.shapelets_ == tuned.shapelets_
    assert plain.sigma_min_ == tuned.sigma_min_
    assert plain.tuned_params_ is None and plain.tune_scores_ is None


def _without_seconds(scores):
    return [{k: v for k, v in s.items() if k != "seconds"} for s in scores]


def test_inner_fits_in_processes_give_the_same_model(data, tuned):
    par = mts.ShapeletEventDetector(**{**BASE, "n_jobs": 2}, tune=GRID, tune_folds=2).fit(data)
    assert _without_seconds(par.tune_scores_) == _without_seconds(tuned.tune_scores_)
    assert par.shapelets_ == tuned.shapelets_


def test_tuning_uses_only_the_training_data(data):
    """Changing episodes outside the training set changes nothing."""
    train = data.subset(range(24))
    a = mts.ShapeletEventDetector(**BASE, tune=GRID, tune_folds=2).fit(train)
    assert a.n_train_ == 24
    b = mts.ShapeletEventDetector(**BASE, tune=GRID, tune_folds=2).fit(data.subset(range(24)))
    assert a.tune_scores_[0]["f1"] == b.tune_scores_[0]["f1"]


def test_tuned_model_round_trips_and_untuned_has_no_tuning_key(tuned, tmp_path):
    d = tuned.to_dict()
    assert d["params"]["tune"] == GRID and d["params"]["tune_folds"] == 2
    assert d["tuning"]["chosen"] == tuned.tuned_params_
    assert d["tuning"]["grid"] == GRID and d["tuning"]["folds"] == 2
    p = tmp_path / "m.json"
    tuned.save(p)
    loaded = mts.ShapeletEventDetector.load(p)
    assert loaded.to_dict() == d
    assert loaded.tuned_params_ == tuned.tuned_params_
    plain = mts.ShapeletEventDetector(**BASE).fit(_dataset(n=16))
    keys = plain.to_dict()
    assert "tuning" not in keys and "tune" not in keys["params"]
    assert "tune_folds" not in keys["params"]


def test_formats_documents_every_tuning_key(tuned):
    text = (ROOT / "docs" / "formats.md").read_text(encoding="utf-8")
    m = re.search(r"<!-- model-keys: tuning -->\n(.*?)(?:\n\n|\Z)", text, flags=re.S)
    assert m
    documented = set(re.findall(r"^\| `([^`]+)`", m.group(1), flags=re.M))
    assert documented == set(tuned.to_dict()["tuning"])


@pytest.mark.parametrize(
    ("edit", "field"),
    [
        (lambda t: t.update(chosen={"w_ext": 99}), "chosen"),
        (lambda t: t.update(scores=[]), "scores"),
        (lambda t: t.update(grid={"metric": ["x"]}), "grid"),
    ],
)
def test_a_broken_tuning_block_is_refused(tuned, tmp_path, edit, field):
    d = tuned.to_dict()
    edit(d["tuning"])
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    with pytest.raises(mts.ModelError, match=field):
        mts.ShapeletEventDetector.load(p)


def test_tune_needs_event_times(data):
    det = mts.ShapeletEventDetector(**BASE, tune=GRID, tune_folds=2)
    with pytest.raises(mts.DataError, match="Dataset"):
        det.fit(data.series, data.labels)
    no_times = mts.Dataset([mts.Episode(ep.series, labels=ep.labels) for ep in data])
    with pytest.raises(mts.DataError, match="event times"):
        det.fit(no_times)


def test_paper_mode_without_tune_is_unchanged(data):
    a = mts.ShapeletEventDetector(**BASE).fit(data.series, data.labels)
    b = mts.ShapeletEventDetector(**BASE, tune=None).fit(data.series, data.labels)
    a.fit_seconds_ = b.fit_seconds_ = 0.0
    assert a.to_dict() == b.to_dict()


# --------------------------------------------------------- nested evaluation, CLI
def test_cross_validate_tunes_inside_each_training_fold(data):
    cv = cross_validate(data, {**BASE, "tune": GRID, "tune_folds": 2}, folds=2)
    tuned = [f.tuned for f in cv.folds]
    assert all(t in tune_points(GRID) for t in tuned)
    doc = cv.to_json_dict()
    assert doc["tuned"] == tuned and doc["params"]["tune"] == GRID
    plain = cross_validate(data, BASE, folds=2).to_json_dict()
    assert "tuned" not in plain


def test_cli_fit_and_evaluate_take_tune(data, tmp_path, capsys):
    csv = tmp_path / "d.csv"
    save_db_csv(data, csv)
    model = tmp_path / "m.json"
    args = ["--sl-max", "0.56s", "--n-lengths", "1", "--w-ext", "5", "--tune-folds", "2"]
    assert main(["fit", str(csv), "-o", str(model), "-q", *args, "--tune", "w_ext=5,3"]) == 0
    doc = json.loads(model.read_text())
    assert doc["params"]["sl_max"] == "0.56s" and doc["tuning"]["grid"] == GRID
    out = tmp_path / "e.json"
    argv = ["evaluate", str(csv), "--folds", "2", "-q", "--json", str(out), *args]
    assert main([*argv, "--tune", "w_ext=5,3"]) == 0
    assert len(json.loads(out.read_text())["tuned"]) == 2
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["fit", str(csv), "-o", str(model), "--tune", "metric=euclidean"])
    assert "--tune" in capsys.readouterr().err


def test_tune_flag_alone_is_auto():
    from mtshapelets.cli.main import build_parser

    args = build_parser().parse_args(["evaluate", "d.csv", "--tune"])
    assert args.tune == "auto"
    args = build_parser().parse_args(["evaluate", "d.csv"])
    assert args.tune is None
