"""Commanded tool trajectories of a stereotypical wiping motion (paper §III-A).

All motions start in a contact-free pose above the table: a minimum-jerk move
down to a hover height, a slow guarded descent into the sponge (the
impedance controller's set-point lies below the table surface, so the
contact force builds up to its set-point), a dwell, the straight-line wipe
(smooth trapezoidal velocity), a dwell, a minimum-jerk release upwards and a
minimum-jerk retreat to the start pose.  Coordinates are the task frame of
:mod:`mtshapelets.simulation.physics` (x along the wipe, z up, table at 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = [
    "Phases",
    "Segment",
    "cruise",
    "hold",
    "minimum_jerk",
    "sample_segments",
    "time_warp",
]

Profile = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class Segment:
    """A piece of trajectory: its duration (s) and a function of local time."""

    duration: float
    profile: Profile
    name: str = ""


@dataclass(frozen=True)
class Phases:
    """Start times (s) of the named segments and the total duration."""

    starts: dict[str, float]
    ends: dict[str, float]
    duration: float


def hold(p: np.ndarray, duration: float, name: str = "") -> Segment:
    """Stay at ``p`` for ``duration`` seconds.

    Examples
    --------
    >>> import numpy as np
    >>> seg = hold(np.array([0.0, 0.0, 0.1]), 1.0)
    >>> pos, vel = seg.profile(np.array([0.0, 0.5]))
    >>> pos[:, 2].tolist(), float(np.abs(vel).max())
    ([0.1, 0.1], 0.0)
    """
    p = np.asarray(p, dtype=np.float64)

    def profile(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return np.broadcast_to(p, (t.size, 3)).copy(), np.zeros((t.size, 3))

    return Segment(float(duration), profile, name)


def minimum_jerk(p0: np.ndarray, p1: np.ndarray, duration: float, name: str = "") -> Segment:
    """Minimum-jerk point-to-point move (zero velocity and acceleration at both ends).

    Examples
    --------
    >>> import numpy as np
    >>> seg = minimum_jerk(np.zeros(3), np.array([1.0, 0.0, 0.0]), 2.0)
    >>> pos, vel = seg.profile(np.array([0.0, 1.0, 2.0]))
    >>> pos[:, 0].round(6).tolist(), vel[:, 0].round(6).tolist()
    ([0.0, 0.5, 1.0], [0.0, 0.9375, 0.0])
    """
    p0 = np.asarray(p0, dtype=np.float64)
    d = np.asarray(p1, dtype=np.float64) - p0
    T = float(duration)

    def profile(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = np.clip(t / T, 0.0, 1.0)[:, None]
        s = tau**3 * (10 - 15 * tau + 6 * tau**2)
        ds = 30 * tau**2 * (1 - tau) ** 2 / T
        return p0 + s * d, ds * d

    return Segment(T, profile, name)


def cruise(p0: np.ndarray, p1: np.ndarray, speed: float, t_acc: float, name: str = "") -> Segment:
    """Straight line at constant ``speed`` with raised-cosine speed-up and slow-down.

    The speed rises from 0 to ``speed`` in ``t_acc`` seconds as
    ``speed * (1 - cos(pi t / t_acc)) / 2`` and falls symmetrically at the
    end; a line too short for that is run at a lower peak speed.

    Examples
    --------
    >>> import numpy as np
    >>> seg = cruise(np.zeros(3), np.array([0.3, 0.0, 0.0]), 0.05, 0.3)
    >>> round(seg.duration, 6)
    6.3
    >>> pos, vel = seg.profile(np.array([0.0, seg.duration / 2, seg.duration]))
    >>> pos[:, 0].round(6).tolist(), vel[:, 0].round(6).tolist()
    ([0.0, 0.15, 0.3], [0.0, 0.05, 0.0])
    """
    p0 = np.asarray(p0, dtype=np.float64)
    d = np.asarray(p1, dtype=np.float64) - p0
    dist = float(np.linalg.norm(d))
    u = d / dist if dist > 0 else np.zeros(3)
    v = float(speed)
    ta = float(t_acc)
    if dist < v * ta:
        v = dist / ta
    tc = dist / v - ta if v > 0 else 0.0
    T = 2 * ta + tc

    def s_of(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        t = np.clip(t, 0.0, T)
        s = np.empty_like(t)
        sv = np.empty_like(t)
        a = t < ta
        s[a] = 0.5 * v * (t[a] - ta / np.pi * np.sin(np.pi * t[a] / ta))
        sv[a] = 0.5 * v * (1 - np.cos(np.pi * t[a] / ta))
        c = (t >= ta) & (t <= ta + tc)
        s[c] = 0.5 * v * ta + v * (t[c] - ta)
        sv[c] = v
        e = t > ta + tc
        r = T - t[e]
        s[e] = dist - 0.5 * v * (r - ta / np.pi * np.sin(np.pi * r / ta))
        sv[e] = 0.5 * v * (1 - np.cos(np.pi * r / ta))
        return s, sv

    def profile(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s, sv = s_of(t)
        return p0 + s[:, None] * u, sv[:, None] * u

    return Segment(T, profile, name)


def time_warp(
    segment: Segment, factor: Callable[[np.ndarray], np.ndarray], step: float = 1e-3
) -> Segment:
    """Run ``segment`` along the same path with its speed multiplied by ``factor``.

    ``factor(tau) > 0`` is a function of the segment's own (nominal) time
    ``tau``: where it is below 1 the motion slows down and takes longer, the
    path stays the same.  Real time is ``t(tau) = integral of 1 / factor``,
    tabulated every ``step`` seconds of nominal time.

    Examples
    --------
    >>> import numpy as np
    >>> seg = cruise(np.zeros(3), np.array([0.3, 0.0, 0.0]), 0.05, 0.3)
    >>> slow = time_warp(seg, lambda tau: np.full_like(tau, 0.5))
    >>> round(slow.duration, 6)
    12.6
    >>> pos, vel = slow.profile(np.array([0.0, slow.duration / 2, slow.duration]))
    >>> pos[:, 0].round(6).tolist(), vel[:, 0].round(6).tolist()
    ([0.0, 0.15, 0.3], [0.0, 0.025, 0.0])
    """
    n = max(2, int(np.ceil(segment.duration / step)) + 1)
    tau = np.linspace(0.0, segment.duration, n)
    f = np.asarray(factor(tau), dtype=np.float64)
    if f.shape != tau.shape or not np.all(np.isfinite(f)) or f.min() <= 0:
        raise ValueError("time_warp: factor must give one finite positive value per time")
    inv = 1.0 / f
    t = np.concatenate([[0.0], np.cumsum(0.5 * (inv[1:] + inv[:-1]) * np.diff(tau))])

    def profile(tq: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tn = np.interp(tq, t, tau)
        pos, vel = segment.profile(tn)
        return pos, vel * np.interp(tn, tau, f)[:, None]

    return Segment(float(t[-1]), profile, segment.name)


def sample_segments(segments: list[Segment], rate: float) -> tuple[np.ndarray, np.ndarray, Phases]:
    """Sample consecutive segments at ``rate`` Hz.

    Returns
    -------
    p, v : ndarray of shape (n, 3)
        Commanded position and velocity at ``t = arange(n) / rate``.
    phases : Phases
        Start and end time of every named segment.

    Examples
    --------
    >>> import numpy as np
    >>> p, v, ph = sample_segments([hold(np.zeros(3), 0.5, "a"), hold(np.ones(3), 0.5, "b")], 10)
    >>> p.shape, ph.starts["b"], ph.duration
    ((11, 3), 0.5, 1.0)
    """
    total = float(sum(s.duration for s in segments))
    n = int(np.floor(total * rate + 1e-9)) + 1
    t = np.arange(n) / rate
    p = np.empty((n, 3))
    v = np.empty((n, 3))
    starts: dict[str, float] = {}
    ends: dict[str, float] = {}
    t0 = 0.0
    for k, seg in enumerate(segments):
        t1 = t0 + seg.duration
        a = int(np.searchsorted(t, t0, side="left"))
        b = n if k == len(segments) - 1 else int(np.searchsorted(t, t1, side="left"))
        if b > a:
            p[a:b], v[a:b] = seg.profile(t[a:b] - t0)
        if seg.name:
            starts[seg.name] = t0
            ends[seg.name] = t1
        t0 = t1
    return p, v, Phases(starts, ends, total)
