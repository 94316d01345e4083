"""Tests of reading wrench messages from ROS bags (written here with rosbags)."""

from __future__ import annotations

import sys

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

import mtshapelets.io
from mtshapelets.errors import DataError
from mtshapelets.io import WrenchRecording, read_wrench_bag
from mtshapelets.io.bags import MissingDependencyError

WRENCH = "geometry_msgs/msg/WrenchStamped"
STRING = "std_msgs/msg/String"
T0 = 1_700_000_000  # seconds: a realistic epoch stamp

# (seconds after T0, nanoseconds) out of order, with a duplicate and a gap
STAMPS = [
    (0, 20_000_000),
    (0, 0),
    (0, 10_000_000),
    (0, 10_000_000),
    (3, 500_000_000),
    (0, 30_000_000),
]


def _values(k):
    """Distinct force and torque for message ``k``."""
    return (k + 0.5, -k, 2.0 * k), (0.1 * k, k + 100.0, -3.25)


def _msg(store, sec, nsec, k, frame="ft_sensor", ros1=False, rng=None):
    types = store.types
    header_args = {"stamp": types["builtin_interfaces/msg/Time"](sec=sec, nanosec=nsec)}
    if ros1:
        header_args["seq"] = k
    header = types["std_msgs/msg/Header"](frame_id=frame, **header_args)
    vec = types["geometry_msgs/msg/Vector3"]
    (fx, fy, fz), (tx, ty, tz) = _values(k) if rng is None else rng.normal(size=(2, 3))
    wrench = types["geometry_msgs/msg/Wrench"](
        force=vec(x=fx, y=fy, z=fz), torque=vec(x=tx, y=ty, z=tz)
    )
    return types[WRENCH](header=header, wrench=wrench)


def _expected(stamps=STAMPS):
    ns = np.array([(T0 + s) * 10**9 + n for s, n in stamps], dtype=np.int64)
    order = np.argsort(ns, kind="stable")
    forces = np.array([_values(k)[0] for k in range(len(stamps))])[order]
    torques = np.array([_values(k)[1] for k in range(len(stamps))])[order]
    return ns[order] / 1e9, forces, torques, order


def _write_ros2(
    path,
    storage,
    stamps=STAMPS,
    *,
    frames=None,
    zero_stamps=False,
    empty=False,
    little_endian=True,
    rng=None,
):
    store = get_typestore(Stores.ROS2_HUMBLE)
    with Writer2(path, version=9, storage_plugin=storage) as w:
        ft = w.add_connection("/ft", WRENCH, typestore=store)
        chat = w.add_connection("/chatter", STRING, typestore=store)
        w.add_connection("/idle", WRENCH, typestore=store)  # never written
        for k, (s, n) in enumerate(stamps):
            frame = frames[k] if frames else "ft_sensor"
            sec, nsec = (0, 0) if zero_stamps else (T0 + s, n)
            msg = _msg(store, sec, nsec, k, frame, rng=rng)
            if not empty:
                raw = store.serialize_cdr(msg, WRENCH, little_endian=little_endian)
                w.write(ft, 1_000 * (k + 1), raw)
            w.write(
                chat, 1_000 * (k + 1), store.serialize_cdr(store.types[STRING](data="hi"), STRING)
            )
    return path


def _write_ros1(path, stamps=STAMPS, *, frames=None, rng=None):
    store = get_typestore(Stores.ROS1_NOETIC)
    with Writer1(path) as w:
        ft = w.add_connection("/ft", WRENCH, typestore=store)
        chat = w.add_connection("/chatter", STRING, typestore=store)
        for k, (s, n) in enumerate(stamps):
            frame = frames[k] if frames else "ft_sensor"
            msg = _msg(store, T0 + s, n, k, frame, ros1=True, rng=rng)
            w.write(ft, 1_000 * (k + 1), store.serialize_ros1(msg, WRENCH))
            w.write(
                chat, 1_000 * (k + 1), store.serialize_ros1(store.types[STRING](data="x"), STRING)
            )
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory):
    root = tmp_path_factory.mktemp("bags")
    sqlite = _write_ros2(root / "sqlite_bag", StoragePlugin.SQLITE3)
    mcap = _write_ros2(root / "mcap_bag", StoragePlugin.MCAP)
    return {
        "ros2-sqlite3-dir": sqlite,
        "ros2-mcap-dir": mcap,
        "ros2-db3-file": next(sqlite.glob("*.db3")),
        "ros2-mcap-file": next(mcap.glob("*.mcap")),
        "ros1": _write_ros1(root / "rec.bag"),
    }


KINDS = ["ros2-sqlite3-dir", "ros2-mcap-dir", "ros2-db3-file", "ros2-mcap-file", "ros1"]


