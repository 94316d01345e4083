"""Placing time-stamped samples on a sampling grid (shared by streaming and resampling).

Kept apart from :mod:`mtshapelets.preprocessing` so the streaming detector
does not import scipy.
"""

from __future__ import annotations

import math

__all__ = ["PHASE_GAIN", "grid_step"]

#: Weight of a new time stamp in the grid phase of :func:`grid_step` (see there).
PHASE_GAIN = 0.1


def grid_step(phase: float, t: float, period: float, gain: float = PHASE_GAIN) -> tuple[int, float]:
    """Place a sample of time ``t`` on a grid whose last sample lies at ``phase``.

    Returns the grid steps from the last sample, ``round((t - phase) / period)``
    (0: the sample falls on the last one's grid sample), and the new phase:
    the grid time ``phase + steps * period`` moved by ``gain`` (default
    ``PHASE_GAIN``) of the way towards ``t``.  The phase so follows a sensor clock that runs a
    little fast or slow, while the jitter of single stamps (up to almost
    half a period) moves no sample.

    Examples
    --------
    >>> grid_step(0.0, 0.047, 0.04)      # one step, the phase 10 % towards 0.047
    (1, 0.0407)
    >>> grid_step(0.0, 0.131, 0.04)[0]   # two samples lost on the way
    3
    """
    steps = math.floor((t - phase) / period + 0.5)
    if steps < 1:
        return steps, phase
    pred = phase + steps * period
    return steps, pred + gain * (t - pred)
