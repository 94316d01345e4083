"""More than one shapelet per class (issue 12.3, ``docs/decisions/disjunction.md``).

A class whose instances come in more than one shape cannot be covered by one
shapelet.  With ``max_shapelets > 1`` the search is run again, greedily, on
what the class's shapelets so far miss:

1. the **uncovered** training data of class ``c``: the episodes of ``c`` in
   which the shapelets found so far give no event (``supervision="presence"``)
   or, with ``supervision="timestamps"``, the labelled events of ``c`` that no
   event of the union matches (Alg. 7's matching); with ``supervision="auto"``
   where only some episodes have times, the episodes (presence labels);
2. a search (:func:`mtshapelets.learning.search.search`, unchanged) for ``c`` alone in
   which only the uncovered data is positive: every other episode, those the
   class's shapelets already cover included, is negative (with time stamps
   the covered events are dropped, so a match on one counts against the
   candidate), so the new shapelet is not a copy of the old ones;
3. the candidate is kept only if it covers at least :data:`MIN_COVER`
   uncovered episodes and the union's F1 on the training episodes rises (per
   episode with presence labels, per event with time stamps).

Detection of a class with several shapelets is the **union** of its
shapelets' events (:func:`mtshapelets.detection.union_events`): all events
sorted by index, and an event closer than :func:`~mtshapelets.detection.union_gap`
samples to the previous kept one is the same event (dropped).  The count cap
applies after the union.  The merge is causal (each event is decided by the
kept events before it), which lets the stream reproduce it exactly
(:class:`mtshapelets.streaming.unions.UnionBuffer`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from mtshapelets.detection import detect_shapelet, union_events, union_gap
from mtshapelets.learning.matching import match_events
from mtshapelets.learning.search import search
from mtshapelets.learning.state import SearchParams
from mtshapelets.learning.timestamps import Stamps
from mtshapelets.shapelet import Event, Shapelet

__all__ = ["MIN_COVER", "extend"]

#: a further shapelet must cover at least this many training episodes the
#: class's shapelets so far miss
MIN_COVER = 2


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
        if params.counts is not None:  # the counts are of the whole problem's episodes
            params = dataclasses.replace(params, counts=None)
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
    if stamps is not None and stamps.known is not None:
        # mixed labels: further shapelets are searched on the presence labels
        stamps, params = None, dataclasses.replace(params, stamps=None)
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
