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

from mtshapelets.errors import TimeStampWarning
from mtshapelets.streaming.detector import StreamingDetector
from mtshapelets.streaming.events import (
    MAX_GAP_SHAPELETS,
    Gap,
    StreamRules,
    TimedEvent,
    confirmation_latency,
)

__all__ = [
    "MAX_GAP_SHAPELETS",
    "Gap",
    "StreamRules",
    "StreamingDetector",
    "TimeStampWarning",
    "TimedEvent",
    "confirmation_latency",
]
