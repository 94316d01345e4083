"""Cyclone DDS readers and writers for ROS 2 topics, with the QoS the node uses.

* :class:`WrenchSubscription` -- the sensor topic: QoS best effort (it
  matches best-effort and reliable publishers alike), volatile, a deep
  history (:data:`SENSOR_DEPTH` messages) so a node that falls behind for a
  moment loses nothing; messages come out as arrays of stamps and wrenches.
  Publishers of another type on the topic are found through DDS discovery
  (:meth:`WrenchSubscription.foreign_publishers`).
* :class:`LinePublisher` -- ``std_msgs/msg/String`` lines: reliable and
  transient-local with the last :data:`LINE_DEPTH` lines kept, so a
  subscriber that joins late still gets them.
* :class:`WrenchPublisher` and :class:`LineSubscription` -- the other ends
  (``ros2-play``, tests, benchmarks).

Writers send plain CDR (XCDR1), as ROS 2 does; readers accept XCDR1 and
XCDR2.  Everything lives on a :class:`Session` (one domain participant).
Needs ``cyclonedds`` (``pip install 'mtshapelets[ros2]'``), imported when
this module is.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Iterator
from typing import Any

import numpy as np

from mtshapelets.errors import MtsError
from mtshapelets.ros2 import messages
from mtshapelets.ros2.names import WRENCH_STAMPED, dds_topic, dds_type, ros_type

try:
    from cyclonedds.builtin import BuiltinDataReader, BuiltinTopicDcpsPublication
    from cyclonedds.core import (
        DDSException,
        InstanceState,
        Policy,
        Qos,
        ReadCondition,
        SampleState,
        ViewState,
        WaitSet,
    )
    from cyclonedds.domain import Domain, DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration
except ImportError:  # the ros2 extra is not installed: this imports, a Session says so
    DDSException = None

__all__ = [
    "LINE_DEPTH",
    "SENSOR_DEPTH",
    "DDSError",
    "LinePublisher",
    "LineSubscription",
    "Session",
    "WrenchPublisher",
    "WrenchSubscription",
]

#: Messages the sensor reader holds before the oldest is dropped (5 s at 2 kHz).
SENSOR_DEPTH = 10_000
#: Lines the event writer keeps for subscribers that join late.
LINE_DEPTH = 1_000


def _xcdr1() -> Any:
    """Writers send plain CDR (XCDR1), as ROS 2 does."""
    return Policy.DataRepresentation(use_cdrv0_representation=True)


def _xcdr_any() -> Any:
    """Readers take XCDR1 and XCDR2."""
    return Policy.DataRepresentation(use_cdrv0_representation=True, use_xcdrv2_representation=True)


class DDSError(MtsError, RuntimeError):
    """Cyclone DDS refused to create a participant, topic, reader or writer."""


def _why(exc: DDSException) -> str:
    """Return the code and text of a Cyclone error, without where the binding met it."""
    return str(exc).split(". Occurred", 1)[0]


class Session:
    """One DDS domain participant, on a domain id and an optional Cyclone configuration.

    Parameters
    ----------
    domain : int
        The domain id (:func:`mtshapelets.ros2.names.domain_id`).
    config : str, optional
        Cyclone DDS configuration XML (e.g.
        :func:`mtshapelets.ros2.names.loopback_config`); default: Cyclone's
        own (``CYCLONEDDS_URI``, else every interface with multicast).

    Notes
    -----
    The DDS entities are deleted with the last reference to them (and at
    exit); a process keeps one session.

    Examples
    --------
    Not run here: it needs the ``ros2`` extra (cyclonedds), and a doctest
    must not open a DDS participant (tests/test_ros2_*.py do, on loopback).

    >>> from mtshapelets.ros2 import loopback_config
    >>> Session(119, loopback_config()).domain  # doctest: +SKIP
    119
    """

    def __init__(self, domain: int, config: str | None = None) -> None:
        if DDSException is None:
            raise ImportError(
                "talking DDS needs the optional 'cyclonedds' package: "
                "pip install 'mtshapelets[ros2]'"
            )
        self.domain = int(domain)
        try:
            # a Domain made first carries the configuration; it must outlive the participant
            self._domain = None if config is None else Domain(self.domain, config)
            self.participant = DomainParticipant(self.domain)
        except DDSException as exc:
            raise DDSError(
                f"Cyclone DDS could not join domain {self.domain} ({_why(exc)}); "
                "check the configuration in CYCLONEDDS_URI"
            ) from None


class _Endpoint:
    """A reader or a writer of one ROS 2 topic on a :class:`Session`.

    Parameters
    ----------
    session : Session
    topic : str
        The ROS 2 topic (``/wrench``, ``/contact_events``).
    """

    message = ""  # the name of the message class in mtshapelets.ros2.messages

    def __init__(self, session: Session, topic: str) -> None:
        self.topic = topic
        self.dds_topic = dds_topic(topic)
        self._dp = session.participant
        with self._errors("topic"):
            self._topic = Topic(self._dp, self.dds_topic, getattr(messages, self.message))

    @contextlib.contextmanager
    def _errors(self, what: str) -> Iterator[None]:
        try:
            yield
        except DDSException as exc:
            msg = f"Cyclone DDS could not create the {what} of {self.topic} ({_why(exc)})"
            raise DDSError(msg) from None

    def _make_reader(self, *policies: Any) -> DataReader:
        """Create the reader, and a waitset that wakes when it has data."""
        with self._errors("reader"):
            reader = DataReader(self._dp, self._topic, qos=Qos(*policies, _xcdr_any()))
            self._waitset = WaitSet(self._dp)
            any_sample = SampleState.Any | ViewState.Any | InstanceState.Any
            self._waitset.attach(ReadCondition(reader, any_sample))
        return reader

    def _make_writer(self, *policies: Any) -> DataWriter:
        with self._errors("writer"):
            return DataWriter(self._dp, self._topic, qos=Qos(*policies, _xcdr1()))

    def wait(self, timeout_s: float) -> bool:
        """Block until messages are there or ``timeout_s`` passed; return whether any are."""
        return self._waitset.wait(duration(seconds=timeout_s)) > 0


class WrenchSubscription(_Endpoint):
    """Read ``geometry_msgs/msg/WrenchStamped`` from a ROS 2 topic.

    ``depth``: the messages held until taken (best effort, keep last).
    """

    message = "WrenchStamped"

    def __init__(self, session: Session, topic: str, depth: int = SENSOR_DEPTH) -> None:
        super().__init__(session, topic)
        self._reader = self._make_reader(
            Policy.Reliability.BestEffort,
            Policy.Durability.Volatile,
            Policy.History.KeepLast(int(depth)),
        )
        self._publications = BuiltinDataReader(self._dp, BuiltinTopicDcpsPublication)
        self._foreign: set[Any] = set()

    def take(self, max_n: int) -> tuple[np.ndarray, np.ndarray]:
        """Take up to ``max_n`` messages: their stamps and their wrenches.

        Returns
        -------
        stamps : ndarray of int64, shape (n,)
            Header stamps in nanoseconds since 1970 (exact).  A message
            stamped 0 (a driver that does not stamp) gets the time it was
            written, the DDS source timestamp.
        wrench : ndarray of float64, shape (n, 6)
            ``fx fy fz tx ty tz``.
        """
        samples = self._reader.take(N=int(max_n))
        stamps: list[int] = []
        rows: list[tuple[float, ...]] = []
        for m in samples:
            info = m.sample_info
            if not info.valid_data:
                continue  # a writer went away, not a message
            s = m.header.stamp
            ns = s.sec * 1_000_000_000 + s.nanosec
            f, q = m.wrench.force, m.wrench.torque
            stamps.append(ns if ns else info.source_timestamp)
            rows.append((f.x, f.y, f.z, q.x, q.y, q.z))
        wrench = np.array(rows, dtype=np.float64).reshape(-1, 6)
        return np.array(stamps, dtype=np.int64), wrench

    def n_publishers(self) -> int:
        """Return the number of matched publishers of the topic now."""
        return int(self._reader.get_subscription_matched_status().current_count)

    def foreign_publishers(self) -> list[str]:
        """Return the types of publishers on the topic with another type, each once.

        DDS never matches them with this reader; their messages are not read.
        """
        out = []
        for ep in self._publications.take(N=256):
            if not ep.sample_info.valid_data or ep.topic_name != self.dds_topic:
                continue
            if ep.type_name != dds_type(WRENCH_STAMPED) and ep.key not in self._foreign:
                self._foreign.add(ep.key)
                out.append(ep.type_name)
        return out


class LinePublisher(_Endpoint):
    """Publish text lines as ``std_msgs/msg/String`` (reliable, transient local).

    ``depth``: the last lines kept for subscribers that join late.
    """

    message = "String"

    def __init__(self, session: Session, topic: str, depth: int = LINE_DEPTH) -> None:
        super().__init__(session, topic)
        self._writer = self._make_writer(
            Policy.Reliability.Reliable(duration(seconds=1)),
            Policy.Durability.TransientLocal,
            Policy.History.KeepLast(int(depth)),
        )

    def publish(self, text: str) -> None:
        """Publish one line."""
        self._writer.write(messages.String(text))

    def flush(self, timeout_s: float = 1.0) -> bool:
        """Wait until reliable subscribers acknowledged every line; ``False`` on timeout."""
        return bool(self._writer.wait_for_acks(duration(seconds=timeout_s)))


class WrenchPublisher(_Endpoint):
    """Publish ``geometry_msgs/msg/WrenchStamped`` as a sensor does (best effort).

    ``frame_id``: the ``header.frame_id`` of every message.
    """

    message = "WrenchStamped"

    def __init__(self, session: Session, topic: str, frame_id: str = "") -> None:
        super().__init__(session, topic)
        self.frame_id = frame_id
        self._writer = self._make_writer(Policy.Reliability.BestEffort, Policy.History.KeepLast(1))

    def publish(self, t: float | int, wrench: Any) -> None:
        """Publish the wrench ``fx fy fz tx ty tz`` stamped ``t`` (float s, or int ns)."""
        self._writer.write(messages.WrenchStamped.of(t, wrench, self.frame_id))

    def n_subscribers(self) -> int:
        """Return the number of matched subscribers now."""
        return int(self._writer.get_publication_matched_status().current_count)

    def wait_for_subscribers(self, n: int = 1, timeout_s: float = 10.0) -> bool:
        """Wait until ``n`` subscribers matched; return whether they did in time."""
        end = time.monotonic() + timeout_s
        while self.n_subscribers() < n:
            if time.monotonic() >= end:
                return False
            time.sleep(0.02)
        return True


class LineSubscription(_Endpoint):
    """Read ``std_msgs/msg/String`` lines (reliable, transient local: none missed)."""

    message = "String"

    def __init__(self, session: Session, topic: str) -> None:
        super().__init__(session, topic)
        self._reader = self._make_reader(
            Policy.Reliability.Reliable(duration(seconds=1)),
            Policy.Durability.TransientLocal,
            Policy.History.KeepAll,
        )

    def take(self, timeout_s: float = 0.0) -> list[tuple[str, int]]:
        """Return the lines there are, waiting up to ``timeout_s`` for one.

        Each comes with its receive time, ``time.monotonic_ns()`` when taken.
        """
        if timeout_s > 0:
            self.wait(timeout_s)
        got = self._reader.take(N=4096)
        now = time.monotonic_ns()
        return [(m.data, now) for m in got if m.sample_info.valid_data]

    def lines(self, until: float, stop: Any = None) -> Iterator[str]:
        """Yield lines until ``time.monotonic()`` passes ``until`` or ``stop(line)`` is true."""
        while time.monotonic() < until:
            for text, _ in self.take(min(0.1, max(0.0, until - time.monotonic()))):
                yield text
                if stop is not None and stop(text):
                    return


def describe_type(dds: str) -> str:
    """Return a DDS type name with its ROS 2 spelling, for messages.

    Examples
    --------
    >>> describe_type("std_msgs::msg::dds_::String_")
    'std_msgs/msg/String (std_msgs::msg::dds_::String_)'
    """
    ros = ros_type(dds)
    return dds if ros == dds else f"{ros} ({dds})"
