"""Detection of events with a learned shapelet (Alg. 4).

The distance profile of the shapelet on a series is clipped at ``delta`` and
its strict relative minima are the matches.  A relative minimum of order
``k`` at offset ``i`` is a value strictly smaller than every other value at
offsets ``i - k .. i + k`` that exist; as in ``scipy.signal.argrelmin``
(``mode="clip"``) the first and last offsets never qualify.  Because the
profile is clipped, a match always has a distance strictly below ``delta``.
The reported event index is the centre of the matched window,
``offset + len(s) // 2``.

Two further rules serve the default learner (``docs/decisions/learner-rules.md``):

* ``rule="excursion"``: one event per excursion of the profile below
  ``delta``; runs closer than ``merge_gap(len(s), merge_window)`` offsets are
  merged and the event sits at the run's smallest distance;
* a per-episode count cap (:func:`apply_cap`): at most ``cap`` events of a
  class per series, those of smallest distance (earlier on ties).

A class with several shapelets (``max_shapelets > 1``) detects the union of
their events (:func:`union_events`, :func:`class_shapelets`).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._bank import SigmaMin, kernel_array
from mtshapelets._kernels.matches import excursion_offsets, minima_offsets
from mtshapelets.distance import distance_profile
from mtshapelets.shapelet import Event, Shapelet

__all__ = [
    "RULES",
    "apply_cap",
    "class_shapelets",
    "detect_how",
    "detect_shapelet",
    "match_windows",
    "merge_gap",
    "minima_order",
    "relative_minima",
    "union_events",
    "union_gap",
    "unions",
]

#: the detection rules
RULES = ("minima", "excursion")


def minima_order(length: int, minima_window: float) -> int:
    """Order ``k`` of the relative-minimum rule for a shapelet of ``length``.

    ``k = max(1, floor(minima_window * length))``: ``minima_window=1`` is the
    paper's "window of len(s)" read as ``len(s)`` samples on each side, ``0.5``
    is the original code's ``argrelmin(order=len(s) // 2)``.

    Examples
    --------
    >>> minima_order(33, 0.5), minima_order(33, 1.0), minima_order(1, 0.5)
    (16, 33, 1)
    """
    if not np.isfinite(minima_window) or minima_window <= 0:
        raise ValueError(f"minima_window must be a positive number, got {minima_window!r}")
    return max(1, int(np.floor(minima_window * length)))


def merge_gap(length: int, merge_window: float) -> int:
    """Largest gap (offsets at or above ``delta``) that the excursion rule bridges.

    ``floor(merge_window * length)``; ``0`` keeps every raw run apart.

    Examples
    --------
    >>> merge_gap(33, 0.5), merge_gap(33, 0.0)
    (16, 0)
    """
    if not np.isfinite(merge_window) or merge_window < 0:
        raise ValueError(f"merge_window must be a number >= 0, got {merge_window!r}")
    return int(np.floor(merge_window * length))


def apply_cap(events: list[Event], cap: int | None) -> list[Event]:
    """Keep at most ``cap`` events: the smallest distances, earlier on ties, in index order.

    Examples
    --------
    >>> ev = [Event("a", 5, 0.3), Event("a", 9, 0.1), Event("a", 20, 0.3)]
    >>> [e.index for e in apply_cap(ev, 2)]
    [5, 9]
    >>> apply_cap(ev, None) == ev
    True
    """
    if cap is None or len(events) <= cap:
        return events
    keep = sorted(range(len(events)), key=lambda i: (events[i].distance, events[i].index))[:cap]
    return [events[i] for i in sorted(keep)]


def relative_minima(profile: np.ndarray, order: int) -> np.ndarray:
    """Offsets of the strict relative minima of ``profile`` (argrelmin, mode="clip").

    Examples
    --------
    >>> relative_minima(np.array([3., 1., 2., 0.5, 2., 3.]), order=2)
    array([3])
    >>> relative_minima(np.array([3., 1., 2., 0.5, 2., 3.]), order=1)
    array([1, 3])
    """
    d = kernel_array(profile)
    if d.ndim != 1:
        raise ValueError(f"profile must be 1-D, got shape {d.shape}")
    if order < 1:
        raise ValueError(f"order must be >= 1, got {order}")
    return minima_offsets(d, int(order))


def detect_shapelet(
    shapelet: Shapelet,
    series: np.ndarray,
    sigma_min: SigmaMin,
    metric: str = "manhattan",
    minima_window: float = 0.5,
    *,
    rule: str = "minima",
    merge_window: float = 0.5,
) -> list[Event]:
    """Alg. 4: every occurrence of ``shapelet.label`` in ``series``.

    A series shorter than the shapelet has no window and no event.
    ``rule="minima"`` is the paper's rule (``minima_window`` sets its order);
    ``rule="excursion"`` gives one event per below-``delta`` excursion, runs
    closer than :func:`merge_gap` merged (``merge_window``).
    ``sigma_min`` is one number or one per series dimension (see
    :func:`~mtshapelets.distance.distance_profile`).

    Examples
    --------
    >>> import numpy as np
    >>> bump = np.r_[np.zeros(10), np.hanning(9), np.zeros(10)]
    >>> series = np.c_[np.r_[bump, bump], np.zeros(58)]
    >>> s = Shapelet("bump", bump[5:24, None], (0,), delta=0.3, info_gain=1.0, density=0.0)
    >>> [(e.index, round(e.distance, 6)) for e in detect_shapelet(s, series, sigma_min=0.1)]
    [(14, 0.0), (43, 0.0)]
    >>> [e.index for e in detect_shapelet(s, series, sigma_min=0.1, rule="excursion")]
    [14, 43]
    """
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    series = np.asarray(series, dtype=np.float64)
    length = shapelet.length
    if series.shape[0] < length:
        return []
    prof = distance_profile(shapelet.values, series, shapelet.dims, sigma_min, metric)
    if rule == "excursion":
        gap = merge_gap(length, merge_window)
        idx = excursion_offsets(prof, float(shapelet.delta), gap)
    else:
        clipped = np.minimum(prof, shapelet.delta)
        idx = relative_minima(clipped, minima_order(length, minima_window))
    half = length // 2
    return [Event(shapelet.label, int(i) + half, float(prof[i])) for i in idx]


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


def detect_how(det: Any, rules_: Mapping[str, Any], sigma_min: Any = None) -> dict[str, Any]:
    """Return the keywords of :func:`~mtshapelets.detection.detect_shapelet` for fitted ``det``."""
    return {
        "sigma_min": det.sigma_min_ if sigma_min is None else sigma_min,
        "metric": det.metric,
        "minima_window": float(det.minima_window),
        "rule": rules_["detection"],
        "merge_window": float(det.merge_window),
    }