@pytest.mark.parametrize("kind", KINDS)
def test_reads_sorted_wrench(bags, kind):
    rec = read_wrench_bag(bags[kind], "/ft")
    times, forces, torques, order = _expected()
    assert isinstance(rec, WrenchRecording)
    assert rec.topic == "/ft" and rec.frame_id == "ft_sensor" and rec.time_source == "header"
    assert rec.times.dtype == np.float64 and rec.times.shape == (len(STAMPS),)
    assert np.array_equal(rec.times, times)
    assert np.all(np.diff(rec.times) >= 0)
    assert np.array_equal(rec.forces, forces)
    assert np.array_equal(rec.torques, torques)
    assert np.array_equal(rec.wrench, np.hstack([forces, torques]))
    # messages 2 and 3 have equal stamps: they keep their order in the bag
    assert list(order) == [1, 2, 3, 0, 5, 4]
    assert list(rec.forces[1:3, 0]) == [2.5, 3.5]
    # the gap is kept, not closed
    assert rec.times[-1] - rec.times[-2] == pytest.approx(3.47, abs=1e-6)
    assert rec.n_samples == len(STAMPS)


@pytest.mark.parametrize("kind", KINDS)
def test_wrong_topic_lists_available_topics(bags, kind):
    with pytest.raises(DataError, match=r"no topic '/wrench'; available: .*/chatter .*/ft ") as ei:
        read_wrench_bag(bags[kind], "/wrench")
    msg = str(ei.value)
    assert str(bags[kind]) in msg and WRENCH in msg and "\n" not in msg


@pytest.mark.parametrize("kind", KINDS)
def test_topic_of_another_type(bags, kind):
    with pytest.raises(DataError, match=rf"topic '/chatter' carries {STRING}, expected {WRENCH}"):
        read_wrench_bag(bags[kind], "/chatter")


@pytest.mark.parametrize("storage", [StoragePlugin.SQLITE3, StoragePlugin.MCAP])
def test_empty_topic(tmp_path, storage):
    bag = _write_ros2(tmp_path / "b", storage)
    with pytest.raises(DataError, match=r"topic '/idle' has no messages"):
        read_wrench_bag(bag, "/idle")
    empty = _write_ros2(tmp_path / "e", storage, empty=True)
    with pytest.raises(DataError, match=r"topic '/ft' has no messages"):
        read_wrench_bag(empty, "/ft")


def test_zero_header_stamps_fall_back_to_log_time(tmp_path):
    bag = _write_ros2(tmp_path / "z", StoragePlugin.MCAP, zero_stamps=True)
    rec = read_wrench_bag(bag, "/ft")
    assert rec.time_source == "log"
    assert np.array_equal(rec.times, np.arange(1, len(STAMPS) + 1) * 1_000 / 1e9)
    assert np.array_equal(rec.forces[:, 0], [k + 0.5 for k in range(len(STAMPS))])


def test_mixed_frame_ids_are_refused(tmp_path):
    frames = ["a", "a", "b", "a", "a", "a"]
    bag = _write_ros2(tmp_path / "f", StoragePlugin.SQLITE3, frames=frames)
    with pytest.raises(DataError, match=r"different frame ids \('a', 'b'\)"):
        read_wrench_bag(bag, "/ft")


def test_missing_path(tmp_path):
    for name in ("nothing", "nothing.bag", "nothing.mcap"):
        with pytest.raises(DataError, match=r"no such bag") as ei:
            read_wrench_bag(tmp_path / name, "/ft")
        assert name in str(ei.value)


@pytest.mark.parametrize("suffix", [".bag", ".mcap", ".db3", ".txt"])
def test_corrupt_file(tmp_path, suffix):
    path = tmp_path / f"junk{suffix}"
    path.write_bytes(np.random.default_rng(0).integers(0, 256, 5000, dtype=np.uint8).tobytes())
    with pytest.raises(DataError, match=r"not a readable ROS bag") as ei:
        read_wrench_bag(path, "/ft")
    assert str(path) in str(ei.value) and "\n" not in str(ei.value)


def test_corrupt_metadata_and_empty_directory(tmp_path):
    (tmp_path / "d").mkdir()
    (tmp_path / "d" / "metadata.yaml").write_text("rosbag2_bagfile_information: [unclosed\n")
    with pytest.raises(DataError, match="not a readable ROS bag"):
        read_wrench_bag(tmp_path / "d", "/ft")
    (tmp_path / "e").mkdir()
    with pytest.raises(DataError, match="not a readable ROS bag"):
        read_wrench_bag(tmp_path / "e", "/ft")


@pytest.mark.parametrize("kind", ["ros1", "ros2-mcap-file", "ros2-db3-file"])
def test_truncated_bag(bags, tmp_path, kind):
    data = bags[kind].read_bytes()
    path = tmp_path / f"cut{bags[kind].suffix}"
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataError, match="not a readable ROS bag"):
        read_wrench_bag(path, "/ft")


def test_missing_rosbags_says_how_to_install(monkeypatch, bags):
    for mod in ("rosbags", "rosbags.highlevel", "rosbags.typesys"):
        monkeypatch.setitem(sys.modules, mod, None)
    with pytest.raises(MissingDependencyError, match=r"pip install mtshapelets\[bags\]") as ei:
        read_wrench_bag(bags["ros1"], "/ft")
    assert isinstance(ei.value, ImportError)


