"""The data layouts users bring: aeon collections, pandas long frames, CSV folders."""

import time

import numpy as np
import pandas as pd
import pytest

import mtshapelets as mts
from mtshapelets.errors import DataError, LayoutError
from mtshapelets.io.layouts import label_set
from mtshapelets.learning.checks import refuse_ndarray_3d


# ------------------------------------------------------------------ labels
@pytest.mark.parametrize(
    ("value", "expected"),
    [
        ("walk", {"walk"}),
        (np.str_("walk"), {"walk"}),
        (3, {"3"}),
        (np.int64(3), {"3"}),
        (3.0, {"3"}),  # pandas turns an int column with gaps into floats
        (np.float32(2.5), {"2.5"}),
        (True, {"True"}),
        (b"push", {"push"}),
        (("push", 7), {"push", "7"}),
        ({"a", "b"}, {"a", "b"}),
        (["a", "a"], {"a"}),
        (np.array(["x", "y"]), {"x", "y"}),
        (None, set()),
        (float("nan"), set()),
        (pd.NA, set()),
        ("", set()),
        ([], set()),
    ],
)
def test_label_set_coerces_to_str(value, expected):
    out = label_set(value)
    assert out == frozenset(expected)
    assert all(type(v) is str for v in out)


@pytest.mark.parametrize(
    ("value", "match"),
    [
        (["a", None], "missing value"),
        ([["a"]], "not a hashable scalar"),
        ({"k": 1}, "not a hashable scalar"),
        (np.zeros((2, 2)), "1-D"),
        (b"\xff", "not UTF-8"),
    ],
)
def test_label_set_refuses(value, match):
    with pytest.raises(DataError, match=match):
        label_set(value, "here")


# -------------------------------------------------------------------- aeon
def test_from_aeon_numpy3d_transposes_and_round_trips(rng):
    X = rng.normal(size=(5, 3, 20))
    y = np.array([0, 1, 1, 2, 0])
    ds = mts.from_aeon(X, y, rate=10.0)
    assert isinstance(ds, mts.Dataset)
    assert len(ds) == 5 and ds.n_dims == 3 and ds.rate == 10.0
    for i in range(5):
        np.testing.assert_array_equal(ds.series[i], X[i].T)
        assert ds.series[i].flags.c_contiguous
    assert ds.labels == [frozenset({str(v)}) for v in y]
    X2, y2 = mts.to_aeon(ds)
    assert isinstance(X2, np.ndarray) and X2.dtype == np.float64
    np.testing.assert_array_equal(X2, X)
    assert y2.tolist() == ["0", "1", "1", "2", "0"]
    assert mts.from_aeon(X2, y2, rate=10.0) == ds


def test_from_aeon_np_list_ragged_round_trips(rng):
    X = [rng.normal(size=(2, n)) for n in (7, 12, 9)]
    ds = mts.from_aeon(X, ["a", "b", "a"])
    assert [s.shape for s in ds.series] == [(7, 2), (12, 2), (9, 2)]
    assert ds.dim_names == ("d0", "d1")
    X2, y2 = mts.to_aeon(ds)
    assert isinstance(X2, list)
    for a, b in zip(X, X2, strict=True):
        np.testing.assert_array_equal(a, b)
    assert y2.tolist() == ["a", "b", "a"]


def test_from_aeon_numpy2d_is_univariate():
    ds = mts.from_aeon(np.arange(12.0).reshape(3, 4))
    assert [s.shape for s in ds.series] == [(4, 1)] * 3
    np.testing.assert_array_equal(ds.series[1][:, 0], [4, 5, 6, 7])
    assert ds.labels == [frozenset()] * 3


def test_from_aeon_label_sets_and_to_aeon_sets():
    X = np.zeros((3, 1, 5))
    ds = mts.from_aeon(X, [{"push", "lift"}, [], "push"])
    assert ds.labels == [frozenset({"push", "lift"}), frozenset(), frozenset({"push"})]
    with pytest.raises(DataError, match=r"episode 0 has 2 labels.*label_type='sets'"):
        mts.to_aeon(ds)
    _, y = mts.to_aeon(ds, label_type="sets")
    assert y.dtype == object and list(y) == ds.labels
    assert mts.from_aeon(*mts.to_aeon(ds, label_type="sets")).labels == ds.labels


