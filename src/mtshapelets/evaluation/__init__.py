"""Evaluation of contact-event detection (paper §IV-A).

* :func:`match_events`: Alg. 7, matching predicted to true event indices.
* :func:`evaluate_detector`: per-class TP/FP/FN/TN, precision, recall and
  Δtime of a fitted detector on a test set.
* :func:`cross_validate`: k-fold or train-fraction evaluation with fit times
  and candidate counts; :meth:`CrossValidationResult.to_json_dict` is the
  ``evaluate --json`` schema (``docs/formats.md``).
* :func:`kfold_indices`, :func:`train_test_indices`, :func:`train_test_split`:
  seeded splits over episodes; :func:`group_kfold_indices`: folds that keep
  each group (recording) together; :func:`shared_runs`: episodes that share
  samples (the warning of :func:`cross_validate` without groups).
* :func:`label_curve`: quality against the share of training episodes with
  time stamps (``supervision="auto"``).
* :func:`table2_rows`: Table II, every pruning combination on a 10 % and a
  90 % training split (the one builder, used by the report, the demo and the
  benchmarks); a row that cannot run is marked *not run* with the reason.
* :func:`metrics_table`, :func:`pruning_table`: Table I and Table II as text
  or Markdown; :func:`table1_data`, :func:`table2_data`: the same as
  :class:`Table` data (cells and notes).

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
    keep_stamps,
)
from mtshapelets.evaluation.curves import LABEL_SHARES, LabelCurve, label_curve
from mtshapelets.evaluation.matching import MatchResult, match_events
from mtshapelets.evaluation.metrics import (
    ClassMetrics,
    EvaluationResult,
    average_metrics,
    check_event_times,
    evaluate_detections,
    evaluate_detector,
)
from mtshapelets.evaluation.splits import (
    SharedSamplesWarning,
    group_kfold_indices,
    kfold_indices,
    shared_runs,
    train_test_indices,
    train_test_split,
)
from mtshapelets.evaluation.table2 import (
    PRUNING_ORDER,
    TABLE2_PARAMS,
    Table2Row,
    count_windows,
    table2_row,
    table2_rows,
)
from mtshapelets.evaluation.tables import (
    Table,
    format_table,
    metrics_table,
    pruning_table,
    table1_data,
    table2_data,
)

__all__ = [
    "LABEL_SHARES",
    "PRUNING_ORDER",
    "TABLE2_PARAMS",
    "ClassMetrics",
    "CrossValidationResult",
    "EvaluationResult",
    "FoldResult",
    "FoldRunner",
    "LabelCurve",
    "MatchResult",
    "SharedSamplesWarning",
    "Table",
    "Table2Row",
    "average_metrics",
    "check_event_times",
    "count_windows",
    "cross_validate",
    "evaluate_detections",
    "evaluate_detector",
    "format_table",
    "group_kfold_indices",
    "keep_stamps",
    "kfold_indices",
    "label_curve",
    "match_events",
    "metrics_table",
    "pruning_table",
    "shared_runs",
    "table1_data",
    "table2_data",
    "table2_row",
    "table2_rows",
    "train_test_indices",
    "train_test_split",
]
