"""Wire compatibility with ROS 2, shown: our CDR bytes against rosbags' ROS 2 serialiser.

``mtshapelets.ros2.messages`` declares ``WrenchStamped`` and ``String`` as
Cyclone DDS types; ``rosbags`` serialises ROS 2 messages as ROS 2 does (plain
CDR behind the encapsulation header).  Both ways: our bytes equal rosbags'
bytes, rosbags reads ours, we read rosbags'; and over DDS itself, a message
serialised by rosbags is read by the node's subscription and the node's
lines are read by rosbags.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="the ros2 extra (cyclonedds) is not installed")
from rosbags.typesys import Stores, get_typestore

from mtshapelets.ros2 import loopback_config
from mtshapelets.ros2.messages import (
    Header,
    String,
    Time,
    Vector3,
    Wrench,
    WrenchStamped,
)

#: a domain of this file only (the suite runs files in parallel)
DOMAIN = 120
STORES = [Stores.ROS2_HUMBLE, Stores.LATEST]

WRENCHES = [
    (1_700_000_000, 250_000_000, "ft_sensor", (1.0, -2.5, 3.25, 0.125, -0.0625, 7.0)),
    (0, 0, "", (0.0, -0.0, 0.0, 0.0, 0.0, 0.0)),
    (-5, 999_999_999, "a", (math.inf, -math.inf, 1e-308, 1e308, 5e-324, -1.0)),
    (2**31 - 1, 1, "kraft/sensör ünter", (np.pi, np.e, -1 / 3, 1e-12, 42.0, -7.5)),
    (12, 3, "xyz" * 33, (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)),  # frame_id of 99 bytes: padding
]
STRINGS = [
    "",
    '{"label": "wipe_start", "index": 76, "time_s": 3.04, "distance": 0.45, "latency_s": 0.56}',
    '{"gap": true, "start_s": 1.0, "end_s": 9.5, "duration_s": 8.5, "index": 237, "missing": 11}',
    "ünïcödé ✓",
    "x" * 1001,
]


def _ours(sec, nanosec, frame, w):
    return WrenchStamped(
        Header(Time(sec, nanosec), frame), Wrench(Vector3(*w[:3]), Vector3(*w[3:]))
    )


def _theirs(store, sec, nanosec, frame, w):
    t = store.types
    vec = t["geometry_msgs/msg/Vector3"]
    return t["geometry_msgs/msg/WrenchStamped"](
        t["std_msgs/msg/Header"](t["builtin_interfaces/msg/Time"](sec, nanosec), frame),
        t["geometry_msgs/msg/Wrench"](vec(*w[:3]), vec(*w[3:])),
    )


def _fields(msg):
    """(sec, nanosec, frame_id, values) of either kind of WrenchStamped."""
    h, f, q = msg.header, msg.wrench.force, msg.wrench.torque
    return h.stamp.sec, h.stamp.nanosec, h.frame_id, (f.x, f.y, f.z, q.x, q.y, q.z)


@pytest.mark.parametrize("store_name", STORES, ids=lambda s: s.name)
@pytest.mark.parametrize("case", WRENCHES, ids=range(len(WRENCHES)))
def test_wrench_stamped_bytes_equal_rosbags_both_ways(store_name, case):
    store = get_typestore(store_name)
    ours = _ours(*case)
    theirs = _theirs(store, *case)
    ours_bytes = ours.serialize()
    theirs_bytes = bytes(store.serialize_cdr(theirs, "geometry_msgs/msg/WrenchStamped"))
    assert ours_bytes[:4] == b"\x00\x01\x00\x00"  # CDR little-endian, as ROS 2 writes it
    assert ours_bytes == theirs_bytes
    # rosbags reads ours, we read rosbags'
    back = store.deserialize_cdr(ours_bytes, "geometry_msgs/msg/WrenchStamped")
    assert _fields(back) == _fields(theirs)
    assert WrenchStamped.deserialize(theirs_bytes) == ours


@pytest.mark.parametrize("store_name", STORES, ids=lambda s: s.name)
@pytest.mark.parametrize("text", STRINGS, ids=range(len(STRINGS)))
def test_string_bytes_equal_rosbags_both_ways(store_name, text):
    store = get_typestore(store_name)
    ours_bytes = String(text).serialize()
    theirs = store.types["std_msgs/msg/String"](text)
    theirs_bytes = bytes(store.serialize_cdr(theirs, "std_msgs/msg/String"))
    assert ours_bytes == theirs_bytes
    assert store.deserialize_cdr(ours_bytes, "std_msgs/msg/String").data == text
    assert String.deserialize(theirs_bytes).data == text


@pytest.mark.parametrize("case", WRENCHES, ids=range(len(WRENCHES)))
def test_the_fast_decoder_equals_the_generic_one(case):
    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl._support import Endianness

    ours = _ours(*case)
    generic = IdlStruct.deserialize.__func__  # cyclonedds' own machine
    for data in (
        ours.serialize(),  # plain CDR, little-endian: the fast path
        ours.serialize(endianness=Endianness.Big),
        ours.serialize(use_version_2=True),
    ):
        assert WrenchStamped.deserialize(data) == generic(WrenchStamped, data) == ours
    # malformed bytes: the generic decoder's error, never a wrong message
    with pytest.raises(Exception):  # noqa: B017 (cyclonedds raises its own types)
        WrenchStamped.deserialize(ours.serialize()[:30])


def test_message_helpers_round_trip_the_stamp_exactly():
    ns = 1_700_000_123_456_789_012
    msg = WrenchStamped.of(ns, [1, 2, 3, 4, 5, 6], "ft")
    assert msg.stamp_ns() == ns
    assert msg.values() == (1.0, 2.0, 3.0, 4.0, 5.0, 6.0)
    assert WrenchStamped.deserialize(msg.serialize()).stamp_ns() == ns


def test_over_dds_rosbags_bytes_in_our_lines_out():
    """On the wire: rosbags' bytes are read by the node's subscription, ours by rosbags."""
    from cyclonedds import _clayer
    from cyclonedds.core import Policy, Qos
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    from mtshapelets.ros2.dds import LinePublisher, Session, WrenchSubscription

    raw_write = getattr(_clayer, "ddspy_write", None)
    raw_take = getattr(_clayer, "ddspy_take", None)
    if raw_write is None or raw_take is None:
        pytest.skip("this cyclonedds has no raw write/take to show the wire bytes with")
    store = get_typestore(Stores.ROS2_HUMBLE)
    session = Session(DOMAIN, loopback_config())
    sub = WrenchSubscription(session, "/wire_wrench")
    writer = DataWriter(
        session.participant, Topic(session.participant, "rt/wire_wrench", WrenchStamped)
    )
    sent = [WRENCHES[0], WRENCHES[3]]
    for case in sent:
        data = bytes(store.serialize_cdr(_theirs(store, *case), "geometry_msgs/msg/WrenchStamped"))
        assert raw_write(writer._ref, data) == 0
    got_t, got_w = _take_all(sub, len(sent))
    assert got_t.tolist() == [sec * 10**9 + ns for sec, ns, _, _ in sent]
    assert got_w.tolist() == [list(w) for _, _, _, w in sent]

    # the node's lines: whatever reads them with rosbags gets the text back
    reader_topic = Topic(session.participant, "rt/wire_events", String)
    reader = DataReader(
        session.participant,
        reader_topic,
        qos=Qos(Policy.Reliability.Reliable(duration(seconds=1)), Policy.Durability.TransientLocal),
    )
    pub = LinePublisher(session, "/wire_events")
    pub.publish(STRINGS[1])
    mask = 0xFFFF  # any sample, view and instance state
    end = time.monotonic() + 10
    raw = []
    while not raw and time.monotonic() < end:
        raw = [data for data, info in raw_take(reader._ref, mask, 10) if info.valid_data]
        time.sleep(0.01)
    assert raw, "the line did not arrive"
    assert raw[0][:2] == b"\x00\x01"  # plain CDR (XCDR1), little-endian, as ROS 2 reads
    assert store.deserialize_cdr(raw[0], "std_msgs/msg/String").data == STRINGS[1]


def _take_all(sub, n, timeout=10.0):
    stamps, rows = [], []
    end = time.monotonic() + timeout
    while sum(len(s) for s in stamps) < n and time.monotonic() < end:
        if sub.wait(0.1):
            t, w = sub.take(100)
            stamps.append(t)
            rows.append(w)
    return np.concatenate(stamps or [np.zeros(0, np.int64)]), np.concatenate(
        rows or [np.zeros((0, 6))]
    )
