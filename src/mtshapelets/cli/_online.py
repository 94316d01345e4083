"""Pieces shared by the online commands, ``stream`` and ``ros2``.

Both feed a :class:`mtshapelets.StreamingDetector` and write what it finds
as JSON lines (``docs/formats.md``): the events, and a line for every gap
that reset the detector.  :class:`Printer` writes the lines (and hands each
to a second sink, the ROS 2 publisher, first), :class:`TimedFeed` runs the
detector on the sensor clock and says on stderr what it skipped or reset.
"""

from __future__ import annotations

import argparse
import json
import math
import warnings
from collections.abc import Callable, Iterable
from typing import IO, Any

import numpy as np


def positive_rate(text: str) -> float:
    """Parse a rate in Hz for argparse: a positive finite number.

    Examples
    --------
    >>> positive_rate("25")
    25.0
    """
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"expected a positive rate in Hz, got {text!r}")
    return value


def positive_seconds(text: str) -> float:
    """Parse a duration in seconds for argparse: positive, ``inf`` allowed.

    Examples
    --------
    >>> positive_seconds("2.5"), positive_seconds("inf")
    (2.5, inf)
    """
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not value > 0:  # inf allowed: fill every gap
        raise argparse.ArgumentTypeError(f"expected a positive number of seconds, got {text!r}")
    return value


def add_rate_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--rate HZ``: the model's sampling rate (the grid samples are placed on)."""
    parser.add_argument(
        "--rate",
        type=positive_rate,
        metavar="HZ",
        help="sampling rate of the model in Hz (default: the model's, else 25)",
    )


def add_max_gap_argument(parser: argparse.ArgumentParser) -> None:
    """Add ``--max-gap S``: the longest gap that is filled in."""
    parser.add_argument(
        "--max-gap",
        type=positive_seconds,
        metavar="S",
        help="longest gap between two samples that is filled in; a longer one resets the "
        "detector (default: twice the longest shapelet, in seconds)",
    )


def model_rate(det: Any, override: float | None) -> float:
    """Return the rate of the grid: ``override``, else the model's, else 25 Hz.

    Examples
    --------
    >>> import types
    >>> model_rate(types.SimpleNamespace(rate_=100.0), None), model_rate(object(), 50.0)
    (100.0, 50.0)
    """
    if override is not None:
        return override
    from mtshapelets._config import DEFAULT_RATE_HZ

    for name in ("rate_", "rate"):
        value = getattr(det, name, None)
        if isinstance(value, int | float) and math.isfinite(value) and value > 0:
            return float(value)
    return DEFAULT_RATE_HZ


def count_cap_note(det: Any) -> str | None:
    """Return the note a stream prints for a model with a per-episode count cap, or ``None``."""
    if not (det.rules()["count_cap"] and getattr(det, "count_caps_", {})):
        return None
    # the offline cap needs the whole episode: say what runs instead
    return (
        "note: the model's per-episode count cap keeps the events of smallest distance of "
        "a whole episode; a stream cannot wait for those, so it keeps each class's first "
        "events up to the cap since the stream began or last reset (a gap)"
    )


def wrench_columns(n_dims: int, source: str) -> slice:
    """Return the columns of ``fx fy fz tx ty tz`` a model of ``n_dims`` reads.

    Examples
    --------
    >>> wrench_columns(3, "a wrench bag"), wrench_columns(6, "a wrench bag")
    (slice(0, 3, None), slice(0, 6, None))
    """
    if n_dims not in (3, 6):
        from mtshapelets.errors import DataError

        raise DataError(
            f"the model has {n_dims} dimensions; {source} gives 3 (forces) or 6 (wrench)"
        )
    return slice(0, n_dims)


class Printer:
    """Write events (and gaps) as JSON lines, flushing each so a pipe sees it at once.

    Parameters
    ----------
    out : text stream
        Where the lines go (stdout).
    rate : float
        The model's rate: ``time_s`` and ``latency_s`` of events without
        times are samples divided by it.
    publish : callable, optional
        Called with every line (without its newline) before it is written
        to ``out``: the ROS 2 node publishes it.

    Examples
    --------
    >>> import io
    >>> from mtshapelets import Event
    >>> out = io.StringIO()
    >>> Printer(out, 25.0)([Event("push", 50, 0.25, 16)])
    >>> print(out.getvalue(), end="")
    {"label": "push", "index": 50, "time_s": 2.0, "distance": 0.25, "latency_s": 0.64}
    """

    def __init__(
        self, out: IO[str], rate: float, publish: Callable[[str], None] | None = None
    ) -> None:
        self.out = out
        self.rate = rate
        self.publish = publish
        self.count = 0

    def _write(self, rec: dict[str, Any]) -> None:
        text = json.dumps(rec)
        if self.publish is not None:
            self.publish(text)
        self.out.write(text + "\n")
        self.out.flush()

    def __call__(self, events: Iterable[Any], index0: int = 0, times: Any = None) -> None:
        """Print events; ``times`` maps an event to its time in seconds (default index/rate)."""
        for e in events:
            time_s = e.index / self.rate if times is None else times(e)
            self._write(
                {
                    "label": e.label,
                    "index": index0 + int(e.index),
                    "time_s": time_s,
                    "distance": float(e.distance),
                    "latency_s": e.latency / self.rate,
                }
            )
            self.count += 1

    def gap(self, start_s: float, end_s: float, index: int, missing: int) -> None:
        """Print a gap that reset the detector."""
        self._write(
            {
                "gap": True,
                "start_s": start_s,
                "end_s": end_s,
                "duration_s": end_s - start_s,
                "index": int(index),
                "missing": int(missing),
            }
        )

    def reset(self, reason: str, last_s: float, back_s: float) -> None:
        """Print a reset of the clock: the next lines count from the next sample."""
        self._write({"reset": True, "reason": reason, "last_s": last_s, "back_s": back_s})