def test_recording_is_immutable_and_checked():
    rec = WrenchRecording(
        times=[0.0, 0.5], forces=np.zeros((2, 3)), torques=np.ones((2, 3)), frame_id="f", topic="/t"
    )
    with pytest.raises(ValueError, match="read-only"):
        rec.forces[0, 0] = 1.0
    with pytest.raises(AttributeError):
        rec.topic = "/other"
    with pytest.raises(DataError, match=r"must have shapes \(n,\), \(n, 3\), \(n, 3\)"):
        WrenchRecording(
            times=[0.0], forces=np.zeros((2, 3)), torques=np.zeros((2, 3)), frame_id="", topic=""
        )
    with pytest.raises(DataError, match="time_source"):
        WrenchRecording(
            times=[0.0],
            forces=np.zeros((1, 3)),
            torques=np.zeros((1, 3)),
            frame_id="",
            topic="",
            time_source="wall",
        )


def test_exported():
    assert set(mtshapelets.io.__all__) >= {"read_wrench_bag", "WrenchRecording"}


def _reference(path, topic):
    """Read with the rosbags deserializer only (the slow, obvious twin)."""
    from rosbags.highlevel import AnyReader

    with AnyReader([path], default_typestore=get_typestore(Stores.LATEST)) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        rows = []
        for con, _, raw in reader.messages(connections=conns):
            m = reader.deserialize(raw, con.msgtype)
            w = m.wrench
            ns = m.header.stamp.sec * 10**9 + m.header.stamp.nanosec
            rows.append((ns, w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z))
            frame = m.header.frame_id
    rows.sort(key=lambda r: r[0])  # list.sort is stable
    arr = np.array(rows, dtype=float)
    ns = np.array([r[0] for r in rows], dtype=np.int64)
    return ns / 1e9, arr[:, 1:4], arr[:, 4:7], frame


@pytest.mark.parametrize("fmt", ["sqlite3", "mcap", "ros1"])
@pytest.mark.parametrize("frame", ["", "f", "ab", "abc", "abcdefg", "abcdefgh", "wrist_ft_ü🙂"])
def test_fast_decoder_matches_rosbags_deserializer(tmp_path, monkeypatch, fmt, frame):
    rng = np.random.default_rng(len(frame))
    stamps = [
        (int(s), int(n))
        for s, n in zip(rng.integers(0, 5, 40), rng.integers(0, 10**9, 40), strict=True)
    ]
    frames = [frame] * len(stamps)
    path = tmp_path / ("b.bag" if fmt == "ros1" else "b")
    if fmt == "ros1":
        _write_ros1(path, stamps, frames=frames, rng=rng)
    else:
        storage = StoragePlugin.SQLITE3 if fmt == "sqlite3" else StoragePlugin.MCAP
        _write_ros2(path, storage, stamps, frames=frames, rng=rng)
    times, forces, torques, ref_frame = _reference(path, "/ft")
    from rosbags.highlevel import AnyReader

    def no_deserialize(*args, **kwargs):
        raise AssertionError("the numpy decoder should have handled this layout")

    monkeypatch.setattr(AnyReader, "deserialize", no_deserialize)
    rec = read_wrench_bag(path, "/ft")
    assert rec.frame_id == ref_frame == frame
    assert np.array_equal(rec.times, times)
    assert np.array_equal(rec.forces, forces)
    assert np.array_equal(rec.torques, torques)


def test_generic_fallback_gives_the_same_result(bags, monkeypatch):
    fast = {kind: read_wrench_bag(bags[kind], "/ft") for kind in KINDS}
    monkeypatch.setattr(mtshapelets.io.bags, "_decode_block", lambda buf, ros2: None)
    for kind in KINDS:
        slow = read_wrench_bag(bags[kind], "/ft")
        assert np.array_equal(slow.times, fast[kind].times)
        assert np.array_equal(slow.wrench, fast[kind].wrench)
        assert slow.frame_id == fast[kind].frame_id


def test_big_endian_cdr_is_read(tmp_path):
    bag = _write_ros2(tmp_path / "be", StoragePlugin.MCAP, little_endian=False)
    rec = read_wrench_bag(bag, "/ft")
    times, forces, torques, _ = _expected()
    assert np.array_equal(rec.times, times)
    assert np.array_equal(rec.forces, forces)
    assert np.array_equal(rec.torques, torques)


@pytest.mark.parametrize("fmt", ["sqlite3", "ros1"])
def test_mixed_frame_ids_of_equal_size_are_refused(tmp_path, fmt):
    frames = ["abc", "abcd", "abc", "abc", "abc", "abc"]  # same CDR size after padding
    if fmt == "ros1":
        frames = ["abc", "xyz", "abc", "abc", "abc", "abc"]
        bag = _write_ros1(tmp_path / "m.bag", frames=frames)
    else:
        bag = _write_ros2(tmp_path / "m", StoragePlugin.SQLITE3, frames=frames)
    with pytest.raises(DataError, match=r"different frame ids \('abc', '(abcd|xyz)'\)"):
        read_wrench_bag(bag, "/ft")
