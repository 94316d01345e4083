"""More than one shapelet per class (issue 12.3, ``docs/decisions/disjunction.md``).

A class whose instances come in more than one shape cannot be covered by one
shapelet.  With ``max_shapelets > 1`` the search is run again, greedily, on
what the class's shapelets so far miss:

1. the **uncovered** training data of class ``c``: the episodes of ``c`` in
   which the shapelets found so far give no event (``supervision="presence"``)
   or, with ``supervision="timestamps"``, the labelled events of ``c`` that no
   event of the union matches (Alg. 7's matching);
2. a search (:func:`mtshapelets._search.search`, unchanged) for ``c`` alone in
   which only the uncovered data is positive: every other episode, those the
   class's shapelets already cover included, is negative (with time stamps
   the covered events are dropped, so a match on one counts against the
   candidate), so the new shapelet is not a copy of the old ones;
3. the candidate is kept only if it covers at least :data:`MIN_COVER`
   uncovered episodes and the union's F1 on the training episodes rises (per
   episode with presence labels, per event with time stamps).

Detection of a class with several shapelets is the **union** of its
shapelets' events (:func:`union_events`): all events sorted by index, and an
event closer than :func:`union_gap` samples to the previous kept one is the
same event (dropped).  The count cap applies after the union.  The merge is
causal (each event is decided by the kept events before it), which lets the
stream reproduce it exactly (:class:`UnionBuffer`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._matching import match_events
from mtshapelets._search import SearchParams, search
from mtshapelets._supervision import Stamps
from mtshapelets.detection import detect_shapelet
from mtshapelets.shapelet import Event, Shapelet

__all__ = [
    "MIN_COVER",
    "UnionBuffer",
    "class_shapelets",
    "extend",
    "match_windows",
    "union_events",
    "union_gap",
    "unions",
]

#: a further shapelet must cover at least this many training episodes the
#: class's shapelets so far miss
MIN_COVER = 2


def union_gap(shapelets: Sequence[Shapelet]) -> int:
    """Events of one class at most this many samples after a kept one are dropped.

    Half the longest shapelet of the class.

    Examples
    --------
    >>> s = [Shapelet("a", np.zeros((l, 1)), (0,), 1.0, 1.0, 0.0) for l in (16, 33)]
    >>> union_gap(s)
    16
    """
    return max(s.length for s in shapelets) // 2


def union_events(found: Sequence[Iterable[Event]], gap: int) -> list[Event]:
    """Return the union of the events of one class's shapelets (``found``, in rank order).

    Events are taken by index (the earlier-ranked shapelet first on equal
    indices); one within ``gap`` samples after the last kept event is the
    same event and is dropped.

    Examples
    --------
    >>> a = [Event("c", 10, 0.1), Event("c", 50, 0.2)]
    >>> b = [Event("c", 14, 0.0), Event("c", 90, 0.3)]
    >>> [e.index for e in union_events([a, b], gap=8)]
    [10, 50, 90]
    """
    order = sorted(
        ((e.index, r, k, e) for r, evs in enumerate(found) for k, e in enumerate(evs)),
        key=lambda t: t[:3],
    )
    out: list[Event] = []
    last = None
    for idx, _, _, e in order:
        if last is None or idx - last > gap:
            out.append(e)
            last = idx
    return out


def class_shapelets(det: Any, c: str) -> tuple[Shapelet, ...]:
    """Return the shapelets of class ``c`` of fitted ``det``: the first, then the further ones."""
    return (det.shapelets_[c], *getattr(det, "more_shapelets_", {}).get(c, ()))


def match_windows(det: Any) -> dict[str, int]:
    """Per class of fitted ``det``, the ``len(s)`` of Alg. 7's matching: its longest shapelet.

    With one shapelet per class, that shapelet's length; a union's event
    comes from any of its shapelets, so the longest one's window is used.

    Examples
    --------
    >>> s = [Shapelet("a", np.zeros((l, 1)), (0,), 1.0, 1.0, 0.0) for l in (16, 33)]
    >>> det = type("D", (), {"shapelets_": {"a": s[0]}, "more_shapelets_": {"a": s[1:]}})()
    >>> match_windows(det)
    {'a': 33}
    """
    return {c: max(s.length for s in class_shapelets(det, c)) for c in det.shapelets_}


def unions(det: Any) -> dict[str, int]:
    """Per class with several shapelets, its :func:`union_gap` (empty: none has)."""
    more = getattr(det, "more_shapelets_", {})
    return {c: union_gap(class_shapelets(det, c)) for c in det.classes_ if more.get(c)}


def _detect_all(shp: Shapelet, series: list[np.ndarray], how: Mapping[str, Any]) -> list:
    return [detect_shapelet(shp, s, **how) for s in series]


def _union_all(per_shp: list[list], gap: int) -> list[list[Event]]:
    return [union_events(evs, gap) for evs in zip(*per_shp, strict=True)]


def _f1(tp: int, fp: int, fn: int) -> float:
    den = 2 * tp + fp + fn
    return 2 * tp / den if den else 0.0


def _presence_score(hits: list[list[Event]], y: np.ndarray) -> tuple[float, np.ndarray]:
    """Episode F1 of the union's events and the positive episodes it misses."""
    fired = np.array([len(h) > 0 for h in hits])
    tp, fp, fn = int((fired & y).sum()), int((fired & ~y).sum()), int((~fired & y).sum())
    return _f1(tp, fp, fn), y & ~fired


