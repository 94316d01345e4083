"""``mtshapelets stream`` on the sensor clock: CSV times and bags that lost messages."""

from __future__ import annotations

import io
import json
import sys
import warnings

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

import mtshapelets as mts
from mtshapelets.cli.main import main
from mtshapelets.streaming import StreamingDetector
from toydata import toy_dataset

RATE = 25.0
WRENCH = "geometry_msgs/msg/WrenchStamped"
T0_NS = 1_700_000_000 * 10**9


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    series, labels, _ = toy_dataset(seed=1)
    # causal (no per-episode count cap): the stream must equal offline detection
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=5, count_cap=False)
    det.fit(series, labels, rate=RATE)
    path = tmp_path_factory.mktemp("model") / "model.json"
    det.save(path)
    return path, det, np.concatenate(series[6:16])


def csv_text(series, times):
    rows = [",".join(repr(float(v)) for v in (t, *x)) for t, x in zip(times, series, strict=True)]
    return "t,fx,fy,fz\n" + "\n".join(rows) + "\n"


def run_cli(argv, capsys, monkeypatch, stdin=""):
    monkeypatch.setattr(sys, "stdin", io.StringIO(stdin))
    rc = main(argv)
    cap = capsys.readouterr()
    return rc, [json.loads(line) for line in cap.out.splitlines()], cap.err


def python_events(det, series, times, max_gap=None):
    stream = StreamingDetector.from_model(det, max_gap=max_gap)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return stream.update(series, times) + stream.finish()


def events_of(out):
    return [r for r in out if "label" in r]


# ----------------------------------------------------------------------- CSV


def test_csv_with_lost_samples_is_on_the_sensor_clock(model, capsys, monkeypatch):
    path, det, series = model
    rng = np.random.default_rng(3)
    keep = rng.random(series.shape[0]) >= 0.05
    keep[0] = True
    t = 12.5 + np.arange(series.shape[0]) / RATE
    rc, out, err = run_cli(
        ["stream", str(path)], capsys, monkeypatch, csv_text(series[keep], t[keep])
    )
    assert rc == 0 and err == ""
    ref = python_events(det, series[keep], t[keep])
    assert len(ref) >= 5
    assert [(r["label"], r["index"]) for r in out] == [(e.label, e.index) for e in ref]
    for r, e in zip(out, ref, strict=True):
        assert r["time_s"] == pytest.approx(e.time - 12.5)
        assert r["time_s"] == pytest.approx(e.index / RATE)  # the clock kept: index = time
        assert r["latency_s"] == pytest.approx(e.latency / RATE)
    # counting lines instead (the old behaviour) shifts the events
    rc, old, _ = run_cli(
        ["stream", str(path), "--clock", "samples"],
        capsys,
        monkeypatch,
        csv_text(series[keep], t[keep]),
    )
    stream = det.stream()
    plain = stream.update(series[keep]) + stream.finish()
    assert [(r["label"], r["index"]) for r in old] == [(e.label, e.index) for e in plain]
    assert [r["index"] for r in old] != [r["index"] for r in out]


def test_csv_long_gap_resets_and_is_reported(model, capsys, monkeypatch):
    path, det, series = model
    n = series.shape[0]
    cut = n // 2
    t = np.arange(n) / RATE
    t[cut:] += 3.0  # three seconds without samples
    rc, out, err = run_cli(["stream", str(path)], capsys, monkeypatch, csv_text(series, t))
    assert rc == 0
    gaps = [r for r in out if "gap" in r]
    assert len(gaps) == 1
    gap = gaps[0]
    assert gap["start_s"] == pytest.approx(t[cut - 1]) and gap["end_s"] == pytest.approx(t[cut])
    assert gap["duration_s"] == pytest.approx(3.04)
    assert gap["index"] == cut + 75 and gap["missing"] == 75
    # line cut + 2: the header is line 1
    max_gap = StreamingDetector.from_model(det).max_gap
    assert err.splitlines() == [
        f"line {cut + 2}: gap of 3.040 s after {t[cut - 1]:.3f} s is longer than the max gap "
        f"{max_gap:.3g} s: detector reset"
    ]
    # events before the gap come before its record, those after it after it
    at = out.index(gap)
    assert all(r["index"] < gap["index"] for r in out[:at])
    assert all(r["index"] >= gap["index"] for r in out[at + 1 :])
    # each side as its own series
    a, b = det.stream(), det.stream()
    ea = a.update(series[:cut]) + a.finish()
    eb = b.update(series[cut:]) + b.finish()
    expect = [(e.label, e.index) for e in ea] + [(e.label, e.index + cut + 75) for e in eb]
    assert sorted((r["label"], r["index"]) for r in events_of(out)) == sorted(expect)
    assert ea and eb
    # --max-gap above the gap fills it instead
    rc, out, err = run_cli(
        ["stream", str(path), "--max-gap", "5"], capsys, monkeypatch, csv_text(series, t)
    )
    assert rc == 0 and err == "" and not [r for r in out if "gap" in r]


