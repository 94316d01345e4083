"""A physics-based simulator of robot wiping, the library's built-in data set.

:func:`simulate_wiping` produces a :class:`~mtshapelets.Dataset` like the
paper's 460 real episodes (§III-A/B, Table I): a table-mounted arm with a
wrist force/torque sensor wipes a sponge in straight lines over a table,
into a movable box, over tightened screws, along a fixed box on either side
and over a table not parallel to the motion.  The physics (impedance
controller, sponge as a spring--damper, LuGre friction with a static peak,
texture, box and screw contact) runs at the sensor's rate; the sensor reads
in its own frame with offset, gravity-compensation residual, drift, noise
and hum; the readings then go through the paper's pipeline -- motion frame
(:func:`mtshapelets.to_motion_frame`) and anti-aliased downsampling to 25 Hz
(:func:`mtshapelets.resample`) -- and every event is labelled at the sample
a human labeller would mark.

``scenario="hard"`` makes it as hard as real recordings (speed that varies,
a sensor that drifts and vibrates, stick-slip, tilted tables, repeated and
close events, classes of more than one shape, unlabelled pieces in contact;
``docs/decisions/hard-scenario.md``); ``dims=6`` adds the torques of a
6-D wrench.

Examples
--------
>>> import mtshapelets as mts
>>> ds = mts.simulate_wiping(n_episodes=12, seed=3)
>>> len(ds), ds.rate, ds.dim_names
(12, 25.0, ('x', 'y', 'z'))
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from mtshapelets.dataset import Dataset, Episode
from mtshapelets.simulation.composition import plan_recordings
from mtshapelets.simulation.episodes import Recording, simulate_recording
from mtshapelets.simulation.scenario import (
    DEFAULT_MIX,
    HARD_MIX,
    RECORDING_KINDS,
    SCENARIOS,
    Scenario,
    preset,
)

__all__ = [
    "DEFAULT_MIX",
    "DIM_NAMES",
    "EVENT_CLASSES",
    "HARD_MIX",
    "RECORDING_KINDS",
    "SCENARIOS",
    "Scenario",
    "preset",
    "simulate_recordings",
    "simulate_wiping",
]

#: The event classes of the paper's Table I, in its order.
EVENT_CLASSES: tuple[str, ...] = (
    "wipe_start",
    "wipe_end",
    "force_inc",
    "force_dec",
    "slide_left_start",
    "slide_left_end",
    "slide_right_start",
    "slide_right_end",
    "movable_box",
    "fixed_screw",
)


#: Names of the dimensions of the simulated episodes, by ``dims``: forces in
#: the motion frame (N), and for 6 the torques about the sensor's origin (N m).
DIM_NAMES: Mapping[int, tuple[str, ...]] = MappingProxyType(
    {3: ("x", "y", "z"), 6: ("fx", "fy", "fz", "tx", "ty", "tz")}
)


def _scenario(scenario: Scenario | str | None, overrides: dict[str, Any]) -> Scenario:
    if isinstance(scenario, str):
        base = preset(scenario)
    elif scenario is None:
        base = Scenario()
    elif isinstance(scenario, Scenario):
        base = scenario
    else:
        raise TypeError(
            f"scenario must be a Scenario or one of {', '.join(SCENARIOS)}, "
            f"got {type(scenario).__name__}"
        )
    return base.replace(**overrides) if overrides else base


def _check_dims(dims: object) -> int:
    if isinstance(dims, bool) or dims not in DIM_NAMES:
        raise ValueError(
            f"dims must be 3 (forces) or 6 (forces and torques, a wrench), got {dims!r}"
        )
    return int(dims)  # type: ignore[call-overload]


def _check_seed(seed: object) -> int | None:
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or int(seed) < 0:
        raise ValueError(f"seed must be a non-negative integer or None, got {seed!r}")
    return int(seed)


def simulate_recordings(
    n_episodes: int = 460,
    seed: int | None = 0,
    *,
    scenario: Scenario | str | None = None,
    dims: int = 3,
    keep_truth: bool = False,
    progress: Callable[[int, int], None] | None = None,
    **overrides: Any,
) -> list[Recording]:
    """Simulate the recordings of a data set, before cutting and shuffling.

    Same parameters as :func:`simulate_wiping`; ``keep_truth`` keeps the
    noise-free physics of every recording.  Recordings come in the planned
    (grouped) order.

    Examples
    --------
    >>> recs = simulate_recordings(3, seed=0, mix={"plain": 1, "free": 1})
    >>> [r.kind for r in recs]
    ['plain', 'plain', 'free']
    """
    sc = _scenario(scenario, overrides)
    seed = _check_seed(seed)
    dims = _check_dims(dims)
    kinds = plan_recordings(n_episodes, sc.mix)
    # child 0 shuffles the episodes (simulate_wiping), child 1 is the robot,
    # children 2.. are the recordings
    children = np.random.SeedSequence(seed).spawn(len(kinds) + 2)
    robot_seq, rec_seqs = children[1], children[2:]
    mount_yaw = float(np.random.default_rng(robot_seq).uniform(0, 2 * np.pi))
    out = []
    for i, (kind, ss) in enumerate(zip(kinds, rec_seqs, strict=True)):
        out.append(
            simulate_recording(
                kind,
                sc,
                np.random.default_rng(ss),
                mount_yaw=mount_yaw,
                keep_truth=keep_truth,
                dims=dims,
            )
        )
        if progress is not None:
            progress(i + 1, len(kinds))
    return out


def _pieces(rec: Recording, index: int, rate: float) -> list[Episode]:
    """Return the episodes of one recording: itself, its two pieces, its first or middle piece."""
    cuts = [(0, rec.series.shape[0])]
    if rec.keep is not None:
        cuts = [rec.keep]
    elif rec.cut is not None:
        cuts = [(0, rec.cut), (rec.cut, rec.series.shape[0])]
        if rec.kind.endswith("_truncated"):
            cuts = cuts[:1]
    eps = []
    for k, (a, b) in enumerate(cuts):
        events = {}
        for lab, idx in rec.events.items():
            inside = [i - a for i in idx if a <= i < b]
            if inside:
                events[lab] = inside
        piece = f", piece {k + 1}" if rec.cut is not None else ""
        eps.append(
            Episode(
                rec.series[a:b],
                labels=frozenset(events),
                events=events,
                times=np.arange(b - a) / rate,
                name=f"recording {index} ({rec.kind}{piece})",
            )
        )
    return eps


def simulate_wiping(
    n_episodes: int = 460,
    seed: int | None = 0,
    *,
    scenario: Scenario | str | None = None,
    dims: int = 3,
    progress: Callable[[int, int], None] | None = None,
    **overrides: Any,
) -> Dataset:
    """Simulate a data set of robot wiping episodes with labelled contact events.

    With the defaults the data set has the composition of the paper's Table
    I: 460 episodes, event counts wipe_start 370, wipe_end 360, force_inc 30,
    force_dec 30, each slide_* 30, movable_box 70, fixed_screw 160, 20
    free-space episodes with an empty label set, about 93 minutes in all.
    As in the paper (§V), some recordings are cut in two pieces so that
    events that would always co-occur (wipe_start/wipe_end, a slide's start
    and end) can be told apart.  The counts are exact for every seed; the
    seed changes the physical parameters and the order of the episodes.

    Parameters
    ----------
    n_episodes : int, default 460
        Number of episodes.  Other sizes scale the mix of recording kinds.
    seed : int or None, default 0
        Seed of the random generator; the same seed gives the same data set.
    scenario : Scenario or {"default", "hard"}, optional
        Parameters to start from (default ``Scenario()``), or a built-in
        scenario by name (:func:`preset`): ``"hard"`` is as hard as real
        recordings; its 460 episodes hold 20 unlabelled pieces in contact
        and 20 fewer plain wipes (wipe_start 350, wipe_end 340).
    dims : {3, 6}, default 3
        3: forces; 6: the 6-D wrench, forces then torques (N m) about the
        sensor's origin, the sponge's face 5--15 cm below it
        (``Scenario.lever_arm``).  The forces are the same for both.
    progress : callable, optional
        Called as ``progress(done, total)`` after each recording.
    **overrides
        Any :class:`Scenario` parameter, e.g. ``speed=(0.08, 0.1)``,
        ``noise=2.0``, ``friction=(0.2, 0.3)``, ``box_mass=(1.0, 2.0)``,
        ``mix={"plain": 1, "free": 1}``.

    Returns
    -------
    Dataset
        Episodes of shape ``(n, dims)``: forces (N) in the motion frame (x
        from the start to the end of the wipe, z towards the table) and for
        ``dims=6`` torques (N m) in the same frame, at ``scenario.rate``
        (25 Hz), time stamps ``arange(n) / rate``, label sets with the
        paper's class names and the labelled sample indices.  Dimension
        names ``DIM_NAMES[dims]``.

    Raises
    ------
    ValueError
        If a parameter is invalid or the scenario unknown (the message
        names it).

    Examples
    --------
    >>> ds = simulate_wiping(n_episodes=8, seed=1, mix={"movable_box": 1, "free": 1})
    >>> ds.event_counts()
    {'movable_box': 4, 'wipe_end': 4, 'wipe_start': 4}
    >>> sum(1 for lab in ds.labels if not lab)
    4
    >>> hard = simulate_wiping(n_episodes=4, seed=0, scenario="hard", dims=6)
    >>> hard.dim_names
    ('fx', 'fy', 'fz', 'tx', 'ty', 'tz')
    """
    sc = _scenario(scenario, overrides)
    seed = _check_seed(seed)
    dims = _check_dims(dims)
    recs = simulate_recordings(n_episodes, seed, scenario=sc, dims=dims, progress=progress)
    episodes: list[Episode] = []
    for i, rec in enumerate(recs):
        episodes.extend(_pieces(rec, i, sc.rate))
    order = np.random.default_rng(np.random.SeedSequence(seed).spawn(1)[0]).permutation(
        len(episodes)
    )
    return Dataset([episodes[i] for i in order], dim_names=DIM_NAMES[dims], rate=sc.rate)
