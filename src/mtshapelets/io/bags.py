"""Reading force/torque recordings from ROS bags.

:func:`read_wrench_bag` reads one topic of ``geometry_msgs/msg/WrenchStamped``
messages from a ROS 2 bag (a directory with ``metadata.yaml``, or a single
``.db3`` (sqlite3) or ``.mcap`` file) or a ROS 1 ``.bag`` file, through the
optional ``rosbags`` package (``pip install mtshapelets[bags]``).  No ROS
installation is needed.  ``rosbags`` is imported only when a bag is read.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from mtshapelets.errors import DataError, MtsError

__all__ = ["MissingDependencyError", "WrenchRecording", "read_wrench_bag", "wrench_topic"]

#: Message type names accepted (rosbags spells ROS 1 types the ROS 2 way).
_WRENCH_TYPES = ("geometry_msgs/msg/WrenchStamped", "geometry_msgs/WrenchStamped")


class MissingDependencyError(MtsError, ImportError):
    """An optional dependency needed for the requested feature is not installed."""


def _frozen(arr: np.ndarray) -> np.ndarray:
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class WrenchRecording:
    """One topic of wrench messages read from a bag.

    Attributes
    ----------
    times : ndarray of shape (n,)
        Time of each sample in seconds (float64), sorted ascending (stable:
        samples with equal stamps keep their order in the bag).  Taken from
        the message header stamps; only when every header stamp is zero
        (a driver that does not stamp) from the time the message was logged.
    forces : ndarray of shape (n, 3)
        ``wrench.force`` (x, y, z), in the order of ``times``.
    torques : ndarray of shape (n, 3)
        ``wrench.torque`` (x, y, z), in the order of ``times``.
    frame_id : str
        ``header.frame_id`` of the messages (all messages share it).
    topic : str
        The topic that was read.
    time_source : {"header", "log"}
        Where ``times`` came from.

    Examples
    --------
    >>> import numpy as np
    >>> rec = WrenchRecording(times=np.array([0.0, 0.01]), forces=np.zeros((2, 3)),
    ...                       torques=np.ones((2, 3)), frame_id="ft", topic="/ft")
    >>> rec.n_samples, rec.wrench.shape
    (2, (2, 6))
    """

    times: np.ndarray
    forces: np.ndarray
    torques: np.ndarray
    frame_id: str
    topic: str
    time_source: str = field(default="header")

    def __post_init__(self) -> None:
        times = _frozen(self.times)
        forces = _frozen(self.forces)
        torques = _frozen(self.torques)
        n = times.shape[0] if times.ndim == 1 else -1
        if n < 0 or forces.shape != (n, 3) or torques.shape != (n, 3):
            raise DataError(
                f"WrenchRecording: times {times.shape}, forces {forces.shape} and torques "
                f"{torques.shape} must have shapes (n,), (n, 3), (n, 3)"
            )
        if self.time_source not in ("header", "log"):
            raise DataError(f"time_source must be 'header' or 'log', got {self.time_source!r}")
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "forces", forces)
        object.__setattr__(self, "torques", torques)

    @property
    def n_samples(self) -> int:
        """Number of messages ``n``."""
        return int(self.times.shape[0])

    @property
    def wrench(self) -> np.ndarray:
        """Forces and torques side by side, shape ``(n, 6)``: fx fy fz tx ty tz."""
        return np.hstack([self.forces, self.torques])


def _import_rosbags():
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:
        raise MissingDependencyError(
            "reading ROS bags needs the optional 'rosbags' package: pip install mtshapelets[bags]"
        ) from exc
    return AnyReader, Stores, get_typestore


def _describe_topics(topics: dict) -> str:
    if not topics:
        return "the bag has no topics"
    return "available: " + ", ".join(
        f"{name} ({info.msgtype or 'mixed types'}, {info.msgcount} messages)"
        for name, info in sorted(topics.items())
    )


def _pick_topic(topics: dict, bag: Path) -> str:
    """Return the one wrench topic (with messages) of the bag, else raise a clear error."""
    wrench = sorted(n for n, i in topics.items() if i.msgtype in _WRENCH_TYPES and i.msgcount)
    if len(wrench) == 1:
        return wrench[0]
    what = "no topic" if not wrench else f"{len(wrench)} topics"
    raise DataError(
        f"{bag}: {what} of {_WRENCH_TYPES[0]} messages, so none is chosen for you "
        f"(name the topic); {_describe_topics(topics)}"
    )


def _open(path: str | os.PathLike[str], action):
    """Open a bag with rosbags and run ``action(reader, bag)``; errors as one DataError."""
    any_reader, stores, get_typestore = _import_rosbags()
    bag = Path(path)
    if not bag.exists():
        raise DataError(f"{bag}: no such bag (file or directory)")
    try:
        # ROS 2 bags written without embedded message definitions need a
        # type store; WrenchStamped is the same in every distribution.
        reader = any_reader([bag], default_typestore=get_typestore(stores.LATEST))
        with reader:
            return action(reader, bag)
    except (DataError, MissingDependencyError):
        raise
    except Exception as exc:  # rosbags, sqlite3, mcap and struct errors alike
        detail = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
        raise DataError(
            f"{bag}: not a readable ROS bag ({type(exc).__name__}{': ' + detail if detail else ''})"
        ) from exc


def wrench_topic(path: str | os.PathLike[str]) -> str:
    """Return the bag's only topic of ``WrenchStamped`` messages.

    Topics of that type without messages do not count.

    Raises
    ------
    DataError
        If the bag cannot be read, or holds no such topic or several (the
        message lists every topic with its type and message count).

    Examples
    --------
    Not run here, as it needs a recorded bag (tests/test_io_bags.py writes
    small ones):

    >>> wrench_topic("recording.mcap")  # doctest: +SKIP
    '/ft_sensor/wrench'
    """
    return _open(path, lambda reader, bag: _pick_topic(reader.topics, bag))


def read_wrench_bag(path: str | os.PathLike[str], topic: str | None = None) -> WrenchRecording:
    """Read the ``WrenchStamped`` messages of one topic from a ROS 1 or ROS 2 bag.

    Parameters
    ----------
    path : str or path-like
        A ROS 2 bag directory (``metadata.yaml`` plus sqlite3 or MCAP
        storage), a single ``.db3`` or ``.mcap`` file, or a ROS 1 ``.bag``.
    topic : str, optional
        The topic, e.g. ``"/ft_sensor/wrench"``; its messages must be
        ``geometry_msgs/msg/WrenchStamped``.  Default: the bag's only topic
        of such messages (:func:`wrench_topic`).

    Returns
    -------
    WrenchRecording
        Times (seconds from the header stamps, sorted stably), forces,
        torques, frame id and topic.

    Raises
    ------
    MissingDependencyError
        If ``rosbags`` is not installed (an :class:`ImportError`).
    DataError
        If the path does not exist or is not a readable bag, the topic is
        not in the bag (the message lists the topics that are), is not
        given and the bag has no wrench topic or several, carries
        another message type, has no messages, or its messages disagree on
        ``frame_id``.

    Examples
    --------
    Not run here, as it needs a recorded bag (tests/test_io_bags.py writes
    small ones):

    >>> rec = read_wrench_bag("recording.mcap", "/ft")  # doctest: +SKIP
    >>> rec.forces.shape  # doctest: +SKIP
    (12000, 3)
    """
    return _open(path, lambda reader, bag: _read_topic(reader, bag, topic))


def _read_topic(reader, bag: Path, topic: str | None) -> WrenchRecording:
    topics = reader.topics
    if topic is None:
        topic = _pick_topic(topics, bag)
    if topic not in topics:
        raise DataError(f"{bag}: no topic {topic!r}; {_describe_topics(topics)}")
    info = topics[topic]
    if info.msgtype not in _WRENCH_TYPES:
        raise DataError(
            f"{bag}: topic {topic!r} carries {info.msgtype or 'messages of several types'}, "
            f"expected {_WRENCH_TYPES[0]}"
        )
    connections = [c for c in reader.connections if c.topic == topic]
    raws: list[bytes] = []
    logged: list[int] = []
    for _con, log_ns, raw in reader.messages(connections=connections):
        raws.append(bytes(raw))
        logged.append(int(log_ns))
    if not raws:
        raise DataError(f"{bag}: topic {topic!r} has no messages")
    msgtype = info.msgtype

    def generic(raw: bytes) -> tuple[int, tuple[float, ...], str]:
        msg = reader.deserialize(raw, msgtype)
        st, f, t = msg.header.stamp, msg.wrench.force, msg.wrench.torque
        ns = int(st.sec) * 1_000_000_000 + int(st.nanosec)
        return ns, (f.x, f.y, f.z, t.x, t.y, t.z), str(msg.header.frame_id)

    stamps, data, frames = _decode_wrenches(raws, reader.is2, generic)
    if len(frames) > 1:
        raise DataError(
            f"{bag}: messages on {topic!r} have different frame ids "
            f"({', '.join(repr(f) for f in sorted(frames))}); a recording needs one sensor frame"
        )
    source = "header"
    ns = stamps
    if not ns.any():
        source = "log"
        ns = np.array(logged, dtype=np.int64)
    order = np.argsort(ns, kind="stable")
    data = data[order]
    times = ns[order] / 1e9
    return WrenchRecording(
        times=times,
        forces=data[:, :3],
        torques=data[:, 3:],
        frame_id=next(iter(frames)),
        topic=topic,
        time_source=source,
    )


def _decode_wrenches(raws, ros2, generic):
    """Decode serialized WrenchStamped messages: stamps (ns), (n, 6) values, frame ids.

    Messages of equal size share one layout (the frame id is the only
    variable-length field), so each size class is decoded at once with numpy
    from the ROS 2 CDR (little endian) or ROS 1 wire format.  Anything that
    does not fit that layout goes through ``generic`` (the rosbags
    deserializer), which the tests also use as the reference.
    """
    n = len(raws)
    stamps = np.empty(n, dtype=np.int64)
    values = np.empty((n, 6), dtype=np.float64)
    frames: set[str] = set()
    lengths = np.fromiter(map(len, raws), dtype=np.int64, count=n)
    for size in np.unique(lengths):
        idx = np.flatnonzero(lengths == size)
        buf = np.frombuffer(b"".join([raws[i] for i in idx]), dtype=np.uint8)
        block = _decode_block(buf.reshape(idx.size, int(size)), ros2)
        if block is None:
            for i in idx:
                stamps[i], values[i], frame = generic(raws[i])
                frames.add(frame)
        else:
            stamps[idx], values[idx], block_frames = block
            frames |= block_frames
    return stamps, values, frames


def _u32(buf: np.ndarray, at: int) -> np.ndarray:
    return np.ascontiguousarray(buf[:, at : at + 4]).view("<u4").ravel().astype(np.int64)


def _decode_block(buf: np.ndarray, ros2: bool):
    """Decode messages of one size (rows of ``buf``); ``None`` if the layout is unexpected."""
    m, size = buf.shape
    if ros2:
        # 4-byte encapsulation header (0, 1 = CDR little endian, options), then
        # int32 sec, uint32 nanosec, uint32 len (with NUL), chars, pad to 8, 6 doubles;
        # alignment counts from the end of the encapsulation header.
        if size < 16 or (buf[:, 0] != 0).any() or (buf[:, 1] != 1).any():
            return None
        sec = np.ascontiguousarray(buf[:, 4:8]).view("<i4").ravel().astype(np.int64)
        nsec = _u32(buf, 8)
        slen = _u32(buf, 12)
        s = int(slen[0])
        if s < 1 or (slen != s).any():
            return None
        start, stop = 16, 16 + s - 1
        offset = 4 + ((12 + s + 7) // 8) * 8
        if size < offset + 48 or (buf[:, stop] != 0).any():
            return None
    else:
        # uint32 seq, uint32 secs, uint32 nsecs, uint32 len, chars, 6 doubles
        s = size - 16 - 48
        if s < 0 or (_u32(buf, 12) != s).any():
            return None
        sec, nsec = _u32(buf, 4), _u32(buf, 8)
        start, stop = 16, 16 + s
        offset = stop
    vals = np.ascontiguousarray(buf[:, offset : offset + 48]).view("<f8").reshape(m, 6)
    try:
        frames = {row.tobytes().decode("utf-8") for row in np.unique(buf[:, start:stop], axis=0)}
    except UnicodeDecodeError:
        return None
    return sec * 1_000_000_000 + nsec, vals, frames
