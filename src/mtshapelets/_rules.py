"""The learner's rules (issue 12): selection, detection rule and count cap of each method.

``method="paper"`` is the paper's learner exactly: the candidate of highest
information gain, Alg. 4's relative minima, no cap.  ``method="default"``
turns on the rules kept by measurement (``docs/decisions/learner-rules.md``).
The parameters ``selection``, ``detection`` and ``count_cap`` override one
rule of the method each when not ``None``.

This module turns the estimator's parameters into what the search, detection
and streaming read: the search parameters of the count selection, the
per-class count caps of a fit, the events of one series and the online
detector.  :class:`~mtshapelets.ShapeletEventDetector` only delegates here.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets._search import POOLED, MatchRule, SearchParams, SearchResult, match_counts
from mtshapelets.detection import apply_cap, detect_shapelet
from mtshapelets.shapelet import Event
from mtshapelets.streaming import StreamingDetector, StreamRules

__all__ = [
    "METHODS",
    "caps_in_force",
    "detect_events",
    "fit_caps",
    "match_rule",
    "rules",
    "search_params",
    "streaming_detector",
    "transform",
]

#: the learners: their selection, detection rule and count cap
METHODS: Mapping[str, Mapping[str, Any]] = {
    "paper": {"selection": "gain", "detection": "minima", "count_cap": False},
    # measured rule by rule (docs/decisions/learner-rules.md): only the count cap
    # never fell below the paper; the count selection and the excursion rule cost
    # recall on some seeds, so they are off (and stay available as overrides)
    "default": {"selection": "gain", "detection": "minima", "count_cap": True},
}


def rules(params: Mapping[str, Any]) -> dict[str, Any]:
    """Return the rules in force for estimator ``params``: the method's, then the overrides.

    Examples
    --------
    >>> rules({"method": "paper", "selection": None, "detection": None, "count_cap": None})
    {'selection': 'gain', 'detection': 'minima', 'count_cap': False}
    >>> rules({"method": "paper", "detection": "excursion"})["detection"]
    'excursion'
    """
    out = dict(METHODS[params["method"]])
    for key in out:
        value = params.get(key)
        if value is not None:
            out[key] = value
    return out


def match_rule(params: Mapping[str, Any], rules_: Mapping[str, Any]) -> MatchRule:
    """Return how matches are found (detection rule and its windows)."""
    return MatchRule(
        rules_["detection"], float(params["minima_window"]), float(params["merge_window"])
    )


def search_params(
    base: SearchParams, params: Mapping[str, Any], stamps: Any = None
) -> SearchParams:
    """Return ``base`` with the near-tie fields when the selection keeps near-ties.

    ``selection="count"`` or ``"nearest"`` (:data:`~mtshapelets._search.POOLED`).
    With ``stamps`` (``supervision="timestamps"``) the near-ties are kept
    whatever the selection and scored by place (:mod:`mtshapelets._supervision`).
    """
    rules_ = rules(params)
    if rules_["selection"] not in POOLED and stamps is None:
        return base
    return dataclasses.replace(
        base,
        selection="count" if stamps is not None else rules_["selection"],
        gain_slack=float(params["gain_slack"]),
        pool_size=int(params["pool_size"]),
        match_rule=match_rule(params, rules_),
        stamps=None if stamps is None else dataclasses.replace(stamps, capped=rules_["count_cap"]),
    )


def fit_caps(
    bank: SeriesBank,
    label_sets: list[frozenset[str]],
    found: SearchResult,
    params: Mapping[str, Any],
    stamps: Any = None,
) -> dict[str, int]:
    """Return per class the most matches of its shapelet in one training episode of the class.

    Empty without the count cap.  The counts of the count selection are
    reused when the search made them.  With ``stamps``
    (``supervision="timestamps"``): the most labelled events of the class
    in one training episode.
    """
    rules_ = rules(params)
    if not rules_["count_cap"]:
        return {}
    if stamps is not None:
        return {c: stamps.cap(c) for c in found.shapelets}
    rule = match_rule(params, rules_)
    euclid = params["metric"] == "euclidean"
    caps = {}
    for c, shp in found.shapelets.items():
        counts = found.counts.get(c)
        if counts is None:
            counts = match_counts(bank, [shp], rule, euclid)[0]
        pos = np.array([c in lab for lab in label_sets])
        caps[c] = max(1, int(counts[pos].max()))
    return caps


def caps_in_force(det: Any, rules_: Mapping[str, Any]) -> dict[str, int]:
    """Return the fitted caps of ``det`` when the count cap is on (else none)."""
    return getattr(det, "count_caps_", {}) if rules_["count_cap"] else {}


def detect_events(det: Any, t: np.ndarray) -> list[Event]:
    """Return every event of every class of fitted ``det`` in series ``t``, by index then label."""
    params = det.get_params()
    rules_ = rules(params)
    caps = caps_in_force(det, rules_)
    events: list[Event] = []
    for c in det.classes_:
        found = detect_shapelet(
            det.shapelets_[c],
            t,
            det.sigma_min_,
            det.metric,
            float(det.minima_window),
            rule=rules_["detection"],
            merge_window=float(params["merge_window"]),
        )
        events.extend(apply_cap(found, caps.get(c)))
    events.sort(key=lambda e: (e.index, e.label))
    return events


def streaming_detector(det: Any) -> StreamingDetector:
    """Return the online detector of fitted ``det`` (the cap's causal counterpart included)."""
    rules_ = rules(det.get_params())
    caps = caps_in_force(det, rules_)
    return StreamingDetector(
        [det.shapelets_[c] for c in det.classes_],
        sigma_min=det.sigma_min_,
        metric=det.metric,
        minima_window=float(det.minima_window),
        n_dims=det.n_dims_,
        rules=StreamRules(
            rules_["detection"], float(det.merge_window), [caps.get(c) for c in det.classes_]
        ),
    )


def transform(det: Any, series: list[np.ndarray]) -> np.ndarray:
    """BMD ``(N, n_classes)`` of every class's shapelet of fitted ``det`` to checked ``series``."""
    out = np.empty((len(series), len(det.classes_)))
    if not series:
        return out
    euclid = det.metric == "euclidean"
    bank = SeriesBank(series, det.sigma_min_)
    for k, c in enumerate(det.classes_):
        s = det.shapelets_[c]
        q = np.ascontiguousarray(s.values.T[None])
        out[:, k] = bank.bmd(q, np.array(s.dims, dtype=np.int64), euclid)[0]
    return out


def set_fitted(
    det: Any, found: Any, data: Any, sigma_min: float, lengths: tuple[int, ...], caps: dict
) -> None:
    """Store a search's result (``found``) on the estimator as its learned attributes."""
    det.classes_ = tuple(found.shapelets)
    det.unlearned_classes_ = found.missing
    det.shapelets_ = dict(found.shapelets)
    det.sigma_min_ = sigma_min
    det.n_dims_ = int(data.n_dims)
    det.rate_ = data.rate
    det.dim_names_ = data.dim_names
    det.lengths_ = lengths
    det.n_candidates_ = found.n_candidates
    det.n_windows_ = found.n_windows
    det.n_train_ = len(data.series)
    det.class_counts_ = found.class_counts
    det.tuned_params_ = det.tune_scores_ = None
    det.count_caps_ = caps
