"""Which recordings make up a simulated data set.

The composition is planned deterministically from the recording mix, so the
event counts of the default data set are exact for every seed; only the
physical parameters of each recording and the order of the episodes are
random.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from mtshapelets.simulation.scenario import RECORDING_KINDS

__all__ = ["episodes_per_recording", "plan_recordings"]


def episodes_per_recording(kind: str) -> int:
    """Return how many episodes one recording of ``kind`` yields (2 if it is split).

    Examples
    --------
    >>> episodes_per_recording("plain"), episodes_per_recording("plain_split")
    (1, 2)
    """
    return RECORDING_KINDS[kind][0]


def plan_recordings(n_episodes: int, mix: Mapping[str, float]) -> list[str]:
    """Return the kinds of the recordings that yield exactly ``n_episodes`` episodes.

    The number of recordings of each kind is proportional to its weight in
    ``mix`` (largest-remainder rounding on the episodes it yields).  If the
    mix has free-space weight and ``n_episodes >= 2``, at least one
    free-space episode is kept, so ``sigma_min`` can be estimated.  Kinds
    come out grouped, in the order of ``mix``.

    Parameters
    ----------
    n_episodes : int
        Number of episodes wanted (>= 1).
    mix : mapping of str to float
        Recording kind -> relative number of recordings.

    Returns
    -------
    list of str
        One entry per recording.

    Raises
    ------
    ValueError
        If ``n_episodes`` is not a positive integer, or it cannot be reached
        (an odd number from split kinds only).

    Examples
    --------
    >>> from mtshapelets.simulation.scenario import DEFAULT_MIX
    >>> kinds = plan_recordings(460, DEFAULT_MIX)
    >>> len(kinds), sum(episodes_per_recording(k) for k in kinds)
    (390, 460)
    >>> plan_recordings(3, {"plain": 1, "free": 1})
    ['plain', 'plain', 'free']
    """
    if isinstance(n_episodes, bool) or not isinstance(n_episodes, int) or n_episodes < 1:
        raise ValueError(f"n_episodes must be a positive integer, got {n_episodes!r}")
    kinds = [k for k, w in mix.items() if w > 0]
    eps = {k: episodes_per_recording(k) for k in kinds}
    per_episode = sum(mix[k] * eps[k] for k in kinds)
    quota = {k: n_episodes * mix[k] / per_episode for k in kinds}  # recordings
    count = {k: math.floor(quota[k] + 1e-9) for k in kinds}
    left = n_episodes - sum(count[k] * eps[k] for k in kinds)
    order = sorted(kinds, key=lambda k: (-(quota[k] - count[k]), kinds.index(k)))
    for k in order:
        if left <= 0:
            break
        if eps[k] <= left and quota[k] - count[k] > 1e-9:
            count[k] += 1
            left -= eps[k]
    singles = [k for k in sorted(kinds, key=lambda k: -mix[k]) if eps[k] == 1]
    while left > 0:
        if not singles and left % 2:
            raise ValueError(
                f"n_episodes={n_episodes} cannot be made from split recordings only "
                f"({', '.join(kinds)}); add a kind that yields one episode to the mix"
            )
        k = singles[0] if singles else kinds[0]
        count[k] += 1
        left -= eps[k]
    if "free" in kinds and count["free"] == 0 and n_episodes >= 2:
        donors = [k for k in singles if k != "free" and count[k] > 0]
        if donors:
            count[max(donors, key=lambda k: count[k])] -= 1
            count["free"] = 1
    return [k for k in kinds for _ in range(count[k])]