def gap_note(start_s: float, end_s: float, max_gap: float) -> str:
    """Return the stderr line of a gap that reset the detector (no newline).

    Examples
    --------
    >>> gap_note(1.0, 6.5, 4.0)
    'gap of 5.500 s after 1.000 s is longer than the max gap 4 s: detector reset'
    """
    return (
        f"gap of {end_s - start_s:.3f} s after {start_s:.3f} s is longer than the max gap "
        f"{max_gap:.3g} s: detector reset"
    )


class TimedFeed:
    r"""Run a detector on the sensor clock; print its events and gaps as ``stream`` does.

    Parameters
    ----------
    stream : StreamingDetector
        Built with the model's ``rate`` (the grid); fed with times.
    printer : Printer
        Gets the events (``time_s`` after the first sample) and the gaps.
    err : callable
        Gets each note for stderr (a skipped time, a gap), without newline.

    Examples
    --------
    >>> import io, numpy as np
    >>> from mtshapelets import Shapelet, StreamingDetector
    >>> s = Shapelet("up", np.arange(4.0)[:, None], (0,), delta=0.5, info_gain=1, density=0)
    >>> notes, out = [], io.StringIO()
    >>> feed = TimedFeed(StreamingDetector([s], sigma_min=0.1, n_dims=1, rate=10.0),
    ...                  Printer(out, 10.0), notes.append)
    >>> feed.feed(np.zeros((3, 1)), np.array([0.0, 0.1, 0.1]), "line 3")
    >>> feed.feed(np.zeros(1), 4.0, "line 4")
    >>> print("\n".join(notes))
    line 3: time 0.1 repeats the time of the previous sample: sample skipped
    line 4: gap of 3.900 s after 0.100 s is longer than the max gap 0.8 s: detector reset
    >>> print(out.getvalue().strip())
    {"gap": true, "start_s": 0.1, "end_s": 4.0, "duration_s": 3.9, "index": 40, "missing": 38}
    """

    def __init__(self, stream: Any, printer: Printer, err: Callable[[str], None]) -> None:
        self.stream = stream
        self.printer = printer
        self.err = err
        self.t0: float | None = None
        self._n_gaps = 0
        self.skipped = 0  # samples skipped for their times, in all
        self.n_gap_lines = 0  # gaps printed, in all
        # the stream's gaps are read only after a step this long (two periods less
        # than max_gap: a skipped sample may lie up to a period after the last one
        # the detector took); reading them costs a copy of all of them
        self._t_max: float | None = None
        self._check = stream.max_gap - 2.0 / stream.rate

    def _when(self, e: Any) -> float:
        return e.time - self.t0

    def _could_gap(self, t: float | np.ndarray) -> bool:
        """Whether feeding ``t`` may have made a gap (and update the latest time)."""
        t_max = self._t_max
        if isinstance(t, float):
            self._t_max = t if t_max is None or t > t_max else t_max
            return t_max is not None and t - t_max > self._check
        seq = np.asarray(t, dtype=np.float64)
        if t_max is not None:
            seq = np.r_[t_max, seq]
        self._t_max = float(seq.max())
        return seq.shape[0] > 1 and bool(
            np.any(seq[1:] - np.maximum.accumulate(seq)[:-1] > self._check)
        )

    def feed(self, x: np.ndarray, t: float | np.ndarray, where: str) -> None:
        """Feed one sample and its time, or a block and its times; print what it confirms."""
        from mtshapelets.errors import TimeStampWarning

        if self.t0 is None:
            self.t0 = float(np.ravel(t)[0])
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", TimeStampWarning)
            events = self.stream.update(x, t)
        for w in caught:
            self.err(f"{where}: {w.message}")
        self.skipped += len(caught)
        if self._could_gap(t):
            events = self._gaps(events, where)
        if events:
            self.printer(events, 0, self._when)

    def _gaps(self, events: list[Any], where: str) -> list[Any]:
        """Print the events before each new gap, and the gap; return the events after."""
        gaps = self.stream.gaps
        t0 = self.t0
        assert t0 is not None
        for g in gaps[self._n_gaps :]:
            self.printer([e for e in events if e.index < g.index], 0, self._when)
            events = [e for e in events if e.index >= g.index]
            self.printer.gap(g.start - t0, g.end - t0, g.index, g.missing)
            self.err(f"{where}: " + gap_note(g.start - t0, g.end - t0, self.stream.max_gap))
            self.n_gap_lines += 1
        self._n_gaps = len(gaps)
        return events

    def finish(self) -> None:
        """End of the series: print the events among its last samples; start afresh."""
        self.printer(self.stream.finish(), 0, self._when)
        self.t0 = None
        self._t_max = None
        self._n_gaps = 0
