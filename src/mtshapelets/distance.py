"""Public distance functions: z-normalisation (Eq. 2) and best match distance (Eq. 1).

A shapelet is given as raw values of shape ``(l, len(dims))`` and is
z-normalised inside; a series is ``(n, D)`` and every window of it is
z-normalised on the fly, dimension by dimension.  The distance of a window is
the mean over its ``l * len(dims)`` cells of ``|z(s)[j] - z(u)[j]|``
(Manhattan) or the root of the mean of squares (Euclidean).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from mtshapelets._bank import (
    SeriesBank,
    SigmaMin,
    check_metric,
    check_sigma_min,
    kernel_array,
    znorm_candidates,
)
from mtshapelets._kernels import stats as _ks

__all__ = ["bmd", "bmd_matrix", "distance_profile", "znorm"]


def znorm(window: np.ndarray, sigma_min: float) -> np.ndarray:
    """z-normalise a 1-D window (Eq. 2).

    ``(w - mean(w)) / std(w)`` if the population std is at least
    ``sigma_min`` (and not zero), else ``w - mean(w)`` (so noise is not
    amplified and a constant window maps to zeros even for ``sigma_min=0``).

    Parameters
    ----------
    window : array_like of shape (l,)
        The window.
    sigma_min : float
        Smallest standard deviation that is divided out.

    Returns
    -------
    ndarray of shape (l,)

    Examples
    --------
    >>> znorm([1.0, 2.0, 3.0], sigma_min=0.1).round(4)
    array([-1.2247,  0.    ,  1.2247])
    >>> znorm([1.0, 1.01, 1.02], sigma_min=0.1).round(4)
    array([-0.01,  0.  ,  0.01])
    """
    w = np.asarray(window, dtype=np.float64)
    if w.ndim != 1 or w.shape[0] == 0:
        raise ValueError(f"znorm expects a non-empty 1-D window, got shape {w.shape}")
    if not np.isfinite(w).all():
        raise ValueError("znorm: window contains NaN or inf")
    return _ks.znorm_1d(kernel_array(w), check_sigma_min(sigma_min))


def _check_series(series: object, what: str = "series") -> np.ndarray:
    arr = np.asarray(series, dtype=np.float64)
    if arr.ndim == 1:
        arr = arr[:, None]
    if arr.ndim != 2 or arr.shape[1] == 0:
        raise ValueError(f"{what} must have shape (n, D), got {np.shape(series)}")
    if not np.isfinite(arr).all():
        raise ValueError(f"{what} contains NaN or inf")
    return kernel_array(arr)


def _check_dims(dims: Sequence[int] | None, n_dims: int, k: int) -> np.ndarray:
    if dims is None:
        dims = tuple(range(k))
    out = np.asarray(tuple(int(d) for d in dims), dtype=np.int64)
    if out.ndim != 1 or out.shape[0] == 0:
        raise ValueError("dims must be a non-empty sequence of dimension indices")
    if len(set(out.tolist())) != out.shape[0]:
        raise ValueError(f"dims has duplicates: {tuple(out.tolist())}")
    if out.min() < 0 or out.max() >= n_dims:
        raise ValueError(f"dims {tuple(out.tolist())} out of range for a series with D={n_dims}")
    if out.shape[0] != k:
        raise ValueError(f"shapelet has {k} columns but dims names {out.shape[0]} dimensions")
    return out


def _check_shapelets(shapelets: object, single: bool) -> np.ndarray:
    arr = np.asarray(shapelets, dtype=np.float64)
    if single:
        if arr.ndim == 1:
            arr = arr[:, None]
        if arr.ndim != 2:
            raise ValueError(f"shapelet must have shape (l, k), got {np.shape(shapelets)}")
        arr = arr[None]
    elif arr.ndim != 3:
        raise ValueError(f"shapelets must have shape (C, l, k), got {np.shape(shapelets)}")
    if arr.shape[1] == 0 or arr.shape[2] == 0:
        raise ValueError(f"shapelet length and width must be >= 1, got shape {arr.shape[1:]}")
    if not np.isfinite(arr).all():
        raise ValueError("shapelet contains NaN or inf")
    return arr


def distance_profile(
    shapelet: np.ndarray,
    series: np.ndarray,
    dims: Sequence[int] | None = None,
    sigma_min: SigmaMin = 0.0,
    metric: str = "manhattan",
) -> np.ndarray:
    """Distance of the shapelet to every window of the series.

    Parameters
    ----------
    shapelet : array_like of shape (l, k)
        Raw shapelet values (z-normalised inside), one column per entry of
        ``dims``.
    series : array_like of shape (n, D)
        The series.
    dims : sequence of int, optional
        Series dimensions matched by the shapelet's columns (default
        ``0..k-1``).
    sigma_min : float or sequence of float
        See :func:`znorm`.  One value per series dimension: windows of
        dimension ``d`` are normalised as ``(x - mean) / max(std, s_d)`` and
        the shapelet, taken to be in z-normalised units already (as a
        learned shapelet is), with floor 1.
    metric : {"manhattan", "euclidean"}

    Returns
    -------
    ndarray of shape (n - l + 1,)
        Entry ``i`` compares the shapelet with ``series[i:i+l]``.

    Raises
    ------
    ValueError
        If the series is shorter than the shapelet, or shapes disagree.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.array([[0., 0.], [1., 5.], [0., 0.], [0., 0.], [1., 5.], [0., 0.]])
    >>> s = np.array([[0., 0.], [1., 5.], [0., 0.]])
    >>> distance_profile(s, t, dims=(0, 1), sigma_min=0.1).round(3)
    array([0.   , 1.414, 1.414, 0.   ])
    """
    euclid = check_metric(metric)
    q = _check_shapelets(shapelet, single=True)
    t = _check_series(series)
    sig = check_sigma_min(sigma_min, t.shape[1])
    d = _check_dims(dims, t.shape[1], q.shape[2])
    if t.shape[0] < q.shape[1]:
        raise ValueError(
            f"series of length {t.shape[0]} is shorter than the shapelet of length {q.shape[1]}"
        )
    bank = SeriesBank([t], sig)
    return bank.profile(znorm_candidates(q, bank.sigma_min)[0], d, 0, euclid)


def bmd(
    shapelet: np.ndarray,
    series: np.ndarray,
    dims: Sequence[int] | None = None,
    sigma_min: SigmaMin = 0.0,
    metric: str = "manhattan",
) -> float:
    """Best match distance (Eq. 1): the minimum of :func:`distance_profile`.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.array([[0.], [1.], [0.], [2.], [4.]])
    >>> bmd([[0.], [1.], [0.]], t, sigma_min=0.1)
    0.0
    """
    return float(np.min(distance_profile(shapelet, series, dims, sigma_min, metric)))


def bmd_matrix(
    shapelets: np.ndarray,
    series_list: Sequence[np.ndarray],
    dims: Sequence[int] | None = None,
    sigma_min: SigmaMin = 0.0,
    metric: str = "manhattan",
) -> np.ndarray:
    """BMD of every shapelet against every series: shape ``(C, N)``.

    All shapelets share one length and one set of ``dims``.  A series
    shorter than the shapelets gets ``+inf`` (it cannot contain them).

    Examples
    --------
    >>> import numpy as np
    >>> rng = np.random.default_rng(0)
    >>> series = [rng.normal(size=(30, 3)) for _ in range(4)]
    >>> shapelets = np.stack([series[0][5:15, :2], series[2][0:10, :2]])
    >>> m = bmd_matrix(shapelets, series, dims=(0, 1), sigma_min=0.1)
    >>> m.shape, bool(m[0, 0] < 1e-12), bool(m[1, 2] < 1e-12)
    ((2, 4), True, True)
    """
    euclid = check_metric(metric)
    q = _check_shapelets(shapelets, single=False)
    if isinstance(series_list, np.ndarray) and series_list.ndim == 2:
        raise ValueError("series_list must be a sequence of (n, D) arrays, not one array")
    ts = [_check_series(s, f"series {i}") for i, s in enumerate(series_list)]
    if not ts:
        return np.empty((q.shape[0], 0))
    n_dims = ts[0].shape[1]
    for i, t in enumerate(ts):
        if t.shape[1] != n_dims:
            raise ValueError(f"series {i} has {t.shape[1]} dimensions, series 0 has {n_dims}")
    d = _check_dims(dims, n_dims, q.shape[2])
    bank = SeriesBank(ts, check_sigma_min(sigma_min, n_dims))
    return bank.bmd(znorm_candidates(q, bank.sigma_min), d, euclid)
