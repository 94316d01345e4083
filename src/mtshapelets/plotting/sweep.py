"""Fig. 6: influence of the learning parameters on precision, recall and training time."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping
from typing import Any

import numpy as np

from mtshapelets.plotting._style import finish, new_figure

__all__ = ["parameter_influence", "plot_parameter_influence"]

_PRETTY = {
    "d_max": r"$d_{max}$",
    "sigma_min": r"$\sigma_{min}$",
    "n_lengths": r"$N_{max}$ (n_lengths)",
    "w_ext": r"$w_{ext}$",
    "sl_max": r"$sl_{max}$",
}

_PREC_COLOR = "#1b7837"
_REC_COLOR = "#762a83"
_TIME_COLOR = "#e66101"


def _as_doc(result: Any) -> Mapping[str, Any]:
    if isinstance(result, Mapping):
        doc = result
    elif hasattr(result, "to_json_dict"):
        doc = result.to_json_dict()
    else:
        raise TypeError(
            f"expected a SweepResult or its to_json_dict() document, got {type(result).__name__}"
        )
    if "grid" not in doc or "points" not in doc:
        raise ValueError("not a sweep document: it needs 'grid' and 'points' (see sweep.json)")
    return doc


def _nan(x: Any) -> float:
    return float("nan") if x is None else float(x)


def parameter_influence(result: Any) -> dict[str, dict[str, Any]]:
    """Average precision, recall and fit time per value of each swept parameter.

    For a one-at-a-time sweep each value has exactly one point; on a full grid
    the points sharing a value are averaged (with their minimum and maximum),
    i.e. the marginal effect of the parameter over the rest of the grid.

    Parameters
    ----------
    result : SweepResult or dict
        A sweep, or its JSON document (``sweep.json``).

    Returns
    -------
    dict
        Parameter -> ``{"values", "precision", "recall", "fit_seconds"}``
        (lists in the order of the grid's values; each metric a list of
        means, plus ``"<metric>_min"``/``"<metric>_max"``) and ``"n_points"``
        (points per value).

    Examples
    --------
    >>> doc = {"grid": {"d_max": [0.3, 0.5]}, "points": [
    ...     {"varied": {"d_max": 0.3}, "average": {"precision": 0.9, "recall": 1.0},
    ...      "mean_fit_seconds": 2.0},
    ...     {"varied": {"d_max": 0.5}, "average": {"precision": 0.95, "recall": 0.9},
    ...      "mean_fit_seconds": 1.0}]}
    >>> parameter_influence(doc)["d_max"]["precision"]
    [0.9, 0.95]
    """
    doc = _as_doc(result)
    out: dict[str, dict[str, Any]] = {}
    for name, values in doc["grid"].items():
        entry: dict[str, Any] = {"values": list(values), "n_points": []}
        for metric in ("precision", "recall", "fit_seconds"):
            for suffix in ("", "_min", "_max"):
                entry[metric + suffix] = []
        for v in values:
            pts = [p for p in doc["points"] if name in p["varied"] and p["varied"][name] == v]
            entry["n_points"].append(len(pts))
            for metric in ("precision", "recall", "fit_seconds"):
                if metric == "fit_seconds":
                    vals = [_fit_seconds(p) for p in pts]
                else:
                    vals = [_nan(p["average"][metric]) for p in pts]
                vals = [x for x in vals if not math.isnan(x)]
                entry[metric].append(float(np.mean(vals)) if vals else float("nan"))
                entry[metric + "_min"].append(float(min(vals)) if vals else float("nan"))
                entry[metric + "_max"].append(float(max(vals)) if vals else float("nan"))
        out[name] = entry
    return out


def _fit_seconds(point: Mapping[str, Any]) -> float:
    if "mean_fit_seconds" in point:
        return float(point["mean_fit_seconds"])
    fs = point.get("fit_seconds") or []
    return float(np.mean(fs)) if fs else float("nan")


def _numeric(values: list[Any]) -> bool:
    return all(isinstance(v, int | float) and not isinstance(v, bool) for v in values)


def plot_parameter_influence(
    result: Any,
    *,
    path: str | os.PathLike[str] | None = None,
    dpi: int = 110,
):
    """Fig. 6: average precision and recall (left axis) and fit time (right) per parameter.

    One panel per swept parameter.  Numeric values sit on a numeric axis,
    others (``pruning``, ``sigma_min=None``) on a categorical one.  On a full
    grid, each marker is the mean over the other parameters and the shaded
    band their range.

    Parameters
    ----------
    result : SweepResult or dict
        A sweep, or its JSON document.
    path : path-like, optional
        Also write the figure there as PNG.
    dpi : int, default 110
        Resolution of the PNG.

    Returns
    -------
    matplotlib.figure.Figure
        With the plotted data as ``fig.mts_data``: the output of
        :func:`parameter_influence` plus ``"design"`` and ``"folds"``.

    Examples
    --------
    >>> doc = {"grid": {"w_ext": [10, 25]}, "design": "one-at-a-time",
    ...        "split": {"folds": 3}, "points": [
    ...     {"varied": {"w_ext": 10}, "average": {"precision": 0.8, "recall": 1.0},
    ...      "mean_fit_seconds": 3.0},
    ...     {"varied": {"w_ext": 25}, "average": {"precision": 0.9, "recall": 0.95},
    ...      "mean_fit_seconds": 1.5}]}
    >>> fig = plot_parameter_influence(doc)
    >>> fig.mts_data["w_ext"]["fit_seconds"]
    [3.0, 1.5]
    """
    doc = _as_doc(result)
    influence = parameter_influence(doc)
    names = list(influence)
    n = len(names)
    cols = min(n, 3)
    rows = -(-n // cols)
    fig = new_figure(4.0 * cols + 0.4, 3.0 * rows + 0.6)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False)).ravel()
    for ax in axes[n:]:
        ax.set_axis_off()
    for ax, name in zip(axes, names, strict=False):
        e = influence[name]
        values = e["values"]
        if _numeric(values):
            x = np.array(values, dtype=float)
            order = np.argsort(x)
        else:
            x = np.arange(len(values), dtype=float)
            order = np.arange(len(values))
            ax.set_xticks(x, ["none" if v is None else str(v) for v in values])
        xs = x[order]
        for metric, colour, marker in (
            ("precision", _PREC_COLOR, "o"),
            ("recall", _REC_COLOR, "s"),
        ):
            y = np.array(e[metric])[order]
            ax.plot(xs, y, marker=marker, color=colour, lw=1.4, ms=5, label=f"avg {metric}")
            if max(e["n_points"]) > 1:
                ax.fill_between(
                    xs,
                    np.array(e[metric + "_min"])[order],
                    np.array(e[metric + "_max"])[order],
                    color=colour,
                    alpha=0.12,
                )
        ax.set_ylim(min(0.5, np.nanmin(np.r_[e["precision"], e["recall"], 1.0]) - 0.05), 1.02)
        ax.set_xlabel(_PRETTY.get(name, name))
        ax.set_ylabel("precision / recall")
        ax.grid(alpha=0.25, lw=0.5)
        tax = ax.twinx()
        t = np.array(e["fit_seconds"])[order]
        tax.plot(xs, t, marker="^", color=_TIME_COLOR, lw=1.2, ls="--", ms=5, label="training time")
        tax.set_ylabel("training time per fold [s]", color=_TIME_COLOR)
        tax.tick_params(axis="y", colors=_TIME_COLOR)
        tax.set_ylim(0, max(1e-9, np.nanmax(np.r_[t, 0.0])) * 1.15 or 1.0)
        h1, l1 = ax.get_legend_handles_labels()
        h2, l2 = tax.get_legend_handles_labels()
        ax.legend(h1 + h2, l1 + l2, fontsize=7, loc="lower left")
    design = doc.get("design", "grid")
    folds = doc.get("split", {}).get("folds")
    how = "each parameter varied alone" if design == "one-at-a-time" else "mean over the grid"
    fig.suptitle(
        "Influence of the learning parameters"
        + (f" ({folds}-fold cross-validation, {how})" if folds else f" ({how})"),
        fontsize=10,
    )
    data: dict[str, Any] = dict(influence)
    data["design"] = design
    data["folds"] = folds
    return finish(fig, data, path, dpi)
