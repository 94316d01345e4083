"""``mtshapelets ros2``: a ROS 2 node that detects contact events live.

Subscribes to ``geometry_msgs/msg/WrenchStamped`` on ``--topic`` over DDS
(Cyclone DDS, ``pip install 'mtshapelets[ros2]'``; no ROS installation
needed), feeds the force (a 3-D model) or the whole wrench (a 6-D model) to
the streaming detector on the header stamps -- the sensor clock, with the
gap handling of ``mtshapelets stream --clock sensor`` -- and publishes every
event the moment it is confirmed on ``--events`` as a
``std_msgs/msg/String`` holding the JSON line ``stream`` prints; the same
lines go to stdout.  Besides events (``docs/formats.md``):

* a gap longer than ``--max-gap`` (a publisher that stopped and came back)
  resets the detector: ``{"gap": true, ...}``, as ``stream`` prints it;
* a clock that goes back by more than ``--max-gap`` (a publisher restarted
  on older stamps, a replay started again) ends the series and starts a
  new one: ``{"reset": true, "reason": "clock", "last_s": .., "back_s": ..}``,
  after which ``index`` and ``time_s`` count from the next sample.

Messages lost on the way (best effort) are filled in like short gaps; a
repeated or out-of-order stamp skips its message; both are noted on stderr
(at most a few lines a second).  A publisher of another type on the topic
is refused (DDS never delivers its messages) with a line on stderr.
SIGINT or SIGTERM ends the node: the messages already received are fed, the
events among the last samples (decided only at the end of a series) are
published, and it exits with status 0.

The domain is ``--domain``, else ``ROS_DOMAIN_ID``, else 0; Cyclone reads
its configuration from ``CYCLONEDDS_URI`` as usual.  The subscription is
best effort (it matches best-effort and reliable publishers); the events
are reliable and transient-local (the last 1000 lines kept for subscribers
that join late).  Choices and measurements: ``docs/decisions/ros2-node.md``.
"""

from __future__ import annotations

import argparse
import gc
import signal
import sys
import threading
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from mtshapelets.cli._online import (
    Printer,
    TimedFeed,
    add_max_gap_argument,
    add_rate_argument,
    count_cap_note,
    model_rate,
    wrench_columns,
)
from mtshapelets.cli._params import positive_int

HELP = "ROS 2 node: detect events live on a WrenchStamped topic, publish them as JSON lines"

#: Most messages fed to the detector in one update (docs/decisions/ros2-node.md).
DEFAULT_BLOCK = 64
#: Messages whose stamps are compared with the model's rate, once.
_RATE_WATCH = 50
#: Seconds between two looks at the publishers of the topic.
_HOUSEKEEPING_S = 0.5
#: After SIGINT/SIGTERM, the longest time spent feeding what has queued up.
_DRAIN_S = 2.0
_PROG = "mtshapelets ros2"


