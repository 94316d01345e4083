"""Evaluation of contact-event detection (paper §IV-A).

* :func:`match_events`: Alg. 7, matching predicted to true event indices.
* :func:`evaluate_detector`: per-class TP/FP/FN/TN, precision, recall and
  Δtime of a fitted detector on a test set.
* :func:`cross_validate`: k-fold or train-fraction evaluation with fit times
  and candidate counts; :meth:`CrossValidationResult.to_json_dict` is the
  ``evaluate --json`` schema (``docs/formats.md``).
* :func:`kfold_indices`, :func:`train_test_indices`, :func:`train_test_split`:
  seeded splits over episodes.
* :func:`metrics_table`, :func:`pruning_table`: Table I and Table II as text
  or Markdown.

Examples
--------
>>> from mtshapelets.evaluation import match_events
>>> match_events([10, 40], [12], window=16).tp
1
"""

from mtshapelets.evaluation.crossval import (
    CrossValidationResult,
    FoldResult,
    FoldRunner,
    cross_validate,
)
from mtshapelets.evaluation.matching import MatchResult, match_events
from mtshapelets.evaluation.metrics import (
    ClassMetrics,
    EvaluationResult,
    average_metrics,
    check_event_times,
    evaluate_detections,
    evaluate_detector,
)
from mtshapelets.evaluation.splits import kfold_indices, train_test_indices, train_test_split
from mtshapelets.evaluation.tables import format_table, metrics_table, pruning_table

__all__ = [
    "ClassMetrics",
    "CrossValidationResult",
    "EvaluationResult",
    "FoldResult",
    "FoldRunner",
    "MatchResult",
    "average_metrics",
    "check_event_times",
    "cross_validate",
    "evaluate_detections",
    "evaluate_detector",
    "format_table",
    "kfold_indices",
    "match_events",
    "metrics_table",
    "pruning_table",
    "train_test_indices",
    "train_test_split",
]
