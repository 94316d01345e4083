"""One simulated recording: parameters, physics, sensor, pipeline and labels.

:func:`simulate_recording` draws every physical parameter of one recording
of a given kind, integrates the physics at the sensor's rate, reads the
sensor, runs the paper's pipeline (motion frame, anti-aliased downsampling
to 25 Hz) and marks each event where a human labeller would:

* touch-down (``wipe_start``) where the normal force first visibly rises
  (a quarter of its set-point), release (``wipe_end``) where it first
  visibly falls (by a quarter);
* the start and end of a slide along a fixed box in the middle of the rise
  and of the fall of the lateral force (it builds up and goes away over a
  few tenths of a second);
* the impact on a movable box and the catch on a screw at their force peak;
* a slow change of the normal force on a tilted table at the end of the
  tilted stretch where the force is largest: at the stop for
  ``force_inc``, just after the motion onset for ``force_dec``.

Each mark gets the labeller's click jitter.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mtshapelets.preprocessing import resample, to_motion_frame
from mtshapelets.simulation import hardness, physics, wrench
from mtshapelets.simulation.physics import GRAVITY
from mtshapelets.simulation.scenario import Scenario
from mtshapelets.simulation.sensor import SensorModel, rot_x, rot_z
from mtshapelets.simulation.trajectory import (
    Phases,
    Segment,
    cruise,
    hold,
    minimum_jerk,
    sample_segments,
    time_warp,
)

__all__ = ["Recording", "RecordingTruth", "simulate_recording"]

#: Peak contact force (N) the parameters of a recording are drawn to stay under (§III-A).
MAX_FORCE = 9.7
#: Minimum spacing of screws along the path (m).
SCREW_SPACING = 0.1
#: Path travelled after motion onset before the first event may happen (m).
EVENT_START_MARGIN = 0.07
#: Path left before the stop after the last event (m).
EVENT_END_MARGIN = 0.04
#: Margin (s) between a cut and the nearest event of a split recording.
CUT_MARGIN = 1.0
#: Margin (s) between a cut and the label of a slow force change: the piece
#: with the label keeps enough of the ramp to show it.
FORCE_CUT_MARGIN = 2.2
#: Time (s) after the motion onset before a cut may come.
ONSET_CUT_MARGIN = 1.6
#: Margin (s) between a cut and the start or end of a slide: the lateral
#: force takes a while to build up and to go away.
SLIDE_CUT_MARGIN = 1.8
#: Close events (hard scenario): path after motion onset before the first
#: event, and left before the stop after the last (m).
TIGHT_START_MARGIN = 0.03
TIGHT_END_MARGIN = 0.025
#: Shortest wipe of a ``plain_middle`` recording (m), and the margin (s)
#: between its piece and the touch-down, the release and the wipe's stop.
MIDDLE_MIN_LENGTH = 0.35
MIDDLE_MARGIN = 1.5
#: Shortest ``plain_middle`` piece (s).
MIDDLE_MIN_PIECE = 2.0


@dataclass
class RecordingTruth:
    """Noise-free physics of a recording at the physics rate (for tests and plots)."""

    rate: float
    force: np.ndarray  # (n, 3) contact force on the tool, motion frame
    diag: np.ndarray  # (n, 5) see physics.integrate
    p_cmd: np.ndarray
    phases: Phases
    params: dict[str, float]
    event_steps: dict[str, list[int]]


@dataclass
class Recording:
    """A simulated recording at the output rate, before any cut."""

    kind: str
    series: np.ndarray  # (n, 3) motion frame, output rate
    events: dict[str, list[int]]
    cut: int | None = None
    truth: RecordingTruth | None = field(default=None, repr=False)
    #: for a ``*_middle`` kind: the only piece kept, ``(start, stop)`` samples
    keep: tuple[int, int] | None = None


def base_kind(kind: str) -> str:
    """Return the physical scenario of a recording kind (without a cut suffix).

    Examples
    --------
    >>> base_kind("screw_2_split"), base_kind("plain_truncated"), base_kind("movable_box")
    ('screw_2', 'plain', 'movable_box')
    >>> base_kind("plain_middle")
    'plain'
    """
    for suffix in ("_split", "_truncated", "_middle"):
        if kind.endswith(suffix):
            return kind[: -len(suffix)]
    return kind


def _u(rng: np.random.Generator, r: tuple[float, float]) -> float:
    return float(rng.uniform(r[0], r[1])) if r[1] > r[0] else float(r[0])


def _sponge_compression(ks: float, c_ref: float, force: float) -> float:
    """Compression ``c`` with ``ks c (1 + c / c_ref) = force``."""
    a = ks / c_ref
    return (-ks + np.sqrt(ks * ks + 4 * a * force)) / (2 * a)


def _band_noise(
    rng: np.random.Generator, n: int, dx: float, lam_min: float, lam_max: float, beta: float
) -> np.ndarray:
    """Unit-rms random profile with power ~ (1/wavelength)^-beta between the wavelengths."""
    m = 1 << int(np.ceil(np.log2(max(n, 2))))
    k = np.fft.rfftfreq(m, dx)  # cycles per metre
    band = (k >= 1.0 / lam_max) & (k <= 1.0 / lam_min)
    amp = np.zeros_like(k)
    amp[band] = k[band] ** (-beta / 2)
    spec = amp * (rng.normal(size=k.size) + 1j * rng.normal(size=k.size))
    x = np.fft.irfft(spec, m)[:n]
    rms = float(np.sqrt(np.mean(x**2)))
    return x / rms if rms > 0 else x


def _texture_grids(
    rng: np.random.Generator, x0: float, x1: float, dx: float, level: float
) -> tuple[np.ndarray, np.ndarray]:
    """Friction texture factor and height undulation (m) on a grid over [x0, x1].

    Friction varies by 3--8 % rms with wavelengths of 1--60 mm (50--1 Hz at
    the wiping speed), plus up to two slightly sticky or slippery spots; the
    table height undulates by 0.05--0.2 mm rms with wavelengths of 3--30 cm.
    """
    x = np.arange(x0, x1 + dx, dx)
    n = x.size
    tex = 1.0 + level * rng.uniform(0.03, 0.08) * _band_noise(rng, n, dx, 1e-3, 6e-2, 1.0)
    for _ in range(int(rng.integers(0, 3))):
        c = rng.uniform(x0, x1)
        w = rng.uniform(0.005, 0.02)
        tex += level * rng.uniform(-0.08, 0.1) * np.exp(-0.5 * ((x - c) / w) ** 2)
    hgt = level * rng.uniform(5e-5, 2e-4) * _band_noise(rng, n, dx, 0.03, 0.3, 2.0)
    hgt -= np.interp(0.0, x, hgt)  # table height 0 at the touch-down point
    return np.maximum(tex, 0.2), hgt


def _first(mask: np.ndarray, start: int = 0) -> int:
    idx = np.flatnonzero(mask[start:])
    return int(idx[0]) + start if idx.size else -1


def _smooth(x: np.ndarray, width: int) -> np.ndarray:
    if width <= 1:
        return x
    k = np.ones(width) / width
    return np.convolve(np.pad(x, (width // 2, width - 1 - width // 2), mode="edge"), k, "valid")


def _screw_spacing(kind: str, p: dict[str, float]) -> float:
    """Minimum distance of screws (m).

    At least ``SCREW_SPACING``, and far enough that a head has left the
    sponge's rear edge before the front edge catches on the next one; more
    where the recording is cut between two screws (at least two seconds of
    wiping).  Close events (``p["tight"]``, hard scenario) keep only a
    centimetre behind the rear edge, except where the recording is cut.
    """
    half_len = p["half_len"]
    if kind == "screw_2_split":
        spacing = max(SCREW_SPACING, 2 * half_len + 0.025) + 0.05
        return max(spacing, 2.0 * p["speed"])
    if p["tight"] > 0:
        return 2 * half_len + 0.01
    return max(SCREW_SPACING, 2 * half_len + 0.025)


def _min_box_length(kind: str, sc: Scenario, speed: float) -> float:
    """Shortest fixed box (m): a slide that is cut must leave room for the cut."""
    lo = sc.fixed_box_length[0]
    if kind.endswith("_split"):
        lo = max(lo, (2 * SLIDE_CUT_MARGIN + 0.4) * speed)
    return min(lo, sc.fixed_box_length[1])


def _draw_params(kind: str, sc: Scenario, rng: np.random.Generator) -> dict[str, float]:
    """Every scalar parameter of one recording (SI units)."""
    full_kind, kind = kind, base_kind(kind)
    p: dict[str, float] = {}
    p["sponge_angle"] = theta = _u(rng, sc.sponge_angle)
    ls, ws = _u(rng, sc.sponge_length), _u(rng, sc.sponge_width)
    p["half_len"] = 0.5 * (ls * np.cos(theta) + ws * np.sin(theta))
    p["half_wid"] = 0.5 * (ls * np.sin(theta) + ws * np.cos(theta))
    p["ks"] = _u(rng, sc.sponge_stiffness)
    p["c_ref"] = float(rng.uniform(0.006, 0.012))
    p["ds"] = float(rng.uniform(5.0, 15.0))
    p["mass"] = m = float(rng.uniform(2.0, 4.0))
    # stiff along the wipe, compliant across it and along the table normal
    p["kx"] = kx = float(rng.uniform(800.0, 2000.0))
    p["ky"] = ky = float(rng.uniform(500.0, 1200.0))
    p["kz"] = kz = float(rng.uniform(300.0, 900.0))
    zeta = float(rng.uniform(0.6, 1.0))
    p["dx"] = 2 * zeta * np.sqrt(kx * m)
    p["dy"] = 2 * zeta * np.sqrt(ky * m)
    p["dz"] = 2 * zeta * np.sqrt(kz * m)
    p["v_stribeck"] = float(rng.uniform(0.005, 0.015))
    p["sigma0"] = float(rng.uniform(200.0, 500.0))
    p["sigma1"] = float(rng.uniform(0.5, 2.0))
    p["sigma2"] = float(rng.uniform(0.0, 2.0))
    aniso = float(rng.uniform(0.8, 1.0))
    c, s = np.cos(theta), np.sin(theta)
    r = np.array([[c, -s], [s, c]])
    a = r @ np.diag([1.0, aniso]) @ r.T
    p["a00"], p["a01"], p["a10"], p["a11"] = (float(v) for v in a.ravel())
    p["speed"] = _u(rng, sc.speed)
    p["t_acc"] = float(rng.uniform(0.3, 0.6))
    # the fastest the wipe gets (a slow variation within it, hard scenario)
    p["speed_max"] = p["speed"] * (1.0 + 2.0 * sc.speed_variation)
    tight = sc.close_events > 0 and bool(rng.random() < sc.close_events)
    p["tight"] = float(tight)
    p["start_margin"] = start_m = TIGHT_START_MARGIN if tight else EVENT_START_MARGIN
    p["end_margin"] = end_m = TIGHT_END_MARGIN if tight else EVENT_END_MARGIN
    p["box_margin"] = TIGHT_START_MARGIN if tight else 0.06

    spacing = _screw_spacing(full_kind, p)
    need = {
        "screw_1": start_m + end_m + 0.02,
        "screw_2": start_m + end_m + spacing + 0.02,
        "screw_3": start_m + end_m + 2 * spacing + 0.02,
        "movable_box": p["box_margin"] + 0.07,
    }.get(kind, 0.0)
    if kind.startswith("slide"):
        need = 2 * p["half_len"] + start_m + end_m + _min_box_length(full_kind, sc, p["speed_max"])
    if full_kind == "plain_middle":
        need = MIDDLE_MIN_LENGTH
    lo, hi = sc.wipe_length
    if kind in ("force_inc", "force_dec"):
        # short wipes: the force changes quickly (but room for a cut far from the event)
        lo, hi = lo + 0.08 * (hi - lo), lo + 0.36 * (hi - lo)
    lo = min(max(lo, need), hi)
    p["wipe_length"] = length = float(rng.uniform(lo, hi)) if hi > lo else lo

    heavy = kind == "movable_box" and sc.heavy_box > 0 and bool(rng.random() < sc.heavy_box)
    box_range = sc.heavy_box_mass if heavy else sc.box_mass
    # forces: draw until the predicted sustained contact force stays under
    # MAX_FORCE (brief peaks of an impact or a catch may go above it)
    for _ in range(200):
        n0 = _u(rng, sc.normal_force)
        mu_k = _u(rng, sc.friction)
        mu_s = mu_k * _u(rng, sc.static_friction_ratio)
        rate = _u(rng, sc.force_rate) if kind in ("force_inc", "force_dec") else 0.0
        dn = rate * length / p["speed"]  # change over the wipe
        if dn > 0:
            # a tilted table: from a light touch up, or down to a light touch
            lo, hi = sc.normal_force
            light = lo + float(rng.uniform(-0.2, 0.3)) * min(lo, 0.5 * (hi - lo))
            n0 = light if kind == "force_inc" else light + dn
        n_peak = n0 + (dn if kind == "force_inc" else 0.0)
        fx_peak = max(mu_s * n0, mu_k * n_peak)
        box_m = _u(rng, box_range)
        box_mu = _u(rng, sc.box_friction)
        box_mus = box_mu * float(rng.uniform(1.3, 1.6))
        if kind == "movable_box":
            fx_peak = mu_k * n0 + box_mu * box_m * GRAVITY
        if kind.startswith("screw"):
            n_peak += 1.5
        if kind.startswith("slide"):
            fx_peak += 1.0
        if np.hypot(n_peak, fx_peak) <= MAX_FORCE:
            break
    p.update(n0=n0, mu_k=mu_k, mu_s=mu_s, force_change=dn, force_rate=rate)
    p.update(box_mass=box_m, box_mu_k=box_mu, box_mu_s=box_mus)

    # depth of the impedance set-point below the table for the force set-point
    c0 = _sponge_compression(p["ks"], p["c_ref"], n0)
    p["depth"] = c0 + n0 / kz
    k_tan = p["ks"] * (1 + 2 * c0 / p["c_ref"])
    k_eff = 1.0 / (1.0 / kz + 1.0 / k_tan)
    p["slope"] = 0.0
    if kind == "force_inc":
        p["slope"] = dn / (k_eff * length)
    elif kind == "force_dec":
        p["slope"] = -dn / (k_eff * length)
    if sc.table_tilt > 0:
        _tilt_table(p, kind, np.deg2rad(sc.table_tilt), k_eff, rng)
    return p


def _tilt_table(
    p: dict[str, float], kind: str, tilt: float, k_eff: float, rng: np.random.Generator
) -> None:
    """Tilt every table a little along and across the wipe (hard scenario).

    Along the wipe the normal force then changes slowly, without a label
    (by at most a third of its set-point over the wipe, and never above
    ``MAX_FORCE - 1``); a ``force_inc``/``force_dec`` table keeps its own
    slope.  Across the wipe the table normal leans sideways, so part of the
    normal force shows in y (``cross_tilt``, rad).
    """
    along = float(rng.uniform(-tilt, tilt))
    p["cross_tilt"] = float(rng.uniform(-tilt, tilt))
    if kind in ("force_inc", "force_dec", "free"):
        return
    span = k_eff * p["wipe_length"]
    cap = min(p["n0"] / 3.0, MAX_FORCE - 1.0 - p["n0"]) / span
    p["slope"] = float(np.clip(along, -p["n0"] / 3.0 / span, max(cap, 0.0)))


def _segments(
    kind: str, p: dict[str, float], sc: Scenario, rng: np.random.Generator
) -> list[Segment]:
    z0 = float(rng.uniform(0.06, 0.10))
    z_hover = float(rng.uniform(0.008, 0.02))
    z_wipe = float(rng.uniform(0.01, 0.03)) if kind == "free" else -p["depth"]
    z_up = float(rng.uniform(0.015, 0.03))
    length = p["wipe_length"]
    start = np.array([0.0, 0.0, z0])
    hover = np.array([0.0, 0.0, z_hover])
    down = np.array([0.0, 0.0, z_wipe])
    end = np.array([length, 0.0, z_wipe])
    # the release lifts and backs off a little along the path (up and back
    # towards the start, where the retreat goes anyway)
    back = float(rng.uniform(0.005, 0.02))
    up = np.array([length - back, 0.0, z_up])
    high = np.array([length - back, 0.0, z0])
    segs = [
        hold(start, rng.uniform(0.6, 1.4), "idle"),
        minimum_jerk(start, hover, rng.uniform(0.9, 1.4), "approach"),
        cruise(hover, down, rng.uniform(0.02, 0.04), 0.15, "descend"),
        hold(down, rng.uniform(0.0, 0.2), "dwell"),
        cruise(down, end, p["speed"], p["t_acc"], "wipe"),
        hold(end, rng.uniform(0.1, 0.35), "stop"),
        minimum_jerk(end, up, rng.uniform(0.5, 0.9), "release"),
        minimum_jerk(up, high, rng.uniform(1.0, 1.5), "lift"),
        minimum_jerk(high, start, rng.uniform(1.8, 2.8), "retreat"),
        hold(start, rng.uniform(0.1, 0.4), "rest"),
    ]
    if kind == "free":
        return segs
    # the hard scenario: speed that varies within the wipe, a bouncing
    # touch-down, a release that brushes the table again
    if sc.speed_variation > 0 or sc.hesitation > 0:
        wipe = segs[4]
        factor = hardness.speed_factor(
            rng, wipe.duration, p["t_acc"], sc.speed_variation, sc.hesitation
        )
        segs[4] = time_warp(wipe, factor)
    if sc.bounce > 0:
        if rng.random() < sc.bounce:
            segs[3:3] = hardness.bounce_segments(rng, down, p["depth"])
        if rng.random() < sc.bounce:
            at = [s.name for s in segs].index("release") + 1
            segs[at:at] = hardness.rebrush_segments(rng, up, p["depth"])
    return segs


def _environment(
    kind: str, p: dict[str, float], sc: Scenario, rng: np.random.Generator
) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Kind-specific objects: movable box, screws, fixed box beside the path."""
    spacing = _screw_spacing(kind, p)
    start_m, end_m = p["start_margin"], p["end_margin"]
    full_kind, kind = kind, base_kind(kind)
    length = p["wipe_length"]
    hl = p["half_len"]
    env = {
        "box_on": 0.0, "box_x0": 1e3, "box_k": 0.0, "box_d": 0.0, "box_cos": 1.0, "box_sin": 0.0,
        "wall_on": 0.0, "wall_side": 1.0, "wall_y": 1.0, "wall_xs": 0.0, "wall_xe": 0.0,
        "wall_k": 0.0, "wall_d": 0.0, "wall_mu": 0.0,
        "screw_r": 0.005, "screw_exit": 0.015, "screw_rho": 0.15, "screw_trel": 0.03,
        "box_h": 0.0, "wall_h": 0.0,
    }  # fmt: skip
    screws = {k: np.zeros(0) for k in ("x", "dn", "k", "ride")}
    if kind == "movable_box":
        at = float(rng.uniform(p["box_margin"], length - 0.07))  # tool position at impact
        phi = float(rng.uniform(-sc.box_angle, sc.box_angle))  # face nearly square to the path
        env.update(
            box_on=1.0, box_x0=at + hl, box_k=float(rng.uniform(3000.0, 8000.0)),
            box_d=float(rng.uniform(10.0, 40.0)), box_cos=np.cos(phi), box_sin=np.sin(phi),
            box_h=float(rng.uniform(0.03, 0.06)),
        )  # fmt: skip
    elif kind.startswith("screw"):
        k = int(kind.split("_")[1])
        slack = length - start_m - end_m - (k - 1) * spacing
        at = start_m + np.sort(rng.uniform(0, slack, k)) + spacing * np.arange(k)
        h = rng.uniform(sc.screw_height[0], sc.screw_height[1], k)
        ride = rng.uniform(0.003, 0.006, k)  # foam indentation before it rides over
        # peak of the catch (N): a few newtons, more on higher heads and under more load
        catch = rng.uniform(2.0, 4.0, k) * np.sqrt(h / 0.0035) * (1 + 0.1 * p["n0"])
        screws = {
            "x": at + hl + env["screw_r"] - ride,
            # a head of 8--12 mm indents the foam locally: 100--300 N per metre of height
            "dn": rng.uniform(100.0, 300.0, k) * h,
            "k": catch / ride,
            "ride": ride,
        }
        env["screw_rho"] = float(rng.uniform(0.1, 0.2))
        env["screw_exit"] = float(rng.uniform(0.01, 0.02))
    elif kind.startswith("slide"):
        side = 1.0 if kind.startswith("slide_left") else -1.0
        room = length - 2 * hl - start_m - end_m
        blen = min(
            max(_u(rng, sc.fixed_box_length), _min_box_length(full_kind, sc, p["speed_max"])),
            room,
        )
        xs = start_m + hl + float(rng.uniform(0.0, max(room - blen, 0.0)))
        env.update(
            wall_on=1.0, wall_side=side, wall_y=p["half_wid"] - _u(rng, sc.slide_overlap),
            wall_xs=xs, wall_xe=xs + blen, wall_k=float(rng.uniform(4e4, 1e5)),
            wall_d=float(rng.uniform(20.0, 100.0)), wall_mu=float(rng.uniform(0.15, 0.35)),
            wall_h=float(rng.uniform(0.03, 0.05)),
        )  # fmt: skip
    return env, screws


