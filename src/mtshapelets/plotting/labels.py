"""What labels buy: precision and recall against the share of stamped training episodes."""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Any

from mtshapelets.plotting._style import finish, new_figure

__all__ = ["label_curve_points", "plot_label_curve"]

_PREC_COLOR = "#1b7837"
_REC_COLOR = "#762a83"


def label_curve_points(curve: Any) -> list[dict[str, float]]:
    """``share``, ``precision``, ``recall`` per point of a label curve or its JSON document.

    Examples
    --------
    >>> doc = {"points": [{"share": 0.0, "average": {"precision": 0.9, "recall": 0.8}}]}
    >>> label_curve_points({"label_curve": doc})
    [{'share': 0.0, 'precision': 0.9, 'recall': 0.8}]
    """
    doc = curve.to_json_dict() if hasattr(curve, "to_json_dict") else curve
    if isinstance(doc, Mapping) and "label_curve" in doc:
        doc = doc["label_curve"]
    if not isinstance(doc, Mapping) or "points" not in doc:
        raise ValueError("not a label curve: expected a LabelCurve or its JSON with 'points'")

    def value(x: Any) -> float:
        return float("nan") if x is None else float(x)

    return [
        {
            "share": float(p["share"]),
            "precision": value(p["average"]["precision"]),
            "recall": value(p["average"]["recall"]),
        }
        for p in doc["points"]
    ]


def plot_label_curve(curve: Any, *, path: str | os.PathLike[str] | None = None, dpi: int = 110):
    """Class-averaged precision and recall against the share of stamped training episodes.

    Parameters
    ----------
    curve : LabelCurve or dict
        :func:`mtshapelets.evaluation.label_curve`'s result, or its JSON
        (``evaluate --label-curve --json``).
    path : path-like, optional
        Also write the figure there as PNG.
    dpi : int, default 110
        Resolution of the PNG.

    Returns
    -------
    matplotlib.figure.Figure
        With the plotted points as ``fig.mts_data["points"]`` (:func:`label_curve_points`).

    Examples
    --------
    >>> doc = {"points": [{"share": s, "average": {"precision": p, "recall": r}}
    ...                   for s, p, r in [(0, 0.88, 0.86), (0.25, 0.91, 0.87), (1, 0.92, 0.87)]]}
    >>> fig = plot_label_curve(doc)
    >>> [p["share"] for p in fig.mts_data["points"]]
    [0.0, 0.25, 1.0]
    """
    points = label_curve_points(curve)
    fig = new_figure(4.8, 3.0)
    ax = fig.add_subplot(1, 1, 1)
    x = [100 * p["share"] for p in points]
    ax.plot(x, [p["precision"] for p in points], "o-", color=_PREC_COLOR, label="precision")
    ax.plot(x, [p["recall"] for p in points], "s--", color=_REC_COLOR, label="recall")
    ax.set_xlabel("training episodes with time stamps [%]")
    ax.set_ylabel("class-averaged score")
    ax.set_xticks(x)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right")
    return finish(fig, {"points": points}, path, dpi)
