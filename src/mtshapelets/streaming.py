"""Online detection (§3.6): a streaming detector equal to the offline one.

:class:`StreamingDetector` consumes a force/torque stream one sample (or one
block) at a time and reports each event as soon as the relative-minimum rule
of Alg. 4 can no longer change its mind about it.  On any series, the union
of what :meth:`StreamingDetector.update` returns plus what
:meth:`StreamingDetector.finish` returns is exactly
:func:`mtshapelets.detection.detect_shapelet` unioned over the shapelets
(same labels, indices and distances), whatever the block sizes.

Latency
-------
For a shapelet of length ``l`` and minimum order ``k``
(:func:`mtshapelets.detection.minima_order`), profile offset ``i`` (event
index ``i + l // 2``) is a strict minimum iff it is below the profile at
offsets ``i - k .. i + k``.  Offset ``i + k`` compares the shapelet with
samples ``i + k .. i + k + l - 1``, so the event is decided when sample
``i + k + l - 1`` arrives, and reported by that very update::

    latency = k + l - 1 - l // 2      samples after the event index

which is also the worst case: every event confirmed by :meth:`update` has
exactly this latency, events confirmed by :meth:`finish` (the last ``k``
offsets, where the offline rule compares only with the offsets that exist)
have a smaller one, measured to the last sample of the stream.

Memory per shapelet is constant: the samples of its longest window (one ring
of ``max(l)`` samples shared by all shapelets) and the last ``2 k + 1``
profile values.  The window statistics are recomputed two-pass over the
ring on every sample, which costs ``O(l)`` like the distance itself and keeps
the profile bit-identical to the offline kernel (see
``docs/decisions.md, Streaming``).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numba import types

from mtshapelets._bank import check_metric, check_sigma_min, kernel_array
from mtshapelets._kernels import stats as _ks
from mtshapelets._kernels import streaming as _kst
from mtshapelets.detection import minima_order
from mtshapelets.errors import DataError
from mtshapelets.shapelet import Event, Shapelet

__all__ = ["StreamingDetector", "confirmation_latency"]

_F64 = np.dtype(np.float64)

_SIG_ONE = types.int64(types.float64[:], types.float64[::1], types.int64[::1])


def confirmation_latency(length: int, minima_window: float = 0.5) -> int:
    """Return the samples between an event's index and the sample that confirms it online.

    ``k + l - 1 - l // 2`` with ``k = minima_order(l, minima_window)``; see
    the module docstring for the derivation.

    Examples
    --------
    >>> confirmation_latency(33), confirmation_latency(33, minima_window=1.0)
    (32, 49)
    >>> confirmation_latency(1)
    1
    """
    length = int(length)
    if length < 1:
        raise ValueError(f"shapelet length must be >= 1, got {length}")
    return minima_order(length, minima_window) + length - 1 - length // 2


def _entry_point(dispatcher: object, sig: object) -> object:
    """Return the compiled function behind ``dispatcher`` for ``sig`` (no type dispatch).

    Falls back to the dispatcher itself where there is none (e.g. under
    ``NUMBA_DISABLE_JIT=1``).
    """
    compile_ = getattr(dispatcher, "compile", None)
    if compile_ is None:
        return dispatcher
    entry = compile_(sig)
    return entry if callable(entry) else dispatcher


class StreamingDetector:
    """Online Alg. 4: events as soon as they are confirmed, equal to offline detection.

    Usually obtained from a fitted model with
    :meth:`mtshapelets.ShapeletEventDetector.stream`.

    Parameters
    ----------
    shapelets : sequence of Shapelet
        The shapelets to match (typically one per class).
    sigma_min : float
        Smallest standard deviation divided out by the z-normalisation (Eq. 2).
    metric : {"manhattan", "euclidean"}
    minima_window : float
        Order of the relative-minimum rule as a fraction of the shapelet
        length (:func:`mtshapelets.detection.minima_order`).
    n_dims : int
        Dimensions ``D`` of every sample.

    Notes
    -----
    Samples are numbered from 0 at construction (or :meth:`reset`); an
    :class:`~mtshapelets.Event` ``index`` counts in those samples and its
    ``latency`` is the index of the sample whose arrival confirmed it minus
    ``index`` (:func:`confirmation_latency` for events returned by
    :meth:`update`).  A sample or block containing NaN or inf is refused with
    a :class:`~mtshapelets.DataError` and leaves the state untouched (nothing
    of that block is consumed).  Not thread-safe: feed one stream from one
    thread.

    Examples
    --------
    >>> import numpy as np
    >>> bump = np.r_[np.zeros(10), np.hanning(9), np.zeros(10)]
    >>> series = np.c_[np.r_[bump, bump], np.zeros(58)]
    >>> s = Shapelet("bump", bump[5:24, None], (0,), delta=0.3, info_gain=1.0, density=0.0)
    >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=2)
    >>> events = []
    >>> for sample in series:
    ...     events += stream.update(sample)
    >>> events += stream.finish()
    >>> [(e.label, e.index, e.latency) for e in events]
    [('bump', 14, 18), ('bump', 43, 14)]
    """

    def __init__(
        self,
        shapelets: Sequence[Shapelet],
        *,
        sigma_min: float,
        metric: str = "manhattan",
        minima_window: float = 0.5,
        n_dims: int,
    ) -> None:
        euclid = check_metric(metric)
        sig = check_sigma_min(sigma_min)
        if isinstance(n_dims, bool) or not isinstance(n_dims, int | np.integer) or n_dims < 1:
            raise ValueError(f"n_dims must be a positive integer, got {n_dims!r}")
        n_dims = int(n_dims)
        shps = tuple(shapelets)
        for i, s in enumerate(shps):
            if not isinstance(s, Shapelet):
                raise TypeError(f"shapelets[{i}] is a {type(s).__name__}, expected a Shapelet")
            if min(s.dims) < 0 or max(s.dims) >= n_dims:
                raise ValueError(
                    f"shapelet {i} ({s.label!r}) uses dims {s.dims}, out of range for "
                    f"samples with n_dims={n_dims}"
                )
            if not np.isfinite(s.values).all():
                raise ValueError(f"shapelet {i} ({s.label!r}) has NaN or inf values")
        self._shapelets = shps
        self._labels = tuple(s.label for s in shps)
        self._sigma_min = sig
        self._metric = metric
        self._minima_window = float(minima_window)
        self._n_dims = n_dims
        orders = [minima_order(s.length, minima_window) for s in shps]
        self._orders = tuple(orders)
        self._half = tuple(s.length // 2 for s in shps)
        self._F, self._I = self._pack(shps, orders, sig, euclid, n_dims)
        n_shp = len(shps)
        o = int(self._I[_kst.H_I_OUT])
        self._out_i = self._I[o : o + 3 * n_shp].reshape(n_shp, 3)
        f = int(self._I[_kst.H_F_OUTD])
        self._out_d = self._F[f : f + n_shp]
        self._one = _entry_point(_kst.update_one, _SIG_ONE)

    # ------------------------------------------------------------------ state
    @staticmethod
    def _pack(
        shps: tuple[Shapelet, ...], orders: list[int], sigma_min: float, euclid: bool, dd: int
    ) -> tuple[np.ndarray, np.ndarray]:
        """Lay the whole state out in one float and one int array (see the kernel module)."""
        n_shp = len(shps)
        cap = max((s.length for s in shps), default=1)
        pairs: dict[tuple[int, int], int] = {}
        cell_keys: list[tuple[int, int]] = []  # (length, dim) of every shapelet column
        q_parts: list[np.ndarray] = []
        shp_rows: list[list[int]] = []
        q_off = 0
        h_off = 0
        for s, order in zip(shps, orders, strict=True):
            length = s.length
            row = [0] * _kst.SHP_FIELDS
            row[_kst.S_LEN] = length
            row[_kst.S_K] = len(s.dims)
            row[_kst.S_ORDER] = order
            row[_kst.S_CELL] = len(cell_keys)
            row[_kst.S_Q] = q_off
            row[_kst.S_HIST] = h_off
            row[_kst.S_HLEN] = 2 * order + 1
            shp_rows.append(row)
            for x, dim in enumerate(s.dims):
                cell_keys.append((length, dim))
                # the offline path z-normalises the (already normalised) values again
                q_parts.append(_ks.znorm_1d(kernel_array(s.values[:, x]), sigma_min))
            q_off += length * len(s.dims)
            h_off += 2 * order + 1
        # the window statistics of each distinct (length, dim) are computed once
        # per sample and shared by every shapelet column that needs them
        for key in sorted(set(cell_keys)):
            pairs[key] = len(pairs)
        cells = [(pairs[key], key[1]) for key in cell_keys]
        n_pair = len(pairs)

        f_sizes = {
            "buf": dd * 2 * cap,
            "hist": h_off,
            "q": q_off,
            "delta": n_shp,
            "mu": n_pair,
            "sc": n_pair,
            "outd": n_shp,
            "sigma": 1,
        }
        f_at: dict[str, int] = {}
        pos = 0
        for name, size in f_sizes.items():
            f_at[name] = pos
            pos += size
        F = np.zeros(pos)
        if q_parts:
            F[f_at["q"] : f_at["q"] + q_off] = np.concatenate(q_parts)
        F[f_at["delta"] : f_at["delta"] + n_shp] = [s.delta for s in shps]
        F[f_at["sigma"]] = sigma_min

        i_sizes = {
            "header": _kst.HEADER,
            "shp": n_shp * _kst.SHP_FIELDS,
            "pair": 2 * n_pair,
            "cell": 2 * len(cells),
            "out": 3 * n_shp,
        }
        i_at: dict[str, int] = {}
        pos = 0
        for name, size in i_sizes.items():
            i_at[name] = pos
            pos += size
        I = np.zeros(pos, dtype=np.int64)
        header = {
            _kst.H_N: 0,
            _kst.H_D: dd,
            _kst.H_CAP: cap,
            _kst.H_S: n_shp,
            _kst.H_P: n_pair,
            _kst.H_EUCLID: int(euclid),
            _kst.H_F_BUF: f_at["buf"],
            _kst.H_F_HIST: f_at["hist"],
            _kst.H_F_Q: f_at["q"],
            _kst.H_F_DELTA: f_at["delta"],
            _kst.H_F_MU: f_at["mu"],
            _kst.H_F_SC: f_at["sc"],
            _kst.H_F_OUTD: f_at["outd"],
            _kst.H_F_SIGMA: f_at["sigma"],
            _kst.H_I_SHP: i_at["shp"],
            _kst.H_I_PAIR: i_at["pair"],
            _kst.H_I_CELL: i_at["cell"],
            _kst.H_I_OUT: i_at["out"],
        }
        for key, value in header.items():
            I[key] = value
        if n_shp:
            I[i_at["shp"] : i_at["shp"] + n_shp * _kst.SHP_FIELDS] = np.ravel(shp_rows)
        for (length, dim), p in pairs.items():
            I[i_at["pair"] + 2 * p] = length
            I[i_at["pair"] + 2 * p + 1] = dim
        if cells:
            I[i_at["cell"] : i_at["cell"] + 2 * len(cells)] = np.ravel(cells)
        return F, I

    # ------------------------------------------------------------- properties
    @property
    def shapelets(self) -> tuple[Shapelet, ...]:
        """The shapelets matched, in the order given."""
        return self._shapelets

    @property
    def n_dims(self) -> int:
        """Dimensions ``D`` of every sample."""
        return self._n_dims

    @property
    def sigma_min(self) -> float:
        """Smallest standard deviation divided out (Eq. 2)."""
        return self._sigma_min

    @property
    def metric(self) -> str:
        """``"manhattan"`` or ``"euclidean"``."""
        return self._metric

    @property
    def minima_window(self) -> float:
        """Order of the relative-minimum rule as a fraction of the shapelet length."""
        return self._minima_window

    @property
    def n_seen(self) -> int:
        """Samples consumed since construction or the last :meth:`reset`/:meth:`finish`."""
        return int(self._I[_kst.H_N])

    @property
    def latency(self) -> dict[str, int]:
        """Per label, the latency (samples) of every event confirmed by :meth:`update`.

        ``k + l - 1 - l // 2`` (:func:`confirmation_latency`); with several
        shapelets of one label, the largest.
        """
        out: dict[str, int] = {}
        for s, k, h in zip(self._shapelets, self._orders, self._half, strict=True):
            out[s.label] = max(out.get(s.label, 0), k + s.length - 1 - h)
        return out

    @property
    def max_latency(self) -> int:
        """Worst-case confirmation latency in samples over all shapelets (0 if none)."""
        return max(self.latency.values(), default=0)

    def __repr__(self) -> str:
        return (
            f"StreamingDetector({len(self._shapelets)} shapelets, n_dims={self._n_dims}, "
            f"metric={self._metric!r}, n_seen={self.n_seen})"
        )

    # ----------------------------------------------------------------- update
    def update(self, x: np.ndarray) -> list[Event]:
        """Consume one sample ``(D,)`` or a block ``(B, D)``; return the events it confirms.

        Events come in the order they were confirmed (then by index and
        label); each has ``latency`` set.  An empty block returns ``[]``.

        Raises
        ------
        DataError
            If the shape is not ``(D,)``/``(B, D)`` or a value is NaN/inf;
            the state is then unchanged.

        Examples
        --------
        >>> import numpy as np
        >>> s = Shapelet("up", np.arange(4.0)[:, None], (0,), delta=0.5, info_gain=1, density=0)
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1)
        >>> stream.update(np.zeros((3, 1)))
        []
        >>> stream.n_seen
        3
        """
        if type(x) is np.ndarray and x.dtype is _F64 and x.shape == (self._n_dims,):
            n = self._one(x, self._F, self._I)
            if n == 0:
                return []
            if n < 0:
                self._raise_nonfinite(x[None], -1 - n)
            return self._events(self._out_i, self._out_d, n)
        return self._update_slow(x)

    def _update_slow(self, x: object) -> list[Event]:
        try:
            arr = np.asarray(x, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise DataError(
                f"update() expects a sample of shape ({self._n_dims},) or a block "
                f"(B, {self._n_dims}) of numbers, got {type(x).__name__}: {exc}"
            ) from None
        dd = self._n_dims
        if arr.ndim == 1 and arr.shape[0] == dd:
            n = self._one(arr, self._F, self._I)
            if n < 0:
                self._raise_nonfinite(arr[None], -1 - n)
            return self._events(self._out_i, self._out_d, n) if n else []
        if arr.ndim != 2 or arr.shape[1] != dd:
            raise DataError(
                f"update() expects a sample of shape ({dd},) or a block (B, {dd}), "
                f"got shape {arr.shape}; the stream has n_dims={dd}"
            )
        if arr.shape[0] == 0:
            return []
        arr = kernel_array(arr)  # one specialisation of the kernel, whatever the layout
        cap = arr.shape[0] * len(self._shapelets)
        out_i = np.empty((cap, 3), dtype=np.int64)
        out_d = np.empty(cap)
        n = _kst.update_block(arr, self._F, self._I, out_i, out_d)
        if n < 0:
            self._raise_nonfinite(arr, -1 - n)
        return self._events(out_i, out_d, n) if n else []

    def _raise_nonfinite(self, block: np.ndarray, flat: int) -> None:
        row, col = divmod(flat, self._n_dims)
        where = f"sample {self.n_seen + row}"
        if block.shape[0] > 1:
            where += f" (row {row} of the block)"
        raise DataError(
            f"{where}, dimension {col}: value {float(block[row, col])} is not finite; nothing of "
            "this input was consumed (drop or interpolate the sample and call update() again)"
        )

    def _events(self, out_i: np.ndarray, out_d: np.ndarray, n: int) -> list[Event]:
        labels = self._labels
        half = self._half
        rows = out_i[:n].tolist()
        dist = out_d[:n].tolist()
        events = [
            (at, off + half[s], labels[s], d) for (s, off, at), d in zip(rows, dist, strict=True)
        ]
        if n > 1:
            events.sort(key=lambda e: (e[0], e[1], e[2]))
        return [Event(lab, idx, d, at - idx) for at, idx, lab, d in events]

    # ------------------------------------------------------------ end, reset
    def finish(self) -> list[Event]:
        """End of stream: return the events among the last offsets, then reset.

        The offline rule compares the last ``k`` offsets only with the
        offsets that exist; once the stream has ended those are decided.
        Their ``latency`` is counted to the last sample of the stream.
        Afterwards the detector is empty and counts samples from 0 again.

        Examples
        --------
        >>> import numpy as np
        >>> s = Shapelet("v", np.array([[1.0], [0.0], [0.0], [1.0]]), (0,), 0.5, 1.0, 0.0)
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1)
        >>> stream.update(np.array([5.0, 4, 3, 2, 1, 0, 0, 1, 2])[:, None])
        []
        >>> stream.finish()
        [Event(label='v', index=6, distance=0.0, latency=2)]
        >>> stream.n_seen
        0
        """
        cap = sum(self._orders)
        out_i = np.empty((cap, 3), dtype=np.int64)
        out_d = np.empty(cap)
        n = _kst.finish(self._F, self._I, out_i, out_d)
        self.reset()
        return self._events(out_i, out_d, n) if n else []

    def reset(self) -> None:
        """Forget the stream: the next sample is sample 0 of a new series.

        Examples
        --------
        >>> import numpy as np
        >>> s = Shapelet("up", np.arange(4.0)[:, None], (0,), delta=0.5, info_gain=1, density=0)
        >>> stream = StreamingDetector([s], sigma_min=0.1, n_dims=1)
        >>> _ = stream.update(np.zeros((5, 1)))
        >>> stream.reset()
        >>> stream.n_seen
        0
        """
        # every other value is written before it is read again
        self._I[_kst.H_N] = 0
