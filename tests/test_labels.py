"""Issue 23: the labels people give (mixed time stamps, event counts, recordings kept together)."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest

from mtshapelets import Dataset, Episode, ShapeletEventDetector
from mtshapelets.cli import main
from mtshapelets.errors import DataError
from mtshapelets.evaluation import (
    SharedSamplesWarning,
    cross_validate,
    group_kfold_indices,
    keep_stamps,
    label_curve,
    shared_runs,
)
from mtshapelets.io import load_csv_dir, load_db_csv, save_db_csv
from mtshapelets.learning.tuning import group_folds

PARAMS = {"sl_max": 12, "n_lengths": 1, "w_ext": 5, "sigma_min": 0.1}


def toy(seed=0, n=24, twice=False):
    """Class ``a``: a bump at its labelled time, and in every positive episode an
    unlabelled dip later on (presence cannot tell them apart); ``twice``: every
    fourth positive episode holds two bumps."""
    rng = np.random.default_rng(seed)
    eps = []
    for i in range(n):
        x = rng.normal(0, 0.05, size=(160 if twice else 120, 1))
        ev = {}
        if i % 2 == 0:
            ts = [int(rng.integers(20, 45))]
            if twice and i % 4 == 0:
                ts.append(int(rng.integers(125, 145)))
            for t in ts:
                w = int(rng.integers(8, 13))
                x[t - w // 2 : t - w // 2 + w, 0] += rng.uniform(1.5, 3) * np.hanning(w)
            u = int(rng.integers(75, 100))
            x[u - 6 : u + 6, 0] -= 2.0 * np.hanning(12)
            ev = {"a": ts}
        eps.append(Episode(x, events=ev, name=f"ep{i}"))
    return Dataset(eps, dim_names=("x",))


def model_key(det):
    d = det.to_dict()
    d["training"].pop("fit_seconds")
    d["params"].pop("supervision", None)
    return json.dumps({k: d[k] for k in ("classes", "rules", "params", "training") if k in d})


# ------------------------------------------------------------------ data model


def test_counts_from_a_mapping_or_repeats():
    ep = Episode(np.zeros((9, 1)), labels={"a": 2, "b": None})
    assert ep.labels == {"a", "b"} and ep.counts == {"a": 2}
    assert Episode(np.zeros((9, 1)), labels=["a", "b", "a"]).counts == {"a": 2, "b": 1}
    assert Episode(np.zeros((9, 1)), labels=["a", "b"]).counts == {}  # a set, said as a list
    partial = Episode(np.zeros((9, 1)), labels={"a": 2}, events={"a": [3]})
    assert not partial.complete("a") and Episode(np.zeros((9, 1)), events={"a": [3]}).complete("a")


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"labels": {"a": 0}}, "count 0 of 'a' is below 1"),
        ({"labels": {"a": -2}}, "count -2 of 'a' is below 1"),
        ({"labels": {"a": 1.5}}, "count 1.5 of 'a' is not a whole number"),
        ({"labels": {"a": 1}, "events": {"a": [2, 5]}}, "2 time stamps of 'a' but its count"),
    ],
)
def test_bad_counts_get_one_line(kwargs, message):
    with pytest.raises(DataError) as info:
        Episode(np.zeros((9, 1)), **kwargs)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_groups_wrong_length_and_subset():
    eps = [Episode(np.zeros((5, 1))) for _ in range(3)]
    with pytest.raises(DataError, match="groups has 2 entries for 3 episodes"):
        Dataset(eps, groups=["r1", "r2"])
    ds = Dataset(eps, groups=["r1", "r1", "r2"])
    assert ds.subset([2, 0]).groups == ("r2", "r1") and ds[1:].groups == ("r1", "r2")
    assert ds != Dataset(eps) and ds.with_groups(None) == Dataset(eps)


# ------------------------------------------------------------------ file formats


def _row(n, labels, stamps, group=None):
    col = "[" + ", ".join(f"{v:.3f}" for v in np.sin(np.arange(n))) + "]"
    t = "[" + ", ".join(f"{k / 25:.2f}" for k in range(n)) + "]"
    out = f"{t};{col};{labels};{stamps}"
    return out + (f";{group}" if group is not None else "")


def test_db_csv_empty_stamps_counts_and_groups(tmp_path):
    f = tmp_path / "db.csv"
    rows = [
        _row(10, "['a', 'b']", "", "trial1"),  # presence only
        _row(10, "['a', 'a', 'b']", "", "trial1"),  # a twice: a count
        _row(10, "['a', 'a']", "[[3], []]", "trial2"),  # a count with one stamp
        _row(10, "['a', 'a']", "[[3, 5], [7]]", "trial2"),  # the older spelling: merged
    ]
    f.write_text("t;x;label;time_stamps;group\n" + "\n".join(rows) + "\n")
    ds = load_db_csv(f)
    assert ds.events == [{}, {}, {"a": [3]}, {"a": [3, 5, 7]}]
    assert ds.counts == [{}, {"a": 2}, {"a": 2}, {}]
    assert ds.groups == ("trial1", "trial1", "trial2", "trial2")
    assert ds.dim_names == ("x",)
    save_db_csv(ds, tmp_path / "copy.csv")
    assert load_db_csv(tmp_path / "copy.csv") == ds


def test_db_csv_more_stamps_than_the_count(tmp_path):
    f = tmp_path / "db.csv"
    f.write_text("t;x;label;time_stamps\n" + _row(10, "['a', 'a']", "[[1, 2, 3], []]") + "\n")
    with pytest.raises(DataError) as info:
        load_db_csv(f)
    text = str(info.value)
    assert "row 1" in text and "'a' is listed 2 times (its count) but has 3 time stamps" in text
    assert "\n" not in text


def test_from_dataframe_groups():
    pd = pytest.importorskip("pandas")
    from mtshapelets.io import from_dataframe

    df = pd.DataFrame(
        {"run": ["r1", "r1", "r2", "r2", "r3"], "fx": [1.0, 2, 3, 4, 5],
         "rec": ["A", None, "A", "A", "B"]}
    )  # fmt: skip
    ds = from_dataframe(df, episode="run", channels=["fx"], group="rec")
    assert ds.groups == ("A", "A", "B")
    df.loc[3, "rec"] = "C"
    with pytest.raises(DataError, match="an episode belongs to one group"):
        from_dataframe(df, episode="run", channels=["fx"], group="rec")
    with pytest.raises(DataError, match="no entry for episode"):
        from_dataframe(df, episode="run", channels=["fx"], group={"r1": "A"})


def test_csv_dir_subfolders_and_stamps(tmp_path):
    for sub, name in [("", "a"), ("t1", "b"), ("t1", "c"), ("t2", "d")]:
        (tmp_path / sub).mkdir(exist_ok=True)
        (tmp_path / sub / f"{name}.csv").write_text("t,fx\n0,1\n0.5,2\n1.0,3\n")
    (tmp_path / "labels.csv").write_text(
        "episode,labels,time_stamps\na,push,1\nt1/b,push;push,2;\nt1/c,,\nt2/d,lift,\n"
    )
    ds = load_csv_dir(tmp_path)
    assert [e.name for e in ds] == ["a", "t1/b", "t1/c", "t2/d"]
    assert ds.groups == ("a", "t1", "t1", "t2")
    assert ds.events == [{"push": [1]}, {"push": [2]}, {}, {}]
    assert ds.counts == [{}, {"push": 2}, {}, {}]
    (tmp_path / "labels.csv").write_text("episode,labels,time_stamps\na,push,1;2\n")
    with pytest.raises(DataError, match="time_stamps has 2 entries for 1 labels"):
        load_csv_dir(tmp_path)


# ------------------------------------------------------------------ learning


def test_auto_is_timestamps_with_every_time_and_presence_without():
    ds = toy()
    stamps = ShapeletEventDetector(**PARAMS, supervision="timestamps").fit(ds)
    auto = ShapeletEventDetector(**PARAMS, supervision="auto").fit(ds)
    assert model_key(auto) == model_key(stamps)
    presence = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    none = ShapeletEventDetector(**PARAMS, supervision="auto").fit(keep_stamps(ds, 0.0, 0))
    assert model_key(none) == model_key(presence)


def test_auto_with_a_few_stamps_finds_the_right_place():
    ds = toy(n=40)
    few = keep_stamps(ds, 0.25, seed=1)
    assert 0 < sum(bool(ev) for ev in few.events) < sum(bool(ev) for ev in ds.events)
    det = ShapeletEventDetector(**PARAMS, supervision="auto").fit(few)
    shp = det.shapelets_["a"]
    assert shp.provenance["selection"] == "place"
    presence = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    test = toy(seed=5)
    from test_supervision import hits

    n_true = sum(len(ev.get("a", [])) for ev in test.events)
    assert hits(presence, test) == 0 and hits(det, test) == n_true
    # the episodes without times still bring candidates (their extrema), labels and counts
    with pytest.raises(DataError, match="class 'a' is labelled but has no event times"):
        ShapeletEventDetector(**PARAMS, supervision="timestamps").fit(few)


def test_counts_set_the_cap():
    ds = toy(n=32, twice=True)
    counted = [{c: len(ev[c]) for c in ev} for ev in ds.events]
    det = ShapeletEventDetector(**PARAMS).fit(ds.series, counted)
    assert det.count_caps_ == {"a": 2}  # the labelled most, not the most matches
    assert det.shapelets_["a"].provenance["selection"] == "count"  # the default with counts
    gain = ShapeletEventDetector(**PARAMS, selection="gain").fit(ds.series, counted)
    assert "selection" not in gain.shapelets_["a"].provenance and gain.count_caps_ == {"a": 2}
    paper = ShapeletEventDetector(**PARAMS, method="paper").fit(ds.series, counted)
    plain_paper = ShapeletEventDetector(**PARAMS, method="paper").fit(ds.series, ds.labels)
    assert model_key(paper) == model_key(plain_paper)  # the paper's method reads no counts
    same = ShapeletEventDetector(**PARAMS).fit(ds.series, [list(ev) for ev in ds.events])
    plain = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    assert model_key(same) == model_key(plain)  # lists without repeats: sets
    sel = ShapeletEventDetector(**PARAMS, selection="count").fit(ds.series, counted)
    assert sel.shapelets_["a"].provenance["selection"] == "count"
    with pytest.raises(DataError, match="labels of episode 0: count 0 of 'a' is below 1"):
        ShapeletEventDetector(**PARAMS).fit(ds.series, [{"a": 0}, *counted[1:]])


# ------------------------------------------------------------------ grouped folds


def recordings(n_rec=6, seed=0):
    """Whole trials and the pieces cut from them (the same samples twice)."""
    rng = np.random.default_rng(seed)
    eps, groups = [], []
    for r in range(n_rec):
        x = rng.normal(0, 0.05, size=(200, 1))
        ev = {}
        if r % 2 == 0:
            x[90:102, 0] += 3 * np.hanning(12)
            ev = {"a": [96]}
        eps.append(Episode(x, events=ev, name=f"trial {r}"))
        eps.append(Episode(x[60:140], events={k: [v[0] - 60] for k, v in ev.items()}))
        eps.append(Episode(x[140:]))
        groups += [f"trial {r}"] * 3
    return Dataset(eps, dim_names=("x",)), groups


def test_group_folds_keep_recordings_together():
    ds, groups = recordings()
    split = group_kfold_indices(ds.labels, groups, 3, seed=0)
    for _, test in split:
        held = {groups[i] for i in test}
        assert {i for i in range(len(ds)) if groups[i] in held} == set(test.tolist())
        assert sum("a" in ds.labels[i] for i in test) == 2  # one labelled trial per fold
    with pytest.raises(DataError, match="cannot split 6 groups into 7 folds"):
        group_folds(ds.labels, groups, 7, seed=0)


def test_cross_validate_groups_and_the_warning():
    ds, groups = recordings()
    assert shared_runs(ds.series) == [(3 * r, 3 * r + k) for r in range(6) for k in (1, 2)]
    with pytest.warns(SharedSamplesWarning, match="share a run of identical samples"):
        cross_validate(ds, PARAMS, folds=3)
    with warnings.catch_warnings():
        warnings.simplefilter("error", SharedSamplesWarning)
        cv = cross_validate(ds, PARAMS, folds=3, groups=groups)
        grouped = cross_validate(ds.with_groups(groups), PARAMS, folds=3)
    assert cv.split == {"folds": 3, "seed": 0, "groups": 6}
    assert [f.test for f in cv.folds] == [f.test for f in grouped.folds]
    for f in cv.folds:
        assert {groups[i] for i in f.test}.isdisjoint(groups[i] for i in f.train)
    with pytest.raises(DataError, match="groups has 3 entries for 18 episodes"):
        cross_validate(ds, PARAMS, folds=3, groups=["a", "b", "c"])


@pytest.mark.parametrize("scenario", ["default", "hard"])
def test_the_warning_never_fires_on_the_simulator(scenario):
    from mtshapelets.simulation import simulate_wiping

    assert shared_runs(simulate_wiping(460, seed=0, scenario=scenario).series) == []


def test_tuning_inner_folds_keep_groups(monkeypatch):
    from mtshapelets.learning import tuning

    ds, groups = recordings(n_rec=9)
    seen = []
    real = tuning.group_folds

    def spy(*args):
        seen.append(real(*args))
        return seen[-1]

    monkeypatch.setattr(tuning, "group_folds", spy)
    det = ShapeletEventDetector(**PARAMS, tune={"w_ext": [5]}, tune_folds=3)
    det.fit(ds.with_groups(groups))
    assert seen and all(
        {groups[i] for i in f}.isdisjoint(groups[j] for j in range(len(ds)) if j not in f)
        for f in seen[0]
    )


# ------------------------------------------------------------------ label curve


def test_label_curve_and_its_figure(tmp_path):
    pytest.importorskip("matplotlib")
    from mtshapelets.plotting import plot_label_curve

    ds = toy(n=30)
    curve = label_curve(ds, PARAMS, shares=(0.0, 0.5, 1.0), folds=3)
    rows = curve.rows()
    assert [r["share"] for r in rows] == [0.0, 0.5, 1.0]
    stamped = cross_validate(ds, {**PARAMS, "supervision": "timestamps"}, folds=3)
    assert rows[-1]["precision"] == stamped.average["precision"]
    presence = cross_validate(ds, PARAMS, folds=3)
    assert rows[0]["recall"] == presence.average["recall"]
    assert "time stamps" in curve.table()
    fig = plot_label_curve(curve.to_json_dict(), path=tmp_path / "curve.png")
    assert (tmp_path / "curve.png").stat().st_size > 0 and len(fig.mts_data["points"]) == 3
    with pytest.raises(ValueError, match="supervision='auto'"):
        label_curve(ds, {"supervision": "timestamps"})


def _one_line_error(capsys, rc):
    err = capsys.readouterr().err.strip().splitlines()
    assert rc != 0 and len(err) == 1, err
    return err[0]


def test_cli_evaluate_label_curve_and_group_by(tmp_path, capsys):
    path = tmp_path / "toy.csv"
    save_db_csv(toy(n=18), path)
    small = ["--sl-max", "12", "--n-lengths", "1", "--w-ext", "5", "--sigma-min", "0.1"]
    out = tmp_path / "curve.json"
    rc = main(["evaluate", str(path), "--folds", "3", "-q", *small, "--label-curve", "0,1",
               "--json", str(out)])  # fmt: skip
    assert rc == 0
    assert "time stamps" in capsys.readouterr().out
    doc = json.loads(out.read_text())["label_curve"]
    assert [p["share"] for p in doc["points"]] == [0.0, 1.0]
    rc = main(["evaluate", str(path), "--folds", "3", "-q", *small, "--group-by", "group"])
    assert "has no group column" in _one_line_error(capsys, rc)
    grouped, groups = recordings()
    save_db_csv(grouped, path)
    assert main(["evaluate", str(path), "--folds", "3", "-q", *small, "--group-by", "episode"]) == 0
    err = capsys.readouterr().err
    assert err.count("warning: ") == 1 and "share a run of identical samples" in err
    save_db_csv(grouped.with_groups(groups), path)
    assert main(["evaluate", str(path), "--folds", "3", "-q", *small]) == 0
    assert "warning" not in capsys.readouterr().err


def test_report_label_curve(tmp_path):
    pytest.importorskip("matplotlib")
    pytest.importorskip("jinja2")
    from mtshapelets.report import build_report

    rep = build_report(toy(n=18), tmp_path, params=PARAMS, folds=3, figures=("labels",),
                       label_curve=True)  # fmt: skip
    results = json.loads((tmp_path / "results.json").read_text())
    assert [p["share"] for p in results["label_curve"]["points"]] == [0.0, 0.1, 0.25, 0.5, 1.0]
    assert (tmp_path / "figures" / "label_curve.png").is_file()
    assert "Time stamps against their share" in [s.heading for s in rep.document.sections]


def test_mixed_score_by_place_count_and_presence():
    from mtshapelets.learning.timestamps import counted

    labels = [frozenset({"a"})] * 3 + [frozenset()]
    events = [{"a": np.array([10, 50])}, {}, {}, {}]
    st = counted([{}, {"a": 2}, {}, {}], labels, ["a"], events)
    assert st.known["a"].tolist() == [2, 1, 0, 2] and st.want["a"].tolist() == [0, 2, 1, 0]
    assert st.cap("a") == 2 and st.n_timed("a") == 1
    # matches, matched labelled events: 2 right; 3 against a count of 2; 3 in a presence
    # episode (the two after the first are not held against it); 1 without the class
    found = np.array([[[2, 2], [3, 0], [3, 0], [1, 0]]])
    tp, fp, fn = 2 + 2 + 1, 0 + 1 + 0 + 1, 0
    assert st.score(found, "a")[0] == pytest.approx(2 * tp / (2 * tp + fp + fn))
    import dataclasses

    strict = dataclasses.replace(st, extra_free=False)
    assert strict.score(found, "a")[0] == pytest.approx(2 * tp / (2 * tp + fp + 2 + fn))
