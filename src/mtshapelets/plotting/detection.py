"""Fig. 4: detection of one class in one episode (Alg. 4)."""

from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets.plotting._style import (
    CLASS_COLOR,
    channel_colors,
    default_dim_names,
    finish,
    fitted_shapelet,
    new_figure,
)

__all__ = ["place_shapelet", "plot_detection"]


def place_shapelet(
    values: np.ndarray, window: np.ndarray, sigma_min: float | np.ndarray
) -> np.ndarray:
    """Map z-normalised shapelet values onto the scale of a matched window.

    Inverts Eq. 2 with the window's statistics, column by column:
    ``z * std + mean`` where the window's std is at least ``sigma_min`` (and
    not zero), ``z + mean`` otherwise -- the shapelet as it would look if it
    had been cut from that window.

    Parameters
    ----------
    values : ndarray of shape (l, k)
        z-normalised shapelet.
    window : ndarray of shape (l, k)
        The matched raw window, same dimensions.
    sigma_min : float or ndarray of shape (k,)
        The model's ``sigma_min``; with one floor per channel, the floors of
        the window's columns, and the scale is ``max(std, floor)``.

    Examples
    --------
    >>> import numpy as np
    >>> w = np.array([[1.0], [3.0], [5.0]])
    >>> z = (w - w.mean()) / w.std()
    >>> np.allclose(place_shapelet(z, w, 0.1), w)
    True
    """
    values = np.asarray(values, dtype=np.float64)
    window = np.asarray(window, dtype=np.float64)
    if values.shape != window.shape:
        raise ValueError(f"shapelet {values.shape} and window {window.shape} differ in shape")
    mu = window.mean(axis=0)
    sd = window.std(axis=0)
    if np.ndim(sigma_min) == 1:
        scale = np.maximum(sd, np.asarray(sigma_min, dtype=np.float64))
    else:
        scale = np.where((sd >= sigma_min) & (sd > 0), sd, 1.0)
    return values * scale + mu