def _place_score(
    hits: list[list[Event]], stamps: Stamps, c: str, window: int
) -> tuple[float, list[np.ndarray]]:
    """Event F1 of the union against the labelled times of ``c`` and the events it misses."""
    ptr, idx = stamps.csr[c]
    tp = fp = fn = 0
    missed = []
    for e, h in enumerate(hits):
        true = idx[ptr[e] : ptr[e + 1]]
        m = match_events([ev.index for ev in h], true.tolist(), window)
        tp, fp, fn = tp + m.tp, fp + m.fp, fn + m.fn
        missed.append(np.array(sorted(m.unmatched_true), dtype=np.int64))
    return _f1(tp, fp, fn), missed


def _rethreshold(bank: Any, shp: Shapelet, fired: np.ndarray, y: np.ndarray, euclid: bool):
    """Return ``shp`` with the ``delta`` that maximises the union's episode F1 (presence).

    An episode fires when the class's shapelets so far (``fired``) or ``shp``
    (BMD below ``delta``) match; ``delta`` is the midpoint between the BMD
    of the last episode let in and the next one (the smaller on ties of F1).
    """
    q = np.ascontiguousarray(shp.values.T[None])
    bmd = bank.bmd(q, np.array(shp.dims, dtype=np.int64), euclid)[0]
    order = np.argsort(bmd, kind="stable")
    d = bmd[order]
    new_tp = np.cumsum((y & ~fired)[order])
    new_fp = np.cumsum((~y & ~fired)[order])
    tp0, fp0 = int((fired & y).sum()), int((fired & ~y).sum())
    fn0 = int(y.sum()) - tp0
    tp, fp, fn = tp0 + new_tp, fp0 + new_fp, fn0 - new_tp
    f1 = 2 * tp / np.maximum(2 * tp + fp + fn, 1)
    ok = np.flatnonzero(np.isfinite(d) & np.r_[d[1:] > d[:-1], True])  # cut between values
    if ok.shape[0] == 0:
        return shp
    j = int(ok[np.argmax(f1[ok])])
    if j + 1 < d.shape[0] and np.isfinite(d[j + 1]):
        delta = float((d[j] + d[j + 1]) / 2)
    else:
        delta = float(np.nextafter(d[j], np.inf))
    prov = dict(shp.provenance, delta_ig=float(shp.delta), threshold="union-f1")
    return dataclasses.replace(shp, delta=delta, provenance=prov)


def _sub_problem(c: str, missed: Any, stamps: Stamps | None, params: SearchParams) -> tuple:
    """Label sets and search parameters in which only the uncovered data of ``c`` is positive."""
    if stamps is None:
        return [frozenset({c}) if m else frozenset() for m in missed], params
    events = [{c: m} if m.shape[0] else {} for m in missed]
    sub = dataclasses.replace(Stamps.build(events, (c,)), extrema=stamps.extrema)
    sub = dataclasses.replace(sub, capped=stamps.capped)
    labels = [frozenset({c}) if m.shape[0] else frozenset() for m in missed]
    return labels, dataclasses.replace(params, stamps=sub)


def extend(
    bank: Any,
    data: Any,
    first: Mapping[str, Shapelet],
    params: SearchParams,
    how: Mapping[str, Any],
    max_shapelets: int,
) -> tuple[dict[str, tuple[Shapelet, ...]], dict[str, np.ndarray]]:
    """Add up to ``max_shapelets - 1`` shapelets to each class of ``first``, greedily.

    ``how`` holds the detection keywords of
    :func:`~mtshapelets.detection.detect_shapelet` (sigma_min, metric,
    minima_window, rule, merge_window).  Returns the further shapelets of the
    classes that got any, and per such class the union's event count in every
    training episode (for the count cap).
    """
    more: dict[str, tuple[Shapelet, ...]] = {}
    counts: dict[str, np.ndarray] = {}
    if max_shapelets <= 1:
        return more, counts
    stamps = params.stamps
    for c, shp in first.items():
        y = np.array([c in lab for lab in data.label_sets])
        per_shp = [_detect_all(shp, data.series, how)]
        shps = [shp]
        while len(shps) < max_shapelets:
            gap = union_gap(shps)
            hits = _union_all(per_shp, gap)
            if stamps is None:
                score, missed = _presence_score(hits, y)
                n_missed = int(missed.sum())
            else:
                score, missed = _place_score(hits, stamps, c, shp.length)
                n_missed = sum(m.shape[0] > 0 for m in missed)
            if n_missed < MIN_COVER:
                break
            labels, sub = _sub_problem(c, missed, stamps, params)
            got = search(bank, labels, (c,), sub).shapelets.get(c)
            if got is None:
                break
            if stamps is None:
                fired = np.array([len(h) > 0 for h in hits])
                got = _rethreshold(bank, got, fired, y, how["metric"] == "euclidean")
            trial = [*per_shp, _detect_all(got, data.series, how)]
            new_hits = _union_all(trial, union_gap([*shps, got]))
            if stamps is None:
                new_score, new_missed = _presence_score(new_hits, y)
                gained = n_missed - int(new_missed.sum())
            else:
                new_score, new_missed = _place_score(new_hits, stamps, c, shp.length)
                gained = n_missed - sum(m.shape[0] > 0 for m in new_missed)
            if gained < MIN_COVER or new_score <= score:
                break
            prov = dict(got.provenance, disjunct=len(shps), covers=int(gained))
            shps.append(dataclasses.replace(got, provenance=prov))
            per_shp = trial
        if len(shps) > 1:
            more[c] = tuple(shps[1:])
            counts[c] = np.array([len(h) for h in _union_all(per_shp, union_gap(shps))])
    return more, counts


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