def test_to_aeon_layouts():
    series = [np.zeros((4, 2)), np.ones((4, 2))]
    X, y = mts.to_aeon(series)
    assert isinstance(X, np.ndarray) and X.shape == (2, 2, 4) and y is None
    X, _ = mts.to_aeon(series, layout="np-list")
    assert isinstance(X, list) and X[1].shape == (2, 4)
    _, y = mts.to_aeon(series, labels=[1, 2])
    assert y.tolist() == ["1", "2"]
    with pytest.raises(DataError, match="np-list"):
        mts.to_aeon([np.zeros((4, 2)), np.zeros((5, 2))], layout="numpy3D")
    with pytest.raises(DataError, match="layout must be"):
        mts.to_aeon(series, layout="nested_univ")
    with pytest.raises(DataError, match="label_type"):
        mts.to_aeon(series, label_type="multi")
    with pytest.raises(DataError, match="2 entries for 3"):
        mts.to_aeon([np.zeros((4, 2))] * 3, labels=[1, 2])


@pytest.mark.parametrize(
    ("X", "match"),
    [
        (np.zeros(5), r"shape \(5,\)"),
        (np.zeros((2, 2, 2, 2)), r"shape \(2, 2, 2, 2\)"),
        ([np.zeros(5)], r"case 0 has shape \(5,\)"),
        ([np.zeros((2, 5)), np.zeros((3, 5))], "case 1 has 3 channels, case 0 has 2"),
        ([], "no cases"),
        (np.zeros((0, 2, 5)), "no cases"),
        (np.zeros((2, 2, 0)), "case 0 has no timepoints"),
        ([["a", "b"]], "case 0 has shape|not numeric"),
        ("X", "3-D array or a list"),
        (5, "3-D array or a list"),
    ],
)
def test_from_aeon_refuses_bad_shapes(X, match):
    with pytest.raises(DataError, match=match):
        mts.from_aeon(X)


def test_from_aeon_refuses_bad_y_and_values():
    with pytest.raises(DataError, match="y has 2 entries for 3 episodes"):
        mts.from_aeon(np.zeros((3, 1, 4)), [1, 2])
    X = np.zeros((2, 1, 4))
    X[1, 0, 2] = np.nan
    with pytest.raises(DataError, match="case 1: non-finite value"):
        mts.from_aeon(X)
    with pytest.raises(DataError, match="from_dataframe"):
        mts.from_aeon(pd.DataFrame({"a": [1.0]}))
    with pytest.raises(DataError, match="rate"):
        mts.from_aeon(np.zeros((1, 1, 4)), rate=0)


def test_from_aeon_output_fits(rng):
    # the Dataset goes to fit as it is: a bump in channel 1 of half the cases
    X = rng.normal(0, 0.05, size=(12, 2, 80))
    X[::2, 1, 30:42] += np.hanning(12) * 5
    y = [{"bump"} if i % 2 == 0 else set() for i in range(12)]
    ds = mts.from_aeon(X, y)
    det = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5).fit(ds)
    assert det.predict(ds) == ds.labels


# ----------------------------------------------------------- 3-D refusal
def test_refuse_ndarray_3d_names_from_aeon_fast():
    big = np.zeros((200, 6, 5000))
    t0 = time.perf_counter()
    with pytest.raises(LayoutError, match=r"mts\.from_aeon") as info:
        refuse_ndarray_3d(big, "fit")
    assert time.perf_counter() - t0 < 1.0
    assert "(200, 6, 5000)" in str(info.value) and str(info.value).startswith("fit:")
    assert isinstance(info.value, TypeError) and isinstance(info.value, ValueError)
    assert isinstance(info.value, mts.DataError)


def test_refuse_ndarray_3d_lets_episode_lists_through():
    refuse_ndarray_3d([np.zeros((10, 3)), np.zeros((4, 3))], "fit")
    refuse_ndarray_3d(np.zeros((10, 3)), "detect")
    refuse_ndarray_3d(mts.from_aeon(np.zeros((2, 3, 10))), "predict")

    class Tensor:  # any array-like with three axes counts
        ndim = 3
        shape = (2, 3, 4)

    with pytest.raises(LayoutError, match=r"transform: .*\(2, 3, 4\)"):
        refuse_ndarray_3d(Tensor(), "transform")


