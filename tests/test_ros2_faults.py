"""Faults on the wire, with the node as a real process over DDS (loopback only).

* a publisher that stops and comes back: after a long gap the detector is
  reset and the gap reported; a publisher restarted on older stamps starts
  a new series (a reset line);
* messages lost and out of order: noted on stderr, never a crash, and the
  events are those of the detector fed the messages as they came;
* a publisher of another type on the topic: refused with a clear line,
  the node goes on with the right one;
* SIGTERM: the events among the last samples are published, exit 0 (this node
  takes its domain from ``ROS_DOMAIN_ID``).

Each test has a domain id of its own (140-149) and bounded waits; the
processes are killed on the way out whatever happens.
"""

from __future__ import annotations

import gc
import json
import signal
import time
import warnings

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="the ros2 extra (cyclonedds) is not installed")

import mtshapelets as mts
from mtshapelets.ros2 import loopback_config
from mtshapelets.ros2.dds import LineSubscription, Session, WrenchPublisher
from mtshapelets.ros2.local import loopback_env, start_node
from mtshapelets.ros2.player import play, timeline
from mtshapelets.streaming import StreamingDetector
from toydata import toy_dataset

RATE = 25.0
T0_NS = 1_700_000_000 * 10**9


@pytest.fixture(scope="module")
def toy(tmp_path_factory):
    series, labels, _ = toy_dataset(seed=1)
    det = mts.ShapeletEventDetector(sl_max=20, n_lengths=2, w_ext=5, count_cap=False)
    det.fit(series, labels, rate=RATE)
    path = tmp_path_factory.mktemp("ros2_faults") / "model.json"
    det.save(path)
    return path, det, series


def _reference(det, x, t):
    """Events of the library's detector fed ``x`` at times ``t`` (what the node must print)."""
    stream = StreamingDetector.from_model(det)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return stream.update(x, t) + stream.finish()


def _publish(pub, t, x, rate_factor=50.0):
    """Publish samples ``x`` (forces) at times ``t`` (s after T0) as a sensor would, faster."""
    tl = timeline([(t, x)], episode_gap=0.0)
    # timeline counts from the first sample: put the stamps back on T0 + t
    base = T0_NS + round(float(t[0]) * 1e9)
    play(tl, pub.publish, rate_factor=rate_factor, stamp0_ns=base)


def _publisher(session, topic):
    pub = WrenchPublisher(session, topic)
    assert pub.wait_for_subscribers(1, 30), "the node did not subscribe in 30 s"
    time.sleep(0.5)  # let the node discover this writer too
    return pub


def _lines(sub, node, timeout=20.0):
    """The node's lines over DDS once it has ended; they must equal its stdout."""
    stdout = [json.loads(line) for line in node.stdout]
    got = []
    end = time.monotonic() + timeout
    for text in sub.lines(until=end, stop=lambda _: len(got) >= len(stdout)):
        got.append(json.loads(text))
    assert got == stdout
    return stdout


def _pairs(lines):
    return [(r["label"], r["index"]) for r in lines if "label" in r]


def test_a_publisher_that_stops_and_comes_back(toy):
    path, det, series = toy
    domain, topic, events = 140, "/f1/wrench", "/f1/events"
    a, b, c = (np.concatenate(series[i : i + 3]) for i in (6, 9, 12))
    ta = np.arange(a.shape[0]) / RATE
    tb = ta[-1] + 5.0 + np.arange(b.shape[0]) / RATE  # back after 5 s: over the max gap
    tc = 1.0 + np.arange(c.shape[0]) / RATE  # a restart on older stamps
    session = Session(domain, loopback_config())
    sub = LineSubscription(session, events)
    with start_node(path, topic, domain, "--events", events) as node:
        pub = _publisher(session, topic)
        _publish(pub, ta, a)
        node.wait_for(rf"{topic}: 1 publisher$", timeout=10, stream="stderr")
        del pub  # the publisher goes away ...
        gc.collect()
        node.wait_for(rf"{topic}: 0 publishers$", timeout=20, stream="stderr")
        pub = _publisher(session, topic)  # ... and comes back
        _publish(pub, tb, b)
        _publish(pub, tc, c)
        time.sleep(1.0)
        assert node.stop(signal.SIGINT, timeout=30) == 0, "\n".join(node.stderr)
    lines = _lines(sub, node)
    gap = next(i for i, r in enumerate(lines) if r.get("gap"))
    reset = next(i for i, r in enumerate(lines) if r.get("reset"))
    assert gap < reset
    g = lines[gap]
    assert g["start_s"] == pytest.approx(ta[-1]) and g["end_s"] == pytest.approx(tb[0])
    assert g["missing"] == round(5.0 * RATE) - 1
    ref_a, ref_b, ref_c = (_reference(det, x, t) for x, t in ((a, ta), (b, tb - tb[0]), (c, tc)))
    assert min(len(ref_a), len(ref_b), len(ref_c)) >= 2
    assert _pairs(lines[:gap]) == [(e.label, e.index) for e in ref_a]
    assert _pairs(lines[gap + 1 : reset]) == [(e.label, e.index + g["index"]) for e in ref_b]
    r = lines[reset]
    assert r["reason"] == "clock" and r["back_s"] == pytest.approx(tb[-1] - tc[0])
    assert _pairs(lines[reset + 1 :]) == [(e.label, e.index) for e in ref_c]
    err = "\n".join(node.stderr)
    assert "is longer than the max gap" in err and "the clock went back" in err
    assert "Traceback" not in err


