"""Tests of db.csv reading and writing (docs/formats.md)."""

from __future__ import annotations

import ast
import csv
import os
import time

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mtshapelets
import mtshapelets.io.dbcsv as dbcsv
from mtshapelets import Dataset, Episode
from mtshapelets.errors import DataError
from mtshapelets.io import load_db_csv, save_db_csv

HEADER = "t;x;y;z;label;time_stamps"

WEIRD_LABELS = [
    "wipe",
    "it's",
    'say "hi"',
    "a;b;c",
    "back\\slash",
    "tab\there",
    "new\nline",
    "cr\rreturn",
    "unicode: äöü ß 漢字 🙂",
    "line\u2028separator",
    "[bracket",
    "]",
    "__import__('os').system('true')",
    "",
    "\x00nul",
    "lone \ud800 surrogate",
    " spaces ",
]


def _row(t, x, y, z, label="[]", stamps="[]"):
    return f"{t};{x};{y};{z};{label};{stamps}"


def _good_cells(n=4):
    t = repr([i / 25 for i in range(n)])
    x = repr([float(i) for i in range(n)])
    return t, x, x, x


def _write(tmp_path, text, name="db.csv", mode="w"):
    path = tmp_path / name
    if mode == "wb":
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8", newline="")
    return path


def _load_rows(tmp_path, *rows, header=HEADER):
    path = _write(tmp_path, header + "\n" + "".join(r + "\n" for r in rows))
    return load_db_csv(path)


def _random_dataset(rng, d=3, n_eps=6, dim_names=None, rate=25.0, with_times=False):
    episodes = []
    for k in range(n_eps):
        n = int(rng.integers(1, 60))
        series = rng.normal(scale=10.0, size=(n, d))
        series[rng.random(series.shape) < 0.05] = 0.0
        labels = set()
        events: dict[str, list[int]] = {}
        for lab in rng.choice(WEIRD_LABELS, size=int(rng.integers(0, 4)), replace=False):
            kind = rng.integers(3)
            if kind == 0:
                labels.add(str(lab))  # occurred, no time stamps
            else:
                events[str(lab)] = sorted(int(i) for i in rng.integers(0, n, size=kind))
        times = np.arange(n) / rate  # explicit, as the simulator writes them
        if with_times and k % 2 == 0:
            times = np.cumsum(rng.uniform(0.01, 0.1, size=n)) + rng.uniform(-5, 5)
        episodes.append(Episode(series, labels=labels, events=events, times=times))
    return Dataset(episodes, dim_names=dim_names, rate=rate)


def _message(excinfo) -> str:
    msg = str(excinfo.value)
    assert "\n" not in msg, f"error message is not one line: {msg!r}"
    return msg


# -- round trips -----------------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize(
    ("d", "dim_names"),
    [(3, None), (6, ("fx", "fy", "fz", "tx", "ty", "tz")), (2, ("a;b", 'q"uote')), (1, ("z",))],
)
def test_round_trip_random(tmp_path, seed, d, dim_names):
    rng = np.random.default_rng(seed)
    rate = float(rng.choice([25.0, 100.0, 12.5, 1000.0, 37.3, 25.123456789, 1 / 3]))
    ds = _random_dataset(rng, d=d, dim_names=dim_names, rate=rate, with_times=seed % 2 == 1)
    path = tmp_path / "rt.csv"
    save_db_csv(ds, path)
    # explicit, irregular times say nothing about the data set's rate: pass it
    back = load_db_csv(path, rate=rate) if seed % 2 else load_db_csv(path)
    assert back == ds
    assert back.rate == ds.rate
    assert back.dim_names == ds.dim_names
    for a, b in zip(ds, back, strict=True):
        assert a.labels == b.labels
        assert a.events == b.events
        assert np.array_equal(a.series, b.series)
    # saving what was loaded gives the same bytes
    save_db_csv(back, tmp_path / "rt2.csv")
    assert (tmp_path / "rt2.csv").read_bytes() == path.read_bytes()


