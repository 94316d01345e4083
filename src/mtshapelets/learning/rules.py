"""The learner's rules (issue 12): selection, detection rule and count cap of each method.

``method="paper"`` is the paper's learner exactly: the candidate of highest
information gain, Alg. 4's relative minima, no cap.  ``method="default"``
turns on the rules kept by measurement (``docs/decisions/learner-rules.md``).
The parameters ``selection``, ``detection`` and ``count_cap`` override one
rule of the method each when not ``None``.

This module turns the estimator's parameters into what the search reads (the
search parameters of the count selection) and computes the per-class rules
of a fit once the shapelets are chosen: the further shapelets of a class
(:mod:`~mtshapelets.learning.further`) and the count caps.  Detection and
streaming read the same :func:`rules` (:mod:`mtshapelets.detector`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets.detection import detect_how
from mtshapelets.learning.further import extend
from mtshapelets.learning.selection import match_counts
from mtshapelets.learning.state import POOLED, MatchRule, SearchParams, SearchResult

__all__ = [
    "METHODS",
    "fit_caps",
    "fit_more",
    "match_rule",
    "rules",
    "search_params",
    "set_fitted",
]

#: the learners: their selection, detection rule, count cap, shapelets per class, d_max
METHODS: Mapping[str, Mapping[str, Any]] = {
    "paper": {
        "selection": "gain",
        "detection": "minima",
        "count_cap": False,
        "max_shapelets": 1,
        "d_max": 0.5,
    },
    # measured rule by rule (docs/decisions/learner-rules.md): only the count cap
    # never fell below the paper; the count selection and the excursion rule cost
    # recall on some seeds, so they are off (and stay available as overrides)
    # further shapelets per class (max_shapelets > 1) traded precision for recall on
    # the hard scenario and cost fit time: off (docs/decisions/disjunction.md)
    # less aggressive pruning won on both scenarios over seeds 0-4
    # (docs/decisions/default-pruning.md)
    "default": {
        "selection": "gain",
        "detection": "minima",
        "count_cap": True,
        "max_shapelets": 1,
        "d_max": 0.3,
    },
}

#: the selection a method uses where label multisets give counts and ``selection`` is
#: not given: the count selection, scored by the counts, won on the hard scenario and
#: tied on the default one (docs/decisions/mixed-supervision.md)
COUNTED_SELECTION: Mapping[str, str] = {"default": "count"}

#: parameters whose ``None`` means "the method's value"; the model JSON's
#: ``params`` holds the method's value for them (never null)
METHOD_VALUED = ("d_max",)


def rules(params: Mapping[str, Any]) -> dict[str, Any]:
    """Return the rules in force for estimator ``params``: the method's, then the overrides.

    Examples
    --------
    >>> r = rules({"method": "paper", "selection": None, "detection": None, "count_cap": None})
    >>> r["selection"], r["count_cap"], r["max_shapelets"], r["d_max"]
    ('gain', False, 1, 0.5)
    >>> rules({"method": "default"})["d_max"], rules({"method": "default", "d_max": 0.5})["d_max"]
    (0.3, 0.5)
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

    ``selection="count"`` or ``"nearest"`` (:data:`~mtshapelets.learning.state.POOLED`).
    With ``stamps`` (``supervision="timestamps"``, or ``"auto"`` where some
    episodes have times) the near-ties are kept whatever the selection and
    scored by place (:mod:`mtshapelets.learning.timestamps`); label
    multisets without times set the counts the count selection expects, and
    the selection of :data:`COUNTED_SELECTION` where ``selection`` is not given.
    """
    rules_ = rules(params)
    if stamps is not None and (not stamps.has_times or not stamps.place):
        # label multisets, no times (or times that set only the cap)
        base = dataclasses.replace(base, counts=stamps.want)
        if params.get("selection") is None and stamps.counted:
            method = COUNTED_SELECTION.get(params["method"], rules_["selection"])
            rules_ = {**rules_, "selection": method}
        stamps = None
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


def fit_more(det: Any, bank: SeriesBank, data: Any, found: SearchResult, params: Any) -> tuple:
    """Return the further shapelets per class (``max_shapelets``) and their union counts."""
    rules_ = rules(det.get_params())
    how = detect_how(det, rules_, bank.sigma_min)
    return extend(bank, data, found.shapelets, params, how, int(rules_["max_shapelets"]))


def fit_caps(
    bank: SeriesBank,
    label_sets: list[frozenset[str]],
    found: SearchResult,
    params: Mapping[str, Any],
    stamps: Any = None,
    union_counts: Mapping[str, np.ndarray] | None = None,
) -> dict[str, int]:
    """Return per class the most matches of its shapelet in one training episode of the class.

    Empty without the count cap.  The counts of the count selection are
    reused when the search made them; ``union_counts``: per class with
    several shapelets, the events of their union per episode.  With ``stamps``
    (``supervision="timestamps"``): the most labelled events of the class
    in one training episode; with mixed labels (times on some episodes,
    label multisets) the same over the episodes whose times or count are
    known, the matches' rule for a class without any.
    """
    rules_ = rules(params)
    if not rules_["count_cap"]:
        return {}
    if stamps is not None and stamps.known is None:
        return {c: stamps.cap(c) for c in found.shapelets}
    labelled = {} if stamps is None else {c: stamps.cap(c) for c in found.shapelets}
    rule = match_rule(params, rules_)
    euclid = params["metric"] == "euclidean"
    caps = {}
    # by shapelet length: a bank holding one length's statistics computes each once
    for c, shp in sorted(found.shapelets.items(), key=lambda kv: kv[1].length):
        if labelled.get(c):  # mixed labels: the labelled counts where there are any
            caps[c] = labelled[c]
            continue
        counts = (union_counts or {}).get(c, found.counts.get(c))
        if counts is None:
            counts = match_counts(bank, [shp], rule, euclid)[0]
        pos = np.array([c in lab for lab in label_sets])
        caps[c] = max(1, int(counts[pos].max()))
    return {c: caps[c] for c in found.shapelets}


def set_fitted(
    det: Any,
    found: Any,
    data: Any,
    sigma_min: float,
    lengths: tuple[int, ...],
    caps: dict,
    more: dict | None = None,
) -> None:
    """Store a search's result (``found``) on the estimator as its learned attributes."""
    det.more_shapelets_ = dict(more or {})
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
