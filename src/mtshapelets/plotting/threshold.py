"""Fig. 3: how the distance threshold ``delta`` of one class was chosen (Alg. 3)."""

from __future__ import annotations

import os
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from mtshapelets.plotting._style import (
    CLASS_COLOR,
    NEGATIVE_COLOR,
    finish,
    fitted_shapelet,
    new_figure,
)

__all__ = ["plot_threshold", "threshold_curves"]


def _log_kde(x: np.ndarray, data: np.ndarray, h: float) -> np.ndarray:
    """Log of the Gaussian KDE with bandwidth ``h`` at every ``x`` (no underflow)."""
    from scipy.special import logsumexp

    u = (x[:, None] - data[None, :]) / h
    return logsumexp(-0.5 * u * u, axis=1) - np.log(data.shape[0] * h * np.sqrt(2.0 * np.pi))


def threshold_curves(
    distances: Sequence[float] | np.ndarray,
    contains: Sequence[bool] | np.ndarray,
    grid: np.ndarray | None = None,
    n_points: int = 600,
    cover: Sequence[float] = (),
) -> dict[str, Any]:
    """Evaluate the curves of Alg. 3 on a grid: both KDEs, the priors and ``P_c``.

    Same estimator as the learner: Gaussian kernels with Scott's bandwidth
    (``std(ddof=1) * n**-0.2``, as ``scipy.stats.gaussian_kde``) over the
    finite distances of each side, priors over all episodes, and
    ``P_c(d) = p_c f_c(d) / (p̄_c f̄_c(d) + p_c f_c(d))`` (Eq. 3).

    Parameters
    ----------
    distances : array_like of shape (N,)
        BMD of the shapelet to each episode (``inf``: episode shorter than the
        shapelet; counted in the priors, left out of the KDEs).
    contains : array_like of bool, shape (N,)
        Whether each episode contains the class.
    grid : ndarray, optional
        Where to evaluate; default ``n_points`` points spanning the finite
        distances plus three bandwidths on each side.
    n_points : int, default 600
        Size of the default grid.
    cover : sequence of float, optional
        Values the default grid must also span (e.g. ``delta``).

    Returns
    -------
    dict
        ``grid``, ``f_pos`` and ``f_neg`` (densities; ``None`` where a KDE
        cannot be built: fewer than two finite values or no spread),
        ``p_pos``/``p_neg`` (priors), ``P_c`` (``None`` unless both KDEs
        exist), ``bandwidths`` ``(h_pos, h_neg)``, and ``crossings``: grid
        intervals' midpoints where ``P_c`` crosses 0.5.

    Examples
    --------
    >>> c = threshold_curves([0.1, 0.15, 0.12, 0.9, 1.0, 0.95], [1, 1, 1, 0, 0, 0])
    >>> c["p_pos"], len(c["crossings"]), bool(0.15 < c["crossings"][0] < 0.9)
    (0.5, 1, True)
    """
    from mtshapelets._kernels.threshold import scott_bandwidth

    d = np.asarray(distances, dtype=np.float64)
    y = np.asarray(contains, dtype=bool)
    if d.ndim != 1 or d.shape != y.shape or d.shape[0] == 0:
        raise ValueError(
            f"distances and contains must be 1-D of equal non-zero length, got {d.shape} "
            f"and {y.shape}"
        )
    finite = np.isfinite(d)
    pos = np.ascontiguousarray(d[finite & y])
    neg = np.ascontiguousarray(d[finite & ~y])
    h_pos = float(scott_bandwidth(pos))
    h_neg = float(scott_bandwidth(neg))
    p_pos = float(y.mean())
    if grid is None:
        fin = np.concatenate([d[finite], np.asarray(cover, dtype=np.float64)])
        h = max(h_pos, h_neg, 1e-3)
        lo = float(fin.min()) - 3 * h if fin.size else 0.0
        hi = float(fin.max()) + 3 * h if fin.size else 1.0
        grid = np.linspace(max(lo, 0.0), hi, int(n_points))
    grid = np.asarray(grid, dtype=np.float64)
    lf_pos = _log_kde(grid, pos, h_pos) if h_pos > 0 else None
    lf_neg = _log_kde(grid, neg, h_neg) if h_neg > 0 else None
    p_c = None
    crossings: list[float] = []
    if lf_pos is not None and lf_neg is not None and 0 < p_pos < 1:
        from scipy.special import expit

        g = (np.log(p_pos) + lf_pos) - (np.log1p(-p_pos) + lf_neg)
        p_c = expit(g)
        sign = np.sign(g)
        for i in np.flatnonzero(sign[:-1] * sign[1:] < 0):
            crossings.append(float(0.5 * (grid[i] + grid[i + 1])))
    return {
        "grid": grid,
        "f_pos": None if lf_pos is None else np.exp(lf_pos),
        "f_neg": None if lf_neg is None else np.exp(lf_neg),
        "p_pos": p_pos,
        "p_neg": 1.0 - p_pos,
        "P_c": p_c,
        "bandwidths": (h_pos, h_neg),
        "crossings": crossings,
    }