@settings(max_examples=40, deadline=None)
@given(
    labels=st.lists(st.text(max_size=10), max_size=4, unique=True),
    values=st.lists(
        st.floats(allow_nan=False, allow_infinity=False, width=64), min_size=1, max_size=8
    ),
)
def test_round_trip_hypothesis(tmp_path_factory, labels, values):
    n = len(values)
    events = {lab: [i % n for i in range(k)] for k, lab in enumerate(labels) if k > 0}
    series = np.array([values, values[::-1], [-v for v in values]]).T
    ds = Dataset([Episode(series, labels=labels, events=events, times=np.arange(n) / 25)])
    path = tmp_path_factory.mktemp("h") / "db.csv"
    save_db_csv(ds, path)
    assert load_db_csv(path) == ds


def test_weird_labels_round_trip_exactly(tmp_path):
    n = 30
    events = {lab: [i] for i, lab in enumerate(WEIRD_LABELS)}
    ds = Dataset(
        [
            Episode(np.zeros((n, 3)), events=events, times=np.arange(n) / 25),
            Episode(np.ones((2, 3)), times=[0.0, 0.04]),
        ]
    )
    save_db_csv(ds, tmp_path / "w.csv")
    back = load_db_csv(tmp_path / "w.csv")
    assert back == ds
    assert back[0].events == events
    assert back[1].labels == frozenset()


def test_save_writes_events_in_dict_order_then_sorted_unstamped(tmp_path):
    ep = Episode(np.zeros((5, 3)), labels={"zz", "aa", "b"}, events={"q": [4, 1], "c": [0]})
    save_db_csv(Dataset([ep]), tmp_path / "o.csv")
    line = (tmp_path / "o.csv").read_text().splitlines()[1]
    label, stamps = line.split(";")[-2:]
    assert ast.literal_eval(label) == ["q", "c", "aa", "b", "zz"]
    assert ast.literal_eval(stamps) == [[4, 1], [0], [], [], []]


def test_empty_event_list_is_saved_as_label_without_time_stamps(tmp_path):
    ep = Episode(np.zeros((5, 3)), events={"a": []})
    save_db_csv(Dataset([ep]), tmp_path / "o.csv")
    back = load_db_csv(tmp_path / "o.csv")[0]
    assert back.labels == {"a"}
    assert back.events == {}


def test_save_writes_times_or_arange_over_rate(tmp_path):
    times = np.array([10.0, 10.5, 11.25])
    ds = Dataset(
        [Episode(np.zeros((3, 3)), times=times), Episode(np.zeros((4, 3)))],
        rate=4.0,
    )
    save_db_csv(ds, tmp_path / "o.csv")
    rows = (tmp_path / "o.csv").read_text().splitlines()[1:]
    assert ast.literal_eval(rows[0].split(";")[0]) == [10.0, 10.5, 11.25]
    assert ast.literal_eval(rows[1].split(";")[0]) == [0.0, 0.25, 0.5, 0.75]
    back = load_db_csv(tmp_path / "o.csv")
    assert back.rate == 4.0  # inferred: the median step is 0.25 s
    assert np.array_equal(back[0].times, times)
    assert np.array_equal(back[1].times, np.arange(4) / 4.0)
    assert all(np.array_equal(a, b) for a, b in zip(back.times, ds.times, strict=True))
    # times=None comes back spelled out: equal in everything but that
    spelled = Dataset([ds[0], Episode(ds[1].series, times=np.arange(4) / 4.0)], rate=4.0)
    assert back == spelled


# -- an independent reader -------------------------------------------------


def _reference_read(path):
    """Slow, obvious reader: csv module plus ast.literal_eval on every cell."""
    with open(path, encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh, delimiter=";"))
    header = rows[0]
    out = []
    for row in rows[1:]:
        if not row:
            continue
        cells = {h: ast.literal_eval(c) for h, c in zip(header, row, strict=True)}
        out.append(cells)
    return header, out


