"""The stream's side of a class with several shapelets: their union, event by event.

Offline, the events of a class with several shapelets are the union of what
each finds (:func:`mtshapelets.detection.union_events`); online, an event can
be reported only once no shapelet of its class can still report an earlier
one.  :class:`UnionBuffer` holds the events until then.
"""

from __future__ import annotations

from collections.abc import Mapping


class UnionBuffer:
    """The stream's side of :func:`union_events`: holds a class's events until they are final.

    An event of a class with several shapelets is final once no shapelet of
    the class can still report an event at or before its index; the stream
    computes that bound per class from its state (``bounds`` of
    :meth:`release`).  Final events are merged in index order exactly as
    :func:`union_events` does, then capped per class.

    Parameters
    ----------
    gaps : mapping of str to int
        Per class with several shapelets, its :func:`union_gap`.
    caps : mapping of str to (int or None)
        Per such class, its count cap (``None``: none).
    """

    def __init__(self, gaps: Mapping[str, int], caps: Mapping[str, int | None]) -> None:
        self.gaps = dict(gaps)
        self.caps = dict(caps)
        self.pending: list[tuple] = []
        self.last: dict[str, int] = {}
        self.emitted: dict[str, int] = {}

    def reset(self) -> None:
        """Forget everything (a new series)."""
        self.pending = []
        self.last = {}
        self.emitted = {}

    def release(self, bounds: Mapping[str, float], at: int) -> list[tuple]:
        """Return the pending events ``(at, index, label, distance, shapelet)`` now final.

        An event is final when its index is below its class's bound; it is
        reported as confirmed by sample ``at``.
        """
        ready = [e for e in self.pending if e[1] < bounds[e[2]]]
        if not ready:
            return []
        self.pending = [e for e in self.pending if not e[1] < bounds[e[2]]]
        out = []
        for e in sorted(ready, key=lambda e: (e[1], e[4])):
            lab = e[2]
            last = self.last.get(lab)
            if last is not None and e[1] - last <= self.gaps[lab]:
                continue
            self.last[lab] = e[1]
            self.emitted[lab] = self.emitted.get(lab, 0) + 1
            cap = self.caps.get(lab)
            if cap is None or self.emitted[lab] <= cap:
                out.append((max(at, e[0]), e[1], lab, e[3], e[4]))
        return out
