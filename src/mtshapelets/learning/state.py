"""What the search knows while it runs: its parameters, state and result.

:class:`SearchParams` holds the hyperparameters the search reads,
:class:`SearchState` everything one search knows while it runs (the series
bank, the class labels, the probe cascade, the best candidate per class and
the gain floors that prune the rest), :class:`SearchResult` what it learned.
The stages of the search (:mod:`~mtshapelets.learning.distances`,
:mod:`~mtshapelets.learning.selection`) read and update one state;
:mod:`~mtshapelets.learning.search` drives them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets._kernels import matches as _km
from mtshapelets.detection import merge_gap, minima_order
from mtshapelets.shapelet import Shapelet

#: the selections that keep the near-ties of the best gain (the pool)
POOLED = ("count", "nearest")


@dataclass(frozen=True)
class MatchRule:
    """How a shapelet's matches in a series are found (the detection rule of Alg. 4)."""

    rule: str = "minima"
    minima_window: float = 0.5
    merge_window: float = 0.5

    def kernel_rule(self, length: int, euclid: bool) -> tuple[int, int, bool]:
        """``(RULE_*, order or gap, euclid)`` for ``count_bank``."""
        if self.rule == "excursion":
            return (_km.RULE_EXCURSION, merge_gap(length, self.merge_window), euclid)
        return (_km.RULE_MINIMA, minima_order(length, self.minima_window), euclid)


@dataclass(frozen=True)
class SearchParams:
    """The hyperparameters the search reads (validated by the estimator).

    ``selection="gain"`` is the paper's (highest information gain).  With
    ``"count"``, every candidate within ``gain_slack`` bits of its class's
    best gain (at most ``pool_size`` of them, by gain) is kept and the one
    whose matches (``match_rule``) in the training episodes best fit one
    match per positive episode and none elsewhere wins (:func:`_count_score`).
    With ``"nearest"``, the same near-ties compete on how well they also
    separate the class from its nearest other class
    (:mod:`mtshapelets.learning.nearest`).
    """

    lengths: tuple[int, ...]
    d_max: float
    w_ext: int
    pruning: str
    euclid: bool
    dens_neg: bool
    max_subset_size: int | None = None
    selection: str = "gain"
    gain_slack: float = 0.0
    pool_size: int = 0
    match_rule: MatchRule = field(default_factory=MatchRule)
    #: the labelled times (``supervision="timestamps"``, :mod:`mtshapelets.learning.timestamps`)
    stamps: Any = None
    #: per class, the events each training episode is expected to hold, from label
    #: multisets (issue 23); the count selection scores by them instead of 0 / 1
    counts: Any = None


@dataclass
class _Entry:
    """A candidate kept for the count-based selection."""

    ig: float
    dens: float
    rank: tuple[int, int, int]
    shapelet: Shapelet


@dataclass
class _Best:
    ig: float
    dens: float
    rank: tuple[int, int, int]
    shapelet: Shapelet


@dataclass
class SearchState:
    """Everything the search knows while it runs.

    ``best`` holds the best candidate per class found so far and ``floors``
    the gain each class has reached: a candidate whose gain bound stays below
    its class's floor cannot win and is pruned (exact).
    """

    params: SearchParams
    bank: SeriesBank
    y: dict[str, np.ndarray]
    probe: list[tuple[np.ndarray, SeriesBank]] | None
    best: dict[str, _Best] = field(default_factory=dict)
    floors: dict[str, float] = field(default_factory=dict)
    n_candidates: int = 0
    n_windows: int = 0
    pool: dict[str, list[_Entry]] = field(default_factory=dict)

    def floor(self, c: str) -> float:
        """Return the gain a candidate of ``c`` must reach not to be pruned (``-inf``: none yet).

        The best gain so far, less ``gain_slack`` when the count-based
        selection keeps the near-ties.
        """
        f = self.floors.get(c, -np.inf)
        slack = self.params.gain_slack
        return f - slack if slack > 0 else f


@dataclass(frozen=True)
class SearchResult:
    """What :func:`search` learned.

    ``keys`` holds, per learned class, the selection key of its shapelet:
    ``(gain, -log density, negated rank)``, the larger the better; results of
    searches over disjoint dimension subsets merge exactly by it
    (:func:`merge_results`).
    """

    shapelets: dict[str, Shapelet]
    missing: tuple[str, ...]
    n_candidates: int
    n_windows: int
    class_counts: dict[str, int]
    #: per class, the matches of its shapelet in every training episode
    #: (``match_rule``); only with ``selection="count"``
    counts: dict[str, np.ndarray] = field(default_factory=dict)
    #: per class, the count score of the chosen shapelet (``selection="count"``)
    scores: dict[str, float] = field(default_factory=dict)
    keys: dict[str, tuple] = field(default_factory=dict)


def _neg(rank: tuple[int, ...]) -> tuple[int, ...]:
    return tuple(-v for v in rank)