HAND_WRITTEN = (
    "t;x;y;z;label;time_stamps\n"
    "[0.0, 0.04, 0.08, 0.12, 0.16];[0.1, -0.2, 3e-1, 4, -5.5e+0];[1, 2, 3, 4, 5];"
    "[0.5, 0.25, .125, 5., -0.0];['wipe', 'push'];[[0], [2, 4]]\n"
    "[1.0,1.04,1.08];[ 7.5 , 8.5 , 9.5 ];[0.0, 0.0, 0.0,];[+1.0, 2.0, 3.0];[];[]\n"
    "[0.0, 0.04];[1.0, 2.0];[3.0, 4.0];[5.0, 6.0];"
    '"[\'slide_end\', ""it\'s"", \'x;y\']";[[], [1], []]\n'
)


def test_hand_written_file_agrees_with_literal_eval_reader(tmp_path):
    quoted = _write(tmp_path, HAND_WRITTEN, "quoted.csv")  # goes through the csv module
    plain = HAND_WRITTEN.replace('"[\'slide_end\', ""it\'s"", \'x;y\']"', "['slide_end', 'a', 'b']")
    assert '"' not in plain
    for p in (quoted, _write(tmp_path, plain, "plain.csv")):
        header, ref = _reference_read(p)
        ds = load_db_csv(p)
        assert header == ["t", "x", "y", "z", "label", "time_stamps"]
        assert len(ds) == len(ref) == 3
        assert ds.rate == 25.0
        for ep, cells in zip(ds, ref, strict=True):
            expected = np.array([cells["x"], cells["y"], cells["z"]], dtype=float).T
            assert np.array_equal(ep.series, expected)
            assert ep.series.dtype == np.float64 and ep.series.flags.c_contiguous
            assert ep.labels == frozenset(cells["label"])
            want = {
                lab: ts for lab, ts in zip(cells["label"], cells["time_stamps"], strict=True) if ts
            }
            assert ep.events == want
            assert np.array_equal(ep.times, np.array(cells["t"], dtype=float))
        assert ds[0].name == f"{p} row 1"


def test_quoted_field_with_semicolon(tmp_path):
    t, x, y, z = _good_cells(3)
    path = _write(tmp_path, HEADER + "\n" + f"{t};{x};{y};{z};\"['a;b', 'c\"\"d']\";[[1], []]\n")
    ep = load_db_csv(path)[0]
    assert ep.labels == {"a;b", 'c"d'}
    assert ep.events == {"a;b": [1]}


def test_bom_crlf_trailing_blank_lines_are_accepted(tmp_path):
    t, x, y, z = _good_cells(3)
    text = "\ufeff" + HEADER + "\r\n" + _row(t, x, y, z, "['a']", "[[2]]") + "\r\n\r\n"
    ds = load_db_csv(_write(tmp_path, text))
    assert len(ds) == 1 and ds[0].events == {"a": [2]}


def test_wrench_file_and_dim_name_selection(tmp_path):
    rng = np.random.default_rng(3)
    names = ("fx", "fy", "fz", "tx", "ty", "tz")
    ds = _random_dataset(rng, d=6, dim_names=names)
    save_db_csv(ds, tmp_path / "w.csv")
    full = load_db_csv(tmp_path / "w.csv")
    assert full.dim_names == names and full.n_dims == 6
    forces = load_db_csv(tmp_path / "w.csv", dim_names=("fz", "fx"))
    assert forces.dim_names == ("fz", "fx")
    for a, b in zip(full, forces, strict=True):
        assert np.array_equal(b.series, a.series[:, [2, 0]])
    with pytest.raises(DataError, match=r"no column 'x'.*fx, fy, fz, tx, ty, tz") as ei:
        load_db_csv(tmp_path / "w.csv", dim_names=("x", "y", "z"))
    _message(ei)


def test_duplicate_labels_in_a_row_are_merged(tmp_path):
    t, x, y, z = _good_cells(6)
    ds = _load_rows(tmp_path, _row(t, x, y, z, "['a', 'b', 'a', 'c']", "[[1], [], [4, 2], []]"))
    assert ds[0].events == {"a": [1, 4, 2]}
    assert ds[0].labels == {"a", "b", "c"}


# -- sampling rate ---------------------------------------------------------


