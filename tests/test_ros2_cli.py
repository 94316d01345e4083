"""``mtshapelets ros2`` / ``ros2-play`` without DDS: the missing extra, names, the layers,
and the node's clock logic and the player's pace in one process.

The tests with real processes over DDS are in test_ros2_live.py and
test_ros2_faults.py.
"""

from __future__ import annotations

import ast
import io
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets.cli._online import Printer, TimedFeed
from mtshapelets.cli.cmd_ros2 import _Node, _Notes
from mtshapelets.cli.main import main
from mtshapelets.ros2 import dds_topic, domain_id
from mtshapelets.ros2.player import play, timeline
from mtshapelets.streaming import StreamingDetector
from toydata import toy_dataset

SRC = Path(__file__).resolve().parents[1] / "src" / "mtshapelets"
RATE = 25.0


@pytest.fixture(scope="module")
def toy_model(tmp_path_factory):
    series, labels, _ = toy_dataset(seed=1)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=5, count_cap=False)
    det.fit(series, labels, rate=RATE)
    path = tmp_path_factory.mktemp("model") / "model.json"
    det.save(path)
    return path, det, series


# ------------------------------------------------------------ without the extra
def _without_cyclonedds(code):
    """Run ``code`` in a fresh interpreter in which cyclonedds cannot be imported."""
    prelude = "import sys; sys.modules['cyclonedds'] = None\n"
    return subprocess.run(
        [sys.executable, "-c", prelude + code],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.parametrize("command", ["ros2", "ros2-play"])
def test_without_the_extra_one_line_says_how_to_get_it(toy_model, command):
    path, _, _ = toy_model
    code = (
        "from mtshapelets.cli.main import main\n"
        f"raise SystemExit(main([{command!r}, {str(path)!r}, '--topic', '/wrench']))\n"
    )
    res = _without_cyclonedds(code)
    assert res.returncode == 2, res.stderr
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, res.stderr
    assert "needs the optional 'cyclonedds' package" in lines[0]
    assert "pip install 'mtshapelets[ros2]'" in lines[0]
    assert lines[0].startswith(f"mtshapelets {command}: error: ")
    assert res.stdout == ""


def test_without_the_extra_nothing_else_changes():
    code = (
        "import mtshapelets, mtshapelets.ros2, mtshapelets.ros2.messages as m\n"
        "from mtshapelets.cli.main import build_parser\n"
        "build_parser()\n"
        "assert m.split_stamp(1.5) == (1, 500000000)\n"
        "try:\n"
        "    m.WrenchStamped\n"
        "except ImportError as exc:\n"
        "    print(exc)\n"
    )
    res = _without_cyclonedds(code)
    assert res.returncode == 0, res.stderr
    assert "pip install 'mtshapelets[ros2]'" in res.stdout


def test_the_commands_never_import_cyclonedds_before_they_run():
    code = (
        "import sys, mtshapelets\n"
        "from mtshapelets.cli.main import build_parser\n"
        "build_parser().parse_args(['ros2', 'm.json', '--topic', '/w'])\n"
        "import mtshapelets.ros2, mtshapelets.ros2.player, mtshapelets.ros2.local\n"
        "print(sorted(m for m in sys.modules if m.startswith('cyclonedds')))\n"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "[]"


# -------------------------------------------------------------------- layers
def _imports(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_only_the_ros2_commands_import_the_ros2_package():
    for path in SRC.rglob("*.py"):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith("ros2/") or rel.startswith("cli/cmd_ros2"):
            continue
        bad = [m for m in _imports(path) if m.startswith("mtshapelets.ros2")]
        assert bad == [], f"{rel} imports {bad}"


def test_only_the_dds_modules_import_cyclonedds():
    users = {
        path.relative_to(SRC).as_posix()
        for path in SRC.rglob("*.py")
        if any(m.split(".")[0] == "cyclonedds" for m in _imports(path))
    }
    assert users == {"ros2/messages.py", "ros2/dds.py"}


def test_the_ros2_package_imports_no_upper_layer():
    for path in (SRC / "ros2").glob("*.py"):
        bad = [
            m
            for m in _imports(path)
            if m.startswith("mtshapelets.") and m.split(".")[1] in ("cli", "io", "evaluation")
        ]
        assert bad == [], f"{path.name} imports {bad}"


# ------------------------------------------------------------- names, errors
def test_topic_and_domain_names():
    assert dds_topic("/wrench") == "rt/wrench"
    assert dds_topic("robot1/ft/wrench") == "rt/robot1/ft/wrench"
    for bad in ("", "/", "/wrench/", "//wrench", "/wr ench", "/a__b", "/1a", "~/w"):
        with pytest.raises(ValueError, match="not a ROS 2 topic name"):
            dds_topic(bad)
    assert domain_id(None, {"ROS_DOMAIN_ID": " 17 "}) == 17
    assert domain_id(None, {"ROS_DOMAIN_ID": ""}) == 0
    with pytest.raises(ValueError, match="--domain='233'"):
        domain_id(233, {})


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--topic", "/wr ench"], "--topic: '/wr ench' is not a ROS 2 topic name"),
        (["--topic", "/w", "--events", "events/"], "--events: 'events/' is not a ROS 2"),
        (["--topic", "/w", "--domain", "300"], "--domain='300' is not a domain id"),
        (["--topic", "/w", "--events", "w"], "--events w is the --topic: the events need"),
    ],
)
def test_bad_names_are_one_line_errors(toy_model, capsys, argv, message):
    path, _, _ = toy_model
    assert main(["ros2", str(path), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err


def test_bad_ros_domain_id_is_one_line_error(toy_model, capsys, monkeypatch):
    path, _, _ = toy_model
    monkeypatch.setenv("ROS_DOMAIN_ID", "lab")
    assert main(["ros2-play", str(path), "--topic", "/w"]) == 2
    err = capsys.readouterr().err
    assert err == (
        "mtshapelets ros2-play: error: ROS_DOMAIN_ID='lab' is not a domain id: "
        "a whole number from 0 to 232\n"
    )


def test_a_bad_cyclone_configuration_is_one_line(toy_model, monkeypatch, capsys):
    pytest.importorskip("cyclonedds", reason="the ros2 extra (cyclonedds) is not installed")
    path, _, _ = toy_model
    code = (
        "from mtshapelets.cli.main import main\n"
        f"raise SystemExit(main(['ros2', {str(path)!r}, '--topic', '/w', '--domain', '121']))\n"
    )
    env = {**os.environ, "CYCLONEDDS_URI": "<CycloneDDS><Domain><Bogus/></Domain></CycloneDDS>"}
    res = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env
    )
    assert res.returncode == 2, res.stderr
    # Cyclone says what is wrong with the configuration first, then our one line
    assert "Bogus: unknown element" in res.stderr
    assert res.stderr.splitlines()[-1] == (
        "mtshapelets ros2: error: Cyclone DDS could not join domain 121 ([DDS_RETCODE_ERROR] "
        "Non specific error); check the configuration in CYCLONEDDS_URI"
    )


def test_a_model_of_other_dimensions_is_refused(tmp_path, capsys):
    pytest.importorskip("cyclonedds", reason="the ros2 extra (cyclonedds) is not installed")
    series, labels, _ = toy_dataset(seed=1, d=2)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=1, w_ext=5).fit(series, labels)
    det.save(tmp_path / "m2.json")
    assert main(["ros2", str(tmp_path / "m2.json"), "--topic", "/w", "--domain", "121"]) == 2
    assert capsys.readouterr().err == (
        "mtshapelets ros2: error: the model has 2 dimensions; a WrenchStamped gives 3 "
        "(forces) or 6 (wrench)\n"
    )


# ----------------------------------------------- the node's logic, no DDS
def _node(det, max_gap=None):
    out, notes = io.StringIO(), []
    stream = StreamingDetector.from_model(det, max_gap=max_gap)
    feed = TimedFeed(stream, Printer(out, RATE), notes.append)
    return _Node(feed, slice(0, 3), "/w", notes.append), out, notes


def _lines(out):
    return [json.loads(line) for line in out.getvalue().splitlines()]


def _reference(det, x, t):
    stream = StreamingDetector.from_model(det)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return stream.update(x, t) + stream.finish()


def _ns(t):
    return np.rint(np.asarray(t) * 1e9).astype(np.int64) + 1_700_000_000 * 10**9


def test_node_equals_the_detector_whatever_the_batches(toy_model):
    _, det, series = toy_model
    x = np.concatenate(series[6:14])
    t = np.arange(x.shape[0]) / RATE
    rng = np.random.default_rng(0)
    node, out, notes = _node(det)
    a = 0
    while a < x.shape[0]:
        b = a + int(rng.integers(1, 40))
        node.take(_ns(t[a:b]), np.hstack([x[a:b], np.zeros_like(x[a:b])]))
        a = b
    node.feed.finish()
    ref = _reference(det, x, t)
    assert len(ref) >= 5 and notes == []
    got = _lines(out)
    assert [(r["label"], r["index"]) for r in got] == [(e.label, e.index) for e in ref]
    assert [r["time_s"] for r in got] == pytest.approx([e.time for e in ref], abs=1e-9)


def test_node_resets_when_the_clock_goes_back(toy_model):
    _, det, series = toy_model
    a, b = series[6], series[7]
    ta = 100.0 + np.arange(a.shape[0]) / RATE
    tb = 50.0 + np.arange(b.shape[0]) / RATE  # a replay started again: earlier stamps
    node, out, notes = _node(det)
    for x, t in ((a, ta), (b, tb)):
        node.take(_ns(t), np.hstack([x, x]))
    node.feed.finish()
    lines = _lines(out)
    k = next(i for i, r in enumerate(lines) if "reset" in r)
    assert lines[k] == {
        "reset": True,
        "reason": "clock",
        "last_s": pytest.approx(ta[-1] - ta[0]),
        "back_s": pytest.approx(ta[-1] - tb[0]),
    }
    ref_a = _reference(det, a, ta - ta[0])
    ref_b = _reference(det, b, tb - tb[0])
    assert [(r["label"], r["index"]) for r in lines[:k]] == [(e.label, e.index) for e in ref_a]
    assert [(r["label"], r["index"]) for r in lines[k + 1 :]] == [(e.label, e.index) for e in ref_b]
    assert [r["time_s"] for r in lines[k + 1 :]] == pytest.approx([e.time for e in ref_b])
    assert node.resets == 1 and any("clock went back" in n for n in notes)


def test_node_notes_lost_and_out_of_order_messages(toy_model):
    _, det, series = toy_model
    x = series[8]
    t = np.arange(x.shape[0]) / RATE
    order = np.arange(x.shape[0])
    order[[20, 21]] = order[[21, 20]]  # two messages swapped
    keep = np.ones(x.shape[0], bool)
    keep[[40, 41, 70]] = False  # three lost
    order = order[keep[order]]
    node, out, notes = _node(det)
    node.take(_ns(t[order]), np.hstack([x[order], x[order]]))
    node.feed.finish()
    assert node.missing == 4  # 40, 41, 70, and 20, which came late and was skipped
    assert node.feed.skipped == 1
    assert any("sample(s) missing" in n for n in notes)
    assert any("out of order" in n for n in notes)
    ref = _reference(det, x[order], t[order])
    assert [(r["label"], r["index"]) for r in _lines(out)] == [(e.label, e.index) for e in ref]


def test_notes_are_throttled_per_kind():
    got = []
    notes = _Notes(got.append, burst=3, per_s=1e-9)
    for i in range(10):
        notes(f"time {i} repeats the time of the previous sample: sample skipped")
    notes("3 sample(s) missing (at 1.000 s): filled in")
    assert len(got) == 4 and got[-1].endswith("filled in")
    assert (
        got[0] == "mtshapelets ros2: time 0 repeats the time of the previous sample: sample skipped"
    )
    assert notes.held == 7


# -------------------------------------------------------------- the player
def test_player_keeps_the_recording_spacing_at_any_speed():
    ep = (np.array([5.0, 5.04, 5.08]), np.arange(9.0).reshape(3, 3))
    tl = timeline([ep, ep], episode_gap=3.0)
    assert tl.times.tolist() == pytest.approx([0, 0.04, 0.08, 3.08, 3.12, 3.16])
    assert tl.starts == (0, 3)
    assert tl.wrench[:, 3:].tolist() == [[0.0, 0.0, 0.0]] * 6
    now = [0.0]
    sent = []
    stats = play(
        tl,
        lambda ns, w: sent.append((ns, now[0], w.tolist())),
        rate_factor=4.0,
        stamp0_ns=10**18,
        clock=lambda: now[0],
        sleep=lambda s: now.__setitem__(0, now[0] + s),
    )
    assert stats.n_published == 6
    assert [s[0] - 10**18 for s in sent] == [
        0,
        40_000_000,
        80_000_000,
        3_080_000_000,
        3_120_000_000,
        3_160_000_000,
    ]
    assert [s[1] for s in sent] == pytest.approx([0, 0.01, 0.02, 0.77, 0.78, 0.79])
    assert sent[4][2] == [3.0, 4.0, 5.0, 0.0, 0.0, 0.0]


def test_player_refuses_bad_input():
    with pytest.raises(ValueError, match="expected times"):
        timeline([(np.zeros(3), np.zeros((3, 2)))])
    with pytest.raises(ValueError, match="rate_factor"):
        play(timeline([]), lambda ns, w: None, rate_factor=0)


def test_ros2_play_refuses_data_of_other_dimensions(tmp_path, capsys):
    pytest.importorskip("cyclonedds", reason="the ros2 extra (cyclonedds) is not installed")
    series, labels, _ = toy_dataset(seed=1, n=8, d=2)
    ds = mts.Dataset([mts.Episode(x, lab) for x, lab in zip(series, labels, strict=True)])
    mts.save_db_csv(ds, tmp_path / "d2.csv")
    assert main(["ros2-play", str(tmp_path / "d2.csv"), "--topic", "/w", "--domain", "121"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "has 2 dimensions; a WrenchStamped carries 3" in err
