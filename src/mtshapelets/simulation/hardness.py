"""What makes real recordings harder than the paper's lab: the hard scenario's parts.

Each function draws one source of difficulty of one recording from the
recording's generator; :mod:`mtshapelets.simulation.episodes` calls them
only where the scenario switches them on (so the default scenario draws
exactly what it drew before they existed):

* :func:`speed_factor` -- the wiping speed varies slowly within a wipe and
  may hesitate (slow down to a near stop, where the friction's static peak
  comes back);
* :func:`stick_slip_patches` -- stretches of table where the friction force
  builds up and collapses every few millimetres;
* :func:`bounce_segments` / :func:`rebrush_segments` -- a touch-down that
  bounces and a release that brushes the table again (repeated, unlabelled
  contact changes);
* :func:`press_steps` -- the pressing force steps up or down during the
  wipe, without a label;
* :func:`vibration` -- the robot's structural vibration, stronger the faster
  the tool moves.

See ``docs/decisions/hard-scenario.md`` for what each one models.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from mtshapelets.simulation.trajectory import Segment, minimum_jerk

__all__ = [
    "bounce_segments",
    "press_steps",
    "rebrush_segments",
    "speed_factor",
    "stick_slip_patches",
    "vibration",
]


def _ramp(x: np.ndarray) -> np.ndarray:
    """Smooth step from 0 (x <= 0) to 1 (x >= 1)."""
    u = np.clip(x, 0.0, 1.0)
    return u * u * (3.0 - 2.0 * u)


def speed_factor(
    rng: np.random.Generator,
    duration: float,
    t_acc: float,
    variation: float,
    hesitation: float,
) -> Callable[[np.ndarray], np.ndarray]:
    """Draw the factor on the cruise speed of one wipe, a function of nominal time.

    The factor is ``1`` during the speed-up and the slow-down (so motion
    onset and stop look as at constant speed), and in between ``1`` plus a
    slow random variation of relative amplitude ``variation`` (three
    sinusoids with periods of 1.5--6 s); with probability ``hesitation`` the
    wipe also slows down once to 10--35 % of its speed.  The factor stays in
    ``[0.1, 1 + 2 variation]``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Source of the draws.
    duration, t_acc : float
        Nominal duration of the wipe and of its speed-up (s).
    variation : float
        Relative amplitude of the slow variation.
    hesitation : float
        Probability of one hesitation.

    Returns
    -------
    callable
        ``factor(tau)`` for an array of nominal times ``tau``.

    Examples
    --------
    >>> import numpy as np
    >>> f = speed_factor(np.random.default_rng(0), 8.0, 0.5, 0.2, 1.0)
    >>> v = f(np.linspace(0.0, 8.0, 801))
    >>> bool(v[0] == 1.0 and v[-1] == 1.0 and 0.1 <= v.min() < 0.5 and v.max() <= 1.4)
    True
    """
    periods = rng.uniform(1.5, 6.0, 3)
    phases = rng.uniform(0.0, 2 * np.pi, 3)
    weights = rng.uniform(0.3, 1.0, 3)
    weights *= variation / weights.sum()
    hes = rng.random() < hesitation
    t_c = float(rng.uniform(0.3, 0.7)) * duration
    half = float(rng.uniform(0.08, 0.25))
    depth = float(rng.uniform(0.1, 0.35))
    edge = min(t_acc, 0.25 * duration)
    hi = 1.0 + 2.0 * variation

    def factor(tau: np.ndarray) -> np.ndarray:
        tau = np.asarray(tau, dtype=np.float64)
        wave = np.zeros_like(tau)
        for p, ph, w in zip(periods, phases, weights, strict=True):
            wave += w * np.sin(2 * np.pi * tau / p + ph)
        f = 1.0 + wave
        if hes:
            near = np.abs(tau - t_c) < half
            dip = 0.5 * (1.0 + np.cos(np.pi * (tau[near] - t_c) / half))
            f[near] *= 1.0 - (1.0 - depth) * dip
        blend = _ramp((tau - edge) / edge) * _ramp((duration - edge - tau) / edge)
        return np.clip(1.0 + (f - 1.0) * blend, 0.1, hi)

    return factor


def stick_slip_patches(
    rng: np.random.Generator, x: np.ndarray, x_lo: float, x_hi: float
) -> np.ndarray:
    """Draw 1--3 stick-slip patches on ``[x_lo, x_hi]``: a friction factor on grid ``x``.

    In a patch (2--8 cm long) the friction rises linearly over 3--12 mm
    (the sponge sticks and its shear loads) and drops at once (it slips), by
    15--45 % of the kinetic level, with soft patch edges.

    Examples
    --------
    >>> import numpy as np
    >>> x = np.linspace(0.0, 0.3, 1501)
    >>> f = stick_slip_patches(np.random.default_rng(1), x, 0.0, 0.3)
    >>> bool(f.min() > 0.7 and f.max() < 1.3 and (f != 1.0).any())
    True
    """
    out = np.ones_like(x)
    for _ in range(int(rng.integers(1, 4))):
        length = float(rng.uniform(0.02, 0.08))
        start = float(rng.uniform(x_lo, max(x_lo, x_hi - length)))
        period = float(rng.uniform(0.003, 0.012))
        amp = float(rng.uniform(0.15, 0.45))
        u = (x - start) / length
        window = _ramp(u / 0.2) * _ramp((1.0 - u) / 0.2)
        saw = np.mod((x - start) / period, 1.0) - 0.5
        out += amp * window * saw
    return out


def bounce_segments(rng: np.random.Generator, down: np.ndarray, depth: float) -> list[Segment]:
    """Bounce at touch-down: lift partly off the table, come back down.

    The set-point rises by 50--120 % of its depth below the table (so the
    force falls by half or the sponge leaves the table) in 0.15--0.3 s and
    returns in 0.2--0.4 s.

    Examples
    --------
    >>> import numpy as np
    >>> segs = bounce_segments(np.random.default_rng(0), np.array([0.0, 0.0, -0.01]), 0.01)
    >>> [s.name for s in segs]
    ['bounce', 'rebound']
    """
    up = down + np.array([0.0, 0.0, float(rng.uniform(0.5, 1.2)) * depth])
    return [
        minimum_jerk(down, up, rng.uniform(0.15, 0.3), "bounce"),
        minimum_jerk(up, down, rng.uniform(0.2, 0.4), "rebound"),
    ]


def rebrush_segments(rng: np.random.Generator, up: np.ndarray, depth: float) -> list[Segment]:
    """After the release, brush the table once more: down to 30--90 % of the depth and up.

    Examples
    --------
    >>> import numpy as np
    >>> segs = rebrush_segments(np.random.default_rng(0), np.array([0.2, 0.0, 0.02]), 0.01)
    >>> [s.name for s in segs]
    ['rebrush', 'rebrush_up']
    """
    brush = np.array(
        [up[0] - float(rng.uniform(0.0, 0.01)), 0.0, -float(rng.uniform(0.3, 0.9)) * depth]
    )
    return [
        minimum_jerk(up, brush, rng.uniform(0.3, 0.5), "rebrush"),
        minimum_jerk(brush, up, rng.uniform(0.3, 0.6), "rebrush_up"),
    ]


def press_steps(
    rng: np.random.Generator,
    p_cmd: np.ndarray,
    v_cmd: np.ndarray,
    rate: float,
    window: tuple[float, float],
    depth: float,
    probability: float,
    max_level: float = 1.6,
) -> None:
    """Step the commanded depth (the pressing force) up or down inside ``window`` (s), in place.

    Each of two possible steps happens with ``probability``: at a random time
    of the window the set-point depth below the table changes by 25--50 % of
    ``depth`` (up or down, to no less than half of it and no more than
    ``max_level`` times it), over 0.15--0.6 s.

    Examples
    --------
    >>> import numpy as np
    >>> p = np.zeros((3000, 3)); p[:, 2] = -0.01
    >>> v = np.zeros((3000, 3))
    >>> press_steps(np.random.default_rng(3), p, v, 1000.0, (0.5, 2.5), 0.01, 1.0)
    >>> bool(p[-1, 2] != -0.01 and p[:400, 2].max() == -0.01)
    True
    """
    t = np.arange(p_cmd.shape[0]) / rate
    level = 1.0
    for _ in range(2):
        happens = rng.random() < probability
        t0 = float(rng.uniform(window[0], window[1]))
        rise = float(rng.uniform(0.15, 0.6))
        size = float(rng.uniform(0.25, 0.5)) * (1.0 if rng.random() < 0.5 else -1.0)
        if not happens or window[1] <= window[0]:
            continue
        size = min(max(size, 0.5 - level), max_level - level)
        level += size
        u = (t - t0) / rise
        p_cmd[:, 2] -= size * depth * _ramp(u)
        s = np.clip(u, 0.0, 1.0)
        v_cmd[:, 2] -= size * depth * 6.0 * s * (1.0 - s) / rise


def vibration(
    rng: np.random.Generator, v_cmd: np.ndarray, rate: float, amplitude: float
) -> np.ndarray:
    """Draw the robot's structural vibration as read by the sensor (n, 3), in newtons.

    Two modes of 4--10 Hz along random directions, amplitude-modulated at
    0.2--1 Hz; the amplitude is ``amplitude`` at a commanded tool speed of
    0.1 m/s and grows with the speed, with a floor of 20 % at rest (the
    joint controllers hold the pose).

    Examples
    --------
    >>> import numpy as np
    >>> v = np.zeros((2000, 3)); v[1000:, 0] = 0.1
    >>> f = vibration(np.random.default_rng(0), v, 1000.0, 0.3)
    >>> bool(np.abs(f[:1000]).max() < np.abs(f[1000:]).max())
    True
    """
    n = v_cmd.shape[0]
    t = np.arange(n) / rate
    freq = rng.uniform(4.0, 10.0, 2)
    phase = rng.uniform(0.0, 2 * np.pi, 2)
    weight = rng.uniform(0.4, 1.0, 2)
    dirs = rng.normal(size=(2, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    f_am = rng.uniform(0.2, 1.0)
    ph_am = rng.uniform(0.0, 2 * np.pi)
    env = amplitude * (0.2 + np.linalg.norm(v_cmd, axis=1) / 0.1)
    env *= 1.0 + 0.5 * np.sin(2 * np.pi * f_am * t + ph_am)
    out = np.zeros((n, 3))
    for k in range(2):
        out += (weight[k] * np.sin(2 * np.pi * freq[k] * t + phase[k]))[:, None] * dirs[k]
    return out * env[:, None]