def test_rate_inferred_from_t(tmp_path):
    n = 50
    t = repr([i * 0.01 for i in range(n)])  # accumulates rounding noise
    x = repr([0.0] * n)
    ds = _load_rows(tmp_path, _row(t, x, x, x))
    assert ds.rate == 100.0


def test_rate_inferred_median_with_jitter(tmp_path):
    rng = np.random.default_rng(0)
    rows = []
    for _ in range(5):
        n = 200
        t = np.cumsum(0.04 + rng.normal(scale=1e-4, size=n))
        x = repr([0.0] * n)
        rows.append(_row(repr(t.tolist()), x, x, x))
    ds = _load_rows(tmp_path, *rows)
    diffs = np.concatenate([np.diff(ep.times) for ep in ds])
    assert ds.rate == float(f"{1 / np.median(diffs):.6g}")
    assert abs(ds.rate - 25.0) < 0.05


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 100, 101])
def test_median_equals_numpy(n):
    rng = np.random.default_rng(n)
    for x in (rng.normal(size=n), np.full(n, 0.04), rng.integers(0, 3, n) * 0.01 + 0.04):
        assert dbcsv._median(x) == float(np.median(x))


def test_rate_falls_back_to_25_hz_with_single_samples(tmp_path):
    ds = _load_rows(
        tmp_path, _row("[3.0]", "[1.0]", "[2.0]", "[3.0]"), _row("[0.5]", *["[0.0]"] * 3)
    )
    assert ds.rate == 25.0


def test_explicit_rate_wins(tmp_path):
    t, x, y, z = _good_cells(5)
    ds = _load_rows(tmp_path, _row(t, x, y, z))
    assert ds.rate == 25.0
    path = tmp_path / "db.csv"
    ds2 = load_db_csv(path, rate=50.0)
    assert ds2.rate == 50.0
    assert np.array_equal(ds2[0].times, np.arange(5) / 25)
    for bad in (0, -1.0, float("nan"), "fast"):
        with pytest.raises(DataError, match="rate must be a positive number"):
            load_db_csv(path, rate=bad)


# -- size and speed --------------------------------------------------------


@pytest.mark.parametrize("quoted", [False, True])
def test_multi_megabyte_cell(tmp_path, quoted):
    rng = np.random.default_rng(1)
    n = 300_000
    x = rng.normal(size=n)
    t = repr((np.arange(n) / 25).tolist())
    xcell = repr(x.tolist())
    assert len(xcell) > 5_000_000
    zeros = repr([0.0] * n)
    label = "['say \"hi\"']" if quoted else "['hi']"  # '"' forces the csv module path
    if quoted:
        label = '"' + label.replace('"', '""') + '"'
    limit = csv.field_size_limit()
    ds = _load_rows(tmp_path, _row(t, xcell, zeros, zeros, label, f"[[{n - 1}]]"))
    assert csv.field_size_limit() == limit  # global csv state restored
    assert np.array_equal(ds[0].series[:, 0], x)
    assert ds[0].events == {('say "hi"' if quoted else "hi"): [n - 1]}


def test_load_460_episodes_is_fast(tmp_path):
    rng = np.random.default_rng(2)
    eps = [
        Episode(
            rng.normal(scale=5, size=(300, 3)),
            events={"wipe": [10, 200]},
            times=np.arange(300) / 25,
        )
        for _ in range(460)
    ]
    ds = Dataset(eps)
    path = tmp_path / "big.csv"
    save_db_csv(ds, path)
    best = np.inf
    for _ in range(2):
        start = time.process_time()
        back = load_db_csv(path)
        best = min(best, time.process_time() - start)
    assert back == ds
    # ~0.5-0.8 s of CPU on the 2-core development machine; a generous bound against
    # regressions such as falling back to literal_eval for float cells
    assert best < 4.0


# -- atomic writing --------------------------------------------------------


def test_failed_save_leaves_no_partial_file(tmp_path, monkeypatch):
    ds = _random_dataset(np.random.default_rng(0), n_eps=5)
    target = tmp_path / "out.csv"
    target.write_text("old content")
    calls = {"n": 0}
    real = dbcsv._csv_line

    def failing(fields):
        calls["n"] += 1
        if calls["n"] == 3:
            raise OSError("disk full")
        return real(fields)

    monkeypatch.setattr(dbcsv, "_csv_line", failing)
    with pytest.raises(OSError, match="disk full"):
        save_db_csv(ds, target)
    assert target.read_text() == "old content"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


