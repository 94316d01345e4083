"""``mtshapelets stream``: events as JSON lines from stdin, a CSV file or a bag."""

from __future__ import annotations

import importlib.util
import io
import json
import select
import subprocess
import sys
import time

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets.cli.main import main
from toydata import toy_dataset

RATE = 25.0


@pytest.fixture(scope="module")
def model(tmp_path_factory):
    series, labels, _ = toy_dataset(seed=1)
    # the count cap needs the whole episode (not causal): a stream equals offline without it
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=5, count_cap=False)
    det.fit(series, labels)
    path = tmp_path_factory.mktemp("model") / "model.json"
    det.save(path)
    stream_series = np.concatenate(series[6:16])  # one continuous recording
    return path, det, stream_series


def csv_lines(series, rate=RATE, torques=False):
    lines = []
    for i, row in enumerate(series):
        vals = [i / rate, *row.tolist()]
        if torques:
            vals += [0.5, -0.5, 0.25]
        lines.append(",".join(repr(float(v)) for v in vals))
    return lines


def run_cli(argv, stdin_text, capsys, monkeypatch):
    monkeypatch.setattr(sys, "stdin", io.StringIO(stdin_text))
    rc = main(argv)
    cap = capsys.readouterr()
    out = [json.loads(line) for line in cap.out.splitlines()]
    return rc, out, cap.err


def reference(det, series):
    """Offline events plus the latency a stream gives them."""
    stream = det.stream()
    events = stream.update(series) + stream.finish()
    assert sorted((e.index, e.label) for e in events) == [
        (e.index, e.label) for e in det.detect(series)
    ]
    return {(e.index, e.label): e for e in events}


def check_output(out, ref, rate=RATE):
    assert sorted((r["index"], r["label"]) for r in out) == sorted(ref)
    for r in out:
        e = ref[(r["index"], r["label"])]
        assert set(r) == {"label", "index", "time_s", "distance", "latency_s"}
        assert r["distance"] == pytest.approx(e.distance, abs=1e-12)
        assert r["time_s"] == pytest.approx(e.index / rate)
        assert r["latency_s"] == pytest.approx(e.latency / rate)
    # printed in the order of confirmation
    confirmed = [round((r["time_s"] + r["latency_s"]) * rate) for r in out]
    assert confirmed == sorted(confirmed)


def test_stdin_events_equal_offline(model, capsys, monkeypatch):
    path, det, series = model
    ref = reference(det, series)
    assert len(ref) >= 5
    rc, out, err = run_cli(
        ["stream", str(path)], "\n".join(csv_lines(series)) + "\n", capsys, monkeypatch
    )
    assert rc == 0 and err == ""
    check_output(out, ref)


def test_malformed_lines_reported_and_skipped(model, capsys, monkeypatch):
    path, det, series = model
    series = series[:600]
    lines = csv_lines(series)
    bad = {
        50: "1.0,2.0",
        120: "2.0,abc,1,2",
        121: "2.0,nan,1,2",
        300: "",
        301: "# a comment",
        302: "1,2,3,4,5",
        450: "0.1,1,inf,1",
    }
    expect_err = {
        50: "line 51: expected 4 or 7 comma-separated fields, got 2",
        120: "line 121: 'abc' is not a number",
        121: "line 122: field 2 is 'nan', not a finite number",
        302: "line 303: expected 4 or 7 comma-separated fields, got 5",
        450: "line 451: field 3 is 'inf', not a finite number",
    }
    for k in sorted(bad):  # ascending: bad[k] ends up at index k
        lines.insert(k, bad[k])
    rc, out, err = run_cli(["stream", str(path), "-"], "\n".join(lines), capsys, monkeypatch)
    assert rc == 0
    assert err.splitlines() == [expect_err[k] for k in sorted(expect_err)]
    check_output(out, reference(det, series))  # bad lines skipped, stream intact


def test_header_and_full_wrench_columns(model, capsys, monkeypatch):
    path, det, series = model
    text = "t,fx,fy,fz,tx,ty,tz\n" + "\n".join(csv_lines(series, torques=True))
    rc, out, err = run_cli(["stream", str(path)], text, capsys, monkeypatch)
    assert rc == 0 and err == ""
    check_output(out, reference(det, series))


def test_csv_file_and_rate(model, tmp_path, capsys, monkeypatch):
    path, det, series = model
    csv = tmp_path / "samples.csv"
    csv.write_text("\n".join(csv_lines(series)) + "\n")
    rc, out, err = run_cli(
        ["stream", str(path), str(csv), "--rate", "100"], "", capsys, monkeypatch
    )
    assert rc == 0 and err == ""
    check_output(out, reference(det, series), rate=100.0)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--bag", "x.bag"], "--bag needs --topic"),
        (["--topic", "/ft"], "--topic needs --bag"),
        (["in.csv", "--bag", "x.bag", "--topic", "/ft"], "either --bag FILE or a CSV"),
        (["missing.csv"], "missing.csv"),
    ],
)
def test_argument_errors_are_one_line(model, capsys, monkeypatch, argv, message):
    path, _, _ = model
    monkeypatch.setattr(sys, "stdin", io.StringIO(""))
    rc = main(["stream", str(path), *argv])
    err = capsys.readouterr().err
    assert rc == 2
    assert len(err.strip().splitlines()) == 1 and message in err