# ------------------------------------------------------------------ pandas
def _long_frame():
    return pd.DataFrame(
        {
            "run": ["r2", "r2", "r2", "r1", "r1", "r2"],
            "t": [0.2, 0.0, 0.1, 0.0, 0.1, 0.3],
            "fx": [3.0, 1.0, 2.0, 10.0, 11.0, 4.0],
            "fy": [-3.0, -1.0, -2.0, -10.0, -11.0, -4.0],
            "label": ["push", "push", None, 7, 7, "lift"],
            "event": [None, None, "push", None, None, None],
        }
    )


def test_from_dataframe_sorts_by_time_and_unions_labels():
    ds = mts.from_dataframe(
        _long_frame(), episode="run", time="t", channels=["fx", "fy"], labels="label"
    )
    assert [e.name for e in ds] == ["r2", "r1"]  # order of first appearance
    np.testing.assert_array_equal(ds.series[0][:, 0], [1, 2, 3, 4])
    np.testing.assert_array_equal(ds.times[0], [0.0, 0.1, 0.2, 0.3])
    assert ds.labels == [frozenset({"push", "lift"}), frozenset({"7"})]
    assert ds.dim_names == ("fx", "fy") and ds.rate == 10.0


def test_from_dataframe_events_column_gives_sample_indices():
    ds = mts.from_dataframe(_long_frame(), episode="run", time="t", channels=["fx"], events="event")
    assert ds.events == [{"push": [1]}, {}]  # row 2 is the second sample of r2 after sorting
    assert ds.labels == [frozenset({"push"}), frozenset()]


def test_from_dataframe_label_mapping_and_series():
    df = _long_frame().drop(columns=["label", "event"])
    ds = mts.from_dataframe(df, episode="run", labels={"r1": ["a", "b"], "r2": 3})
    assert ds.labels == [frozenset({"3"}), frozenset({"a", "b"})]
    assert ds.dim_names == ("t", "fx", "fy")  # no time= : t is a channel
    ds2 = mts.from_dataframe(df, episode="run", labels=pd.Series({"r1": "a", "r2": "b"}))
    assert ds2.labels == [frozenset({"b"}), frozenset({"a"})]
    with pytest.raises(DataError, match=r"no entry for episode\(s\) \['r1'\]"):
        mts.from_dataframe(df, episode="run", labels={"r2": "a"})
    with pytest.raises(DataError, match=r"names episode\(s\) \['r9'\]"):
        mts.from_dataframe(df, episode="run", labels={"r1": "a", "r2": "b", "r9": "c"})


def test_from_dataframe_multiindex_and_datetimes():
    idx = pd.MultiIndex.from_product([[0, 1], range(3)], names=["case", "timepoint"])
    df = pd.DataFrame({"a": np.arange(6.0), "b": np.arange(6.0) * 2}, index=idx)
    ds = mts.from_dataframe(df, episode="case", time="timepoint")
    assert len(ds) == 2 and ds.dim_names == ("a", "b") and ds.rate == 1.0
    stamps = pd.to_datetime(["2024-01-01 00:00:00.0", "2024-01-01 00:00:00.5"], utc=True)
    df2 = pd.DataFrame({"ep": [1, 1], "when": stamps, "f": [0.0, 1.0]})
    ds2 = mts.from_dataframe(df2, episode="ep", time="when")
    assert ds2.rate == 2.0 and ds2.times[0][1] - ds2.times[0][0] == 0.5
    assert ds2.times[0][0] == pd.Timestamp("2024-01-01", tz="UTC").timestamp()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"episode": "session"}, r"no column 'session'"),
        ({"episode": "run", "time": "stamp"}, r"no column 'stamp'"),
        ({"episode": "run", "labels": "classes"}, r"no column 'classes'"),
        ({"episode": "run", "channels": ["fx", "fz"]}, r"no column 'fz'"),
        ({"episode": "run", "channels": ["label"]}, r"'label' has dtype object"),
        ({"episode": "run", "channels": ["fx", "fx"]}, r"'fx' is named twice"),
        ({"episode": "run", "channels": []}, "channels is empty"),
        ({"episode": "run", "time": "label"}, r"time column 'label' has dtype"),
    ],
)
def test_from_dataframe_refuses_bad_columns(kwargs, match):
    with pytest.raises(DataError, match=match):
        mts.from_dataframe(_long_frame(), **kwargs)