@pytest.mark.parametrize("name", ["t", "label", "time_stamps", "", " x"])
def test_save_refuses_unrepresentable_dim_names(tmp_path, name):
    ds = Dataset([Episode(np.zeros((2, 2)))], dim_names=(name, "other"))
    with pytest.raises(DataError, match=r"cannot be a db\.csv column"):
        save_db_csv(ds, tmp_path / "o.csv")
    assert not (tmp_path / "o.csv").exists()


def test_save_refuses_what_load_would_refuse(tmp_path):
    with pytest.raises(DataError, match="no samples"):
        save_db_csv(Dataset([Episode(np.zeros((0, 3)))]), tmp_path / "a.csv")
    stepped_back = Episode(np.zeros((3, 3)), times=[0.0, 0.2, 0.1])  # kept as given
    with pytest.raises(DataError, match="needs a Dataset"):
        save_db_csv([stepped_back], tmp_path / "c.csv")
    assert list(tmp_path.iterdir()) == []


def test_simulated_data_round_trips(tmp_path):
    ds = mtshapelets.simulate_wiping(n_episodes=12, seed=3)
    save_db_csv(ds, tmp_path / "sim.csv")
    assert load_db_csv(tmp_path / "sim.csv") == ds


def test_top_level_names():
    assert mtshapelets.load_db_csv is load_db_csv
    assert mtshapelets.save_db_csv is save_db_csv


# -- hostile input ---------------------------------------------------------


def _expect(tmp_path, *rows, match, header=HEADER):
    with pytest.raises(DataError, match=match) as ei:
        _load_rows(tmp_path, *rows, header=header)
    msg = _message(ei)
    assert str(tmp_path / "db.csv") in msg
    return msg


def test_missing_file(tmp_path):
    path = tmp_path / "nope.csv"
    with pytest.raises(FileNotFoundError, match=r"nope\.csv"):
        load_db_csv(path)


def test_empty_file(tmp_path):
    with pytest.raises(DataError, match="the file is empty") as ei:
        load_db_csv(_write(tmp_path, ""))
    _message(ei)
    with pytest.raises(DataError, match="the file is empty"):
        load_db_csv(_write(tmp_path, "\n\n\n"))


def test_header_only_is_no_episodes(tmp_path):
    with pytest.raises(DataError, match="no episodes") as ei:
        load_db_csv(_write(tmp_path, HEADER + "\n"))
    _message(ei)
    with pytest.raises(DataError, match="no episodes"):
        load_db_csv(_write(tmp_path, HEADER))


@pytest.mark.parametrize(
    ("header", "match"),
    [
        ("t;x;y;z;label", r"header is 't;x;y;z;label'; expected t;<dimension names>"),
        ("x;y;z;label;time_stamps", "header is"),
        ("t;x;y;z;labels;time_stamps", "header is"),
        ("t;x;y;z;label;time_stamps;extra", "header is"),
        ("time;x;y;z;label;time_stamps", "header is"),
        ("t;label;time_stamps", "header is"),
        ("t;x;;z;label;time_stamps", "column without a name"),
        ("t;x;label;z;label;time_stamps", "column 'label' in the middle"),
        ("t;x;x;z;label;time_stamps", "column 'x' twice"),
        ("t,x,y,z,label,time_stamps", "header is"),
    ],
)
def test_bad_header(tmp_path, header, match):
    t, x, _, _ = _good_cells()
    d = max(header.count(";") - 2, 1)
    row = ";".join([t, *[x] * d, "[]", "[]"])
    _expect(tmp_path, row, header=header, match=match)


def test_row_with_wrong_number_of_fields(tmp_path):
    t, x, y, z = _good_cells()
    msg = _expect(
        tmp_path,
        _row(t, x, y, z),
        f"{t};{x};{y};[];[]",
        match=r"row 2: has 5 fields, the header has 6",
    )
    assert "t;x;y;z;label;time_stamps" in msg
    _expect(tmp_path, _row(t, x, y, z) + ";[]", match="row 1: has 7 fields")


