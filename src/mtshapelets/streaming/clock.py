"""The sensor clock of a stream fed with sample times (``update(x, t=...)``).

Each sample is placed on the model's grid relative to the previous one
(:func:`mtshapelets._clock.grid_step`); the grid samples of a short gap are
filled in, a gap longer than ``max_gap`` ends the series and resets the
detector, and a time that does not advance the clock is skipped with a
:class:`~mtshapelets.TimeStampWarning` (the module docstring of
:mod:`mtshapelets.streaming` says why).  :class:`TimedUpdates` holds these
steps as methods of :class:`~mtshapelets.streaming.detector.StreamingDetector`,
which provides the untimed update they feed (``_update_slow``, ``_one``,
``_events``, ``_finish_raw``).
"""

from __future__ import annotations

import warnings

import numpy as np

from mtshapelets._clock import grid_step
from mtshapelets.errors import DataError, TimeStampWarning
from mtshapelets.shapelet import Event
from mtshapelets.streaming.events import Gap, TimedEvent

_F64 = np.dtype(np.float64)

#: with the excursion rule, the clock keeps the times of this many longest
#: shapelet lengths beyond the latency (an excursion longer than that gets the
#: time of a later sample)
_EXCURSION_RING = 64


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


def _as_floats(value: object, expects: str) -> np.ndarray:
    """``value`` as a float64 array; a :class:`DataError` ``"<expects>: <why>"`` if it is none."""
    try:
        return np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{expects}: {exc}") from None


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


class TimedUpdates:
    """The timed half of :class:`~mtshapelets.streaming.detector.StreamingDetector`."""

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