def test_from_dataframe_refuses_bad_values():
    df = _long_frame()
    df.loc[1, "t"] = 0.2  # r2 now has t = 0.2 twice
    with pytest.raises(DataError, match=r"episode 'r2': time 0.2 occurs twice"):
        mts.from_dataframe(df, episode="run", time="t", channels=["fx"])
    df = _long_frame()
    df.loc[3, "run"] = None
    with pytest.raises(DataError, match="episode column 'run' is missing at row 3"):
        mts.from_dataframe(df, episode="run", channels=["fx"])
    df = _long_frame()
    df.loc[4, "fx"] = np.nan
    with pytest.raises(DataError, match="r1: non-finite value"):
        mts.from_dataframe(df, episode="run", channels=["fx"])
    df = _long_frame()
    df["label"] = [["a"], [], [["nested"]], [], [], []]
    with pytest.raises(DataError, match="column 'label', row 2"):
        mts.from_dataframe(df, episode="run", channels=["fx"], labels="label")
    with pytest.raises(DataError, match="no rows"):
        mts.from_dataframe(_long_frame().iloc[:0], episode="run", channels=["fx"])
    with pytest.raises(DataError, match="must be a pandas DataFrame"):
        mts.from_dataframe({"run": [1]}, episode="run")
    only_ids = pd.DataFrame({"run": ["a"], "note": ["x"]})
    with pytest.raises(DataError, match="no numeric column left"):
        mts.from_dataframe(only_ids, episode="run")


def test_from_dataframe_without_pandas(monkeypatch):
    import builtins

    real = builtins.__import__

    def no_pandas(name, *args, **kwargs):
        if name == "pandas":
            raise ImportError("no pandas here")
        return real(name, *args, **kwargs)

    monkeypatch.setattr(builtins, "__import__", no_pandas)
    with pytest.raises(ImportError, match=r"mtshapelets\[pandas\]"):
        mts.from_dataframe(object())


# -------------------------------------------------------------- CSV folder
def _write_dir(d, labels="episode,labels\nrun02,\nrun01,touch;lift\nrun03,touch\n"):
    (d / "run01.csv").write_text("t,fx,fz\n0.0,1.0,2.0\n0.1,1.5,2.5\n0.2,1.0,2.0\n")
    (d / "run02.csv").write_text("t,fx,fz\n0.1,0.5,0.0\n0.0,0.0,0.0\n")  # unsorted
    (d / "run03.csv").write_text("t,fx,fz\n0.0,3.0,3.0\n0.1,3.0,3.5\n")
    if labels is not None:
        (d / "labels.csv").write_text(labels)
    return d


def test_load_csv_dir_reads_episodes_in_labels_order(tmp_path):
    ds = mts.load_csv_dir(_write_dir(tmp_path))
    assert [e.name for e in ds] == ["run02", "run01", "run03"]
    assert ds.labels == [frozenset(), frozenset({"touch", "lift"}), frozenset({"touch"})]
    assert ds.dim_names == ("fx", "fz") and ds.rate == 10.0
    np.testing.assert_array_equal(ds.series[0], [[0.0, 0.0], [0.5, 0.0]])  # sorted by t
    np.testing.assert_array_equal(ds.times[0], [0.0, 0.1])


def test_load_csv_dir_label_rows_join_and_names_with_suffix(tmp_path):
    labels = "episode,labels,note\nrun01.csv,touch,x\nrun01,lift,\nrun02,,\nrun03, touch ,\n"
    ds = mts.load_csv_dir(_write_dir(tmp_path, labels))
    assert [e.name for e in ds] == ["run01", "run02", "run03"]
    assert ds.labels[0] == {"touch", "lift"} and ds.labels[2] == {"touch"}


def test_load_csv_dir_options(tmp_path):
    _write_dir(tmp_path, labels=None)
    ds = mts.load_csv_dir(tmp_path, labels=None, time=None, channels=["fz"], rate=5.0)
    assert [e.name for e in ds] == ["run01", "run02", "run03"]  # file-name order
    assert ds.dim_names == ("fz",) and ds.rate == 5.0 and ds.episodes[0].times is None
    np.testing.assert_array_equal(ds.series[1][:, 0], [0.0, 0.0])  # file order, not sorted
    ds = mts.load_csv_dir(tmp_path, labels=None, time=None)
    assert ds.dim_names == ("t", "fx", "fz") and ds.rate == 25.0
    semi = tmp_path / "semi"
    semi.mkdir()
    (semi / "a.csv").write_text("t;f\n0;1\n1;2\n")
    (semi / "labels.csv").write_text("episode;labels\na;x\n")
    assert mts.load_csv_dir(semi, delimiter=";").labels == [frozenset({"x"})]