def test_ragged_columns(tmp_path):
    t, x, y, z = _good_cells(4)
    short = repr([1.0, 2.0, 3.0])
    _expect(tmp_path, _row(t, x, short, z), match=r"row 1, field 'y': has 3 values but 't' has 4")
    _expect(tmp_path, _row(short, x, y, z), match=r"field 'x': has 4 values but 't' has 3")


@pytest.mark.parametrize("token", ["nan", "NaN", "inf", "-inf", "Infinity", "1e999", "-1e400"])
@pytest.mark.parametrize("field", ["t", "x", "y", "z"])
def test_non_finite_values(tmp_path, token, field):
    cells = dict(zip("txyz", _good_cells(5), strict=True))
    values = ast.literal_eval(cells[field])
    parts = [repr(v) for v in values]
    parts[3] = token
    cells[field] = "[" + ", ".join(parts) + "]"
    msg = _expect(
        tmp_path,
        _row(*cells.values()),
        match=rf"row 1, field '{field}': non-finite value '{token}' at sample 3",
    )
    assert "not allowed" in msg


@pytest.mark.parametrize(
    ("cell", "match"),
    [
        ("[0.0, 1.0, abc, 3.0]", r"value 'abc' at sample 2 is not a number"),
        ("[0.0, 1_000.0, 2.0, 3.0]", r"value '1_000.0' at sample 1 is not a number"),
        ("[0.0, \u0661, 2.0, 3.0]", "'\u0661' at sample 1 is not a number"),
        ("[0.0, 0x10, 2.0, 3.0]", r"'0x10' at sample 1 is not a number"),
        ("[0.0, 1e, 2.0, 3.0]", r"'1e' at sample 1 is not a number"),
        ("[0.0, 1-2, 2.0, 3.0]", r"'1-2' at sample 1 is not a number"),
        ("[0.0, 1 2, 2.0, 3.0]", r"'1 2' at sample 1 is not a number"),
        ("[0.0, , 2.0, 3.0]", r"empty value at sample 1"),
        ("[0.0, 1.0, 2.0, 3.0,,]", r"empty value at sample 4"),
        ("[,]", r"empty value at sample 0"),
        ("[[0.0, 1.0, 2.0, 3.0]]", r"'\[0.0' at sample 0 is not a number"),
        ("(0.0, 1.0, 2.0, 3.0)", r"expected a list literal like \[0.1, 0.2\]"),
        ("0.0, 1.0, 2.0, 3.0", r"expected a list literal"),
        ("", r"expected a list literal"),
        ("[0.0, 1.0, 2.0, 3.0j]", r"'3.0j' at sample 3 is not a number"),
        ("[0.0, True, 2.0, 3.0]", r"'True' at sample 1 is not a number"),
    ],
)
def test_non_numeric_values(tmp_path, cell, match):
    t, x, _, z = _good_cells(4)
    _expect(tmp_path, _row(t, x, cell, z), match=rf"row 1, field 'y': (value )?{match}")


def test_empty_episode(tmp_path):
    _expect(
        tmp_path, _row("[]", "[]", "[]", "[]"), match="row 1, field 't': the episode has no samples"
    )


@pytest.mark.parametrize(
    "t_cell",
    ["[0.0, 0.04, 0.03, 0.12]", "[0.0, 0.04, 0.04, 0.12]"],
)
def test_non_monotonic_t_is_kept_as_given(tmp_path, t_cell):
    # learning never reads t (events are sample indices), so a recording with a
    # repeated or stepped-back stamp loads unchanged instead of being refused
    _, x, y, z = _good_cells(4)
    ds = _load_rows(tmp_path, _row(t_cell, x, y, z))
    np.testing.assert_array_equal(ds[0].times, ast.literal_eval(t_cell))


CODE = "__import__('os').system('touch {marker}')"


