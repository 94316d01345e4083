"""Online detection (§3.6): a streaming detector equal to the offline one.

:class:`StreamingDetector` consumes a force/torque stream one sample (or one
block) at a time and reports each event as soon as the relative-minimum rule
of Alg. 4 can no longer change its mind about it.  On any series, the union
of what :meth:`StreamingDetector.update` returns plus what
:meth:`StreamingDetector.finish` returns is exactly
:func:`mtshapelets.detection.detect_shapelet` unioned over the shapelets
(same labels, indices and distances), whatever the block sizes.

Latency
-------
For a shapelet of length ``l`` and minimum order ``k``
(:func:`mtshapelets.detection.minima_order`), profile offset ``i`` (event
index ``i + l // 2``) is a strict minimum iff it is below the profile at
offsets ``i - k .. i + k``.  Offset ``i + k`` compares the shapelet with
samples ``i + k .. i + k + l - 1``, so the event is decided when sample
``i + k + l - 1`` arrives, and reported by that very update::

    latency = k + l - 1 - l // 2      samples after the event index

which is also the worst case: every event confirmed by :meth:`update` has
exactly this latency, events confirmed by :meth:`finish` (the last ``k``
offsets, where the offline rule compares only with the offsets that exist)
have a smaller one, measured to the last sample of the stream.

Memory per shapelet is constant: the samples of its longest window (one ring
of ``max(l)`` samples shared by all shapelets) and the last ``2 k + 1``
profile values.  The window statistics are recomputed two-pass over the
ring on every sample, which costs ``O(l)`` like the distance itself and keeps
the profile bit-identical to the offline kernel (see
``docs/decisions/streaming-bit-exact.md``).

Sample times
------------
A stream that drops samples (a loaded network, a busy logger) keeps its
clock when every sample comes with its time: ``update(x, t=...)`` with the
detector built for the model's sampling rate (``rate=``, or
:meth:`StreamingDetector.from_model`).  Each sample is placed on the model's
grid relative to the previous one (:func:`mtshapelets._clock.grid_step`:
``round((t - phase) * rate)`` steps after the grid time ``phase`` of the
previous sample, a phase that follows the stamps slowly), so the jitter of
single stamps moves nothing and a clock that runs a little fast or slow
never accumulates an error.  The grid samples in between
(a short gap) are filled by linear interpolation between the two samples
around it; a gap longer than ``max_gap`` seconds ends the series there (the
events among its last offsets are reported as by :meth:`finish`), resets the
detector and is recorded in :attr:`StreamingDetector.gaps`.  A time that does
not advance the clock by at least half a period (a duplicate, a sample out of
order) is skipped with a :class:`TimeStampWarning` that names it.  Events
then carry their time on the sensor clock (:class:`TimedEvent`) and an
``index`` on the grid counted from the stream's first sample, gaps included
(the time of a sample is its grid time, which differs from its stamp by the
smoothed-out jitter).
The choice of interpolation and the default ``max_gap`` are measured in
``docs/decisions/streaming-clock.md``.  Without times nothing of this
applies: every sample is the next grid sample, as before.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import types

from mtshapelets._bank import SigmaMin, check_metric, check_sigma_min, kernel_array, kernel_floor
from mtshapelets._clock import grid_step
from mtshapelets._disjunction import UnionBuffer
from mtshapelets._kernels import stats as _ks
from mtshapelets._kernels import streaming as _kst
from mtshapelets.detection import RULES, merge_gap, minima_order
from mtshapelets.errors import DataError, TimeStampWarning
from mtshapelets.shapelet import Event, Shapelet

__all__ = [
    "Gap",
    "StreamRules",
    "StreamingDetector",
    "TimeStampWarning",
    "TimedEvent",
    "confirmation_latency",
]

#: Default ``max_gap`` in lengths of the model's longest shapelet (measured in
#: ``docs/decisions/streaming-clock.md``).
MAX_GAP_SHAPELETS = 2.0

_F64 = np.dtype(np.float64)


@dataclass(frozen=True)
class StreamRules:
    """The default learner's rules online (:meth:`ShapeletEventDetector.stream` fills them).

    Attributes
    ----------
    detection : {"minima", "excursion"}
        Alg. 4's relative minima, or one event per below-``delta`` excursion
        (runs closer than ``merge_window`` shapelet lengths merged).
    merge_window : float
        Gap the excursion rule bridges, as a fraction of the shapelet length.
    count_caps : sequence of (int or None), or None
        Per shapelet, the most events kept: online the first ``cap`` since
        construction or :meth:`StreamingDetector.reset` (the causal
        counterpart of the offline per-series cap, which keeps those of
        smallest distance).  ``None``: no cap.
    unions : mapping of str to int, or None
        Per label with several shapelets, the gap of the union of their
        events (:func:`mtshapelets._disjunction.union_events`): its events
        are held until no shapelet of the label can still report an earlier
        one, then merged as offline (and capped per label).  ``None``: none.

    Examples
    --------
    >>> StreamRules("excursion").merge_window
    0.5
    """

    detection: str = "minima"
    merge_window: float = 0.5
    count_caps: Sequence[int | None] | None = None
    unions: Mapping[str, int] | None = None


#: with the excursion rule, the clock keeps the times of this many longest
#: shapelet lengths beyond the latency (an excursion longer than that gets the
#: time of a later sample)
_EXCURSION_RING = 64

_SIG_ONE = types.int64(types.float64[:], types.float64[::1], types.int64[::1])


def confirmation_latency(length: int, minima_window: float = 0.5) -> int:
    """Return the samples between an event's index and the sample that confirms it online.

    ``k + l - 1 - l // 2`` with ``k = minima_order(l, minima_window)``; see
    the module docstring for the derivation.

    Examples
    --------
    >>> confirmation_latency(33), confirmation_latency(33, minima_window=1.0)
    (32, 49)
    >>> confirmation_latency(1)
    1
    """
    length = int(length)
    if length < 1:
        raise ValueError(f"shapelet length must be >= 1, got {length}")
    return minima_order(length, minima_window) + length - 1 - length // 2


def _entry_point(dispatcher: object, sig: object) -> object:
    """Return the compiled function behind ``dispatcher`` for ``sig`` (no type dispatch).

    Falls back to the dispatcher itself where there is none (e.g. under
    ``NUMBA_DISABLE_JIT=1``).
    """
    compile_ = getattr(dispatcher, "compile", None)
    if compile_ is None:
        return dispatcher
    entry = compile_(sig)
    return entry if callable(entry) else dispatcher


@dataclass(frozen=True)
class TimedEvent(Event):
    """An :class:`~mtshapelets.Event` of a stream fed with sample times.

    ``index`` counts grid samples from the stream's first sample (filled
    samples and the grid samples of a long gap included) and ``time`` is the
    event's time on the sensor clock, in the unit of the times given
    (seconds): the time of the sample at ``index``, interpolated where that
    sample was filled in.

    Examples
    --------
    >>> TimedEvent("push", 42, 0.12, 16, 101.68)
    TimedEvent(label='push', index=42, distance=0.12, latency=16, time=101.68)
    """

    time: float = math.nan

    @classmethod
    def shifted(cls, event: Event, base: int, time: float) -> TimedEvent:
        """Return ``event`` (indexed from grid sample ``base``) at ``base + index``, timed.

        Examples
        --------
        >>> TimedEvent.shifted(Event("push", 2, 0.12, 16), 40, 101.68)
        TimedEvent(label='push', index=42, distance=0.12, latency=16, time=101.68)
        """
        return cls(event.label, base + event.index, event.distance, event.latency, float(time))


@dataclass(frozen=True)
class Gap:
    """A gap in a time-stamped stream longer than ``max_gap``: the detector was reset.

    Attributes
    ----------
    start : float
        Time of the last sample before the gap.
    end : float
        Time of the first sample after it.
    index : int
        Grid index (counted like :attr:`TimedEvent.index`) of that sample,
        the first of the new series.
    missing : int
        Grid samples that lie inside the gap, never seen by the detector.

    Examples
    --------
    >>> Gap(start=1.2, end=3.0, index=75, missing=44).duration
    1.8
    """

    start: float
    end: float
    index: int
    missing: int

    @property
    def duration(self) -> float:
        """``end - start``: seconds between the samples on either side."""
        return self.end - self.start


class _Clock:
    """The time-keeping state of a stream fed with sample times (see ``Sample times``)."""

    __slots__ = ("base", "g_last", "gaps", "phase", "ring", "t_last", "tau", "x_last")

    def __init__(self, ring: int) -> None:
        self.ring = ring
        self.tau = np.empty(ring)  # time of grid sample g at tau[g % ring]
        self.t_last: float | None = None
        self.x_last: np.ndarray | None = None
        self.phase = 0.0  # grid time of the last sample (_clock.grid_step)
        self.g_last = -1  # grid index of the last sample fed
        self.base = 0  # grid index of the detector's sample 0
        self.gaps: list[Gap] = []


def _fill_rows(
    x0: np.ndarray, x1: np.ndarray, t0: float, t1: float, steps: int, fill: str
) -> tuple[np.ndarray, np.ndarray]:
    """Return the ``steps - 1`` grid samples strictly between two samples and their times."""
    frac = np.arange(1, steps) / steps
    times = t0 + frac * (t1 - t0)
    if fill == "hold":
        return np.repeat(x0[None, :], steps - 1, axis=0), times
    return x0[None, :] + frac[:, None] * (x1 - x0)[None, :], times


class StreamingDetector:
    """Online Alg. 4: events as soon as they are confirmed, equal to offline detection.

    Usually obtained from a fitted model with
    :meth:`mtshapelets.ShapeletEventDetector.stream`.

    Parameters
    ----------
    shapelets : sequence of Shapelet
        The shapelets to match (typically one per class).
    sigma_min : float or sequence of float
        Smallest standard deviation divided out by the z-normalisation
        (Eq. 2), or one floor per channel (``n_dims`` values; see
        :func:`mtshapelets.distance.distance_profile`).
    metric : {"manhattan", "euclidean"}
    minima_window : float
        Order of the relative-minimum rule as a fraction of the shapelet
        length (:func:`mtshapelets.detection.minima_order`).
    n_dims : int
        Dimensions ``D`` of every sample.
    rate : float, optional
        The model's sampling rate in Hz: the grid that samples given with
        times (``update(x, t=...)``) are placed on.  Needed only for those.
    max_gap : float, optional
        Longest time in seconds between two consecutive samples that is
        filled in; a longer gap resets the detector (see ``Sample times`` in
        the module docs).  Default: ``MAX_GAP_SHAPELETS`` times the longest
        shapelet, in seconds at ``rate``.  ``math.inf`` fills every gap.
    rules : StreamRules, optional
        Detection rule and count caps of the default learner (default: Alg.
        4's relative minima, no cap).

    Notes
    -----
    Samples are numbered from 0 at construction (or :meth:`reset`); an
    :class:`~mtshapelets.Event` ``index`` counts in those samples and its
    ``latency`` is the index of the sample whose arrival confirmed it minus
    ``index`` (:func:`confirmation_latency` for events returned by
    :meth:`update`).  A sample or block containing NaN or inf is refused with
    a :class:`~mtshapelets.DataError` and leaves the state untouched (nothing
    of that block is consumed).  Not thread-safe: feed one stream from one
    thread.

    Examples
    --------
    >>> import numpy as np
    >>> bump = np.r_[np.zeros(10), np.hanning(9), np.zeros(10)]
    >>> series = np.c_[np.r_[bump, bump], np.zeros(58)]
    >>> s = Shapelet("bump", bump[5:24, None], (0,), delta=0.3, info_gain=1.0, density=0.0)
    >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=2)
    >>> events = []
    >>> for sample in series:
    ...     events += stream.update(sample)
    >>> events += stream.finish()
    >>> [(e.label, e.index, e.latency) for e in events]
    [('bump', 14, 18), ('bump', 43, 14)]

    The same series at 10 Hz with times, two samples lost (filled in):

    >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=2, rate=10.0)
    >>> t = 100.0 + np.arange(58) / 10
    >>> keep = np.ones(58, dtype=bool)
    >>> keep[[20, 40]] = False
    >>> events = stream.update(series[keep], t=t[keep]) + stream.finish()
    >>> [(e.label, e.index, round(e.time, 3)) for e in events]
    [('bump', 14, 101.4), ('bump', 43, 104.3)]
    """

    def __init__(
        self,
        shapelets: Sequence[Shapelet],
        *,
        sigma_min: SigmaMin,
        metric: str = "manhattan",
        minima_window: float = 0.5,
        n_dims: int,
        rate: float | None = None,
        max_gap: float | None = None,
        rules: StreamRules | None = None,
    ) -> None:
        euclid = check_metric(metric)
        rules = StreamRules() if rules is None else rules
        rule, merge_window, count_caps = rules.detection, rules.merge_window, rules.count_caps
        if rule not in RULES:
            raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
        if isinstance(n_dims, bool) or not isinstance(n_dims, int | np.integer) or n_dims < 1:
            raise ValueError(f"n_dims must be a positive integer, got {n_dims!r}")
        n_dims = int(n_dims)
        sig = check_sigma_min(sigma_min, n_dims)
        floor, self._scale = kernel_floor(sig)
        shps = tuple(shapelets)
        for i, s in enumerate(shps):
            if not isinstance(s, Shapelet):
                raise TypeError(f"shapelets[{i}] is a {type(s).__name__}, expected a Shapelet")
            if min(s.dims) < 0 or max(s.dims) >= n_dims:
                raise ValueError(
                    f"shapelet {i} ({s.label!r}) uses dims {s.dims}, out of range for "
                    f"samples with n_dims={n_dims}"
                )
            if not np.isfinite(s.values).all():
                raise ValueError(f"shapelet {i} ({s.label!r}) has NaN or inf values")
        self._shapelets = shps
        self._labels = tuple(s.label for s in shps)
        self._sigma_min = sig
        self._metric = metric
        self._minima_window = float(minima_window)
        self._n_dims = n_dims
        self._rule = rule
        self._merge_window = float(merge_window)
        if rule == "excursion":
            orders = [merge_gap(s.length, merge_window) for s in shps]
        else:
            orders = [minima_order(s.length, minima_window) for s in shps]
        self._orders = tuple(orders)
        self._half = tuple(s.length // 2 for s in shps)
        self._caps = self._check_caps(count_caps, len(shps))
        self._emitted = [0] * len(shps)
        self._capping = any(c is not None for c in self._caps)
        self._union = self._check_unions(rules.unions)
        self._waiting = False  # the union holds events not yet final
        self._F, self._I = self._pack(shps, orders, floor, euclid, n_dims, rule == "excursion")
        n_shp = len(shps)
        o = int(self._I[_kst.H_I_OUT])
        self._out_i = self._I[o : o + 3 * n_shp].reshape(n_shp, 3)
        f = int(self._I[_kst.H_F_OUTD])
        self._out_d = self._F[f : f + n_shp]
        self._one = _entry_point(_kst.update_one, _SIG_ONE)
        if self._scale is not None:
            # one floor per channel: the kernels see every sample divided by it
            self._one = _scaled_entry(self._one, self._scale)
        self._rate, self._max_gap = self._check_clock(rate, max_gap)
        self._fill = "linear"  # measured against "hold": docs/decisions/streaming-clock.md
        self._clock: _Clock | None = None  # set by the first update with times

    @staticmethod
    def _check_caps(count_caps: object, n_shp: int) -> tuple[int | None, ...]:
        if count_caps is None:
            return (None,) * n_shp
        caps = tuple(count_caps)  # type: ignore[arg-type]
        if len(caps) != n_shp:
            raise ValueError(
                f"count_caps must hold one entry per shapelet ({n_shp}), got {len(caps)}"
            )
        for c in caps:
            if c is not None and (isinstance(c, bool) or not isinstance(c, int) or c < 1):
                raise ValueError(f"count_caps entries must be None or integers >= 1, got {c!r}")
        return caps

    def _check_unions(self, unions: Mapping[str, int] | None) -> UnionBuffer | None:
        """Return the buffer of the labels whose shapelets' events are merged (``None``: none)."""
        if not unions:
            return None
        first: dict[str, int] = {}
        for k, lab in enumerate(self._labels):
            first.setdefault(lab, k)
        for lab, gap in unions.items():
            if lab not in first or isinstance(gap, bool) or not isinstance(gap, int) or gap < 0:
                raise ValueError(f"unions: {lab!r} -> {gap!r} needs a label and a gap >= 0")
        return UnionBuffer(unions, {lab: self._caps[first[lab]] for lab in unions})

    def _bounds(self) -> dict[str, float]:
        """Per union label, the smallest index an event not yet reported may still have."""
        n = self.n_seen
        out: dict[str, float] = {}
        r0 = int(self._I[_kst.H_I_RUN])
        for k, (s, o, h) in enumerate(zip(self._shapelets, self._orders, self._half, strict=True)):
            if s.label not in self._union.gaps:
                continue
            if self._rule == "excursion":
                is_open = self._I[r0 + 3 * k] == 1
                b = int(self._I[r0 + 3 * k + 1]) + h if is_open else n - s.length + 1 + h
            else:
                b = n - (o + s.length - 1 - h)
            out[s.label] = min(out.get(s.label, math.inf), b)
        return out

    def _check_clock(
        self, rate: float | None, max_gap: float | None
    ) -> tuple[float | None, float | None]:
        if rate is not None:
            if isinstance(rate, bool) or not isinstance(rate, int | float | np.number):
                raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
            if not (math.isfinite(rate) and rate > 0):
                raise ValueError(f"rate must be a positive number of Hz, got {rate!r}")
            rate = float(rate)
        if max_gap is not None:
            if isinstance(max_gap, bool) or not isinstance(max_gap, int | float | np.number):
                raise ValueError(f"max_gap must be a positive number of seconds, got {max_gap!r}")
            if not max_gap > 0:
                raise ValueError(f"max_gap must be a positive number of seconds, got {max_gap!r}")
            max_gap = float(max_gap)
        elif rate is not None:
            longest = max((s.length for s in self._shapelets), default=1)
            max_gap = MAX_GAP_SHAPELETS * longest / rate
        return rate, max_gap

    @classmethod
    def from_model(
        cls, model: Any, *, rate: float | None = None, max_gap: float | None = None
    ) -> StreamingDetector:
        """Build the streaming detector of a fitted model, on the model's sampling grid.

        Like :meth:`mtshapelets.ShapeletEventDetector.stream`, with ``rate``
        (default: the rate the model was fitted with, ``model.rate_``) and
        ``max_gap`` set for samples given with times.

        Examples
        --------
        >>> import numpy as np
        >>> from mtshapelets import ShapeletEventDetector
        >>> x = [np.r_[np.zeros(20), np.hanning(8), np.zeros(20)][:, None] for _ in range(4)]
        >>> x += [np.zeros((48, 1)) + 0.01 * np.arange(48)[:, None] for _ in range(4)]
        >>> y = [{"bump"}] * 4 + [set()] * 4
        >>> det = ShapeletEventDetector(sl_max=10, n_lengths=1).fit(x, y, rate=50.0)
        >>> stream = StreamingDetector.from_model(det)
        >>> stream.rate, stream.max_gap
        (50.0, 0.4)
        """
        base = model.stream()
        if rate is None:
            rate = getattr(model, "rate_", None)
        return cls(
            base.shapelets,
            sigma_min=base.sigma_min,
            metric=base.metric,
            minima_window=base.minima_window,
            n_dims=base.n_dims,
            rate=rate,
            max_gap=max_gap,
            rules=StreamRules(
                base._rule,
                base._merge_window,
                base._caps,
                None if base._union is None else base._union.gaps,
            ),
        )

    # ------------------------------------------------------------------ state
    @staticmethod
    def _pack(
        shps: tuple[Shapelet, ...],
        orders: list[int],
        sigma_min: float,
        euclid: bool,
        dd: int,
        excursion: bool = False,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Lay the whole state out in one float and one int array (see the kernel module)."""
        n_shp = len(shps)
        cap = max((s.length for s in shps), default=1)
        pairs: dict[tuple[int, int], int] = {}
        cell_keys: list[tuple[int, int]] = []  # (length, dim) of every shapelet column
        q_parts: list[np.ndarray] = []
        shp_rows: list[list[int]] = []
        q_off = 0
        h_off = 0
        for s, order in zip(shps, orders, strict=True):
            length = s.length
            row = [0] * _kst.SHP_FIELDS
            row[_kst.S_LEN] = length
            row[_kst.S_K] = len(s.dims)
            row[_kst.S_ORDER] = order
            row[_kst.S_CELL] = len(cell_keys)
            row[_kst.S_Q] = q_off
            row[_kst.S_HIST] = h_off
            hlen = 1 if excursion else 2 * order + 1
            row[_kst.S_HLEN] = hlen
            row[_kst.S_RULE] = _kst.RULE_EXCURSION if excursion else _kst.RULE_MINIMA
            shp_rows.append(row)
            for x, dim in enumerate(s.dims):
                cell_keys.append((length, dim))
                # the offline path z-normalises the (already normalised) values again
                q_parts.append(_ks.znorm_1d(kernel_array(s.values[:, x]), sigma_min))
            q_off += length * len(s.dims)
            h_off += hlen
        # the window statistics of each distinct (length, dim) are computed once
        # per sample and shared by every shapelet column that needs them
        for key in sorted(set(cell_keys)):
            pairs[key] = len(pairs)
        cells = [(pairs[key], key[1]) for key in cell_keys]
        n_pair = len(pairs)

        f_sizes = {
            "buf": dd * 2 * cap,
            "hist": h_off,
            "q": q_off,
            "delta": n_shp,
            "mu": n_pair,
            "sc": n_pair,
            "outd": n_shp,
            "sigma": 1,
            "run": n_shp,
        }
        f_at: dict[str, int] = {}
        pos = 0
        for name, size in f_sizes.items():
            f_at[name] = pos
            pos += size
        F = np.zeros(pos)
        if q_parts:
            F[f_at["q"] : f_at["q"] + q_off] = np.concatenate(q_parts)
        F[f_at["delta"] : f_at["delta"] + n_shp] = [s.delta for s in shps]
        F[f_at["sigma"]] = sigma_min

        i_sizes = {
            "header": _kst.HEADER,
            "shp": n_shp * _kst.SHP_FIELDS,
            "pair": 2 * n_pair,
            "cell": 2 * len(cells),
            "out": 3 * n_shp,
            "run": 3 * n_shp,
        }
        i_at: dict[str, int] = {}
        pos = 0
        for name, size in i_sizes.items():
            i_at[name] = pos
            pos += size
        I = np.zeros(pos, dtype=np.int64)
        header = {
            _kst.H_N: 0,
            _kst.H_D: dd,
            _kst.H_CAP: cap,
            _kst.H_S: n_shp,
            _kst.H_P: n_pair,
            _kst.H_EUCLID: int(euclid),
            _kst.H_F_BUF: f_at["buf"],
            _kst.H_F_HIST: f_at["hist"],
            _kst.H_F_Q: f_at["q"],
            _kst.H_F_DELTA: f_at["delta"],
            _kst.H_F_MU: f_at["mu"],
            _kst.H_F_SC: f_at["sc"],
            _kst.H_F_OUTD: f_at["outd"],
            _kst.H_F_SIGMA: f_at["sigma"],
            _kst.H_I_SHP: i_at["shp"],
            _kst.H_I_PAIR: i_at["pair"],
            _kst.H_I_CELL: i_at["cell"],
            _kst.H_I_OUT: i_at["out"],
            _kst.H_F_RUN: f_at["run"],
            _kst.H_I_RUN: i_at["run"],
        }
        for key, value in header.items():
            I[key] = value
        if n_shp:
            I[i_at["shp"] : i_at["shp"] + n_shp * _kst.SHP_FIELDS] = np.ravel(shp_rows)
        for (length, dim), p in pairs.items():
            I[i_at["pair"] + 2 * p] = length
            I[i_at["pair"] + 2 * p + 1] = dim
        if cells:
            I[i_at["cell"] : i_at["cell"] + 2 * len(cells)] = np.ravel(cells)
        return F, I

    # ------------------------------------------------------------- properties
    @property
    def shapelets(self) -> tuple[Shapelet, ...]:
        """The shapelets matched, in the order given."""
        return self._shapelets

    @property
    def n_dims(self) -> int:
        """Dimensions ``D`` of every sample."""
        return self._n_dims

    @property
    def sigma_min(self) -> SigmaMin:
        """Smallest standard deviation divided out (Eq. 2), or one per channel."""
        return self._sigma_min

    @property
    def metric(self) -> str:
        """``"manhattan"`` or ``"euclidean"``."""
        return self._metric

    @property
    def minima_window(self) -> float:
        """Order of the relative-minimum rule as a fraction of the shapelet length."""
        return self._minima_window

    @property
    def rate(self) -> float | None:
        """Sampling rate (Hz) of the grid that time-stamped samples are placed on."""
        return self._rate

    @property
    def max_gap(self) -> float | None:
        """Longest gap (s) between two time-stamped samples that is filled in."""
        return self._max_gap

    @property
    def gaps(self) -> tuple[Gap, ...]:
        """The gaps longer than :attr:`max_gap` since the stream began, oldest first.

        Each reset the detector; cleared by :meth:`reset` and :meth:`finish`.
        """
        return () if self._clock is None else tuple(self._clock.gaps)

    @property
    def n_seen(self) -> int:
        """Samples consumed since construction or the last :meth:`reset`/:meth:`finish`."""
        return int(self._I[_kst.H_N])

    @property
    def latency(self) -> dict[str, int]:
        """Per label, the latency (samples) of every event confirmed by :meth:`update`.

        ``k + l - 1 - l // 2`` (:func:`confirmation_latency`); with several
        shapelets of one label, the largest.  With the excursion rule, the
        latency of an excursion one offset long (``merge_gap + 1 + l - 1 -
        l // 2``); longer excursions are reported later.
        """
        out: dict[str, int] = {}
        extra = 1 if self._rule == "excursion" else 0
        for s, k, h in zip(self._shapelets, self._orders, self._half, strict=True):
            out[s.label] = max(out.get(s.label, 0), k + extra + s.length - 1 - h)
        return out

    @property
    def max_latency(self) -> int:
        """Worst-case confirmation latency in samples over all shapelets (0 if none)."""
        return max(self.latency.values(), default=0)

    def __repr__(self) -> str:
        return (
            f"StreamingDetector({len(self._shapelets)} shapelets, n_dims={self._n_dims}, "
            f"metric={self._metric!r}, n_seen={self.n_seen})"
        )

    # ----------------------------------------------------------------- update
    def update(self, x: np.ndarray, t: float | np.ndarray | None = None) -> list[Event]:
        """Consume one sample ``(D,)`` or a block ``(B, D)``; return the events it confirms.

        Events come in the order they were confirmed (then by index and
        label); each has ``latency`` set.  An empty block returns ``[]``.

        Parameters
        ----------
        x : array_like of shape (D,) or (B, D)
            One sample or a block of samples.
        t : float or array_like of shape (B,), optional
            The time of each sample in seconds on the sensor clock (needs
            ``rate``).  Gaps are then filled onto the grid or, when longer
            than ``max_gap``, reset the detector; events are
            :class:`TimedEvent`.  Once a stream has been fed with times,
            every update needs them (until :meth:`reset`).

        Raises
        ------
        DataError
            If the shape is not ``(D,)``/``(B, D)``, a value or time is
            NaN/inf, or times are given to a detector without a ``rate``
            (or left out on a stream fed with times); the state is then
            unchanged.

        Warns
        -----
        TimeStampWarning
            For each sample whose time does not advance the clock by half a
            grid period at least (a duplicate, out of order); it is skipped.

        Examples
        --------
        >>> import numpy as np
        >>> s = Shapelet("up", np.arange(4.0)[:, None], (0,), delta=0.5, info_gain=1, density=0)
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1)
        >>> stream.update(np.zeros((3, 1)))
        []
        >>> stream.n_seen
        3

        With times, a lost sample is filled in and a repeated time skipped:

        >>> import warnings
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1, rate=25.0)
        >>> with warnings.catch_warnings(record=True) as caught:
        ...     warnings.simplefilter("always")
        ...     _ = stream.update(np.zeros((4, 1)), t=[0.0, 0.04, 0.12, 0.12])
        >>> stream.n_seen, str(caught[0].message)
        (4, 'time 0.12 repeats the time of the previous sample: sample skipped')
        """
        if t is None and self._clock is None:
            if type(x) is np.ndarray and x.dtype is _F64 and x.shape == (self._n_dims,):
                n = self._one(x, self._F, self._I)
                if n == 0:
                    return self._events(self._out_i, self._out_d, 0) if self._waiting else []
                if n < 0:
                    self._raise_nonfinite(x[None], -1 - n)
                return self._events(self._out_i, self._out_d, n)
            return self._update_slow(x)
        return self._update_timed(x, t)

    # ----------------------------------------------------------- sample times
    def _start_clock(self, t: object) -> _Clock:
        if t is None:
            raise DataError(
                "this stream was fed with sample times: pass t= on every update "
                "(or call reset() to start a stream without times)"
            )
        if self._rate is None or self._max_gap is None:
            raise DataError(
                "update(x, t=...) needs the model's sampling rate: build the detector with "
                "rate=HZ (StreamingDetector.from_model takes the rate the model was fitted with)"
            )
        if self._clock is None:
            if self.n_seen:
                raise DataError(
                    f"this stream was fed {self.n_seen} samples without times; call reset() "
                    "before feeding samples with times"
                )
            ring = self.max_latency + 2
            if self._rule == "excursion":
                # an excursion is reported after it ends: keep the times of
                # the samples of long excursions too
                ring += _EXCURSION_RING * max(s.length for s in self._shapelets)
            self._clock = _Clock(ring)
        return self._clock

    def _as_timed_block(self, x: object, t: object) -> tuple[np.ndarray, np.ndarray]:
        """``x`` as a finite ``(B, D)`` float block and ``t`` as finite ``(B,)`` times."""
        dd = self._n_dims
        expects = (
            f"update() expects a sample ({dd},) or a block (B, {dd}) of numbers and numeric times"
        )
        arr = _as_floats(x, expects)
        times = _as_floats(t, expects)
        if arr.ndim == 1 and arr.shape[0] == dd:
            arr = arr[None, :]
            if times.ndim != 0:
                raise DataError(f"one sample needs one time t, got an array of shape {times.shape}")
            times = times.reshape(1)
        elif arr.ndim != 2 or arr.shape[1] != dd:
            raise DataError(
                f"update() expects a sample of shape ({dd},) or a block (B, {dd}), "
                f"got shape {arr.shape}; the stream has n_dims={dd}"
            )
        elif times.shape != (arr.shape[0],):
            raise DataError(
                f"a block of {arr.shape[0]} samples needs times of shape ({arr.shape[0]},), "
                f"got {times.shape}"
            )
        if not np.isfinite(arr).all():
            self._raise_nonfinite(arr, int(np.flatnonzero(~np.isfinite(arr))[0]))
        if not np.isfinite(times).all():
            row = int(np.flatnonzero(~np.isfinite(times))[0])
            raise DataError(
                f"time {float(times[row])} of row {row} is not finite; nothing of this input "
                "was consumed"
            )
        return arr, times

    def _update_timed(self, x: object, t: object) -> list[Event]:
        clock = self._start_clock(t)
        if (
            clock.t_last is not None
            and type(x) is np.ndarray
            and x.dtype is _F64
            and x.shape == (self._n_dims,)
            and isinstance(t, float)
            and 0.0 < t - clock.t_last <= self._max_gap  # type: ignore[operator]
        ):
            # the common case, one sample one grid step on: no block to build
            t = float(t)
            steps, phase = grid_step(clock.phase, t, 1.0 / self._rate)  # type: ignore[operator]
            if steps == 1:
                n = self._one(x, self._F, self._I)
                if n < 0:
                    self._raise_nonfinite(x[None], -1 - n)
                clock.g_last += 1
                clock.tau[clock.g_last % clock.ring] = phase
                clock.t_last, clock.x_last, clock.phase = t, x.copy(), phase
                return self._timed(self._events(self._out_i, self._out_d, n)) if n else []
        block, times = self._as_timed_block(x, t)
        period = 1.0 / float(self._rate)  # type: ignore[arg-type]
        max_gap = float(self._max_gap)  # type: ignore[arg-type]
        events: list[Event] = []
        rows: list[np.ndarray] = []
        taus: list[np.ndarray] = []
        for j in range(block.shape[0]):
            tj = float(times[j])
            xj = block[j].copy()
            phase = tj
            if clock.t_last is None:
                clock.g_last = 0
            else:
                dt = tj - clock.t_last
                steps, phase = grid_step(clock.phase, tj, period) if dt > 0 else (0, 0.0)
                if steps < 1:
                    warnings.warn(_skip_message(tj, clock.t_last, period), TimeStampWarning, 3)
                    continue
                if dt > max_gap:
                    events += self._feed(rows, taus)
                    rows, taus = [], []
                    events += self._timed(self._finish_raw())
                    clock.gaps.append(Gap(clock.t_last, tj, clock.g_last + steps, steps - 1))
                    clock.base = clock.g_last + steps
                    phase = tj  # a new series: its clock starts at its first sample
                elif steps > 1:
                    fx, ft = _fill_rows(clock.x_last, xj, clock.phase, phase, steps, self._fill)
                    rows.append(fx)
                    taus.append(ft)
                clock.g_last += steps
            rows.append(xj[None, :])
            taus.append(np.array([phase]))
            clock.t_last, clock.x_last, clock.phase = tj, xj, phase
        events += self._feed(rows, taus)
        return events

    def _feed(self, rows: list[np.ndarray], taus: list[np.ndarray]) -> list[Event]:
        """Run grid samples (and their times) through the detector; timed events."""
        if not rows:
            return []
        clock = self._clock
        assert clock is not None
        block = np.concatenate(rows) if len(rows) > 1 else rows[0]
        tb = np.concatenate(taus) if len(taus) > 1 else taus[0]
        local0 = self.n_seen
        ring = clock.ring
        keep = min(ring, local0)  # earlier samples an event of this block may sit on
        before = (clock.base + np.arange(local0 - keep, local0)) % ring
        tau_all = np.concatenate([clock.tau[before], tb])
        events = self._update_slow(block)
        last = np.arange(max(0, tb.shape[0] - ring), tb.shape[0])
        clock.tau[(clock.base + local0 + last) % ring] = tb[last]
        first = local0 - keep
        return [TimedEvent.shifted(e, clock.base, tau_all[e.index - first]) for e in events]

    def _timed(self, events: list[Event]) -> list[Event]:
        """Return timed copies of events among the last samples fed (times from the ring)."""
        clock = self._clock
        assert clock is not None
        base, tau, ring = clock.base, clock.tau, clock.ring
        return [TimedEvent.shifted(e, base, tau[(base + e.index) % ring]) for e in events]

    def _update_slow(self, x: object) -> list[Event]:
        dd = self._n_dims
        arr = _as_floats(
            x,
            f"update() expects a sample of shape ({dd},) or a block (B, {dd}) of numbers, "
            f"got {type(x).__name__}",
        )
        if arr.ndim == 1 and arr.shape[0] == dd:
            n = self._one(arr, self._F, self._I)
            if n < 0:
                self._raise_nonfinite(arr[None], -1 - n)
            return self._events(self._out_i, self._out_d, n) if n or self._waiting else []
        if arr.ndim != 2 or arr.shape[1] != dd:
            raise DataError(
                f"update() expects a sample of shape ({dd},) or a block (B, {dd}), "
                f"got shape {arr.shape}; the stream has n_dims={dd}"
            )
        if arr.shape[0] == 0:
            return []
        if self._scale is not None:
            arr = arr * self._scale
        arr = kernel_array(arr)  # one specialisation of the kernel, whatever the layout
        cap = arr.shape[0] * len(self._shapelets)
        out_i = np.empty((cap, 3), dtype=np.int64)
        out_d = np.empty(cap)
        n = _kst.update_block(arr, self._F, self._I, out_i, out_d)
        if n < 0:
            self._raise_nonfinite(arr, -1 - n)
        return self._events(out_i, out_d, n) if n or self._waiting else []

    def _raise_nonfinite(self, block: np.ndarray, flat: int) -> None:
        row, col = divmod(flat, self._n_dims)
        where = f"sample {self.n_seen + row}"
        if block.shape[0] > 1:
            where += f" (row {row} of the block)"
        raise DataError(
            f"{where}, dimension {col}: value {float(block[row, col])} is not finite; nothing of "
            "this input was consumed (drop or interpolate the sample and call update() again)"
        )

    def _events(
        self, out_i: np.ndarray, out_d: np.ndarray, n: int, final: bool = False
    ) -> list[Event]:
        labels = self._labels
        half = self._half
        rows = out_i[:n].tolist()
        dist = out_d[:n].tolist()
        events = [
            (at, off + half[s], labels[s], d, s) for (s, off, at), d in zip(rows, dist, strict=True)
        ]
        if self._union is not None:
            events = self._merged(events, final)
        if len(events) > 1:
            events.sort(key=lambda e: (e[0], e[1], e[2]))
        if self._capping:
            events = self._capped(events)
        return [Event(lab, idx, d, at - idx) for at, idx, lab, d, _ in events]

    def _merged(self, events: list[tuple], final: bool) -> list[tuple]:
        """Hold the events of union labels until final, then merge them (:class:`UnionBuffer`)."""
        union = self._union
        assert union is not None
        union.pending += [e for e in events if e[2] in union.gaps]
        out = [e for e in events if e[2] not in union.gaps]
        bounds = {lab: math.inf for lab in union.gaps} if final else self._bounds()
        out += union.release(bounds, self.n_seen - 1)
        self._waiting = bool(union.pending)
        return out

    def _capped(self, events: list[tuple]) -> list[tuple]:
        """Drop the events beyond their shapelet's cap since the last reset (confirmation order)."""
        keep = []
        for e in events:
            s = e[4]
            if self._union is not None and e[2] in self._union.gaps:
                keep.append(e)  # capped per label by the union
                continue
            self._emitted[s] += 1
            cap = self._caps[s]
            if cap is None or self._emitted[s] <= cap:
                keep.append(e)
        return keep

    # ------------------------------------------------------------ end, reset
    def finish(self) -> list[Event]:
        """End of stream: return the events among the last offsets, then reset.

        The offline rule compares the last ``k`` offsets only with the
        offsets that exist; once the stream has ended those are decided.
        Their ``latency`` is counted to the last sample of the stream.
        Afterwards the detector is empty and counts samples from 0 again.

        Examples
        --------
        >>> import numpy as np
        >>> s = Shapelet("v", np.array([[1.0], [0.0], [0.0], [1.0]]), (0,), 0.5, 1.0, 0.0)
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1)
        >>> stream.update(np.array([5.0, 4, 3, 2, 1, 0, 0, 1, 2])[:, None])
        []
        >>> stream.finish()
        [Event(label='v', index=6, distance=0.0, latency=2)]
        >>> stream.n_seen
        0
        """
        events = self._finish_raw()
        if self._clock is not None:
            events = self._timed(events)
        self.reset()
        return events

    def _finish_raw(self) -> list[Event]:
        """Return the events among the last offsets; the detector (not the clock) restarts."""
        cap = sum(self._orders) + len(self._shapelets)
        out_i = np.empty((cap, 3), dtype=np.int64)
        out_d = np.empty(cap)
        n = _kst.finish(self._F, self._I, out_i, out_d)
        events = self._events(out_i, out_d, n, final=True) if n or self._waiting else []
        self._restart()
        return events

    def _restart(self) -> None:
        """Empty the detector (not the clock): sample 0, no open excursion, caps counted anew."""
        self._I[_kst.H_N] = 0
        r = int(self._I[_kst.H_I_RUN])
        self._I[r : r + 3 * len(self._shapelets)] = 0
        self._emitted = [0] * len(self._shapelets)
        if self._union is not None:
            self._union.reset()
        self._waiting = False

    def reset(self) -> None:
        """Forget the stream: the next sample is sample 0 of a new series.

        Examples
        --------
        >>> import numpy as np
        >>> s = Shapelet("up", np.arange(4.0)[:, None], (0,), delta=0.5, info_gain=1, density=0)
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1)
        >>> _ = stream.update(np.zeros((5, 1)))
        >>> stream.reset()
        >>> stream.n_seen
        0
        """
        # every other value is written before it is read again
        self._restart()
        self._clock = None


def _as_floats(value: object, expects: str) -> np.ndarray:
    """``value`` as a float64 array; a :class:`DataError` ``"<expects>: <why>"`` if it is none."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{expects}: {exc}") from None


def _scaled_entry(one: Callable, scale: np.ndarray) -> Callable:
    """``one`` fed each sample multiplied by ``scale`` (one floor per channel)."""

    def call(x: np.ndarray, f: np.ndarray, i: np.ndarray) -> int:
        return one(x * scale, f, i)

    return call


def _skip_message(t: float, t_last: float, period: float) -> str:
    """Why a time-stamped sample does not advance the clock."""
    if t == t_last:
        return f"time {t!r} repeats the time of the previous sample: sample skipped"
    if t < t_last:
        return (
            f"time {t!r} is before the previous sample's time {t_last!r} (out of order): "
            "sample skipped"
        )
    return (
        f"time {t!r} is only {t - t_last:.3g} s after the previous sample and falls on its "
        f"grid sample (the model's sampling period is {period:.3g} s): sample skipped"
    )
