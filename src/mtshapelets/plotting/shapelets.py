"""Fig. 5: every learned shapelet, one panel per class."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from mtshapelets.plotting._style import channel_colors, default_dim_names, finish, new_figure

__all__ = ["plot_shapelets"]

#: The paper's class order (Table I); other classes follow, sorted.
PAPER_ORDER: tuple[str, ...] = (
    "wipe_start",
    "wipe_end",
    "force_inc",
    "force_dec",
    "slide_left_start",
    "slide_left_end",
    "slide_right_start",
    "slide_right_end",
    "movable_box",
    "fixed_screw",
)


def class_order(classes: Sequence[str]) -> list[str]:
    """Order classes as in the paper's Table I, then the others sorted.

    Examples
    --------
    >>> class_order(["push", "wipe_end", "wipe_start"])
    ['wipe_start', 'wipe_end', 'push']
    """
    have = set(classes)
    return [c for c in PAPER_ORDER if c in have] + sorted(have - set(PAPER_ORDER))


def plot_shapelets(
    detector: Any,
    *,
    dim_names: Sequence[str] | None = None,
    rate: float | None = None,
    ncols: int | None = None,
    path: str | os.PathLike[str] | None = None,
    dpi: int = 110,
):
    """Fig. 5: the z-normalised shapelet of every class, channels in their colours.

    Each panel shows one class's shapelet ``s``: one line per dimension it
    uses, coloured like that channel everywhere else
    (:func:`~mtshapelets.plotting.channel_colors`), with length, ``delta`` and
    information gain in the title.  All panels share the time axis, so long
    and short shapelets compare at a glance.

    Parameters
    ----------
    detector : ShapeletEventDetector
        A fitted detector.
    dim_names : sequence of str, optional
        Channel names (default ``x, y, z`` for three channels).
    rate : float, optional
        Sampling rate in Hz: the time axis is in seconds; without it, in
        samples.
    ncols : int, optional
        Panels per row (default up to 5).
    path : path-like, optional
        Also write the figure there as PNG.
    dpi : int, default 110
        Resolution of the PNG.

    Returns
    -------
    matplotlib.figure.Figure
        With the plotted data as ``fig.mts_data``: ``classes`` (panel order),
        ``colors`` (channel -> colour) and ``panels``: label -> ``{"dims":
        channel names, "values": (l, k) array, "colors": colour per line,
        "delta", "info_gain", "length"}``.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets import ShapeletEventDetector
    >>> rng = np.random.default_rng(0)
    >>> series = [rng.normal(0, 0.05, (80, 2)) for _ in range(12)]
    >>> for s in series[::2]:
    ...     s[30:42, 1] += 5 * np.hanning(12)
    >>> labels = [{"bump"} if i % 2 == 0 else set() for i in range(12)]
    >>> det = ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5).fit(series, labels)
    >>> fig = plot_shapelets(det, dim_names=("x", "z"))
    >>> fig.mts_data["classes"]
    ['bump']
    """
    shapelets = getattr(detector, "shapelets_", None)
    if shapelets is None:
        raise ValueError("plot_shapelets needs a fitted detector (call fit() or load() first)")
    if not shapelets:
        raise ValueError("the model has no shapelets to plot")
    n_dims = int(getattr(detector, "n_dims_", 1 + max(max(s.dims) for s in shapelets.values())))
    names = tuple(dim_names) if dim_names is not None else default_dim_names(n_dims)
    if len(names) != n_dims:
        raise ValueError(f"{len(names)} dim_names for a model of {n_dims} dimensions")
    colours = channel_colors(names)
    order = class_order(list(shapelets))
    n = len(order)
    cols = int(ncols) if ncols else min(5, n)
    rows = -(-n // cols)
    scale = 1.0 / float(rate) if rate else 1.0
    unit = "time [s]" if rate else "sample"

    fig = new_figure(2.7 * cols + 0.6, 2.2 * rows + 0.7)
    axes = np.atleast_1d(fig.subplots(rows, cols, squeeze=False, sharex=True)).ravel()
    panels: dict[str, dict[str, Any]] = {}
    for ax, label in zip(axes, order, strict=False):
        s = shapelets[label]
        xs = np.arange(s.length) * scale
        line_names = [names[d] for d in s.dims]
        for j, name in enumerate(line_names):
            ax.plot(xs, s.values[:, j], color=colours[name], lw=1.6)
        ax.set_title(f"{label}\nl={s.length}, δ={s.delta:.3g}, IG={s.info_gain:.2f}", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.25, lw=0.5)
        panels[label] = {
            "dims": line_names,
            "values": s.values,
            "colors": [colours[c] for c in line_names],
            "delta": float(s.delta),
            "info_gain": float(s.info_gain),
            "length": s.length,
        }
    for ax in axes[n:]:
        ax.set_axis_off()
    for ax in axes[:n][-cols:]:
        ax.set_xlabel(unit, fontsize=8)
    for ax in axes[:n:cols]:
        ax.set_ylabel("z-normalised", fontsize=8)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color=colours[c], lw=2) for c in names]
    fig.legend(handles, list(names), loc="outside lower center", ncols=len(names), fontsize=8)
    sigma = getattr(detector, "sigma_min_", None)
    fig.suptitle(
        "Learned shapelets, one per class"
        + (f" (σ_min = {_sigma_title(sigma)})" if sigma is not None else ""),
        fontsize=10,
    )
    data = {"classes": order, "colors": colours, "panels": panels}
    return finish(fig, data, path, dpi)


def _sigma_title(sigma: object) -> str:
    if isinstance(sigma, tuple):
        return ", ".join(f"{v:.3g}" for v in sigma)
    return f"{sigma:.3g}"