def test_csv_duplicate_and_out_of_order_lines(model, capsys, monkeypatch):
    path, det, series = model
    series = series[:400]
    t = (np.arange(400) / RATE).tolist()
    lines = csv_text(series, t).splitlines()
    # line numbers count the header: sample k is on line k + 2
    lines.insert(101 + 1, lines[101])  # a duplicate of sample 100 (line 102)
    lines.insert(251 + 2, f"{t[30]!r},0,0,0")  # a stale sample after sample 250
    rc, out, err = run_cli(["stream", str(path)], capsys, monkeypatch, "\n".join(lines) + "\n")
    assert rc == 0
    assert err.splitlines() == [
        f"line 103: time {t[100]!r} repeats the time of the previous sample: sample skipped",
        f"line 254: time {t[30]!r} is before the previous sample's time {t[250]!r} "
        "(out of order): sample skipped",
    ]
    stream = det.stream()
    ref = stream.update(series) + stream.finish()
    assert [(r["label"], r["index"]) for r in out] == [(e.label, e.index) for e in ref]


def test_model_without_rate_counts_lines_as_before(capsys, monkeypatch, tmp_path):
    series, labels, _ = toy_dataset(seed=1)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=5, count_cap=False)
    det.fit(series, labels)
    path = tmp_path / "m.json"
    det.save(path)
    x = np.concatenate(series[6:16])
    t = np.arange(x.shape[0]) * 0.1  # not the grid: ignored by --clock auto here
    rc, out, err = run_cli(["stream", str(path)], capsys, monkeypatch, csv_text(x, t))
    stream = det.stream()
    ref = stream.update(x) + stream.finish()
    assert rc == 0 and err == ""
    assert [(r["label"], r["index"]) for r in out] == [(e.label, e.index) for e in ref]
    # asked for, the sensor clock uses the default 25 Hz grid
    rc, out, err = run_cli(
        ["stream", str(path), "--clock", "sensor", "--max-gap", "inf"],
        capsys,
        monkeypatch,
        csv_text(x, t),
    )
    assert rc == 0 and out
    # samples 0.1 s apart on a 25 Hz grid: 1.5 grid samples filled in after each
    assert max(r["index"] for r in out) > 1.5 * x.shape[0]


# ----------------------------------------------------------------------- bags