def add_common_arguments(parser: argparse.ArgumentParser, topic_help: str) -> None:
    """Add ``--topic`` and ``--domain`` (shared with ``ros2-play``)."""
    parser.add_argument("--topic", required=True, metavar="T", help=topic_help)
    parser.add_argument(
        "--domain",
        type=int,
        metavar="N",
        help="DDS domain id, 0-232 (default: $ROS_DOMAIN_ID, else 0)",
    )


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``ros2``."""
    parser.add_argument("model", metavar="MODEL.json", help="fitted model (mtshapelets fit)")
    add_common_arguments(parser, "ROS 2 topic of the geometry_msgs/msg/WrenchStamped messages")
    parser.add_argument(
        "--events",
        default="/contact_events",
        metavar="T",
        help="ROS 2 topic the events are published on, as std_msgs/msg/String JSON lines "
        "(default: %(default)s)",
    )
    add_rate_argument(parser)
    add_max_gap_argument(parser)
    parser.add_argument(
        "--block",
        type=positive_int,
        default=DEFAULT_BLOCK,
        metavar="N",
        help="most messages fed to the detector at once when they queue up "
        "(default: %(default)s; 1 feeds them one by one)",
    )


class _Notes:
    """stderr notes, per kind at most ``burst`` at once and then one a second; the rest counted.

    The kind is ``"skipped"`` for a sample skipped for its time (the
    detector's note ends so), ``"missing"`` for lost samples, ``"gap"`` for
    a gap, else ``"other"``: a flood of one kind never hides another.
    """

    def __init__(self, err: Callable[[str], None], burst: int = 5, per_s: float = 1.0) -> None:
        self.err = err
        self.burst = burst
        self.per_s = per_s
        self._buckets: dict[str, list[float]] = {}  # kind -> [tokens, last time, held]

    @property
    def held(self) -> int:
        """Notes not shown since the last one shown, over all kinds."""
        return int(sum(b[2] for b in self._buckets.values()))

    @staticmethod
    def _kind(text: str) -> str:
        if text.endswith("sample skipped"):
            return "skipped"
        if text.endswith("filled in"):
            return "missing"
        return "gap" if text.endswith("detector reset") else "other"

    def __call__(self, text: str) -> None:
        now = time.monotonic()
        b = self._buckets.setdefault(self._kind(text), [float(self.burst), now, 0])
        b[0] = min(self.burst, b[0] + (now - b[1]) * self.per_s)
        b[1] = now
        if b[0] < 1:
            b[2] += 1
            return
        b[0] -= 1
        if b[2]:
            self.err(f"{_PROG}: ({int(b[2])} notes like this one not shown)")
        b[2] = 0
        self.err(f"{_PROG}: {text}")


class _Node:
    """The detector on the sensor clock, fed with batches of messages."""

    def __init__(self, feed: TimedFeed, columns: slice, topic: str, notes: _Notes) -> None:
        self.feed = feed
        self.columns = columns
        self.topic = topic
        self.notes = notes
        self.rate = float(feed.stream.rate)
        self.max_gap = float(feed.stream.max_gap)
        self.origin: int | None = None  # stamp (ns) that times count from
        self.t_last: float | None = None  # latest time fed
        self.messages = 0
        self.missing = 0
        self.resets = 0
        self._first: list[float] | None = []  # the first stamps, to compare their rate

    def take(self, stamps: np.ndarray, wrench: np.ndarray) -> None:
        """Feed one batch (stamps in ns); a clock going back over max_gap starts a new series."""
        self.messages += stamps.shape[0]
        if self.origin is None:
            self.origin = int(stamps[0])
        if stamps.shape[0] == 1:  # the common case of a node that keeps up
            self._take_one((int(stamps[0]) - self.origin) * 1e-9, wrench[0, self.columns])
            return
        # seconds after the first stamp: exact to the nanosecond (epoch seconds in a
        # float are not: 2e-7 s apart)
        times = (stamps - self.origin) * 1e-9
        values = np.ascontiguousarray(wrench[:, self.columns])
        while times.shape[0]:
            prev = times[0] if self.t_last is None else self.t_last
            running = np.maximum.accumulate(np.r_[prev, times])
            back = np.flatnonzero(running[:-1] - times > self.max_gap)
            cut = int(back[0]) if back.shape[0] else times.shape[0]
            if cut:
                self._feed(times[:cut], values[:cut])
            if cut == times.shape[0]:
                return
            self._reset(float(times[cut]))
            times, values = times[cut:], values[cut:]

    def _take_one(self, t: float, row: np.ndarray) -> None:
        """:meth:`take` of one message, without arrays."""
        last = self.t_last
        if last is not None and last - t > self.max_gap:
            self._reset(t)
            last = None
        elif last is not None and 1.5 <= (t - last) * self.rate and t - last <= self.max_gap:
            self._missing(round((t - last) * self.rate) - 1, t)
        if self._first is not None:
            self._watch_rate(np.array([t]))
        self.feed.feed(row, t, self.topic)  # the detector's one-sample path
        self.t_last = t if last is None or t > last else last

    def _feed(self, times: np.ndarray, values: np.ndarray) -> None:
        self._note_missing(times)
        if self._first is not None:
            self._watch_rate(times)
        self.feed.feed(values, times, self.topic)
        top = float(times.max())
        self.t_last = top if self.t_last is None else max(self.t_last, top)

    def _missing(self, n: int, t: float) -> None:
        self.missing += n
        at = t - (self.feed.t0 if self.feed.t0 is not None else t)
        self.notes(f"{self.topic}: {n} sample(s) missing (at {at:.3f} s): filled in")

    def _note_missing(self, times: np.ndarray) -> None:
        """Count (and note) the grid samples lost between consecutive messages."""
        seq = times if self.t_last is None else np.r_[self.t_last, times]
        dt = seq[1:] - np.maximum.accumulate(seq)[:-1]  # after the latest so far
        ok = (dt > 0) & (dt <= self.max_gap)
        lost = np.where(ok, np.rint(dt * self.rate) - 1, 0).clip(min=0)
        n = int(lost.sum())
        if n:
            self._missing(n, float(seq[int(np.flatnonzero(lost)[0]) + 1]))

    def _watch_rate(self, times: np.ndarray) -> None:
        """Say once when messages come faster than the model's grid (most are skipped)."""
        assert self._first is not None
        self._first.extend(times.tolist())
        if len(self._first) < _RATE_WATCH:
            return
        dt = float(np.median(np.diff(self._first)))
        self._first = None
        if 0 < dt < 0.5 / self.rate:
            self.notes(
                f"{self.topic}: messages come at about {1 / dt:.0f} Hz, faster than the "
                f"model's grid of {self.rate:g} Hz: one per grid period is used, the others "
                "are skipped (resample the sensor, or give --rate for a model fitted at its rate)"
            )

    def _reset(self, t: float) -> None:
        """End the series (its last events published) and start a new one at stamp ``t``."""
        last = self.t_last
        assert last is not None and self.feed.t0 is not None
        last_s = last - self.feed.t0
        self.feed.finish()
        self.feed.printer.reset("clock", last_s, last - t)
        self.notes(
            f"{self.topic}: the clock went back {last - t:.3f} s (after {last_s:.3f} s): "
            "a new series starts, index and time_s count from its first sample"
        )
        self.resets += 1
        self.t_last = None

    def summary(self) -> str:
        """One line: what came and what the node did."""
        f = self.feed
        return (
            f"{_PROG}: {self.topic}: {self.messages} messages, {self.missing} missing samples "
            f"filled in, {f.skipped} skipped, {f.n_gap_lines} gaps, {self.resets} resets, "
            f"{f.printer.count} events"
        )


def install_stop() -> tuple[threading.Event, Callable[[], None]]:
    """SIGINT/SIGTERM set an event (in the main thread); return it and the undo."""
    stop = threading.Event()
    if threading.current_thread() is not threading.main_thread():
        return stop, lambda: None
    old = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}

    def handler(signum: int, frame: Any) -> None:
        stop.set()

    for s in old:
        signal.signal(s, handler)

    def undo() -> None:
        for s, h in old.items():
            signal.signal(s, h)

    return stop, undo


