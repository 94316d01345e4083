"""The ROS 2 node live, as a separate process over DDS, equals offline ``detect``.

A model is fitted on simulated episodes (3-D forces and 6-D wrenches); 20
other episodes are written as a db.csv and published by ``mtshapelets
ros2-play`` (another process, 100 times real time, the episodes 10 s apart
on the sensor clock) to ``mtshapelets ros2`` (a third).  Every event the
node publishes must be an event ``detect`` finds offline in the same
episode: same label, same index, time within one sample; none missing,
none extra.  The lines this process reads over DDS must equal the node's
stdout.  SIGINT ends the node, which publishes the events among the last
samples first and exits 0.

Everything runs on the loopback interface (``mtshapelets.ros2.local``:
Cyclone bound to 127.0.0.1, multicast off) on a domain id of its own per
test, so test files running in parallel never meet.
"""

from __future__ import annotations

import json
import re
import signal

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="the ros2 extra (cyclonedds) is not installed")

import mtshapelets as mts
from mtshapelets.ros2 import loopback_config
from mtshapelets.ros2.dds import LineSubscription, Session
from mtshapelets.ros2.local import start_node, start_player

#: one domain id per test of this file (test_ros2_faults.py: 140-149)
DOMAINS = {3: 130, 6: 131, "bag": 132}
N_TRAIN, N_PLAY = 24, 20
RATE_FACTOR = "100"


@pytest.fixture(scope="module")
def models(tmp_path_factory):
    """Per dimension: model file, db.csv of the played episodes, detector, those episodes."""
    folder = tmp_path_factory.mktemp("ros2_live")
    out = {}
    for dims in (3, 6):
        ds = mts.simulate_wiping(n_episodes=N_TRAIN + N_PLAY, seed=2, dims=dims)
        # no per-episode count cap: a stream cannot apply it (it keeps the first events)
        det = mts.ShapeletEventDetector(sl_max=30, n_lengths=2, w_ext=10, count_cap=False)
        det.fit(ds[:N_TRAIN])
        model = folder / f"model{dims}.json"
        det.save(model)
        csv = folder / f"play{dims}.csv"
        mts.save_db_csv(ds[N_TRAIN:], csv)
        out[dims] = (model, csv, det, mts.load_db_csv(csv))
    return out


def _split_episodes(lines):
    """Events per series of the node's output: a gap line starts the next series."""
    series = [{"start_s": 0.0, "base": 0, "events": []}]
    for r in lines:
        if r.get("gap"):
            series.append({"start_s": r["end_s"], "base": r["index"], "events": []})
        else:
            assert "label" in r, r
            series[-1]["events"].append(r)
    return series


@pytest.mark.parametrize("dims", [3, 6])
def test_live_events_equal_offline_detect(models, dims):
    model, csv, det, played = models[dims]
    domain = DOMAINS[dims]
    topic, events = f"/live{dims}/wrench", f"/live{dims}/contact_events"
    session = Session(domain, loopback_config())
    sub = LineSubscription(session, events)
    with start_node(model, topic, domain, "--events", events) as node:
        with start_player(csv, topic, domain, "--rate-factor", RATE_FACTOR, "--wait", "60") as pl:
            assert pl.wait(timeout=180) == 0, "\n".join(pl.stderr)
        assert node.stop(signal.SIGINT, timeout=60) == 0, "\n".join(node.stderr)
    stdout = [json.loads(line) for line in node.stdout]

    # the same lines over DDS, in the same order (transient local: none missed)
    dds = []
    for text in sub.lines(until=_deadline(20), stop=lambda _: len(dds) >= len(stdout)):
        dds.append(json.loads(text))
    assert dds == stdout

    summary = node.wait_for(r"messages, ", timeout=1, stream="stderr")
    n = sum(len(x) for x in played.series)
    assert re.search(rf": {n} messages, 0 missing samples filled in, 0 skipped, ", summary)

    series = _split_episodes(stdout)
    assert len(series) == N_PLAY
    period = 1.0 / det.rate_
    n_events = 0
    for k, (x, got) in enumerate(zip(played.series, series, strict=True)):
        ref = det.detect(x)
        n_events += len(ref)
        live = [(r["label"], r["index"] - got["base"]) for r in got["events"]]
        assert sorted(live) == sorted((e.label, e.index) for e in ref), f"episode {k}"
        for r in got["events"]:
            offline = (r["index"] - got["base"]) * period
            assert abs((r["time_s"] - got["start_s"]) - offline) < period, (k, r)
    assert n_events >= 20  # the comparison is not vacuous


def _write_bag(path, x, rate, t0_ns=1_700_000_000 * 10**9):
    """An MCAP bag of one WrenchStamped topic ``/ft``, a message per row of ``x``, lossless."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    t = store.types
    vec = t["geometry_msgs/msg/Vector3"]
    with Writer(path, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conn = w.add_connection("/ft", "geometry_msgs/msg/WrenchStamped", typestore=store)
        for k, row in enumerate(x):
            ns = t0_ns + round(k * 1e9 / rate)
            msg = t["geometry_msgs/msg/WrenchStamped"](
                t["std_msgs/msg/Header"](
                    t["builtin_interfaces/msg/Time"](ns // 10**9, ns % 10**9), "ft"
                ),
                t["geometry_msgs/msg/Wrench"](vec(*row[:3]), vec(*row[3:])),
            )
            w.write(conn, ns, store.serialize_cdr(msg, "geometry_msgs/msg/WrenchStamped"))
    return path


def test_a_bag_played_live_equals_stream_of_the_bag(models, tmp_path, capsys):
    """``ros2-play BAG`` into the node gives what ``stream --bag`` gives offline."""
    from mtshapelets.cli.main import main

    model, _, det, played = models[6]
    x = np.concatenate(played.series[:4])
    bag = _write_bag(tmp_path / "run", x, det.rate_)
    assert main(["stream", str(model), "--bag", str(bag)]) == 0
    offline = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert len(offline) >= 5
    domain, topic = DOMAINS["bag"], "/bag/wrench"
    with start_node(model, topic, domain, "--events", "/bag/events") as node:
        with start_player(bag, topic, domain, "--rate-factor", RATE_FACTOR, "--wait", "60") as pl:
            assert pl.wait(timeout=120) == 0, "\n".join(pl.stderr)
        assert node.stop(signal.SIGTERM, timeout=60) == 0, "\n".join(node.stderr)
    live = [json.loads(line) for line in node.stdout]
    assert [(r["label"], r["index"]) for r in live] == [(r["label"], r["index"]) for r in offline]
    assert [r["time_s"] for r in live] == pytest.approx([r["time_s"] for r in offline], abs=1e-6)
    assert f" /ft: {x.shape[0]} messages" in pl.stderr[0]


def _deadline(seconds):
    import time

    return time.monotonic() + seconds
