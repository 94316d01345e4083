"""A bank of series: concatenated storage plus cached window statistics.

Learning compares thousands of candidates with the same training series, so
the series are concatenated once and the window mean and z-normalisation
scale are computed once per length and reused by every candidate.
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from mtshapelets._kernels import distance as _kd
from mtshapelets._kernels import stats as _ks
from mtshapelets._kernels import sweep as _ksw

METRICS = ("manhattan", "euclidean")


def kernel_array(values: object, dtype: type = np.float64) -> np.ndarray:
    """``values`` as the one array type the kernels are compiled for.

    numba compiles a kernel once per argument type, and an array's type
    includes its dtype, its layout (C, F or strided) and whether it is
    writeable.  Every array handed to a kernel goes through here, so each
    kernel has exactly one specialisation whatever the caller passed (float32,
    ints, Fortran order, a strided view, a read-only buffer): C-contiguous,
    aligned, writeable, of ``dtype``.  Copies only when ``values`` is not
    already such an array, so a float64 C-ordered input is used as it is
    (and results for it are unchanged).

    Examples
    --------
    >>> a = np.asfortranarray(np.ones((3, 2), dtype=np.float32))
    >>> b = kernel_array(a)
    >>> b.dtype, b.flags.c_contiguous, b.flags.writeable
    (dtype('float64'), True, True)
    >>> c = np.zeros(4)
    >>> kernel_array(c) is c
    True
    """
    arr = np.asarray(values, dtype=dtype)
    flags = arr.flags
    if not (flags.c_contiguous and flags.aligned and flags.writeable):
        arr = np.array(arr, dtype=dtype, order="C", copy=True)
    return arr


def check_metric(metric: str) -> bool:
    """Return True for Euclidean, False for Manhattan; raise on anything else."""
    if metric not in METRICS:
        raise ValueError(f"metric must be one of {METRICS}, got {metric!r}")
    return metric == "euclidean"


#: a z-normalisation floor: one number (Eq. 2) or one number per channel
SigmaMin = float | tuple[float, ...]


def check_sigma_min(sigma_min: object, n_dims: int | None = None) -> SigmaMin:
    """Validate ``sigma_min``: a finite number >= 0, or one finite number > 0 per channel.

    A sequence comes back as a tuple of floats; with ``n_dims`` its length
    must be ``n_dims``.

    Examples
    --------
    >>> check_sigma_min(0.3), check_sigma_min([0.3, 0.02])
    (0.3, (0.3, 0.02))
    >>> check_sigma_min([0.3, 0.02], n_dims=3)
    Traceback (most recent call last):
    ...
    ValueError: sigma_min has 2 values (one per channel) but the data have D=3 channels
    """
    if isinstance(sigma_min, list | tuple | np.ndarray):
        return _check_per_channel(sigma_min, n_dims)
    try:
        value = float(sigma_min)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise ValueError(f"sigma_min must be a number >= 0, got {sigma_min!r}") from None
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"sigma_min must be a finite number >= 0, got {sigma_min!r}")
    return value


def _check_per_channel(sigma_min: object, n_dims: int | None) -> tuple[float, ...]:
    arr = np.asarray(sigma_min, dtype=object)
    if arr.ndim != 1 or arr.shape[0] == 0:
        raise ValueError(
            f"sigma_min per channel must be a flat non-empty sequence of numbers, got {sigma_min!r}"
        )
    values = []
    for v in arr:
        if isinstance(v, bool) or not isinstance(v, int | float | np.integer | np.floating):
            raise ValueError(f"sigma_min per channel must hold numbers, got {v!r}")
        f = float(v)
        if not (np.isfinite(f) and f > 0):
            raise ValueError(f"sigma_min per channel must be finite numbers > 0, got {v!r}")
        values.append(f)
    if n_dims is not None and len(values) != n_dims:
        raise ValueError(
            f"sigma_min has {len(values)} values (one per channel) but the data have "
            f"D={n_dims} channels"
        )
    return tuple(values)


def kernel_floor(sigma_min: SigmaMin) -> tuple[float, np.ndarray | None]:
    """Return the scalar floor the kernels run with and the channel scale applied before them.

    A scalar ``sigma_min`` is Eq. 2 as it stands: ``(sigma_min, None)``.  One
    floor ``s_d`` per channel normalises a window of channel ``d`` as
    ``(x - mean) / max(std, s_d)``, which equals Eq. 2 with floor 1 on the
    channel divided by ``s_d``: ``(1.0, 1 / s)``, and every series is
    multiplied by ``1 / s`` before it reaches a kernel (:func:`scale_series`).

    Examples
    --------
    >>> kernel_floor(0.3)
    (0.3, None)
    >>> kernel_floor((0.5, 0.25))
    (1.0, array([2., 4.]))
    """
    if isinstance(sigma_min, tuple):
        return 1.0, 1.0 / np.asarray(sigma_min, dtype=np.float64)
    return float(sigma_min), None


def scale_series(series: np.ndarray, scale: np.ndarray | None) -> np.ndarray:
    """``series`` (n, D) with channel ``d`` multiplied by ``scale[d]`` (unchanged for None)."""
    if scale is None:
        return series
    return kernel_array(np.asarray(series, dtype=np.float64) * scale)


def sigma_text(sigma_min: SigmaMin) -> str:
    """``sigma_min`` for a message: ``0.3`` or ``0.3,0.02`` (4 significant digits).

    Examples
    --------
    >>> sigma_text(0.33333), sigma_text((0.3, 0.0212345))
    ('0.3333', '0.3,0.02123')
    """
    if isinstance(sigma_min, tuple):
        return ",".join(f"{v:.4g}" for v in sigma_min)
    return f"{float(sigma_min):.4g}"


def sigma_json(sigma_min: SigmaMin) -> float | list[float]:
    """``sigma_min`` as JSON: a number, or a list of one number per channel."""
    if isinstance(sigma_min, tuple):
        return [float(v) for v in sigma_min]
    return float(sigma_min)


class SeriesBank:
    """Series concatenated as ``(D, total)`` with per-length window statistics.

    With one ``sigma_min`` per channel, the stored data are the series with
    channel ``d`` divided by ``sigma_min[d]`` and :attr:`sigma_min` is 1 (see
    :func:`kernel_floor`): z-normalised windows, BMDs and profiles are those
    of the per-channel floor; raw values read from :attr:`data` are rescaled.
    """

    def __init__(
        self, series: Sequence[np.ndarray], sigma_min: SigmaMin, max_lengths: int | None = None
    ) -> None:
        if len(series) == 0:
            raise ValueError("no series given")
        d = series[0].shape[1]
        floor, scale = kernel_floor(check_sigma_min(sigma_min, d))
        self.lengths = np.array([s.shape[0] for s in series], dtype=np.int64)
        self.offsets = np.zeros(len(series), dtype=np.int64)
        if len(series) > 1:
            self.offsets[1:] = np.cumsum(self.lengths)[:-1]
        self.data = np.empty((d, int(self.lengths.sum())))
        for o, s in zip(self.offsets, series, strict=True):
            self.data[:, o : o + s.shape[0]] = s.T
        if scale is not None:
            # one floor per channel: Eq. 2 with floor 1 on the rescaled channels
            self.data *= scale[:, None]
        self.n_dims = d
        self.sigma_min = floor
        self._stats: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        #: the window statistics of at most this many lengths are held (None: all)
        self.max_lengths = max_lengths
        self._root: SeriesBank = self

    def subset(self, indices: np.ndarray) -> SeriesBank:
        """Return a view of the series at ``indices``: same storage, same statistics.

        Nothing is copied: the view keeps this bank's ``data`` and selects
        its ``offsets`` and ``lengths``; window statistics always come from
        (and are cached in) the bank that owns the storage.
        """
        idx = np.asarray(indices, dtype=np.int64)
        sub = object.__new__(SeriesBank)
        sub.data = self.data
        sub.offsets = np.ascontiguousarray(self.offsets[idx])
        sub.lengths = np.ascontiguousarray(self.lengths[idx])
        sub.n_dims = self.n_dims
        sub.sigma_min = self.sigma_min
        sub._stats = {}
        sub.max_lengths = self.max_lengths
        sub._root = self._root
        return sub

    def __len__(self) -> int:
        return int(self.lengths.shape[0])

    def stats(self, length: int) -> tuple[np.ndarray, np.ndarray]:
        """``(mean, inv)`` of every window of ``length`` (cached by the owning bank).

        With ``max_lengths`` set, the statistics of the length asked for
        longest ago are dropped before those of a new length are computed
        (recomputing gives the same numbers: the cache only saves time).

        Examples
        --------
        >>> bank = SeriesBank([np.arange(12.0).reshape(6, 2)], 0.3, max_lengths=1)
        >>> mean, inv = bank.stats(3)
        >>> mean.shape, sorted(bank._stats)
        ((2, 6), [3])
        >>> _ = bank.stats(4)
        >>> sorted(bank._stats)
        [4]
        """
        if self._root is not self:
            return self._root.stats(length)
        got = self._stats.get(length)
        if got is not None and self.max_lengths is not None:
            self._stats[length] = self._stats.pop(length)  # now the last asked for
        if got is None:
            if self.max_lengths is not None:
                while self._stats and len(self._stats) >= self.max_lengths:
                    self._stats.pop(next(iter(self._stats)), None)
            # a single series (detection) is not worth waking the thread pool
            stats = _ks.bank_stats_serial if len(self) == 1 else _ks.bank_stats
            mean, inv, _ = stats(self.data, self.offsets, self.lengths, length, self.sigma_min)
            got = (mean, inv)
            self._stats[length] = got
        return got

    def bmd(self, q: np.ndarray, dims: np.ndarray, euclid: bool) -> np.ndarray:
        """BMD ``(C, N)`` of z-normalised candidates ``q`` ``(C, k, l)``."""
        n_cand = q.shape[0]
        if n_cand == 0:
            return np.empty((0, len(self)))
        mean, inv = self.stats(int(q.shape[2]))
        qp = pad_block(q)
        out = _ksw.bmd_bank(
            qp,
            dims,
            self.data,
            mean,
            inv,
            self.offsets,
            self.lengths,
            euclid,
            numba.get_num_threads(),
        )
        return out[:n_cand]

    def profile(self, q: np.ndarray, dims: np.ndarray, e: int, euclid: bool) -> np.ndarray:
        """Distance profile of one z-normalised candidate ``(k, l)`` on series ``e``."""
        mean, inv = self.stats(int(q.shape[1]))
        qp = pad_block(q[None])
        return _kd.profile_one(
            qp, dims, self.data, mean, inv, int(self.offsets[e]), int(self.lengths[e]), euclid
        )


def pad_block(q: np.ndarray) -> np.ndarray:
    """Pad the candidate axis to a multiple of the kernel's block size."""
    n = q.shape[0]
    rem = (-n) % _kd.BLOCK
    if rem == 0:
        return kernel_array(q)
    pad = np.repeat(q[-1:], rem, axis=0)
    return kernel_array(np.concatenate([q, pad], axis=0))


def znorm_candidates(values: np.ndarray, sigma_min: float) -> np.ndarray:
    """z-normalise raw shapelets ``(C, l, k)`` into kernel layout ``(C, k, l)``."""
    c, length, k = values.shape
    out = np.empty((c, k, length))
    for i in range(c):
        for x in range(k):
            out[i, x] = _ks.znorm_1d(kernel_array(values[i, :, x]), sigma_min)
    return out