def plot_detection(
    detector: Any,
    series: np.ndarray,
    label: str,
    *,
    events: Mapping[str, Sequence[int]] | Sequence[int] | None = None,
    dim_names: Sequence[str] | None = None,
    rate: float | None = None,
    title: str | None = None,
    path: str | os.PathLike[str] | None = None,
):
    """Fig. 4: the series, the shapelet at each match, the clipped distance profile.

    Top: the episode, every channel in its colour (the shapelet's channels
    solid, the others faint), the shapelet placed at each match (rescaled to
    the matched window, see :func:`place_shapelet`), the detected event times
    (solid) and the labelled ones if known (dashed).  Middle: the shapelet
    itself.  Bottom: the distance profile clipped at ``delta``
    (``min(delta, d_t,S)``), the threshold and the detections, plotted at the
    centre of each window so the three panels share the time axis.

    Parameters
    ----------
    detector : ShapeletEventDetector
        A fitted detector.
    series : ndarray of shape (n, D)
        The episode.
    label : str
        The class to detect.
    events : mapping or sequence of int, optional
        The labelled event times (sample indices): a mapping label -> indices
        (like ``Episode.events``) or the indices of ``label``.
    dim_names : sequence of str, optional
        Channel names (default ``x, y, z`` for three channels).
    rate : float, optional
        Sampling rate in Hz: the time axis is in seconds; without it, in
        samples.
    title : str, optional
        Figure title (default: the class and the counts).
    path : path-like, optional
        Also write the figure there as PNG at 110 dpi (for another
        resolution, ``fig.savefig(path, dpi=...)`` on the returned figure).

    Returns
    -------
    matplotlib.figure.Figure
        With the plotted data as ``fig.mts_data``: ``label``, ``delta``,
        ``length``, ``dims``, ``profile`` (raw distance profile), ``clipped``
        (``min(profile, delta)``), ``offsets`` (window starts of the matches),
        ``indices`` (detected event indices, ``offset + length // 2``, equal to
        the class's events of ``detector.detect(series)``), ``truth`` (the
        labelled indices of ``label``) and ``placed`` (the shapelet values
        drawn at each match).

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
    >>> fig = plot_detection(det, series[0], "bump", events={"bump": [36]})
    >>> fig.mts_data["indices"] == [e.index for e in det.detect(series[0])]
    True
    """
    from mtshapelets.detection import detect_shapelet
    from mtshapelets.distance import distance_profile

    shp = fitted_shapelet(detector, label, "plot_detection")
    t = np.asarray(series, dtype=np.float64)
    if t.ndim != 2:
        raise ValueError(f"series must have shape (n, D), got {t.shape}")
    names = tuple(dim_names) if dim_names is not None else default_dim_names(t.shape[1])
    if len(names) != t.shape[1]:
        raise ValueError(f"{len(names)} dim_names for a series with {t.shape[1]} dimensions")
    length = shp.length
    if t.shape[0] < length:
        raise ValueError(
            f"the episode has {t.shape[0]} samples, fewer than the shapelet's {length}: "
            "nothing to detect"
        )
    sigma_min = detector.sigma_min_
    profile = distance_profile(shp.values, t, shp.dims, sigma_min, detector.metric)
    clipped = np.minimum(profile, shp.delta)
    found = detect_shapelet(
        shp, t, sigma_min, detector.metric, float(getattr(detector, "minima_window", 0.5))
    )
    half = length // 2
    indices = [int(e.index) for e in found]
    offsets = [i - half for i in indices]
    truth = _labelled_indices(events, label)
    dims = list(shp.dims)
    floors = np.asarray(sigma_min)[dims] if isinstance(sigma_min, tuple) else float(sigma_min)
    placed = [place_shapelet(shp.values, t[i : i + length, dims], floors) for i in offsets]

    scale = 1.0 / float(rate) if rate else 1.0
    unit = "time [s]" if rate else "sample"
    x = np.arange(t.shape[0]) * scale
    colours = channel_colors(names)

    fig = new_figure(8.0, 6.2)
    gs = fig.add_gridspec(3, 4, height_ratios=(2.2, 1.2, 1.5))
    ax_t = fig.add_subplot(gs[0, :])
    ax_s = fig.add_subplot(gs[1, 1:3])
    ax_d = fig.add_subplot(gs[2, :], sharex=ax_t)
    _draw_episode(ax_t, x, t, names, colours, dims)
    _draw_matches(ax_t, ax_d, offsets, placed, indices, truth, length, scale)
    ax_t.set_ylabel("force [N]")
    handles, names_ = ax_t.get_legend_handles_labels()
    fig.legend(handles, names_, fontsize=7, loc="outside upper center", ncols=len(handles))
    ax_t.tick_params(labelbottom=False)

    xs = np.arange(length) * scale
    for j, d in enumerate(dims):
        ax_s.plot(xs, shp.values[:, j], color=colours[names[d]], lw=1.6, label=names[d])
    ax_s.set_title(
        f"shapelet s: {length} samples, dims {', '.join(names[d] for d in dims)}", fontsize=8
    )
    ax_s.set_xlabel(unit, fontsize=8)
    ax_s.set_ylabel("z-norm.", fontsize=8)
    ax_s.tick_params(labelsize=7)

    xc = (np.arange(profile.shape[0]) + half) * scale
    ax_d.plot(xc, profile, color="0.6", lw=0.8, label=r"$d_{t,S}$")
    ax_d.plot(xc, clipped, color="black", lw=1.3, label=r"min(δ, $d_{t,S}$)")
    ax_d.axhline(shp.delta, color="#e66101", lw=1.2, ls="--", label=f"δ = {shp.delta:.4g}")
    if offsets:
        ax_d.plot(
            np.array(indices) * scale,
            clipped[offsets],
            "o",
            color=CLASS_COLOR,
            ms=6,
            label="relative minima",
        )
    low = float(np.min(profile))
    pad = 0.25 * (shp.delta - low) + 0.05 * shp.delta
    ax_d.set_ylim(max(0.0, low - pad), 2.0 * shp.delta + 1e-9)
    ax_d.set_xlabel(unit)
    ax_d.set_ylabel("distance")
    ax_d.legend(fontsize=7, loc="upper right", ncols=4)
    for ax in (ax_t, ax_s, ax_d):
        ax.grid(alpha=0.25, lw=0.5)
    if title is None:
        title = f"Detection of {label}: {len(indices)} detected" + (
            f", {len(truth)} labelled" if events is not None else ""
        )
    ax_t.set_title(title, fontsize=10)
    data = {
        "label": label,
        "delta": float(shp.delta),
        "length": length,
        "dims": tuple(dims),
        "profile": profile,
        "clipped": clipped,
        "offsets": offsets,
        "indices": indices,
        "truth": truth,
        "placed": placed,
    }
    return finish(fig, data, path, 110)


def _labelled_indices(
    events: Mapping[str, Sequence[int]] | Sequence[int] | None, label: str
) -> list[int]:
    """Return the labelled indices of ``label`` (from a mapping per label, or as given)."""
    if events is None:
        return []
    if isinstance(events, Mapping):
        return [int(i) for i in events.get(label, [])]
    return [int(i) for i in events]


def _draw_episode(ax_t, x, t, names, colours, dims) -> None:
    """Draw every channel, the shapelet's channels solid and the others faint."""
    for d, name in enumerate(names):
        used = d in dims
        ax_t.plot(
            x,
            t[:, d],
            color=colours[name],
            lw=1.1 if used else 0.8,
            alpha=1.0 if used else 0.35,
            label=name + ("" if used else " (unused)"),
        )


def _draw_matches(ax_t, ax_d, offsets, placed, indices, truth, length, scale) -> None:
    """Draw the shapelet at each match and the detected (solid) and labelled (dashed) times."""
    for k, (i, vals) in enumerate(zip(offsets, placed, strict=True)):
        xs = (i + np.arange(length)) * scale
        ax_t.axvspan(xs[0], xs[-1], color=CLASS_COLOR, alpha=0.08, lw=0)
        for j in range(vals.shape[1]):
            ax_t.plot(
                xs,
                vals[:, j],
                color="black",
                lw=2.2,
                alpha=0.75,
                label="shapelet at match" if k == 0 and j == 0 else None,
            )
    for k, i in enumerate(indices):
        for ax in (ax_t, ax_d):
            ax.axvline(
                i * scale,
                color=CLASS_COLOR,
                lw=1.4,
                label="detected" if k == 0 and ax is ax_t else None,
            )
    for k, i in enumerate(truth):
        for ax in (ax_t, ax_d):
            ax.axvline(
                i * scale,
                color="black",
                lw=1.0,
                ls="--",
                label="labelled" if k == 0 and ax is ax_t else None,
            )