def _label_steps(
    kind: str, diag: np.ndarray, release: np.ndarray, ph: Phases, rate: float, p: dict
) -> dict[str, list[int]]:
    """Event times in physics steps, where a labeller would mark them."""
    kind = base_kind(kind)
    if kind == "free":
        return {}
    normal = diag[:, 0]
    step = {k: round(v * rate) for k, v in ph.starts.items()}
    onset, stop, rel = step["wipe"], step["stop"], step["release"]
    ev: dict[str, list[int]] = {}
    ev["wipe_start"] = [_first(normal >= 0.25 * p["n0"])]  # a quarter of the set-point
    before = float(np.median(normal[stop:rel]))
    ev["wipe_end"] = [_first(normal <= 0.75 * before, rel)]
    if kind == "movable_box":
        i0 = _first(diag[:, 1] > 0)
        w = int(0.4 * rate)
        ev["movable_box"] = [i0 + int(np.argmax(diag[i0 : i0 + w, 1]))]
    elif kind.startswith("screw"):
        ev["fixed_screw"] = [int(i) for i in release]
    elif kind.startswith("slide"):
        side = "left" if kind.startswith("slide_left") else "right"
        fw = diag[:, 2]
        touch = np.flatnonzero(fw > 0.05 * fw.max())
        span = touch[-1] - touch[0]
        plateau = float(np.median(fw[touch[0] + span // 4 : touch[-1] - span // 4 + 1]))
        on = np.flatnonzero(fw >= 0.5 * plateau)  # the middle of the rise
        ev[f"slide_{side}_start"] = [int(on[0])]
        ev[f"slide_{side}_end"] = [int(on[-1])]  # and of the fall
    elif kind == "force_inc":
        ev[kind] = [stop]  # where the increase ends: the largest force
    elif kind == "force_dec":
        ev[kind] = [onset + round(0.5 * p["t_acc"] * rate)]  # where the decrease begins
    for lab, idx in ev.items():
        if any(i < 0 for i in idx):
            raise RuntimeError(f"simulator: event {lab} of a {kind} recording did not happen")
    return ev


def _cut_allowed(
    kind: str, events: dict[str, list[int]], ph: Phases, rate: float, n: int, shrink: float
) -> np.ndarray:
    """Return where a cut may go, with every margin times ``shrink`` (see :func:`_cut`)."""

    def margin(seconds: float) -> int:
        m = round(seconds * rate)
        return m if shrink == 1.0 else round(m * shrink)

    m = margin(CUT_MARGIN)
    base = base_kind(kind)
    lo = round((ph.starts["wipe"] + ONSET_CUT_MARGIN) * rate)
    hi = round(ph.starts["stop"] * rate) - m
    if base.startswith("slide"):
        side = "left" if base.startswith("slide_left") else "right"
        a, b = events[f"slide_{side}_start"][0], events[f"slide_{side}_end"][0]
        ms = min(margin(SLIDE_CUT_MARGIN), max(m, (b - a - round(0.4 * rate)) // 2))
        lo, hi = a + ms, b - ms
    elif base == "screw_2":
        lo, hi = events["fixed_screw"][0] + m, events["fixed_screw"][1] - m
    allowed = np.zeros(n, dtype=bool)
    allowed[max(lo, 1) : max(min(hi + 1, n - 1), 1)] = True
    for lab, idx in events.items():
        mm = margin(FORCE_CUT_MARGIN) if lab in ("force_inc", "force_dec") else m
        for i in idx:
            allowed[max(0, i - mm) : i + mm + 1] = False
    return allowed


def _cut(
    kind: str,
    events: dict[str, list[int]],
    ph: Phases,
    rate: float,
    n: int,
    rng: np.random.Generator,
) -> int | None:
    """Sample index where a split or truncated recording is cut (None: not cut).

    A slide is cut between its start and end, two screws between them, any
    other recording somewhere in the wipe; never closer than ``CUT_MARGIN``
    to an event or to the stop, ``ONSET_CUT_MARGIN`` after the motion onset
    and ``FORCE_CUT_MARGIN`` from the label of a slow change of the normal
    force (a piece keeps enough of the ramp to show it).
    """
    if not (kind.endswith("_split") or kind.endswith("_truncated")):
        return None
    # a fast or uneven wipe (hard scenario) may leave no room with the full
    # margins: then they shrink, down to a third
    for shrink in (1.0, 0.75, 0.5, 0.35):
        allowed = _cut_allowed(kind, events, ph, rate, n, shrink)
        choices = np.flatnonzero(allowed)
        if choices.size:
            return int(rng.choice(choices))
    raise RuntimeError(f"simulator: no room to cut a {kind} recording")


def _middle(events: dict[str, list[int]], rate: float, rng: np.random.Generator) -> tuple[int, int]:
    """Return the piece ``(start, stop)`` kept of a ``plain_middle`` recording.

    It lies inside the wipe, ``MIDDLE_MARGIN`` after the touch-down and before
    the release, and is at least ``MIDDLE_MIN_PIECE`` long where the wipe
    has room for that.
    """
    m = round(MIDDLE_MARGIN * rate)
    lo, hi = events["wipe_start"][0] + m, events["wipe_end"][0] - m
    if hi - lo < round(rate):
        raise RuntimeError("simulator: no room for the middle piece of a plain_middle recording")
    length = int(rng.integers(min(round(MIDDLE_MIN_PIECE * rate), hi - lo), hi - lo + 1))
    start = int(rng.integers(lo, hi - length + 1))
    return start, start + length


def _read_torques(
    sc: Scenario,
    sim: dict[str, np.ndarray],
    env: dict[str, float],
    p: dict[str, float],
    sensor: SensorModel,
    rng: np.random.Generator,
) -> np.ndarray:
    """Read the torque channels (n, 3), sensor frame, physics rate, from their own ``rng``."""
    lever = _u(rng, sc.lever_arm)
    geo = {
        "lever": lever,
        "com": lever * float(rng.uniform(0.4, 0.7)),
        "height": float(rng.uniform(0.005, 0.02)),
        "mass": sensor.tool_mass,
        "half_len": p["half_len"],
        "half_wid": p["half_wid"],
    }
    tau = wrench.contact_torque(
        sim["force"], sim["acc"], sim["diag"], sim["p_cmd"], sim["v_cmd"], env, geo
    )
    if "cross_tilt" in p:
        tau = tau @ rot_x(p["cross_tilt"]).T
    channels = sensor.torque_channels(rng, sc)
    raw = channels.read(tau @ sim["to_world"].T, sim["acc"], sc.physics_rate, rng)
    if "vibration" in sim:
        raw += wrench.vibration_torque(sim["vibration"], geo["com"])
    return raw


def simulate_recording(
    kind: str,
    scenario: Scenario,
    rng: np.random.Generator,
    *,
    mount_yaw: float = 0.0,
    keep_truth: bool = False,
    dims: int = 3,
) -> Recording:
    """Simulate one recording of ``kind`` (see ``RECORDING_KINDS``).

    Parameters
    ----------
    kind : str
        Recording kind.
    scenario : Scenario
        Parameter ranges.
    rng : numpy.random.Generator
        Source of every random draw of this recording.
    mount_yaw : float, default 0
        Rotation of the sensor against the gripper about the tool axis (rad),
        a property of the robot, the same for all its recordings.
    keep_truth : bool, default False
        Keep the noise-free physics (:class:`RecordingTruth`).
    dims : {3, 6}, default 3
        3: forces; 6: the wrench, forces then torques about the sensor's
        origin (N m).  The torques draw from a child of ``rng``, so the
        forces are the same for both.

    Returns
    -------
    Recording
        The motion-frame series at ``scenario.rate``, the labelled events
        (sample indices) and, for split kinds, the cut index.

    Examples
    --------
    >>> import numpy as np
    >>> rec = simulate_recording("plain", Scenario(), np.random.default_rng(0))
    >>> sorted(rec.events), rec.series.shape[1]
    (['wipe_end', 'wipe_start'], 3)
    """
    if dims not in (3, 6):
        raise ValueError(f"dims must be 3 (forces) or 6 (forces and torques), got {dims!r}")
    sc = scenario
    rate = sc.physics_rate
    dt = 1.0 / rate
    p = _draw_params(kind, sc, rng)
    segs = _segments(base_kind(kind), p, sc, rng)
    p_cmd, v_cmd, ph = sample_segments(segs, rate)
    if sc.press_changes > 0 and base_kind(kind) not in ("free", "force_inc", "force_dec"):
        # the pressing force steps up or down mid-wipe (hard scenario; a slow
        # change of a tilted table is a class of its own and keeps its ramp)
        window = (ph.starts["wipe"] + p["t_acc"] + 0.3, ph.starts["stop"] - 0.5)
        top = min(1.6, (MAX_FORCE - 1.0) / max(p["n0"], 1e-9))
        hardness.press_steps(
            rng, p_cmd, v_cmd, rate, window, p["depth"], sc.press_changes, max_level=top
        )
    env, screws = _environment(kind, p, sc, rng)
    gx0, gdx = -0.15, 2e-4
    tex, hgt = _texture_grids(rng, gx0, p["wipe_length"] + 0.25, gdx, sc.texture)
    if sc.stick_slip > 0 and base_kind(kind) != "free" and rng.random() < sc.stick_slip:
        x = gx0 + gdx * np.arange(tex.size)
        tex = tex * hardness.stick_slip_patches(rng, x, 0.01, p["wipe_length"])
    values = {name: p.get(name, env.get(name, 0.0)) for name in physics.PARAM_NAMES}
    values.update(grid_x0=gx0, grid_dx=gdx, box_mass=p["box_mass"])
    values["box_mu_s"], values["box_mu_k"] = p["box_mu_s"], p["box_mu_k"]
    par = physics.pack_params(**values)
    force, acc, diag, release = physics.integrate(
        p_cmd, v_cmd, par, hgt, tex, screws["x"], screws["dn"], screws["k"], screws["ride"], dt
    )
    steps = _label_steps(kind, diag, release, ph, rate, p)

    # sensor and the paper's pipeline
    wipe_yaw = float(rng.uniform(-np.pi, np.pi))
    sensor = SensorModel.draw(
        rng, sc, wipe_yaw=wipe_yaw, sponge_angle=p["sponge_angle"], mount_yaw=mount_yaw
    )
    to_world = rot_z(wipe_yaw)
    contact = force
    if "cross_tilt" in p:  # the table leans across the wipe (hard scenario)
        contact = force @ rot_x(p["cross_tilt"]).T
    raw = sensor.read(contact @ to_world.T, acc @ to_world.T, rate, rng)
    sim = {"force": force, "acc": acc, "diag": diag, "p_cmd": p_cmd, "v_cmd": v_cmd}
    sim["to_world"] = to_world
    if sc.vibration > 0:
        sim["vibration"] = hardness.vibration(rng, v_cmd, rate, sc.vibration)
        raw += sim["vibration"]
    direction = to_world[:, 0]
    motion = to_motion_frame(raw, sensor.r_believed, wipe_direction=direction)
    series = resample(motion, rate, sc.rate)
    if dims == 6:
        raw_t = _read_torques(sc, sim, env, p, sensor, rng.spawn(1)[0])
        motion_t = to_motion_frame(raw_t, sensor.r_believed, wipe_direction=direction)
        series = np.hstack([series, resample(motion_t, rate, sc.rate)])
    n_out = series.shape[0]

    events: dict[str, list[int]] = {}
    for lab, idx in steps.items():
        out = []
        for i in idx:
            t = i / rate + rng.normal(0.0, sc.label_jitter)
            out.append(int(np.clip(round(t * sc.rate), 0, n_out - 1)))
        events[lab] = sorted(out)

    cut = _cut(kind, events, ph, sc.rate, n_out, rng)
    keep = _middle(events, sc.rate, rng) if kind.endswith("_middle") else None

    truth = None
    if keep_truth:
        motion_truth = force.copy()
        motion_truth[:, 1] *= -1.0  # task frame (y left, z up) -> motion frame (y right, z down)
        motion_truth[:, 2] *= -1.0
        truth = RecordingTruth(rate, motion_truth, diag, p_cmd, ph, {**p, **env}, steps)
    return Recording(kind, series, events, cut, truth, keep)
