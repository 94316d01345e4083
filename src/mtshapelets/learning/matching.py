"""Matching predicted to true events (Alg. 7, as in the original code).

For each true event ``e`` the nearest prediction ``p`` is its candidate; the
pair counts if ``|p - e| < window`` (strict; ``window`` is the length of the
class's shapelet).  A prediction claimed by several true events keeps the
closest one; the other claimants stay unmatched (false negatives) and are
*not* offered their second-nearest prediction, exactly like the original
evaluation code.

Ties are broken towards the earlier sample: of two predictions equally near a
true event the earlier one is its candidate, and of two true events equally
near one prediction the earlier one keeps it.

This module is part of the core (it imports nothing of the library) so that
the estimator's inner cross-validation (:mod:`mtshapelets.learning.tuning`) and the
evaluation layer (:mod:`mtshapelets.evaluation`, which re-exports it) score
with one implementation.
"""

from __future__ import annotations

import bisect
import operator
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

__all__ = ["MatchResult", "match_events"]


def _ratio(num: int, den: int) -> float:
    return num / den if den > 0 else float("nan")


class EventCounts:
    """What true positives, false positives and false negatives give (Eq. 5-9).

    The one arithmetic of a matching (:class:`MatchResult`) and of the summed
    metrics of a class (:class:`mtshapelets.evaluation.ClassMetrics`); a
    subclass has ``tp``, ``fp`` and ``fn``.
    """

    tp: int
    fp: int
    fn: int

    @property
    def n_predicted(self) -> int:
        """Number of predictions (``TP + FP``)."""
        return self.tp + self.fp

    @property
    def n_true(self) -> int:
        """Number of true events (``TP + FN``)."""
        return self.tp + self.fn

    @property
    def precision(self) -> float:
        """``TP / (TP + FP)`` (Eq. 8); ``nan`` without any prediction."""
        return _ratio(self.tp, self.n_predicted)

    @property
    def recall(self) -> float:
        """``TP / (TP + FN)`` (Eq. 9); ``nan`` without any true event."""
        return _ratio(self.tp, self.n_true)


@dataclass(frozen=True)
class MatchResult(EventCounts):
    """Outcome of matching the predictions of one class in one series.

    Parameters
    ----------
    pairs : tuple of (int, int)
        The matched ``(predicted, true)`` sample indices, sorted by prediction.
    unmatched_predicted : tuple of int
        Predictions that matched no true event (false positives), sorted.
    unmatched_true : tuple of int
        True events without a matched prediction (false negatives), sorted.

    Examples
    --------
    >>> r = match_events([10, 50], [12, 90], window=16)
    >>> r.pairs, r.tp, r.fp, r.fn, r.tn(200)
    (((10, 12),), 1, 1, 1, 197)
    """

    pairs: tuple[tuple[int, int], ...]
    unmatched_predicted: tuple[int, ...]
    unmatched_true: tuple[int, ...]

    @property
    def tp(self) -> int:
        """True positives: matched predictions."""
        return len(self.pairs)

    @property
    def fp(self) -> int:
        """False positives: predictions minus TP (Eq. 5)."""
        return len(self.unmatched_predicted)

    @property
    def fn(self) -> int:
        """False negatives: true events minus TP (Eq. 6)."""
        return len(self.unmatched_true)

    @property
    def abs_delta(self) -> int:
        """Sum of ``|p - e|`` over the matched pairs, in samples."""
        return sum(abs(p - e) for p, e in self.pairs)

    def tn(self, n_samples: int) -> int:
        """Return the true negatives of a series of ``n_samples`` samples (Eq. 7).

        ``TN = len(t) - |true| - FP``: every sample is a potential event.
        """
        return int(n_samples) - self.n_true - self.fp


def _indices(values: Iterable[object], what: str) -> list[int]:
    out = []
    for v in values:
        if isinstance(v, bool | np.bool_):
            raise TypeError(f"{what} index {v!r} is a bool, expected an integer sample index")
        try:
            out.append(operator.index(v))  # type: ignore[arg-type]
        except TypeError:
            raise TypeError(f"{what} index {v!r} is not an integer sample index") from None
    out.sort()
    return out


def match_events(predicted: Iterable[int], true: Iterable[int], window: float) -> MatchResult:
    """Match predicted to true event indices of one class in one series (Alg. 7).

    Parameters
    ----------
    predicted : iterable of int
        Sample indices of the detected events (any order).  Equal indices
        are separate predictions, but a true event only ever looks at the
        first of them, so at most one of them can match.
    true : iterable of int
        Sample indices of the labelled events (any order).
    window : float
        A pair matches only if ``|p - e| < window``; in the paper this is
        ``len(s)``, the length of the class's shapelet.

    Returns
    -------
    MatchResult
        Matched pairs and the unmatched predictions and true events.

    Notes
    -----
    Each true event ``e`` looks only at its nearest prediction (the earlier
    one on a tie).  If several true events pick the same prediction, the
    nearest of them (the earlier one on a tie) keeps it and the others become
    false negatives without trying another prediction.  This reproduces the
    original evaluation code; it can undercount TP when events are closer
    together than ``window``, which the detector's relative-minimum rule makes
    rare.

    Examples
    --------
    One prediction claimed by two true events: the closer keeps it.

    >>> match_events([20], [14, 24], window=16).pairs
    ((20, 24),)

    The window is strict.

    >>> match_events([16], [0], window=16).tp, match_events([15], [0], window=16).tp
    (0, 1)
    """
    window = float(window)
    if not window > 0:
        raise ValueError(f"window must be a positive number of samples, got {window!r}")
    preds = _indices(predicted, "predicted")
    trues = _indices(true, "true")
    # prediction position -> (distance, true position) of its best claimant
    claims: dict[int, tuple[int, int]] = {}
    if preds:
        for j, e in enumerate(trues):
            k = bisect.bisect_left(preds, e)  # preds[k-1] < e <= preds[k]
            best = k if k < len(preds) else k - 1
            if k > 0 and e - preds[k - 1] <= abs(preds[best] - e):
                best = k - 1  # earlier prediction wins a tie
            best = bisect.bisect_left(preds, preds[best])  # first of equal predictions
            dist = abs(preds[best] - e)
            if dist < window and (best not in claims or dist < claims[best][0]):
                claims[best] = (dist, j)  # strict '<': the earlier true event keeps a tie
    matched_true = {j for _, j in claims.values()}
    pairs = tuple((preds[i], trues[claims[i][1]]) for i in sorted(claims))
    return MatchResult(
        pairs=pairs,
        unmatched_predicted=tuple(p for i, p in enumerate(preds) if i not in claims),
        unmatched_true=tuple(e for j, e in enumerate(trues) if j not in matched_true),
    )
