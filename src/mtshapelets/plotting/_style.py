"""Shared look of the figures: channel colours, figure creation, saving.

Matplotlib is used only through its object-oriented API with an explicit Agg
canvas (``matplotlib.figure.Figure`` + ``FigureCanvasAgg``): nothing here
calls ``matplotlib.use``, imports ``pyplot`` or touches ``rcParams``, so
plotting works headless and leaves the caller's matplotlib state alone.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import Any

__all__ = [
    "CLASS_COLOR",
    "NEGATIVE_COLOR",
    "channel_colors",
    "finish",
    "new_figure",
]

#: Colours of named force/torque channels: the robotics convention of RViz
#: and ROS (x red, y green, z blue); torques in darker shades of the same.
_NAMED: dict[str, str] = {
    "x": "#d62728",
    "y": "#2ca02c",
    "z": "#1f77b4",
    "fx": "#d62728",
    "fy": "#2ca02c",
    "fz": "#1f77b4",
    "tx": "#8c1515",
    "ty": "#1b6e1b",
    "tz": "#174a7c",
}

#: Channels with other names take these, in the order of ``dim_names``.
_PALETTE: tuple[str, ...] = (
    "#ff7f0e",
    "#9467bd",
    "#8c564b",
    "#e377c2",
    "#17becf",
    "#bcbd22",
    "#7f7f7f",
)

#: Episodes that contain the class (Fig. 3) and detections (Fig. 4).
CLASS_COLOR = "#7b3294"
#: Episodes without the class (Fig. 3).
NEGATIVE_COLOR = "#7f7f7f"


def channel_colors(dim_names: Sequence[str]) -> dict[str, str]:
    """Colour of each channel, the same in every figure of a data set.

    ``x``/``fx`` red, ``y``/``fy`` green, ``z``/``fz`` blue, ``tx``/``ty``/``tz``
    darker shades of those (names compared case-insensitively, ignoring a
    leading ``f``/``t`` only as listed); any other name takes the next colour
    of a fixed palette in the order of ``dim_names``.

    Parameters
    ----------
    dim_names : sequence of str
        Names of the dimensions, in data-set order.

    Returns
    -------
    dict of str to str
        Channel name -> hex colour.

    Examples
    --------
    >>> channel_colors(["x", "y", "z"])
    {'x': '#d62728', 'y': '#2ca02c', 'z': '#1f77b4'}
    >>> channel_colors(["x", "pressure"])["pressure"]
    '#ff7f0e'
    """
    out: dict[str, str] = {}
    k = 0
    for name in dim_names:
        colour = _NAMED.get(str(name).strip().lower())
        if colour is None:
            colour = _PALETTE[k % len(_PALETTE)]
            k += 1
        out[str(name)] = colour
    return out


def new_figure(width: float, height: float, **kwargs: Any):
    """Return a ``Figure`` with its own Agg canvas and constrained layout.

    Raises
    ------
    ImportError
        If matplotlib is not installed (with the command that installs it).
    """
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError:  # pragma: no cover - matplotlib ships with the plot extra
        raise ImportError("plotting needs matplotlib: pip install 'mtshapelets[plot]'") from None
    kwargs.setdefault("layout", "constrained")
    fig = Figure(figsize=(width, height), **kwargs)
    FigureCanvasAgg(fig)
    return fig


def finish(fig: Any, data: dict[str, Any], path: str | os.PathLike[str] | None, dpi: int):
    """Attach the plotted ``data`` as ``fig.mts_data`` and save a PNG to ``path``."""
    fig.mts_data = data
    if path is not None:
        out = Path(path)
        fig.savefig(out, dpi=dpi, format="png")
    return fig


def default_dim_names(n_dims: int) -> tuple[str, ...]:
    """``("x", "y", "z")`` for 3 dimensions, ``d0, d1, ...`` otherwise."""
    if n_dims == 3:
        return ("x", "y", "z")
    return tuple(f"d{k}" for k in range(n_dims))


def fitted_shapelet(detector: Any, label: str, who: str) -> Any:
    """Return the shapelet of ``label`` of a fitted ``detector`` (``who`` names the caller)."""
    shapelets = getattr(detector, "shapelets_", None)
    if shapelets is None:
        raise ValueError(f"{who} needs a fitted detector (call fit() or load() first)")
    if label not in shapelets:
        raise ValueError(
            f"the model has no shapelet for {label!r}; it has {', '.join(sorted(shapelets))}"
        )
    return shapelets[label]