def _publisher(pub: Any, notes: _Notes) -> Callable[[str], None]:
    """``pub.publish``, noting a failure on stderr instead of raising (stdout still gets it)."""

    def publish(text: str) -> None:
        try:
            pub.publish(text)
        except Exception as exc:  # a DDS error must not lose the stdout line
            notes(f"{pub.topic}: publishing failed ({type(exc).__name__}: {exc})")

    return publish


def _housekeeping(sub: Any, state: dict[str, int], notes: _Notes) -> None:
    """Refuse publishers of another type; say when the number of publishers changes."""
    from mtshapelets.ros2.dds import describe_type
    from mtshapelets.ros2.names import WRENCH_STAMPED

    for type_name in sub.foreign_publishers():
        notes(
            f"refused a publisher of {describe_type(type_name)} on {sub.topic}: this node "
            f"reads {WRENCH_STAMPED}; its messages are ignored"
        )
    n = sub.n_publishers()
    if n != state.get("publishers", 0):
        state["publishers"] = n
        notes(f"{sub.topic}: {n} publisher{'s' if n != 1 else ''}")


def _loop(sub: Any, node: _Node, block: int, stop: threading.Event) -> None:
    """Take and feed messages until ``stop``; then what is left; then end the series."""
    state: dict[str, int] = {}
    next_look = 0.0
    while not stop.is_set():
        if sub.wait(0.1):
            times, wrench = sub.take(block)
            if times.shape[0]:
                node.take(times, wrench)
        now = time.monotonic()
        if now >= next_look:
            _housekeeping(sub, state, node.notes)
            next_look = now + _HOUSEKEEPING_S
    end = time.monotonic() + _DRAIN_S
    while time.monotonic() < end:  # what arrived before the signal is not lost
        times, wrench = sub.take(block)
        if not times.shape[0]:
            break
        node.take(times, wrench)
    node.feed.finish()