def write_bag(path, fine, keep, *, topics=("/ft",), rate=100.0):
    store = get_typestore(Stores.ROS2_HUMBLE)
    types = store.types
    vec = types["geometry_msgs/msg/Vector3"]
    with Writer2(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = [w.add_connection(name, WRENCH, typestore=store) for name in topics]
        for k in np.flatnonzero(keep):
            ns = T0_NS + round(k * 1e9 / rate)
            f = fine[k]
            msg = types[WRENCH](
                header=types["std_msgs/msg/Header"](
                    stamp=types["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9),
                    frame_id="ft",
                ),
                wrench=types["geometry_msgs/msg/Wrench"](
                    force=vec(x=f[0], y=f[1], z=f[2]), torque=vec(x=0.0, y=0.0, z=0.0)
                ),
            )
            raw = store.serialize_cdr(msg, WRENCH)
            for conn in conns:
                w.write(conn, ns + 1_000_000, raw)  # received 1 ms later
    return path


def test_bag_that_lost_messages_gives_the_same_events(model, tmp_path, capsys, monkeypatch):
    """Acceptance: 5 % of the messages lost at random and one 0.5 s burst."""
    path, det, series = model
    fine = mts.resample(series, RATE, 100.0)  # the sensor at 100 Hz
    n = fine.shape[0]
    full = write_bag(tmp_path / "full", fine, np.ones(n, dtype=bool))
    rng = np.random.default_rng(7)
    keep = rng.random(n) >= 0.05
    keep[0] = keep[-1] = True
    b0 = n // 2
    keep[b0 : b0 + 50] = False  # 0.5 s at 100 Hz
    lossy = write_bag(tmp_path / "lossy", fine, keep)

    rc, ref, err = run_cli(["stream", str(path), "--bag", str(full)], capsys, monkeypatch)
    assert rc == 0 and err == ""
    assert len(ref) >= 8
    rc, got, err = run_cli(["stream", str(path), "--bag", str(lossy)], capsys, monkeypatch)
    assert rc == 0 and err == ""

    burst = (b0 / 100.0, (b0 + 50) / 100.0)
    reach = max(s.length for s in det.shapelets_.values()) / RATE  # windows touching the burst

    def outside(r):
        return not (burst[0] - reach <= r["time_s"] <= burst[1] + reach)

    want = [r for r in ref if outside(r)]
    have = [r for r in got if outside(r)]
    assert len(want) >= 6 and len(have) == len(want)
    for r, g in zip(want, have, strict=True):
        assert g["label"] == r["label"]
        assert abs(g["time_s"] - r["time_s"]) <= 1 / RATE + 1e-9
        assert abs(g["index"] - r["index"]) <= 1
    # by message count (the old way) the same bag loses or moves events
    rc, old, _ = run_cli(
        ["stream", str(path), "--bag", str(lossy), "--clock", "samples"], capsys, monkeypatch
    )
    moved = [
        r
        for r in want
        if not any(o["label"] == r["label"] and abs(o["index"] - r["index"]) <= 1 for o in old)
    ]
    assert len(moved) >= 3


def test_bag_long_gap_is_reported(model, tmp_path, capsys, monkeypatch):
    path, _, series = model
    fine = mts.resample(series, RATE, 100.0)
    n = fine.shape[0]
    keep = np.ones(n, dtype=bool)
    keep[2000:2300] = False  # 3 s
    bag = write_bag(tmp_path / "gap", fine, keep)
    rc, out, err = run_cli(["stream", str(path), "--bag", str(bag)], capsys, monkeypatch)
    assert rc == 0
    (gap,) = [r for r in out if "gap" in r]
    assert gap["start_s"] == pytest.approx(19.99) and gap["end_s"] == pytest.approx(23.0)
    assert gap["index"] == 575
    assert "gap of 3.010 s after 19.990 s" in err and "detector reset" in err
    at = out.index(gap)
    assert all(r["index"] < 575 for r in out[:at]) and all(r["index"] >= 575 for r in out[at:])
    assert out[:at] and out[at + 1 :]


def test_bag_topic_auto_selection(model, tmp_path, capsys, monkeypatch):
    path, _, series = model
    fine = mts.resample(series[:300], RATE, 100.0)
    keep = np.ones(fine.shape[0], dtype=bool)
    one = write_bag(tmp_path / "one", fine, keep)
    rc, a, err = run_cli(["stream", str(path), "--bag", str(one)], capsys, monkeypatch)
    assert rc == 0 and err == ""
    rc, b, _ = run_cli(
        ["stream", str(path), "--bag", str(one), "--topic", "/ft"], capsys, monkeypatch
    )
    assert a == b
    two = write_bag(tmp_path / "two", fine, keep, topics=("/left/ft", "/right/ft"))
    rc, out, err = run_cli(["stream", str(path), "--bag", str(two)], capsys, monkeypatch)
    assert rc == 2 and out == []
    assert len(err.strip().splitlines()) == 1
    assert "2 topics of geometry_msgs/msg/WrenchStamped" in err
    assert "/left/ft (geometry_msgs/msg/WrenchStamped, 1200 messages)" in err
    assert "/right/ft" in err and "--topic" in err
    rc, out, err = run_cli(
        ["stream", str(path), "--bag", str(two), "--topic", "/right/ft"], capsys, monkeypatch
    )
    assert rc == 0 and out == a


def test_read_wrench_bag_picks_the_only_wrench_topic(tmp_path):
    from mtshapelets.errors import DataError
    from mtshapelets.io import read_wrench_bag, wrench_topic

    fine = np.zeros((20, 3))
    keep = np.ones(20, dtype=bool)
    one = write_bag(tmp_path / "one", fine, keep, topics=("/wrist/ft",))
    assert wrench_topic(one) == "/wrist/ft"
    assert read_wrench_bag(one).topic == "/wrist/ft"
    two = write_bag(tmp_path / "two", fine, keep, topics=("/a", "/b"))
    with pytest.raises(DataError, match=r"2 topics of .*WrenchStamped.*name the topic.*/a .*/b "):
        read_wrench_bag(two)
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Writer2(tmp_path / "none", version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/chatter", "std_msgs/msg/String", typestore=store)
        msg = store.types["std_msgs/msg/String"](data="hi")
        w.write(conn, 1, store.serialize_cdr(msg, "std_msgs/msg/String"))
    with pytest.raises(DataError, match=r"no topic of .*WrenchStamped.*/chatter"):
        wrench_topic(tmp_path / "none")
