"""Matching predicted to true events (Alg. 7): re-exported from the core.

The implementation lives in :mod:`mtshapelets.learning.matching` so that the core's
own inner cross-validation (``tune``, :mod:`mtshapelets.learning.tuning`) scores with
the same matching as :mod:`mtshapelets.evaluation`, without the core importing
the evaluation layer.

Examples
--------
>>> match_events([10, 50], [12, 90], window=16).tp
1
"""

from mtshapelets.learning.matching import MatchResult, match_events

__all__ = ["MatchResult", "match_events"]