def plot_threshold(
    detector: Any,
    series: Sequence[np.ndarray],
    labels: Sequence[Iterable[str]],
    label: str,
    *,
    path: str | os.PathLike[str] | None = None,
    dpi: int = 110,
):
    """Fig. 3: BMDs of episodes with and without ``label``, both KDEs, ``P_c`` and ``delta``.

    Pass the episodes the model was trained on to see exactly the picture
    Alg. 3 chose ``delta`` from; any other episodes show how well that
    ``delta`` separates them.

    Parameters
    ----------
    detector : ShapeletEventDetector
        A fitted detector.
    series : sequence of arrays of shape (n_i, D)
        Episodes.
    labels : sequence of iterables of str
        The label set of each episode.
    label : str
        The class whose threshold to show.
    path : path-like, optional
        Also write the figure there as PNG.
    dpi : int, default 110
        Resolution of the PNG.

    Returns
    -------
    matplotlib.figure.Figure
        With the plotted data as ``fig.mts_data``: ``label``, ``delta`` (the
        model's, the vertical line), ``bmd`` and ``contains`` (per episode),
        ``n_infinite`` (episodes shorter than the shapelet, not drawn) and the
        curves of :func:`threshold_curves` (``grid``, ``f_pos``, ``f_neg``,
        ``P_c``, ``p_pos``, ``bandwidths``, ``crossings``).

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
    >>> fig = plot_threshold(det, series, labels, "bump")
    >>> fig.mts_data["delta"] == det.shapelets_["bump"].delta
    True
    """
    shp = fitted_shapelet(detector, label, "plot_threshold")
    series = list(series)
    label_sets = [frozenset(lab) for lab in labels]
    if len(series) != len(label_sets):
        raise ValueError(f"got {len(series)} series but {len(label_sets)} label sets")
    k = list(detector.classes_).index(label)
    bmd = detector.transform(series)[:, k]
    contains = np.array([label in lab for lab in label_sets], dtype=bool)
    delta = float(shp.delta)
    curves = threshold_curves(bmd, contains, cover=(delta,))
    finite = np.isfinite(bmd)
    pos, neg = bmd[finite & contains], bmd[finite & ~contains]

    fig = new_figure(6.4, 4.6)
    ax_d, ax_p = fig.subplots(2, 1, sharex=True, height_ratios=(1.4, 1.0))
    grid = curves["grid"]
    bins = np.linspace(grid[0], grid[-1], 41)
    for vals, colour, name, f, h in (
        (neg, NEGATIVE_COLOR, f"without {label}", curves["f_neg"], curves["bandwidths"][1]),
        (pos, CLASS_COLOR, f"with {label}", curves["f_pos"], curves["bandwidths"][0]),
    ):
        if vals.size:
            ax_d.hist(vals, bins=bins, density=True, color=colour, alpha=0.25, lw=0)
            ax_d.plot(
                vals,
                np.full(vals.shape, 0.03),
                "|",
                color=colour,
                ms=8,
                alpha=0.7,
                transform=ax_d.get_xaxis_transform(),
            )
        if f is not None:
            ax_d.plot(grid, f, color=colour, lw=1.8, label=f"KDE {name} (n={vals.size}, h={h:.3g})")
        elif vals.size:
            ax_d.plot([], [], color=colour, label=f"{name} (n={vals.size}, no KDE)")
    ax_d.set_ylabel("density")
    ax_d.legend(fontsize=8, loc="upper right")
    if curves["P_c"] is not None:
        ax_p.plot(grid, curves["P_c"], color="black", lw=1.6, label=r"$P_c(d)$ (Eq. 3)")
    ax_p.axhline(0.5, color="0.5", lw=0.8, ls=":")
    ax_p.set_ylim(-0.05, 1.05)
    ax_p.set_ylabel(r"$P_c(d)$")
    ax_p.set_xlabel("best match distance d = BMD(s, t)")
    for ax in (ax_d, ax_p):
        ax.axvline(delta, color="#e66101", lw=1.6, ls="--")
        ax.grid(alpha=0.25, lw=0.5)
    ax_p.annotate(
        f"δ = {delta:.4g}",
        (delta, 0.62),
        xycoords=("data", "axes fraction"),
        xytext=(4, 0),
        textcoords="offset points",
        color="#e66101",
        fontsize=9,
    )
    kind = shp.provenance.get("threshold", "")
    n_inf = int((~finite).sum())
    extra = f"; {n_inf} episodes shorter than the shapelet not drawn" if n_inf else ""
    fig.suptitle(
        f"Threshold of {label}: information gain {shp.info_gain:.3f} bits"
        f"{f', {kind}' if kind else ''}{extra}",
        fontsize=10,
    )
    data = {
        "label": label,
        "delta": delta,
        "bmd": bmd,
        "contains": contains,
        "n_infinite": n_inf,
        **curves,
    }
    return finish(fig, data, path, dpi)