def test_lost_and_out_of_order_messages_are_noted_never_fatal(toy):
    path, det, series = toy
    domain, topic, events = 141, "/f2/wrench", "/f2/events"
    x = np.concatenate(series[6:14])
    t = np.arange(x.shape[0]) / RATE
    rng = np.random.default_rng(5)
    order = np.arange(x.shape[0])
    for i in rng.choice(np.arange(50, x.shape[0] - 2), size=6, replace=False):
        order[[i, i + 1]] = order[[i + 1, i]]  # late by one message
    order = order[rng.random(order.shape[0]) >= 0.05]  # 5 % lost
    order[0] = 0
    session = Session(domain, loopback_config())
    sub = LineSubscription(session, events)
    with start_node(path, topic, domain, "--events", events) as node:
        pub = _publisher(session, topic)
        for i in order:  # stamps as they are, published in this order
            pub.publish(T0_NS + round(float(t[i]) * 1e9), np.r_[x[i], 0.0, 0.0, 0.0])
            time.sleep(0.0002)
        time.sleep(1.0)
        assert node.stop(signal.SIGINT, timeout=30) == 0, "\n".join(node.stderr)
    lines = _lines(sub, node)
    ref = _reference(det, x[order], t[order])
    assert len(ref) >= 5
    assert _pairs(lines) == [(e.label, e.index) for e in ref]
    err = "\n".join(node.stderr)
    assert "sample(s) missing" in err and "filled in" in err
    assert "out of order" in err or "repeats the time" in err
    assert "Traceback" not in err
    skipped = int(np.sum(t[order] <= np.maximum.accumulate(np.r_[-1.0, t[order]])[:-1]))
    assert skipped >= 1
    assert f": {order.shape[0]} messages, " in node.stderr[-1]
    assert f" {skipped} skipped, 0 gaps, 0 resets, {len(ref)} events" in node.stderr[-1]


def test_a_publisher_of_another_type_is_refused(toy):
    from cyclonedds.pub import DataWriter
    from cyclonedds.topic import Topic

    from mtshapelets.ros2.messages import String

    path, det, series = toy
    domain, topic, events = 142, "/f3/wrench", "/f3/events"
    session = Session(domain, loopback_config())
    sub = LineSubscription(session, events)
    with start_node(path, topic, domain, "--events", events) as node:
        # another participant, as another node would be, writing String on the topic
        other = Session(domain)
        wrong = DataWriter(other.participant, Topic(other.participant, "rt/f3/wrench", String))
        wrong.write(String("not a wrench"))
        line = node.wait_for(r"refused a publisher", timeout=20, stream="stderr")
        assert line == (
            "mtshapelets ros2: refused a publisher of std_msgs/msg/String "
            "(std_msgs::msg::dds_::String_) on /f3/wrench: this node reads "
            "geometry_msgs/msg/WrenchStamped; its messages are ignored"
        )
        x = np.concatenate(series[6:9])
        t = np.arange(x.shape[0]) / RATE
        pub = _publisher(session, topic)
        _publish(pub, t, x)
        for _ in range(20):
            wrong.write(String("still not a wrench"))
        time.sleep(1.0)
        assert node.stop(signal.SIGINT, timeout=30) == 0, "\n".join(node.stderr)
    lines = _lines(sub, node)
    assert _pairs(lines) == [(e.label, e.index) for e in _reference(det, x, t)]
    assert sum("refused" in s for s in node.stderr) == 1  # once per publisher
    assert f": {x.shape[0]} messages, " in node.stderr[-1]


def _ends_on_an_undecided_event(det, series):
    """A series cut where its last event can only be decided by the end of the stream."""
    for x in series[6:]:
        for n in range(x.shape[0], 20, -1):
            t = np.arange(n) / RATE
            stream = StreamingDetector.from_model(det)
            confirmed = stream.update(x[:n], t)
            last = stream.finish()
            if last and confirmed:
                return x[:n], t, confirmed, last
    raise AssertionError("no series ends on an undecided event")


def test_sigterm_publishes_the_events_among_the_last_samples(toy):
    path, det, series = toy
    domain, topic, events = 143, "/f4/wrench", "/f4/events"
    x, t, confirmed, last = _ends_on_an_undecided_event(det, series)
    session = Session(domain, loopback_config())
    sub = LineSubscription(session, events)
    env = loopback_env(ROS_DOMAIN_ID=str(domain))  # the domain from the environment
    with start_node(path, topic, None, "--events", events, env=env) as node:
        assert f"(rt/f4/wrench, domain {domain})" in node.stderr[0]
        pub = _publisher(session, topic)
        _publish(pub, t, x)
        seen = []
        for text in sub.lines(
            until=time.monotonic() + 20, stop=lambda _: len(seen) >= len(confirmed)
        ):
            seen.append(json.loads(text))
        assert _pairs(seen) == [(e.label, e.index) for e in confirmed]
        time.sleep(0.5)
        assert [json.loads(text) for text, _ in sub.take()] == []  # the last not yet decided
        assert node.stop(signal.SIGTERM, timeout=30) == 0, "\n".join(node.stderr)
    rest = []
    for text in sub.lines(until=time.monotonic() + 20, stop=lambda _: len(rest) >= len(last)):
        rest.append(json.loads(text))
    assert _pairs(rest) == [(e.label, e.index) for e in last]
    assert [json.loads(s) for s in node.stdout] == seen + rest