def test_load_csv_dir_missing_labels_file(tmp_path):
    _write_dir(tmp_path, labels=None)
    with pytest.raises(DataError, match=r"labels\.csv: no labels file.*labels=None"):
        mts.load_csv_dir(tmp_path)


@pytest.mark.parametrize(
    ("labels", "match"),
    [
        ("episode,labels\nrun01,a\nrun02,\n", r"no row for episode file\(s\) \['run03.csv'\]"),
        (
            "episode,labels\nrun01,a\nrun02,\nrun03,\nrun04,b\n",
            r"names episode\(s\) \['run04'\] that have no .csv file",
        ),
        ("name,classes\nrun01,a\n", "expected the columns episode,labels"),
        ("", "expected the columns episode,labels"),
        ("episode,labels\n", "names no episode"),
        ("episode,labels\n,a\n", "line 2: empty episode name"),
    ],
)
def test_load_csv_dir_mismatched_labels(tmp_path, labels, match):
    with pytest.raises(DataError, match=match):
        mts.load_csv_dir(_write_dir(tmp_path, labels))


@pytest.mark.parametrize(
    ("name", "text", "match"),
    [
        ("run03.csv", "t,fx,fy\n0.0,1.0,2.0\n", r"channels \['fx', 'fy'\] differ"),
        ("run03.csv", "t,fx,fz\n", "no samples"),
        ("run03.csv", "", "the file is empty"),
        ("run03.csv", "t,fx,fz\n0.0,abc,1.0\n", "run03.csv: could not convert"),
        ("run03.csv", "t,fx,fz\n0.0,1.0\n", "run03.csv"),
        ("run03.csv", "t,fx,fx\n0.0,1.0,1.0\n", "column 'fx' twice"),
        ("run03.csv", "t,fx,fz\n0.0,1.0,1.0\n0.0,2.0,2.0\n", "time 0.0 occurs twice"),
        ("run03.csv", "t,fx,fz\n0.0,nan,1.0\n", "run03: non-finite value"),
    ],
)
def test_load_csv_dir_bad_episode_files(tmp_path, name, text, match):
    _write_dir(tmp_path)
    (tmp_path / name).write_text(text)
    with pytest.raises(DataError, match=match):
        mts.load_csv_dir(tmp_path)


def test_load_csv_dir_not_a_folder(tmp_path):
    with pytest.raises(DataError, match="not a folder"):
        mts.load_csv_dir(tmp_path / "nowhere")
    with pytest.raises(DataError, match=r"no episode files"):
        mts.load_csv_dir(tmp_path, labels=None)
    _write_dir(tmp_path)
    with pytest.raises(DataError, match=r"no column 'fy' \(channels\)"):
        mts.load_csv_dir(tmp_path, channels=["fy"])


# ------------------------------------------------- BasicMotions benchmark rule
def _bench():
    import sys
    from pathlib import Path

    root = str(Path(__file__).resolve().parent.parent)
    if root not in sys.path:  # `benchmarks` is a top-level package of the repo
        sys.path.insert(0, root)
    from benchmarks import bench_basicmotions

    return bench_basicmotions


def test_basicmotions_rule_one_class_per_case(rng):
    # aeon-style single-label data: every case has one class, a bump in its channel
    X = rng.normal(0, 0.05, size=(18, 3, 60))
    y = np.array(["a", "b", "c"] * 6)
    for i, c in enumerate(y):
        X[i, "abc".index(c), 20:32] += np.hanning(12) * 4
    ds = mts.from_aeon(X, y)
    det = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, sigma_min=0.1).fit(ds)
    bench = _bench()
    single = bench.predict_single(det, ds)
    assert single == list(y)
    for s, p in zip(single, det.predict(ds), strict=True):
        if len(p) == 1:  # the rule is predict's answer wherever that is one class
            assert {s} == p
    res = bench.score(det, ds)
    assert res["accuracy"] == 1.0
    with pytest.raises(ValueError, match="has 0 labels"):
        bench.score(det, mts.from_aeon(X))


def test_basicmotions_skips_without_aeon(capsys):
    import importlib.util

    if importlib.util.find_spec("aeon") is not None:
        pytest.skip("aeon is installed: the benchmark would run, not skip")
    assert _bench().main([]) == 0
    assert "skipped: aeon is not installed (pip install aeon)" in capsys.readouterr().out
