"""What a stream reports and obeys: its rules, events, gaps and latency.

:class:`StreamRules` carries the default learner's rules online,
:class:`TimedEvent` is an event of a stream fed with sample times,
:class:`Gap` a gap after which the stream was reset, and
:func:`confirmation_latency` the samples between an event and the sample
that confirms it (derived in :mod:`mtshapelets.streaming`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from mtshapelets.detection import minima_order
from mtshapelets.shapelet import Event

__all__ = ["MAX_GAP_SHAPELETS", "Gap", "StreamRules", "TimedEvent", "confirmation_latency"]

#: Default ``max_gap`` in lengths of the model's longest shapelet (measured in
#: ``docs/decisions/streaming-clock.md``).
MAX_GAP_SHAPELETS = 2.0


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
        events (:func:`mtshapelets.detection.union_events`): its events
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
