"""``mtshapelets ros2-play``: publish a recording on a ROS 2 topic as a sensor would.

Reads a ``db.csv`` episode set or a ROS bag (``--bag-topic``: its wrench
topic, default the only one) and publishes every sample as a
``geometry_msgs/msg/WrenchStamped`` on ``--topic``, one message per sample
at the sample's time: in real time, or ``--rate-factor`` times faster.  The
header stamps are the wall clock at the start plus the recording's times,
so their spacing is the recording's at any speed; the episodes of a
``db.csv`` follow each other ``--episode-gap`` seconds apart on that clock
(and ``gap / rate-factor`` seconds apart on the wall clock), longer than a
node's ``--max-gap``, so a node resets between two episodes and finds the
events ``detect`` finds in each.  A 3-D data set is published as forces
(torques 0), a 6-D one as ``fx fy fz tx ty tz``.

QoS best effort, as sensor drivers publish.  Before the first message the
player waits up to ``--wait`` seconds for a subscriber (best-effort
messages sent before anyone listens are lost).  SIGINT or SIGTERM stops
it (status 0).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from mtshapelets.cli._params import nonnegative_float, positive_float
from mtshapelets.cli.cmd_ros2 import (
    add_common_arguments,
    check_names,
    install_stop,
    require_cyclonedds,
)

HELP = "publish a db.csv episode set or a ROS bag on a ROS 2 topic as a sensor would"

_BAG_SUFFIXES = (".bag", ".db3", ".mcap")
#: After the first subscriber matched: time for it to discover this publisher too.
_SETTLE_S = 0.5
_PROG = "mtshapelets ros2-play"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the arguments of ``ros2-play``."""
    parser.add_argument(
        "data", metavar="DATA", help="a db.csv file, or a ROS bag (.bag, .db3, .mcap, a folder)"
    )
    add_common_arguments(parser, "ROS 2 topic to publish the WrenchStamped messages on")
    parser.add_argument(
        "--rate-factor",
        type=positive_float,
        default=1.0,
        metavar="F",
        help="play F times faster than real time (default: %(default)g)",
    )
    parser.add_argument(
        "--episode-gap",
        type=nonnegative_float,
        default=10.0,
        metavar="S",
        help="seconds of sensor clock between two episodes of a db.csv (default: %(default)g)",
    )
    parser.add_argument(
        "--bag-topic",
        metavar="T",
        help="the bag's wrench topic (default: its only WrenchStamped topic)",
    )
    parser.add_argument(
        "--frame-id", default="", metavar="ID", help="header.frame_id of the messages"
    )
    parser.add_argument(
        "--wait",
        type=nonnegative_float,
        default=10.0,
        metavar="S",
        help="wait up to S seconds for a subscriber before publishing (default: %(default)g)",
    )


def _is_bag(path: Path) -> bool:
    return path.is_dir() or path.suffix.lower() in _BAG_SUFFIXES


def load_episodes(
    path: str, bag_topic: str | None
) -> tuple[list[tuple[np.ndarray, np.ndarray]], str]:
    """Return the episodes ``(times, values)`` of DATA and a description of them."""
    p = Path(path)
    if _is_bag(p):
        from mtshapelets.io import read_wrench_bag, wrench_topic

        topic = wrench_topic(p) if bag_topic is None else bag_topic
        rec = read_wrench_bag(p, topic)
        return [(rec.times, rec.wrench)], f"{p} {topic}: {rec.n_samples} messages"
    if bag_topic is not None:
        raise ValueError("--bag-topic needs a bag (.bag, .db3, .mcap or a bag folder)")
    from mtshapelets.cli._common import load_dataset

    ds = load_dataset(path)
    dims = len(ds.dim_names)
    if dims not in (3, 6):
        raise ValueError(
            f"{p} has {dims} dimensions; a WrenchStamped carries 3 (force) or 6 (wrench)"
        )
    episodes = list(zip(ds.times, ds.series, strict=True))
    return episodes, f"{p}: {len(episodes)} episodes, {sum(len(t) for t, _ in episodes)} samples"


def _warn_unordered(episodes: list[tuple[np.ndarray, np.ndarray]]) -> None:
    for k, (t, _) in enumerate(episodes):
        bad = np.flatnonzero(np.diff(np.asarray(t, dtype=np.float64)) <= 0)
        if bad.shape[0]:
            sys.stderr.write(
                f"{_PROG}: episode {k}: times do not increase at sample {int(bad[0]) + 1} "
                f"({bad.shape[0]} places): published as they are (a node skips such messages)\n"
            )


def _wait_for_subscriber(pub: Any, topic: str, wait_s: float) -> None:
    if wait_s <= 0:
        return
    if pub.wait_for_subscribers(1, wait_s):
        time.sleep(_SETTLE_S)
    else:
        sys.stderr.write(f"{_PROG}: no subscriber on {topic} after {wait_s:g} s: publishing\n")


def run(args: argparse.Namespace) -> int:
    """Publish DATA on the topic; return 0 when done or stopped."""
    domain = check_names(args)
    require_cyclonedds(_PROG)
    from mtshapelets.ros2.dds import Session, WrenchPublisher
    from mtshapelets.ros2.player import play, timeline

    episodes, what = load_episodes(args.data, args.bag_topic)
    _warn_unordered(episodes)
    tl = timeline(episodes, args.episode_gap)
    session = Session(domain)
    pub = WrenchPublisher(session, args.topic, args.frame_id)
    span = float(tl.times.max()) if tl.n_samples else 0.0
    sys.stderr.write(
        f"{_PROG}: {what} ({span:.1f} s of sensor clock) -> {args.topic} "
        f"(domain {domain}) at {args.rate_factor:g}x\n"
    )
    sys.stderr.flush()
    stop, undo = install_stop()
    try:
        _wait_for_subscriber(pub, args.topic, 0.0 if stop.is_set() else args.wait)
        stats = play(tl, pub.publish, rate_factor=args.rate_factor, stop=stop.is_set)
    finally:
        undo()
    sys.stderr.write(
        f"{_PROG}: published {stats.n_published} of {tl.n_samples} messages in "
        f"{stats.wall_s:.2f} s (at most {stats.max_lag_s * 1e3:.1f} ms behind)\n"
    )
    return 0
