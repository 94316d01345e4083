"""Figures of what a model learned, after the paper's Fig. 3-6 (needs matplotlib).

* :func:`plot_threshold` (Fig. 3): BMDs of the episodes with and without a
  class, both KDEs, ``P_c`` and the chosen ``delta``.
* :func:`plot_detection` (Fig. 4): one episode, the shapelet at each match,
  the clipped distance profile, ``delta`` and the detected and labelled times.
* :func:`plot_shapelets` (Fig. 5): every learned shapelet, one panel per class.
* :func:`plot_parameter_influence` (Fig. 6): precision, recall and training
  time against each parameter of a sweep (:func:`mtshapelets.sweep.sweep`).
* :func:`plot_episode_gallery`: one episode per class with its labelled times.
* :func:`plot_label_curve`: precision and recall against the share of
  training episodes with time stamps (:func:`mtshapelets.evaluation.label_curve`).

Every function returns a :class:`matplotlib.figure.Figure` with its own Agg
canvas (headless; ``pyplot``, ``matplotlib.use`` and ``rcParams`` are never
touched), saves it as PNG when given ``path``, and attaches what it drew as
``fig.mts_data`` (a dict, documented per function) so the numbers behind a
figure can be checked.  Channels have the same colour in every figure
(:func:`channel_colors`: x red, y green, z blue).

This package is imported only when used; the core library never imports it.

Examples
--------
>>> from mtshapelets.plotting import channel_colors
>>> channel_colors(("x", "y", "z"))["z"]
'#1f77b4'
"""

from __future__ import annotations

import importlib
from typing import Any

_LAZY: dict[str, str] = {
    "channel_colors": "mtshapelets.plotting._style",
    "plot_threshold": "mtshapelets.plotting.threshold",
    "threshold_curves": "mtshapelets.plotting.threshold",
    "plot_detection": "mtshapelets.plotting.detection",
    "place_shapelet": "mtshapelets.plotting.detection",
    "plot_shapelets": "mtshapelets.plotting.shapelets",
    "plot_parameter_influence": "mtshapelets.plotting.sweep",
    "parameter_influence": "mtshapelets.plotting.sweep",
    "plot_episode_gallery": "mtshapelets.plotting._episodes",
    "plot_label_curve": "mtshapelets.plotting.labels",
    "label_curve_points": "mtshapelets.plotting.labels",
}

__all__ = sorted(_LAZY)


def __getattr__(name: str) -> Any:
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'mtshapelets.plotting' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
