"""A gallery of episodes, one per event class, with the labelled event times.

The figure lets a reader judge a data set at a glance -- in particular the
built-in simulator's realism: each panel shows the three force components of
one episode that contains the class, a solid line at each labelled time of
that class and dotted lines at the other labelled events of the episode.
Matplotlib is imported only when the function runs, and only its
object-oriented Agg canvas is used (no ``pyplot``, no global state).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import numpy as np

__all__ = ["plot_episode_gallery"]

#: Paper's class order (Table I).
_ORDER = (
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
_COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2")


def _pick(dataset, label: str | None) -> int | None:
    """Index of a representative episode for ``label`` (None: free space)."""
    best, best_key = None, None
    for i, ep in enumerate(dataset):
        if label is None:
            if ep.labels:
                continue
            key = -ep.n_samples
        else:
            if label not in ep.labels:
                continue
            # prefer complete recordings (touch-down and release both in it)
            # with few other classes, so the event is seen in context
            whole = {"wipe_start", "wipe_end"} <= ep.labels
            key = (not whole, len(ep.labels), i)
        if best_key is None or key < best_key:
            best, best_key = i, key
    return best


def plot_episode_gallery(
    dataset,
    path: str | os.PathLike[str],
    *,
    classes: Sequence[str] | None = None,
    include_free: bool = True,
    dpi: int = 110,
) -> Path:
    """Write a PNG with one episode per event class and its labelled times.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times (e.g. from :func:`mtshapelets.simulate_wiping`).
    path : path-like
        Where to write the PNG.
    classes : sequence of str, optional
        Classes to show, in order.  Default: the paper's classes that occur,
        then any others, sorted.
    include_free : bool, default True
        Add a panel with an episode whose label set is empty, if there is one.
    dpi : int, default 110
        Resolution.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If there is nothing to plot, or a requested class is not in the data set.

    Examples
    --------
    >>> import tempfile, os
    >>> import mtshapelets as mts
    >>> ds = mts.simulate_wiping(n_episodes=6, seed=0, mix={"movable_box": 1, "free": 1})
    >>> with tempfile.TemporaryDirectory() as d:
    ...     out = plot_episode_gallery(ds, os.path.join(d, "g.png"))
    ...     out.read_bytes()[1:4] == b"PNG"
    True
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    present = set(dataset.classes)
    if classes is None:
        wanted = [c for c in _ORDER if c in present] + sorted(present - set(_ORDER))
    else:
        wanted = list(classes)
        missing = [c for c in wanted if c not in present]
        if missing:
            raise ValueError(
                f"class(es) {', '.join(missing)} not in the data set "
                f"(it has {', '.join(sorted(present)) or 'none'})"
            )
    panels: list[tuple[str, int]] = []
    for c in wanted:
        i = _pick(dataset, c)
        if i is not None:
            panels.append((c, i))
    if include_free:
        i = _pick(dataset, None)
        if i is not None:
            panels.append(("(no event: free space)", i))
    if not panels:
        raise ValueError("nothing to plot: the data set has no episodes")

    ncols = 3 if len(panels) > 4 else min(2, len(panels))
    nrows = -(-len(panels) // ncols)
    fig = Figure(figsize=(5.2 * ncols, 2.7 * nrows), layout="constrained")
    FigureCanvasAgg(fig)
    names = list(dataset.dim_names)
    rate = float(dataset.rate)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for ax in axes.ravel()[len(panels) :]:
        ax.set_axis_off()
    for ax, (title, i) in zip(axes.ravel(), panels, strict=False):
        ep = dataset[i]
        t = ep.times if ep.times is not None else np.arange(ep.n_samples) / rate
        for d in range(ep.n_dims):
            ax.plot(t, ep.series[:, d], lw=1.0, color=_COLORS[d % len(_COLORS)], label=names[d])
        for lab, idx in sorted(ep.events.items()):
            main = lab == title
            for k in idx:
                ax.axvline(
                    t[k],
                    color="crimson" if main else "0.45",
                    lw=1.6 if main else 0.9,
                    ls="-" if main else ":",
                    zorder=0,
                )
                if not main:
                    ax.annotate(
                        lab,
                        (t[k], 1.0),
                        xycoords=("data", "axes fraction"),
                        rotation=90,
                        fontsize=6,
                        color="0.35",
                        ha="right",
                        va="top",
                    )
        n_ev = len(ep.events.get(title, []))
        extra = f", {n_ev} events" if n_ev > 1 else ""
        ax.set_title(f"{title}  [{ep.name or f'episode {i}'}{extra}]", fontsize=8)
        ax.set_xlabel("time [s]", fontsize=7)
        ax.set_ylabel("force [N]", fontsize=7)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.25, lw=0.5)
    axes.ravel()[0].legend(fontsize=7, loc="lower left", ncols=len(names))
    fig.suptitle(
        "One episode per event class (solid red: labelled time of the class; "
        "dotted: other labelled events); motion frame, x along the wipe, z towards the table",
        fontsize=9,
    )
    out = Path(path)
    fig.savefig(out, dpi=dpi, format="png")
    return out
