"""Play recordings back as a sensor would: one message per sample, on the sample's time.

:func:`timeline` lays episodes (or one recording) end to end on one sensor
clock, a pause of ``episode_gap`` seconds between two episodes; :func:`play`
hands every sample to a publisher at its time, in real time or
``rate_factor`` times faster.  The stamps keep the recording's spacing
whatever the speed (a node sees the sensor clock it would see live); only
the wall-clock pace changes.  Nothing here needs DDS: ``publish`` is any
callable (``mtshapelets ros2-play`` passes
:meth:`mtshapelets.ros2.dds.WrenchPublisher.publish`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["PlayStats", "Timeline", "play", "timeline"]

#: a sleep shorter than this is not worth it: the sample goes out now
_MIN_SLEEP_S = 2e-4


@dataclass(frozen=True)
class Timeline:
    """Samples on one sensor clock.

    Attributes
    ----------
    times : ndarray of shape (n,)
        Seconds after the first sample.
    wrench : ndarray of shape (n, 6)
        ``fx fy fz tx ty tz`` of each sample.
    starts : tuple of int
        Index of the first sample of each episode.
    """

    times: np.ndarray
    wrench: np.ndarray
    starts: tuple[int, ...]

    @property
    def n_samples(self) -> int:
        """Number of samples."""
        return int(self.times.shape[0])


def timeline(
    episodes: Sequence[tuple[np.ndarray, np.ndarray]], episode_gap: float = 10.0
) -> Timeline:
    """Lay episodes ``(times (n,), values (n, 3 or 6))`` end to end on one clock.

    Each episode keeps its own spacing; the next begins ``episode_gap``
    seconds after the last sample of the one before (a sensor that stops,
    then comes back: longer than a node's ``max_gap``, it resets the
    detector, so each episode is detected on its own, as ``detect`` does).
    3-D values are forces; their torques are published as zeros.

    Examples
    --------
    >>> import numpy as np
    >>> ep = (np.array([0.0, 0.04, 0.08]), np.ones((3, 3)))
    >>> tl = timeline([ep, ep], episode_gap=10.0)
    >>> tl.times.tolist(), tl.starts, tl.wrench.shape
    ([0.0, 0.04, 0.08, 10.08, 10.12, 10.16], (0, 3), (6, 6))
    """
    if not (episode_gap >= 0 and np.isfinite(episode_gap)):
        raise ValueError(f"episode_gap must be a finite number of seconds >= 0, got {episode_gap}")
    times, rows, starts = [], [], []
    offset, n = 0.0, 0
    for k, (t, x) in enumerate(episodes):
        t = np.asarray(t, dtype=np.float64)
        x = np.asarray(x, dtype=np.float64)
        if t.ndim != 1 or x.ndim != 2 or x.shape[0] != t.shape[0] or x.shape[1] not in (3, 6):
            raise ValueError(
                f"episode {k}: expected times (n,) and values (n, 3) or (n, 6), "
                f"got {t.shape} and {x.shape}"
            )
        if t.shape[0] == 0:
            continue
        if x.shape[1] == 3:
            x = np.hstack([x, np.zeros_like(x)])
        rel = t - t[0] + offset
        times.append(rel)
        rows.append(x)
        starts.append(n)
        n += t.shape[0]
        offset = float(rel.max()) + episode_gap
    if not times:
        return Timeline(np.zeros(0), np.zeros((0, 6)), ())
    return Timeline(np.concatenate(times), np.concatenate(rows), tuple(starts))


@dataclass(frozen=True)
class PlayStats:
    """What :func:`play` did.

    Attributes
    ----------
    n_published : int
        Samples handed to ``publish``.
    wall_s : float
        Seconds from the first to the last.
    max_lag_s : float
        Furthest behind its schedule a sample went out (the publisher could
        not keep the pace where this grows).
    """

    n_published: int
    wall_s: float
    max_lag_s: float


def play(
    tl: Timeline,
    publish: Callable[[int, np.ndarray], None],
    *,
    rate_factor: float = 1.0,
    stamp0_ns: int | None = None,
    stop: Callable[[], bool] | None = None,
    clock: Callable[[], float] = time.monotonic,
    sleep: Callable[[float], None] = time.sleep,
) -> PlayStats:
    """Call ``publish(stamp_ns, wrench)`` for every sample at its time.

    Sample ``i`` goes out ``tl.times[i] / rate_factor`` seconds after the
    first (never before an earlier one) and is stamped ``stamp0_ns +
    tl.times[i]`` in integer nanoseconds (``stamp0_ns`` default: the wall
    clock now, as a live sensor's stamps are).

    Parameters
    ----------
    tl : Timeline
    publish : callable
        ``publish(stamp_ns, wrench (6,))``.
    rate_factor : float
        1 plays in real time, 10 ten times faster.
    stamp0_ns : int, optional
        Stamp of the first sample, nanoseconds since 1970.
    stop : callable, optional
        Polled before each sample; playing ends when it returns true.
    clock, sleep : callable
        The pace keeper (tests pass a fake one).

    Examples
    --------
    >>> import numpy as np
    >>> tl = timeline([(np.arange(3) * 0.5, np.zeros((3, 3)))])
    >>> sent = []
    >>> now = [0.0]
    >>> stats = play(tl, lambda t, w: sent.append((t, now[0])), rate_factor=2.0,
    ...              stamp0_ns=10**11, clock=lambda: now[0],
    ...              sleep=lambda s: now.__setitem__(0, now[0] + s))
    >>> sent, stats.n_published
    ([(100000000000, 0.0), (100500000000, 0.25), (101000000000, 0.5)], 3)
    """
    if not rate_factor > 0:
        raise ValueError(f"rate_factor must be > 0, got {rate_factor}")
    base = time.time_ns() if stamp0_ns is None else int(stamp0_ns)
    due = (np.maximum.accumulate(tl.times) / rate_factor if tl.n_samples else tl.times).tolist()
    stamps = (base + np.rint(tl.times * 1e9).astype(np.int64)).tolist()
    start = clock()
    max_lag = 0.0
    n = 0
    for i in range(tl.n_samples):
        if stop is not None and stop():
            break
        wait = start + due[i] - clock()
        if wait > _MIN_SLEEP_S:
            sleep(wait)
        else:
            max_lag = max(max_lag, -wait)
        publish(stamps[i], tl.wrench[i])
        n += 1
    return PlayStats(n, clock() - start, max_lag)