def test_bad_model_file(tmp_path, capsys):
    bad = tmp_path / "model.json"
    bad.write_text('{"format": "something else"}')
    assert main(["stream", str(bad)]) == 2
    assert "error" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["stream", str(bad), "--rate", "-3"])


def test_real_process_prints_before_eof(model):
    """The event arrives on stdout while stdin is still open (line buffering, flush)."""
    path, det, series = model
    first = min(reference(det, series).values(), key=lambda e: e.index + e.latency)
    upto = first.index + first.latency + 1  # samples needed to confirm it
    proc = subprocess.Popen(
        [sys.executable, "-m", "mtshapelets.cli.main", "stream", str(path)],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        bufsize=1,
    )
    try:
        lines = csv_lines(series)
        proc.stdin.write("\n".join(lines[:upto]) + "\n")
        proc.stdin.flush()
        deadline = time.monotonic() + 60
        ready = []
        while not ready and time.monotonic() < deadline:
            ready, _, _ = select.select([proc.stdout], [], [], 0.5)
            assert proc.poll() is None, proc.stderr.read()
        assert ready, "no event printed before end of input"
        rec = json.loads(proc.stdout.readline())
        assert (rec["index"], rec["label"]) == (first.index, first.label)
        proc.stdin.write("\n".join(lines[upto:]) + "\n")
        proc.stdin.close()
        rest = proc.stdout.read()
        assert proc.wait(timeout=60) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
    out = [rec] + [json.loads(line) for line in rest.splitlines()]
    check_output(out, reference(det, series))


_HAVE_BAGS = (
    importlib.util.find_spec("rosbags") is not None
    and importlib.util.find_spec("mtshapelets.preprocessing") is not None
)


def _write_bag(fmt, bag, fine, bag_rate):
    """Write ``fine`` as WrenchStamped messages in a ROS 2 (sqlite3/MCAP) or ROS 1 bag."""
    from rosbags.typesys import Stores, get_typestore

    wrench_t = "geometry_msgs/msg/WrenchStamped"
    if fmt == "ros1":
        from rosbags.rosbag1 import Writer

        store = get_typestore(Stores.ROS1_NOETIC)
        writer = Writer(bag)
        serialize = store.serialize_ros1
    else:
        from rosbags.rosbag2 import StoragePlugin, Writer

        store = get_typestore(Stores.ROS2_HUMBLE)
        plugin = StoragePlugin.SQLITE3 if fmt == "ros2-sqlite3" else StoragePlugin.MCAP
        writer = Writer(bag, version=9, storage_plugin=plugin)
        serialize = store.serialize_cdr
    types = store.types
    time_t = "builtin_interfaces/msg/Time"
    header_kw = {"seq": 0} if fmt == "ros1" else {}
    with writer as w:
        conn = w.add_connection("/ft", wrench_t, typestore=store)
        for k, f in enumerate(fine):
            ns = 1_700_000_000 * 10**9 + round(k * 1e9 / bag_rate)
            stamp = types[time_t](sec=ns // 10**9, nanosec=ns % 10**9)
            vec = types["geometry_msgs/msg/Vector3"]
            msg = types[wrench_t](
                header=types["std_msgs/msg/Header"](**header_kw, stamp=stamp, frame_id="ft"),
                wrench=types["geometry_msgs/msg/Wrench"](
                    force=vec(x=f[0], y=f[1], z=f[2]), torque=vec(x=0.0, y=0.0, z=0.0)
                ),
            )
            w.write(conn, ns, serialize(msg, wrench_t))


@pytest.mark.skipif(not _HAVE_BAGS, reason="rosbags or mtshapelets.preprocessing missing")
@pytest.mark.parametrize("fmt", ["ros2-sqlite3", "ros2-mcap", "ros1"])
def test_bag_input(model, tmp_path, capsys, fmt):
    path, det, series = model
    bag = tmp_path / ("rec.bag" if fmt == "ros1" else "rec")
    bag_rate = 100.0
    # the recording at 4x the model's rate (sample-and-hold), as a sensor gives it
    fine = np.repeat(series, 4, axis=0)
    _write_bag(fmt, bag, fine, bag_rate)
    expected_series = mts.resample(fine, bag_rate, RATE)
    rc = main(["stream", str(path), "--bag", str(bag), "--topic", "/ft"])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    out = [json.loads(line) for line in cap.out.splitlines()]
    check_output(out, reference(det, np.asarray(expected_series)))
    assert out
    # the rate given explicitly gives the same
    rc = main(["stream", str(path), "--bag", str(bag), "--topic", "/ft", "--bag-rate", "100"])
    cap2 = capsys.readouterr()
    assert rc == 0 and cap2.out == cap.out


def test_count_cap_model_says_what_the_stream_applies(model, tmp_path, capsys, monkeypatch):
    """A per-episode cap is not causal: ``stream`` says it keeps the first events instead."""
    path, _, series = model
    capped = mts.ShapeletEventDetector.load(path)
    capped.set_params(count_cap=True)
    capped.count_caps_ = {c: 1 for c in capped.classes_}
    p = tmp_path / "capped.json"
    capped.save(p)
    text = "\n".join(csv_lines(series)) + "\n"
    rc, out, err = run_cli(["stream", str(p)], text, capsys, monkeypatch)
    assert rc == 0 and err.startswith("note: the model's per-episode count cap")
    per_class = {}
    for r in out:
        per_class[r["label"]] = per_class.get(r["label"], 0) + 1
    assert per_class and max(per_class.values()) == 1  # the first event of each class only