def check_names(args: argparse.Namespace) -> int:
    """Validate the topics and the domain before anything is loaded; return the domain."""
    from mtshapelets.ros2.names import dds_topic, domain_id

    names = {}
    for flag, name in (("--topic", args.topic), ("--events", getattr(args, "events", None))):
        if name is not None:
            try:
                names[flag] = dds_topic(name)
            except ValueError as exc:
                raise ValueError(f"{flag}: {exc}") from None
    if names.get("--events") == names["--topic"]:
        raise ValueError(
            f"--events {args.events} is the --topic: the events need a topic of their own"
        )
    return domain_id(args.domain)


def require_cyclonedds(command: str) -> None:
    """Raise the one-line error that says how to get Cyclone DDS, if it is missing."""
    from mtshapelets.ros2.names import have_cyclonedds

    if not have_cyclonedds():
        from mtshapelets.io.bags import MissingDependencyError

        raise MissingDependencyError(
            f"{command} needs the optional 'cyclonedds' package: pip install 'mtshapelets[ros2]'"
        )


def run(args: argparse.Namespace) -> int:
    """Run the node until SIGINT or SIGTERM."""
    domain = check_names(args)
    require_cyclonedds("mtshapelets ros2")
    from mtshapelets import ShapeletEventDetector, StreamingDetector
    from mtshapelets.ros2.dds import LinePublisher, Session, WrenchSubscription

    det = ShapeletEventDetector.load(args.model)
    columns = wrench_columns(det.n_dims_, "a WrenchStamped")
    rate = model_rate(det, args.rate)
    stream = StreamingDetector.from_model(det, rate=rate, max_gap=args.max_gap)
    notes = _Notes(lambda text: sys.stderr.write(text + "\n"))
    note = count_cap_note(det)
    if note is not None:
        sys.stderr.write(note + "\n")

    session = Session(domain)
    sub = WrenchSubscription(session, args.topic)
    pub = LinePublisher(session, args.events)
    printer = Printer(sys.stdout, rate, publish=_publisher(pub, notes))
    feed = TimedFeed(stream, printer, notes)
    node = _Node(feed, columns, args.topic, notes)
    what = "force" if det.n_dims_ == 3 else "wrench"
    banner = (
        f"{_PROG}: {args.topic} ({sub.dds_topic}, domain {domain}) -> {args.events}: "
        f"{det.n_dims_}-D model ({what}) of {len(stream.shapelets)} shapelets at {rate:g} Hz, "
        f"max gap {stream.max_gap:g} s\n"
    )
    stop, undo = install_stop()  # before the banner: who waits for it may signal at once
    try:
        sys.stderr.write(banner)
        sys.stderr.flush()
        # what the setup made (numba, the model, DDS) is never scanned by the garbage
        # collector again: no long collection pauses between a sample and its event
        gc.collect()
        gc.freeze()
        _loop(sub, node, args.block, stop)
    finally:
        undo()
    if not pub.flush(1.0):
        notes(f"{args.events}: not every subscriber acknowledged the last lines within 1 s")
    sys.stderr.write(node.summary() + "\n")
    return 0
