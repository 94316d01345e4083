"""The documented parameters of the wiping simulator.

A :class:`Scenario` holds ranges from which every recording draws its own
values (uniformly), multipliers of the noise sources, and the mix of
recording kinds.  The defaults reproduce the paper's setup (§III-A) and the
composition of its data set (Table I); see ``docs/decisions/sim-*.md``
for where each number comes from.  :func:`preset` names the two built-in
scenarios: ``"default"`` (the paper's lab) and ``"hard"`` (as hard as real
recordings; ``docs/decisions/hard-scenario.md``).
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from importlib import resources
from types import MappingProxyType
from typing import Any

__all__ = ["DEFAULT_MIX", "HARD_MIX", "RECORDING_KINDS", "SCENARIOS", "Scenario", "preset"]

Range = tuple[float, float]

#: Recording kinds: name -> (number of episodes it yields, labels of each piece).
#: A ``*_split`` recording is cut in two pieces (§V of the paper), a
#: ``plain_truncated`` one keeps only its first piece.
RECORDING_KINDS: Mapping[str, tuple[int, str]] = MappingProxyType(
    {
        "free": (1, "robot moves through the air above the table; no label"),
        "plain": (1, "wipe over the empty table: wipe_start, wipe_end"),
        "plain_middle": (1, "a piece from inside a plain wipe: in contact, no label"),
        "plain_split": (2, "plain wipe cut mid-wipe: {wipe_start} and {wipe_end}"),
        "plain_truncated": (1, "first piece of a cut plain wipe: {wipe_start}"),
        "movable_box": (1, "wipe into a movable box and push it: + movable_box"),
        "screw_1": (1, "wipe over one tightened screw: + fixed_screw"),
        "screw_2": (1, "wipe over two screws: + 2 x fixed_screw"),
        "screw_2_split": (2, "screw_2 cut between the screws: one screw in each piece"),
        "screw_3": (1, "wipe over three screws: + 3 x fixed_screw"),
        "slide_left": (1, "wipe along a fixed box on the left: + slide_left_start/_end"),
        "slide_left_split": (2, "slide_left cut mid-slide: {.., start} and {end, ..}"),
        "slide_right": (1, "wipe along a fixed box on the right: + slide_right_start/_end"),
        "slide_right_split": (2, "slide_right cut mid-slide: {.., start} and {end, ..}"),
        "force_inc": (1, "wipe up a table not parallel to the motion: + force_inc"),
        "force_inc_split": (2, "force_inc cut mid-wipe; the label is in the second piece"),
        "force_dec": (1, "wipe down a table not parallel to the motion: + force_dec"),
        "force_dec_split": (2, "force_dec cut mid-wipe; the label is in the first piece"),
    }
)

#: Number of recordings of each kind in the default 460-episode data set.
#: Event counts: wipe_start 370, wipe_end 360, force_inc 30, force_dec 30,
#: each slide_* 30, movable_box 70, fixed_screw 160; 20 free-space episodes;
#: 70 recordings are cut in two pieces and 10 truncated (paper §V).
DEFAULT_MIX: Mapping[str, int] = MappingProxyType(
    {
        "free": 20,
        "plain": 90,
        "plain_split": 0,
        "plain_truncated": 10,
        "movable_box": 70,
        "screw_1": 20,
        "screw_2": 30,
        "screw_2_split": 10,
        "screw_3": 20,
        "slide_left": 15,
        "slide_left_split": 15,
        "slide_right": 15,
        "slide_right_split": 15,
        "force_inc": 15,
        "force_inc_split": 15,
        "force_dec": 15,
        "force_dec_split": 15,
    }
)

#: Recordings of the 460-episode data set of the hard scenario: the default
#: mix with 20 of the 90 plain wipes replaced by unlabelled pieces from inside
#: a wipe (in contact, no event).  Event counts: wipe_start 350, wipe_end
#: 340, the other classes as in Table I; 20 free-space and 20 contact
#: episodes without a label.
HARD_MIX: Mapping[str, int] = MappingProxyType({**DEFAULT_MIX, "plain": 70, "plain_middle": 20})

#: Names of the built-in scenarios, see :func:`preset`.
SCENARIOS: tuple[str, ...] = ("default", "hard")

# name -> (lower bound, upper bound) that a range parameter must lie in
_RANGE_LIMITS: dict[str, Range] = {
    "speed": (0.005, 0.5),
    "wipe_length": (0.12, 1.0),
    "normal_force": (0.3, 30.0),
    "force_rate": (0.02, 10.0),
    "friction": (0.05, 1.5),
    "static_friction_ratio": (1.0, 3.0),
    "sponge_angle": (0.0, math.pi / 2),
    "sponge_length": (0.03, 0.25),
    "sponge_width": (0.02, 0.15),
    "sponge_stiffness": (100.0, 20000.0),
    "box_mass": (0.05, 5.0),
    "box_friction": (0.05, 1.5),
    "screw_height": (0.0005, 0.015),
    "fixed_box_length": (0.02, 0.5),
    "slide_overlap": (0.0005, 0.03),
    "heavy_box_mass": (0.05, 5.0),
    "lever_arm": (0.01, 0.5),
}

_SCALE_LIMITS: dict[str, Range] = {
    "noise": (0.0, 20.0),
    "texture": (0.0, 20.0),
    "sensor_noise": (0.0, 10.0),
    "bias": (0.0, 10.0),
    "drift": (0.0, 1.0),
    "label_jitter": (0.0, 1.0),
    "drift_swing": (0.0, 2.0),
    "box_angle": (0.0, 0.5),
    "speed_variation": (0.0, 0.5),
    "hesitation": (0.0, 1.0),
    "stick_slip": (0.0, 1.0),
    "table_tilt": (0.0, 3.0),
    "vibration": (0.0, 5.0),
    "bounce": (0.0, 1.0),
    "press_changes": (0.0, 1.0),
    "close_events": (0.0, 1.0),
    "heavy_box": (0.0, 1.0),
}


@dataclass(frozen=True)
class Scenario:
    """Parameters of :func:`mtshapelets.simulate_wiping`.

    Ranges are ``(low, high)`` tuples; every recording draws its value
    uniformly from the range (``low == high`` fixes it).  The defaults
    reproduce the paper's setup (§III-A) and data set (Table I).

    Parameters
    ----------
    speed : (float, float), default (0.046, 0.055)
        Wiping speed along the straight line (m/s).  The paper's
        0.46--0.55 m/s contradicts 93 min over 460 episodes; the default
        reads it as 0.046--0.055 m/s (``docs/decisions/sim-wiping-speed.md``).
    wipe_length : (float, float), default (0.20, 0.45)
        Length of the straight-line wipe (m).  Kinds that need room (three
        screws, a box beside the path) draw from the upper part.
    normal_force : (float, float), default (1.0, 5.5)
        Set-point of the normal force on a level table (N).
    force_rate : (float, float), default (0.9, 1.4)
        How fast the normal force changes on a table not parallel to the
        motion (N/s), up for ``force_inc``, down for ``force_dec``; the tilt
        of the table follows from it and the contact stiffness (0.3--2.5
        degrees with the defaults).
    friction : (float, float), default (0.3, 0.7)
        Kinetic friction coefficient sponge/table.
    static_friction_ratio : (float, float), default (1.15, 1.5)
        Static over kinetic friction (the peak at motion onset).
    sponge_angle : (float, float), default (0, pi/4)
        Angle between the sponge's front and the wiping direction (rad).
    sponge_length, sponge_width : (float, float), default (0.09, 0.12), (0.05, 0.07)
        Sponge footprint (m).
    sponge_stiffness : (float, float), default (800, 2500)
        Compression stiffness of the sponge (N/m).
    box_mass : (float, float), default (0.5, 1.2)
        Mass of the movable box (kg).
    box_friction : (float, float), default (0.3, 0.6)
        Kinetic friction coefficient box/table.
    screw_height : (float, float), default (0.002, 0.005)
        Height of a screw head above the table (m).
    fixed_box_length : (float, float), default (0.08, 0.20)
        Length of the fixed box along the path (m); clipped so the slide
        fits in the wipe.
    slide_overlap : (float, float), default (0.003, 0.006)
        How far the sponge's nominal footprint reaches into the fixed box (m).
    noise : float, default 1.0
        Multiplier of every sensor imperfection (white noise, bias, drift,
        mains hum, orientation error); 0 gives the ideal sensor.
    sensor_noise : float, default 0.25
        Standard deviation of the white noise at the physics rate (N).
    bias : float, default 0.15
        Standard deviation of the per-axis sensor offset (N); the residual of
        the gravity compensation comes on top.
    drift : float, default 0.01
        Standard deviation of the per-axis drift rate (N/s).
    texture : float, default 1.0
        Multiplier of the surface texture (friction and height variation).
    label_jitter : float, default 0.04
        Standard deviation of the labeller's click around the event (s).
    drift_swing : float, default 0.08
        Largest amplitude of the slow drift oscillation, per axis (N).
    box_angle : float, default 0.06
        Largest angle between the movable box's face and the square to the
        path (rad).
    speed_variation : float, default 0
        Relative amplitude of a slow variation of the wiping speed *within*
        a wipe (0: constant cruise speed).
    hesitation : float, default 0
        Probability that a wipe slows down to 10--35 % of its speed for a
        moment (where the friction's static peak comes back).
    stick_slip : float, default 0
        Probability that a recording's table has stick-slip patches, where
        the friction force builds up and collapses every few millimetres.
    table_tilt : float, default 0
        Largest tilt (degrees) of *every* table along and across the wipe
        (a slow unlabelled change of the normal force, and cross-talk into
        y); the tilt of ``force_inc``/``force_dec`` tables is separate.
    vibration : float, default 0
        Amplitude (N) of the robot's structural vibration (3--11 Hz) at a
        tool speed of 0.1 m/s; it grows with the speed.
    bounce : float, default 0
        Probability that the touch-down bounces (touch, partial lift, touch
        again) and, independently, that the release brushes the table
        again: repeated, unlabelled contact changes.
    press_changes : float, default 0
        Probability that the pressing force steps up or down (by 25--50 %)
        during the wipe, and again, independently, a second time: force
        increases and decreases inside an episode that carry no label.
    close_events : float, default 0
        Probability that a recording's events sit as close to the
        touch-down, the stop and each other as the sponge allows.
    heavy_box : float, default 0
        Share of movable boxes whose mass is drawn from ``heavy_box_mass``.
    heavy_box_mass : (float, float), default (1.3, 1.9)
        Mass of a heavy movable box (kg).
    lever_arm : (float, float), default (0.05, 0.15)
        Distance from the sensor's origin to the sponge's face along the
        tool axis (m); the torques of a 6-D wrench (``dims=6``) follow from it.
    mix : mapping of str to float, default DEFAULT_MIX
        Relative number of recordings of each kind (see ``RECORDING_KINDS``).
        With the default and 460 episodes the counts are exact; for other
        sizes they are scaled (largest remainder).
    physics_rate : float, default 1000.0
        Rate of the physics and of the raw sensor (Hz), at least 500.
    rate : float, default 25.0
        Rate of the episodes after low-pass filtering and downsampling (Hz).

    Examples
    --------
    >>> s = Scenario(speed=(0.1, 0.1), noise=0.5)
    >>> s.speed, s.noise
    ((0.1, 0.1), 0.5)
    >>> Scenario(speed=(0.2, 0.1))
    Traceback (most recent call last):
    ...
    ValueError: Scenario.speed: low 0.2 is above high 0.1; give (low, high)
    """

    speed: Range = (0.046, 0.055)
    wipe_length: Range = (0.20, 0.45)
    normal_force: Range = (1.0, 5.5)
    force_rate: Range = (0.9, 1.4)
    friction: Range = (0.3, 0.7)
    static_friction_ratio: Range = (1.15, 1.5)
    sponge_angle: Range = (0.0, math.pi / 4)
    sponge_length: Range = (0.09, 0.12)
    sponge_width: Range = (0.05, 0.07)
    sponge_stiffness: Range = (800.0, 2500.0)
    box_mass: Range = (0.5, 1.2)
    box_friction: Range = (0.3, 0.6)
    screw_height: Range = (0.002, 0.005)
    fixed_box_length: Range = (0.08, 0.20)
    slide_overlap: Range = (0.003, 0.006)
    noise: float = 1.0
    sensor_noise: float = 0.25
    bias: float = 0.15
    drift: float = 0.01
    texture: float = 1.0
    label_jitter: float = 0.04
    drift_swing: float = 0.08
    box_angle: float = 0.06
    speed_variation: float = 0.0
    hesitation: float = 0.0
    stick_slip: float = 0.0
    table_tilt: float = 0.0
    vibration: float = 0.0
    bounce: float = 0.0
    press_changes: float = 0.0
    close_events: float = 0.0
    heavy_box: float = 0.0
    heavy_box_mass: Range = (1.3, 1.9)
    lever_arm: Range = (0.05, 0.15)
    mix: Mapping[str, float] = field(default_factory=lambda: dict(DEFAULT_MIX))
    physics_rate: float = 1000.0
    rate: float = 25.0

    def __post_init__(self) -> None:
        for name, (lo_lim, hi_lim) in _RANGE_LIMITS.items():
            object.__setattr__(self, name, _check_range(name, getattr(self, name), lo_lim, hi_lim))
        for name, (lo_lim, hi_lim) in _SCALE_LIMITS.items():
            object.__setattr__(self, name, _check_scalar(name, getattr(self, name), lo_lim, hi_lim))
        object.__setattr__(self, "mix", MappingProxyType(_check_mix(self.mix)))
        pr = _check_scalar("physics_rate", self.physics_rate, 500.0, 100000.0)
        r = _check_scalar("rate", self.rate, 1.0, pr / 4)
        object.__setattr__(self, "physics_rate", pr)
        object.__setattr__(self, "rate", r)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Names of all parameters, for messages and the command line."""
        return tuple(f.name for f in fields(cls))

    def replace(self, **changes: Any) -> Scenario:
        """Return a copy with some parameters changed (validated)."""
        unknown = sorted(set(changes) - set(self.field_names()))
        if unknown:
            raise ValueError(
                f"unknown scenario parameter(s) {', '.join(unknown)}; "
                f"valid: {', '.join(self.field_names())}"
            )
        values = {f.name: getattr(self, f.name) for f in fields(self)}
        values["mix"] = dict(self.mix)
        values.update(changes)
        return Scenario(**values)


def _hard_values() -> dict[str, Any]:
    """Parameters of the hard scenario: ``hard.toml`` (``docs/decisions/hard-scenario.md``)."""
    text = resources.files(__package__).joinpath("hard.toml").read_text(encoding="utf-8")
    values: dict[str, Any] = {
        name: tuple(v) if isinstance(v, list) else v for name, v in tomllib.loads(text).items()
    }
    values["mix"] = dict(HARD_MIX)
    return values


def preset(name: str) -> Scenario:
    """Return a built-in scenario by name (one of ``SCENARIOS``).

    ``"default"`` is ``Scenario()``, the paper's lab.  ``"hard"`` is as hard
    as real recordings: the speed varies within and between episodes, the
    sensor drifts and vibrates, friction sticks and slips, every table is a
    little tilted, events repeat or sit close together, boxes come light and
    heavy, and 20 of the 460 episodes are unlabelled pieces in contact.

    Parameters
    ----------
    name : str
        ``"default"`` or ``"hard"``.

    Returns
    -------
    Scenario

    Raises
    ------
    ValueError
        If ``name`` is not a built-in scenario (the message lists them).

    Examples
    --------
    >>> preset("default") == Scenario()
    True
    >>> preset("hard").speed
    (0.03, 0.1)
    >>> preset("easy")
    Traceback (most recent call last):
    ...
    ValueError: unknown scenario 'easy'; valid: default, hard
    """
    if name == "default":
        return Scenario()
    if name == "hard":
        return Scenario(**_hard_values())
    raise ValueError(f"unknown scenario {name!r}; valid: {', '.join(SCENARIOS)}")


def _check_range(name: str, value: object, lo_lim: float, hi_lim: float) -> Range:
    try:
        lo, hi = value  # type: ignore[misc]
        lo, hi = float(lo), float(hi)
    except (TypeError, ValueError):
        raise ValueError(
            f"Scenario.{name} must be a (low, high) pair of numbers, got {value!r}"
        ) from None
    if not (math.isfinite(lo) and math.isfinite(hi)):
        raise ValueError(f"Scenario.{name} must be finite, got {value!r}")
    if lo > hi:
        raise ValueError(f"Scenario.{name}: low {lo:g} is above high {hi:g}; give (low, high)")
    if lo < lo_lim or hi > hi_lim:
        raise ValueError(
            f"Scenario.{name} = ({lo:g}, {hi:g}) is outside the physically sensible "
            f"range [{lo_lim:g}, {hi_lim:g}]"
        )
    return (lo, hi)


def _check_scalar(name: str, value: object, lo_lim: float, hi_lim: float) -> float:
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"Scenario.{name} must be a number, got {value!r}") from None
    if not math.isfinite(v) or v < lo_lim or v > hi_lim:
        raise ValueError(f"Scenario.{name} = {value!r} must lie in [{lo_lim:g}, {hi_lim:g}]")
    return v


def _check_mix(mix: object) -> dict[str, float]:
    if not isinstance(mix, Mapping):
        raise ValueError(
            f"Scenario.mix must be a mapping recording kind -> weight, got {type(mix).__name__}"
        )
    out: dict[str, float] = {}
    for kind, w in mix.items():
        if kind not in RECORDING_KINDS:
            raise ValueError(
                f"Scenario.mix: unknown recording kind {kind!r}; "
                f"valid: {', '.join(RECORDING_KINDS)}"
            )
        try:
            wf = float(w)
        except (TypeError, ValueError):
            raise ValueError(f"Scenario.mix[{kind!r}] must be a number, got {w!r}") from None
        if not math.isfinite(wf) or wf < 0:
            raise ValueError(f"Scenario.mix[{kind!r}] must be a non-negative number, got {w!r}")
        out[kind] = wf
    if sum(out.values()) <= 0:
        raise ValueError("Scenario.mix has no positive weight; give at least one recording kind")
    return out
