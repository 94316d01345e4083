"""The online detector: :class:`StreamingDetector`, sample by sample or block by block.

Equal to the offline detection (:func:`mtshapelets.detection.detect_shapelet`
unioned over the shapelets) on any series and any block sizes; the latency,
memory and sample-time rules are derived in :mod:`mtshapelets.streaming`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from numba import types

from mtshapelets._bank import SigmaMin, check_metric, check_sigma_min, kernel_array, kernel_floor
from mtshapelets._kernels import stats as _ks
from mtshapelets._kernels import streaming as _kst
from mtshapelets.detection import RULES, merge_gap, minima_order
from mtshapelets.errors import DataError
from mtshapelets.shapelet import Event, Shapelet
from mtshapelets.streaming.clock import _F64, TimedUpdates, _as_floats, _Clock
from mtshapelets.streaming.events import (
    MAX_GAP_SHAPELETS,
    Gap,
    StreamRules,
)
from mtshapelets.streaming.unions import UnionBuffer

__all__ = ["StreamingDetector"]


_SIG_ONE = types.int64(types.float64[:], types.float64[::1], types.int64[::1])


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


class StreamingDetector(TimedUpdates):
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


def _scaled_entry(one: Callable, scale: np.ndarray) -> Callable:
    """``one`` fed each sample multiplied by ``scale`` (one floor per channel)."""

    def call(x: np.ndarray, f: np.ndarray, i: np.ndarray) -> int:
        return one(x * scale, f, i)

    return call