@pytest.mark.parametrize("field", ["t", "x", "z", "label", "time_stamps", "header"])
def test_code_in_a_cell_is_never_executed(tmp_path, field):
    marker = tmp_path / "pwned"
    code = CODE.format(marker=marker)
    t, x, y, z = _good_cells(4)
    cells = {"t": t, "x": x, "y": y, "z": z, "label": "['a']", "time_stamps": "[[1]]"}
    header = HEADER
    if field == "header":
        header = "t;x;y;" + code + ";label;time_stamps"
        # a valid file whose dimension is named like code: loads, runs nothing
        ds = _load_rows(tmp_path, ";".join(cells.values()), header=header)
        assert ds.dim_names[2] == code
    else:
        for wrapped in (code, f"[{code}]", f"[0.0, {code}]"):
            cells[field] = wrapped
            with pytest.raises(DataError, match=rf"field '{field}'") as ei:
                _load_rows(tmp_path, ";".join(cells.values()), header=header)
            _message(ei)
    assert not marker.exists()


@pytest.mark.parametrize("field", ["t", "x", "label", "time_stamps"])
@pytest.mark.parametrize("opener", ["[", "(", "{"])
def test_deeply_nested_brackets(tmp_path, field, opener):
    closer = {"[": "]", "(": ")", "{": "}"}[opener]
    deep = "[" + opener * 20_000 + "1" + closer * 20_000 + "]"
    t, x, y, z = _good_cells(4)
    cells = {"t": t, "x": x, "y": y, "z": z, "label": "[]", "time_stamps": "[]"}
    cells[field] = deep
    _expect(tmp_path, ";".join(cells.values()), match=rf"row 1, field '{field}'")


def test_deep_unary_chain_in_label(tmp_path):
    t, x, y, z = _good_cells(4)
    _expect(tmp_path, _row(t, x, y, z, "[" + "-" * 100_000 + "1]"), match="field 'label'")
    _expect(tmp_path, _row(t, x, y, z, "[" + "1+" * 100_000 + "1]"), match="field 'label'")


@pytest.mark.parametrize(
    ("label", "stamps", "match"),
    [
        ("'wipe'", "[[1]]", r"field 'label': expected a list literal like \['wipe', 'push'\]"),
        (
            "['wipe', 3]",
            "[[1], []]",
            r"field 'label': label\[1\] is '3' \(int\), expected a quoted",
        ),
        ("[b'wipe']", "[[1]]", r"label\[0\] is .* \(bytes\)"),
        ("[('a', 'b')]", "[[1]]", r"label\[0\] is .* \(tuple\)"),
        ("[['a']]", "[[1]]", r"label\[0\] is .* \(list\)"),
        ("['a' 'b', 'c']", "[[1], []]", None),  # implicit concatenation is a literal: fine
        ("[f'{1}']", "[[1]]", r"field 'label': not a valid list literal"),
        ("['a'", "[[1]]", r"field 'label': expected a list literal"),
        ("['a']", "[1]", r"time_stamps\[0\] is '1', expected a list of sample indices"),
        (
            "['a']",
            "[[1.5]]",
            r"time_stamps\[0\]\[0\] is '1.5' \(float\); sample indices must be whole",
        ),
        ("['a']", "[[True]]", r"time_stamps\[0\]\[0\] is 'True' \(bool\)"),
        ("['a']", "[['1']]", r"time_stamps\[0\]\[0\] is \"'1'\" \(str\)"),
        ("['a']", "[[-1]]", r"time_stamps\[0\]\[0\] is -1; sample indices must not be negative"),
        ("['a']", "[[4]]", r"time_stamps\[0\]\[0\] is 4, past the end of the episode \(4 samples"),
        ("['a']", "[[10**9]]", r"field 'time_stamps': not a valid list literal"),
        ("['a']", "[[[1]]]", r"field 'time_stamps': nested 3 levels deep"),
        ("['a']", "[(1, 2)]", r"time_stamps\[0\] is '\(1, 2\)'"),
        ("['a']", "[[1], [2]]", r"'label' has 1 entries but 'time_stamps' has 2"),
        ("['a', 'b']", "[[1]]", r"'label' has 2 entries but 'time_stamps' has 1"),
        ("['a']", "{1: 2}", r"field 'time_stamps': expected a list literal"),
    ],
)
def test_bad_labels_and_time_stamps(tmp_path, label, stamps, match):
    t, x, y, z = _good_cells(4)
    if match is None:
        ds = _load_rows(tmp_path, _row(t, x, y, z, label, stamps))
        assert ds[0].events == {"ab": [1]}
        return
    _expect(tmp_path, _row(t, x, y, z, label, stamps), match=rf"row 1\b.*{match}")


def test_error_names_the_right_row(tmp_path):
    t, x, y, z = _good_cells(4)
    good = _row(t, x, y, z)
    _expect(
        tmp_path, good, good, "", _row(t, x, "[1.0, 2.0, nan, 3.0]", z), match=r"row 4, field 'y'"
    )


@pytest.mark.parametrize("seed", range(5))
def test_random_bytes(tmp_path, seed):
    rng = np.random.default_rng(seed)
    data = rng.integers(0, 256, size=4096, dtype=np.uint8).tobytes()
    with pytest.raises(DataError) as ei:
        load_db_csv(_write(tmp_path, data, mode="wb"))
    _message(ei)


def test_non_utf8_names_the_byte(tmp_path):
    t, x, y, z = _good_cells(3)
    data = (HEADER + "\n" + _row(t, x, y, z, "['caf\xe9']", "[[]]") + "\n").encode("latin-1")
    with pytest.raises(DataError, match=r"not a UTF-8 text file \(byte \d+, line 2") as ei:
        load_db_csv(_write(tmp_path, data, mode="wb"))
    _message(ei)


@pytest.mark.parametrize("seed", range(5))
def test_random_printable_text(tmp_path, seed):
    rng = np.random.default_rng(seed)
    alphabet = list("[](),;'\"0123456789.e-+ \nabcnaif_")
    body = "".join(rng.choice(alphabet, size=3000))
    with pytest.raises(DataError) as ei:
        load_db_csv(_write(tmp_path, HEADER + "\n" + body))
    _message(ei)


def test_nul_bytes(tmp_path):
    t, x, y, z = _good_cells(3)
    _expect(tmp_path, _row(t, x.replace("1.0", "1\x00.0"), y, z), match="field 'x'")
    _expect(tmp_path, _row(t, x, y, z, "['a\x00']", "[[]]"), match="field 'label'")


def test_malformed_csv_quoting(tmp_path):
    t, x, y, z = _good_cells(3)
    _expect(tmp_path, _row(t, x, y, z, "\"['a']\"junk", "[[]]"), match="malformed CSV")


def test_field_size_limit_restored_after_error(tmp_path):
    limit = csv.field_size_limit()
    with pytest.raises(DataError):
        load_db_csv(_write(tmp_path, HEADER + '\n"unterminated'))
    assert csv.field_size_limit() == limit


def test_directory_instead_of_file(tmp_path):
    with pytest.raises(OSError):
        load_db_csv(tmp_path)
    assert os.path.isdir(tmp_path)


def test_whole_float_indices_are_accepted(tmp_path):
    t, x, y, z = _good_cells(4)
    ds = _load_rows(tmp_path, _row(t, x, y, z, "['a']", "[[1.0, 3]]"))
    assert ds[0].events == {"a": [1, 3]}


def test_rows_are_split_one_at_a_time_as_the_whole_text_would_be():
    from mtshapelets.io.dbcsv import _split_lines

    def whole(text):  # the rows of the text split at once (the former reader)
        rows = [line.split(";") if line else [] for line in text.split("\n")]
        if rows and not rows[-1]:
            rows.pop()
        return rows

    rng = np.random.default_rng(0)
    pieces = ["", "a;b", "[1.0, 2.0];x", ";", "c"]
    for _ in range(300):
        lines = [pieces[i] for i in rng.integers(0, len(pieces), int(rng.integers(0, 6)))]
        text = "\n".join(lines) + ("\n" if rng.random() < 0.5 else "")
        if text:
            assert list(_split_lines(text)) == whole(text), repr(text)
