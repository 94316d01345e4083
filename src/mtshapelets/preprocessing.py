"""Pre-processing of raw force/torque recordings (paper §III-B).

The paper feeds the learner forces that were

1. expressed in a *motion frame* whose x axis points from the start of the
   straight-line wipe to its end and whose z axis points towards the table,
   and
2. low-pass filtered and downsampled from the sensor's rate to 25 Hz.

:func:`to_motion_frame` and :func:`resample` do exactly that for a user's own
recordings; the built-in simulator (:func:`mtshapelets.simulate_wiping`) runs
its sensor readings through the same two functions.

Conventions
-----------
* An orientation maps *sensor* coordinates to *world* coordinates:
  ``f_world = R @ f_sensor``.  It may be one 3x3 rotation matrix, one per
  sample ``(n, 3, 3)``, or unit quaternions ``(4,)`` / ``(n, 4)`` in the
  ROS order ``(x, y, z, w)`` (``geometry_msgs/Quaternion``, the ``transform``
  of ``tf`` from the sensor frame to the world frame).
* The motion frame: ``z`` = minus the table normal (towards the table),
  ``x`` = the wipe direction projected onto the table plane,
  ``y = z × x`` (right-handed; for a horizontal table ``y`` points to the
  right of the wipe direction when seen from above).
"""

from __future__ import annotations

import itertools
import math
import warnings
from fractions import Fraction
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from scipy import signal, special

from mtshapelets._clock import grid_step
from mtshapelets.errors import DataError, TimeStampWarning

__all__ = [
    "StampedSegment",
    "motion_frame_basis",
    "resample",
    "resample_stamped",
    "to_motion_frame",
]

#: Tolerance on ``R.T @ R == I`` and ``det(R) == 1`` for rotation matrices.
_ORTHO_TOL = 1e-6
#: Tolerance on the norm of a quaternion.
_QUAT_TOL = 1e-3
#: Stop-band attenuation (dB) of the anti-aliasing filter of :func:`resample`.
_STOP_DB = 60.0
#: Pass band edge of the anti-aliasing filter, as a fraction of the lower Nyquist frequency.
_PASS_FRACTION = 0.8
#: Largest numerator/denominator for which the exact polyphase path is taken.
_MAX_RATIO_TERM = 1000


# ---------------------------------------------------------------------------
# motion frame
# ---------------------------------------------------------------------------
def _as_vector3(value: object, name: str) -> np.ndarray:
    try:
        v = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"{name} is not numeric ({exc})") from None
    if v.shape != (3,):
        raise DataError(f"{name} must be a 3-vector, got shape {v.shape}")
    if not np.isfinite(v).all():
        raise DataError(f"{name} has a non-finite component: {v.tolist()}")
    return v


def motion_frame_basis(
    wipe_direction: object, table_normal: object = (0.0, 0.0, 1.0)
) -> np.ndarray:
    """Return the rotation whose rows are the motion-frame axes in world coordinates.

    Parameters
    ----------
    wipe_direction : array_like of shape (3,) or (2, 3)
        The direction of the straight-line wipe in the world frame, or its
        start and end positions (the direction is ``end - start``).  It need
        not be unit length nor exactly parallel to the table: its component
        along ``table_normal`` is removed.
    table_normal : array_like of shape (3,), default (0, 0, 1)
        The normal of the table surface pointing *away* from the table (up
        for a horizontal table), in the world frame.

    Returns
    -------
    numpy.ndarray of shape (3, 3)
        ``M`` with ``f_motion = M @ f_world``; its rows are the x, y and z
        axes of the motion frame.

    Examples
    --------
    >>> motion_frame_basis([0.0, 2.0, 0.0]).round(6) + 0.0
    array([[ 0.,  1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0., -1.]])
    """
    try:
        d = np.asarray(wipe_direction, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"wipe_direction is not numeric ({exc})") from None
    if d.shape == (2, 3):
        d = d[1] - d[0]
    d = _as_vector3(d, "wipe_direction")
    up = _as_vector3(table_normal, "table_normal")
    nu = float(np.linalg.norm(up))
    if nu < 1e-12:
        raise DataError("table_normal is the zero vector; give the table's upward normal")
    up = up / nu
    x = d - np.dot(d, up) * up
    nx = float(np.linalg.norm(x))
    if nx <= 1e-9 * max(1.0, float(np.linalg.norm(d))):
        raise DataError(
            f"wipe_direction {d.tolist()} has no component along the table "
            f"(zero, or parallel to the table normal {up.tolist()}); give the direction "
            "from the start to the end of the wipe"
        )
    x = x / nx
    z = -up
    y = np.cross(z, x)
    return np.stack([x, y, z])


def _quat_to_matrix(q: np.ndarray) -> np.ndarray:
    """Rotation matrices (n, 3, 3) of unit quaternions (n, 4) in (x, y, z, w) order."""
    x, y, z, w = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    r = np.empty((q.shape[0], 3, 3))
    r[:, 0, 0] = 1 - 2 * (y * y + z * z)
    r[:, 0, 1] = 2 * (x * y - z * w)
    r[:, 0, 2] = 2 * (x * z + y * w)
    r[:, 1, 0] = 2 * (x * y + z * w)
    r[:, 1, 1] = 1 - 2 * (x * x + z * z)
    r[:, 1, 2] = 2 * (y * z - x * w)
    r[:, 2, 0] = 2 * (x * z - y * w)
    r[:, 2, 1] = 2 * (y * z + x * w)
    r[:, 2, 2] = 1 - 2 * (x * x + y * y)
    return r


def _orientations(orientations: object, n: int) -> np.ndarray:
    """Return validated rotation matrices of shape (1, 3, 3) or (n, 3, 3)."""
    try:
        o = np.asarray(orientations, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"orientations are not numeric ({exc})") from None
    if not np.isfinite(o).all():
        where = np.argwhere(~np.isfinite(o))[0]
        sample = int(where[0]) if o.ndim >= 2 and o.shape[0] == n and o.shape != (3, 3) else 0
        raise DataError(f"orientations: non-finite value at sample {sample}")
    if o.shape in ((4,), (n, 4)):
        q = o.reshape(-1, 4)
        norms = np.linalg.norm(q, axis=1)
        bad = np.flatnonzero(np.abs(norms - 1.0) > _QUAT_TOL)
        if bad.size:
            i = int(bad[0])
            raise DataError(
                f"orientations: quaternion at sample {i} has norm {norms[i]:.6g}; "
                "give unit quaternions in (x, y, z, w) order"
            )
        return _quat_to_matrix(q / norms[:, None])
    if o.shape == (3, 3):
        r = o[None]
    elif o.shape == (n, 3, 3):
        r = o
    else:
        raise DataError(
            f"orientations must be a rotation matrix (3, 3), one per sample ({n}, 3, 3), "
            f"or quaternions (x, y, z, w) of shape (4,) or ({n}, 4); got shape {o.shape}"
        )
    err = np.abs(np.einsum("nji,njk->nik", r, r) - np.eye(3)).max(axis=(1, 2))
    det = np.linalg.det(r)
    bad = np.flatnonzero((err > _ORTHO_TOL) | (np.abs(det - 1.0) > _ORTHO_TOL))
    if bad.size:
        i = int(bad[0])
        what = "is not orthonormal" if err[i] > _ORTHO_TOL else f"has determinant {det[i]:.6g}"
        raise DataError(
            f"orientations: the matrix at sample {i} {what}; give sensor-to-world "
            "rotation matrices (orthonormal, determinant +1)"
        )
    return r


def to_motion_frame(
    forces: object,
    orientations: object = None,
    *,
    wipe_direction: object = None,
    table_normal: object = (0.0, 0.0, 1.0),
) -> np.ndarray:
    """Express force (or wrench) readings in the motion frame of a straight wipe.

    Parameters
    ----------
    forces : array_like of shape (n, 3) or (n, 6)
        Forces, or wrenches ``(fx, fy, fz, tx, ty, tz)``, one row per sample,
        in the *sensor* frame (or in the world frame if ``orientations`` is
        None).  For a wrench both triples are rotated; torques are not moved
        to another reference point.
    orientations : array_like, optional
        Sensor-to-world orientation: a rotation matrix (3, 3), one per sample
        (n, 3, 3), or unit quaternions (4,) / (n, 4) in ROS order
        ``(x, y, z, w)``.  ``None`` means ``forces`` are already in the world
        frame.
    wipe_direction : array_like of shape (3,) or (2, 3)
        Direction of the wipe in the world frame, or its start and end
        positions.  Required.
    table_normal : array_like of shape (3,), default (0, 0, 1)
        Upward normal of the table in the world frame.

    Returns
    -------
    numpy.ndarray of shape (n, 3) or (n, 6)
        The readings in the motion frame: x along the wipe, z towards the
        table, y completing a right-handed frame.

    Raises
    ------
    DataError
        If a shape is wrong, a value is not finite, a matrix is not a
        rotation, a quaternion is not unit length, or the wipe direction is
        zero or perpendicular to the table.

    Examples
    --------
    A sensor whose z axis points down and whose x axis points along world y,
    wiping along world y, pressed onto the table (the table pushes up):

    >>> import numpy as np
    >>> x_s, y_s, z_s = [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]  # in world
    >>> R = np.column_stack([x_s, y_s, z_s])   # sensor-to-world, determinant +1
    >>> f_sensor = np.array([[-1.0, 0.0, -5.0]])   # friction along -x_s, table along -z_s
    >>> to_motion_frame(f_sensor, R, wipe_direction=[0.0, 1.0, 0.0]).round(6) + 0.0
    array([[-1.,  0., -5.]])
    """
    if wipe_direction is None:
        raise DataError(
            "wipe_direction is required: the world-frame direction (or start and end "
            "positions) of the straight-line wipe"
        )
    try:
        f = np.asarray(forces, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"forces are not numeric ({exc})") from None
    if f.ndim != 2 or f.shape[1] not in (3, 6):
        raise DataError(f"forces must have shape (n, 3) or (n, 6) (a wrench), got {f.shape}")
    bad = ~np.isfinite(f)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise DataError(f"forces: non-finite value {f[i, j]!r} at sample {i}, column {j}")
    n = f.shape[0]
    m = motion_frame_basis(wipe_direction, table_normal)
    if orientations is None:
        rot = m[None]
    else:
        rot = np.einsum("ij,njk->nik", m, _orientations(orientations, n))
    out = np.empty_like(f)
    for k in range(0, f.shape[1], 3):
        if rot.shape[0] == 1:
            out[:, k : k + 3] = f[:, k : k + 3] @ rot[0].T
        else:
            out[:, k : k + 3] = np.einsum("nij,nj->ni", rot, f[:, k : k + 3])
    return out


# ---------------------------------------------------------------------------
# resampling
# ---------------------------------------------------------------------------
def _check_rate(rate: object, name: str) -> float:
    try:
        r = float(rate)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise DataError(f"{name} must be a positive number of Hz, got {rate!r}") from None
    if not np.isfinite(r) or r <= 0:
        raise DataError(f"{name} must be a positive number of Hz, got {rate!r}")
    return r


def _ratio(rate_in: float, rate_out: float) -> tuple[int, int] | None:
    """``(up, down)`` with ``up / down == rate_out / rate_in``, or None if not small."""
    frac = (Fraction(rate_out) / Fraction(rate_in)).limit_denominator(_MAX_RATIO_TERM)
    if frac.numerator == 0 or frac.numerator > _MAX_RATIO_TERM:
        return None
    if abs(float(frac) * rate_in - rate_out) > 1e-9 * rate_out:
        return None
    return frac.numerator, frac.denominator


def _kaiser_design(transition: float) -> tuple[int, float]:
    """Odd number of taps and Kaiser beta for ``_STOP_DB`` and a normalised transition."""
    numtaps, beta = signal.kaiserord(_STOP_DB, transition)
    return numtaps | 1, beta


def _edge_pad(x: np.ndarray, pad: int, fit: int) -> np.ndarray:
    """Extend ``x`` (n, D) by ``pad`` samples each side, odd about a local line fit.

    The extension at distance ``k`` before the first sample is
    ``2 * a - x[k]``, where ``a`` is the value at the first sample of the line
    fitted to the first ``fit`` samples (likewise at the end).  A straight
    line is therefore continued exactly, and noise on the very first sample
    does not leak into the extension.
    """
    n = x.shape[0]
    fit = max(1, min(fit, n))
    out = np.empty((n + 2 * pad, x.shape[1]))
    out[pad : pad + n] = x
    k = np.minimum(np.arange(1, pad + 1), n - 1)
    for side in (0, 1):
        seg = x[:fit] if side == 0 else x[n - fit :][::-1]
        if fit >= 2:
            t = np.arange(fit, dtype=np.float64)
            tc = t - t.mean()
            slope = (tc[:, None] * (seg - seg.mean(axis=0))).sum(axis=0) / (tc @ tc)
            anchor = seg.mean(axis=0) - slope * t.mean()
        else:
            anchor = seg[0]
        inner = x[k] if side == 0 else x[n - 1 - k]
        ext = 2.0 * anchor - inner
        if side == 0:
            out[:pad] = ext[::-1]
        else:
            out[pad + n :] = ext
    return out


def _lowpass(fs: float, f_pass: float, f_stop: float) -> np.ndarray:
    """Linear-phase Kaiser FIR at ``fs`` Hz: flat to ``f_pass``, -60 dB from ``f_stop``."""
    numtaps, beta = _kaiser_design((f_stop - f_pass) / (fs / 2.0))
    h = signal.firwin(numtaps, 0.5 * (f_pass + f_stop), window=("kaiser", beta), fs=fs)
    h.setflags(write=False)
    return h


@lru_cache(maxsize=32)
def _poly_stages(
    up: int, down: int, f_pass: float, f_stop: float, rate_in: float
) -> tuple[tuple[int, int, np.ndarray], ...]:
    """Polyphase stages ``(up_i, down_i, filter_i)`` (memoised: pure in its arguments).

    A pure decimation by a composite factor runs in two stages when that
    needs fewer multiplications: the first, cheap stage only has to keep
    what would fold onto the final band ``[0, f_stop]`` out, so its
    stop band starts at ``rate_in / d1 - f_stop``; the second, sharp stage
    works at the lower rate.
    """
    single = ((up, down, _lowpass(rate_in * up, f_pass, f_stop)),)
    if up != 1:
        return single
    best, best_cost = single, single[0][2].size / down
    for d1 in range(2, down):
        if down % d1:
            continue
        fs1 = rate_in / d1
        n1 = _kaiser_design((fs1 - f_stop - f_pass) / (rate_in / 2.0))[0]
        n2 = _kaiser_design((f_stop - f_pass) / (fs1 / 2.0))[0]
        cost = n1 / d1 + n2 / down
        if cost < best_cost:
            best_cost = cost
            best = (
                (1, d1, _lowpass(rate_in, f_pass, fs1 - f_stop)),
                (1, down // d1, _lowpass(fs1, f_pass, f_stop)),
            )
    return best


def _resample_poly(
    x: np.ndarray, up: int, down: int, f_pass: float, f_stop: float, rate_in: float, n_out: int
) -> np.ndarray:
    stages = _poly_stages(up, down, f_pass, f_stop, rate_in)
    # input samples each output needs on either side, over all stages
    reach, scale = 0.0, 1.0
    for u, d, h in stages:
        reach += (h.size // 2) / u * scale
        scale *= d / u
    # pad by a multiple of `down` input samples so the output grid stays aligned
    m = -(-(int(np.ceil(reach)) + -(-down // up) + 1) // down)
    pad = m * down
    y = _edge_pad(x, pad, fit=max(2, down // (4 * up)))
    for u, d, h in stages:
        y = signal.resample_poly(y, u, d, axis=0, window=h, padtype="constant")
    start = m * up
    return y[start : start + n_out]


def _resample_sinc(
    x: np.ndarray, rate_in: float, rate_out: float, f_pass: float, f_stop: float, n_out: int
) -> np.ndarray:
    """Band-limited interpolation at arbitrary output times (Kaiser-windowed sinc)."""
    width = (f_stop - f_pass) / (rate_in / 2.0)
    numtaps, beta = _kaiser_design(width)
    half = numtaps // 2
    span = half + 1.0  # the window reaches zero one sample beyond the taps
    cutoff = 0.5 * (f_pass + f_stop) / rate_in  # cycles per input sample
    step = rate_in / rate_out
    pad = half + int(np.ceil(step)) + 2
    xp = _edge_pad(x, pad, fit=max(2, round(step / 4)))
    out = np.empty((n_out, x.shape[1]))
    offs = np.arange(-half, half + 1)
    i0_beta = special.i0(beta)
    chunk = max(1, 2_000_000 // offs.size)
    for a in range(0, n_out, chunk):
        k = np.arange(a, min(n_out, a + chunk))
        t = k * step + pad
        idx = np.floor(t).astype(np.int64)[:, None] + offs[None, :]
        tau = t[:, None] - idx
        win = special.i0(beta * np.sqrt(np.clip(1.0 - (tau / span) ** 2, 0.0, None))) / i0_beta
        w = 2.0 * cutoff * np.sinc(2.0 * cutoff * tau) * win
        w /= w.sum(axis=1, keepdims=True)
        out[k] = np.einsum("kt,ktd->kd", w, xp[idx])
    return out


def resample(series: object, rate_in: float, rate_out: float) -> np.ndarray:
    """Resample a series with an anti-aliasing low-pass filter.

    The filter is a linear-phase Kaiser-windowed FIR with at least 60 dB of
    attenuation from the lower of the two Nyquist frequencies upwards and a
    flat pass band up to 80 % of it, so nothing above the new Nyquist
    frequency folds back into the result and there is no time shift.  A rate
    ratio that is a fraction with terms up to 1000 (1000 Hz to 25 Hz, 100 Hz
    to 30 Hz, 44.1 kHz to 48 kHz) is resampled exactly by a polyphase filter
    (:func:`scipy.signal.resample_poly`); any other ratio by windowed-sinc
    interpolation at the exact output times.  Edges are extended by an odd
    reflection about a line fitted to the first (last) samples, so an offset
    or a trend is kept up to the first and last output sample.

    Parameters
    ----------
    series : array_like of shape (n,) or (n, D)
        Uniformly sampled values, one row per sample.
    rate_in, rate_out : float
        Sampling rates in Hz of the input and of the result.

    Returns
    -------
    numpy.ndarray of shape (m,) or (m, D)
        ``m = round(n * rate_out / rate_in)`` samples at times
        ``arange(m) / rate_out`` (the input's first sample is at time 0).

    Raises
    ------
    DataError
        If a rate is not a positive finite number, or the series is not a
        finite 1-D or 2-D array.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(2000) / 1000.0
    >>> x = np.sin(2 * np.pi * 2.0 * t) + np.sin(2 * np.pi * 40.0 * t)   # 2 Hz + 40 Hz
    >>> y = resample(x, 1000.0, 25.0)
    >>> y.shape
    (50,)

    Away from the first and last three samples (where the edge extension, a
    line fitted to the first samples, is bent by the 40 Hz tone) the result
    is the 2 Hz wave alone:

    >>> err = np.abs(y - np.sin(2 * np.pi * 2.0 * np.arange(50) / 25.0))
    >>> bool(err[3:-3].max() < 0.01)
    True
    """
    r_in = _check_rate(rate_in, "rate_in")
    r_out = _check_rate(rate_out, "rate_out")
    try:
        x = np.asarray(series, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"series is not numeric ({exc})") from None
    one_d = x.ndim == 1
    if one_d:
        x = x[:, None]
    if x.ndim != 2:
        raise DataError(f"series must have shape (n,) or (n, D), got {np.shape(series)}")
    bad = ~np.isfinite(x)
    if bad.any():
        i, j = (int(v) for v in np.argwhere(bad)[0])
        raise DataError(f"series: non-finite value {x[i, j]!r} at sample {i}, dimension {j}")
    n = x.shape[0]
    n_out = round(n * r_out / r_in)
    if n == 0 or n_out == 0:
        out = np.zeros((n_out, x.shape[1]))
    elif r_in == r_out:
        out = x.copy()
    else:
        f_stop = 0.5 * min(r_in, r_out)
        f_pass = _PASS_FRACTION * f_stop
        ratio = _ratio(r_in, r_out)
        if ratio is not None:
            out = _resample_poly(x, ratio[0], ratio[1], f_pass, f_stop, r_in, n_out)
        else:
            out = _resample_sinc(x, r_in, r_out, f_pass, f_stop, n_out)
    out = np.ascontiguousarray(out)
    return out[:, 0] if one_d else out


# ---------------------------------------------------------------------------
# resampling by time stamp
# ---------------------------------------------------------------------------
class StampedSegment(NamedTuple):
    """One stretch without a long gap of a time-stamped series, on a uniform grid.

    Attributes
    ----------
    index : int
        Grid index (at the output rate) of the first sample, counted from the
        first time stamp of the whole series: ``round((times[0] - t_first) * rate_out)``.
    times : ndarray of shape (m,)
        Time of each sample on the sensor clock (interpolated between the
        stamps of the samples kept).
    values : ndarray of shape (m, D)
        The samples at ``rate_out``.
    """

    index: int
    times: np.ndarray
    values: np.ndarray


def _stamped_input(times: object, series: object) -> tuple[np.ndarray, np.ndarray]:
    try:
        t = np.asarray(times, dtype=np.float64)
        x = np.asarray(series, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise DataError(f"times and series must be numeric ({exc})") from None
    if x.ndim == 1:
        x = x[:, None]
    if x.ndim != 2 or t.shape != (x.shape[0],):
        raise DataError(
            f"times {t.shape} and series {np.shape(series)} must have shapes (n,) and (n, D)"
        )
    if x.shape[0] == 0:
        raise DataError("resample_stamped: the series has no samples")
    for name, arr in (("times", t), ("series", x)):
        bad = ~np.isfinite(arr)
        if bad.any():
            i = int(np.argwhere(bad)[0][0])
            raise DataError(f"{name}: non-finite value at sample {i}")
    return t, x


def _in_order(t: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Sort by time (stably) and drop repeated times, warning once per sample."""
    if (np.diff(t) < 0).any():
        late = np.flatnonzero(t < np.maximum.accumulate(t))
        for i in late:
            warnings.warn(
                f"sample {i}: time {float(t[i])!r} is before an earlier sample's (out of order): "
                "sorted into place",
                TimeStampWarning,
                3,
            )
        order = np.argsort(t, kind="stable")
        t, x = t[order], x[order]
    dup = np.flatnonzero(np.diff(t) == 0) + 1
    for i in dup:
        warnings.warn(
            f"time {float(t[i])!r} repeats the time of the sample before: sample dropped",
            TimeStampWarning,
            3,
        )
    if dup.size:
        keep = np.ones(t.shape[0], dtype=bool)
        keep[dup] = False
        t, x = t[keep], x[keep]
    return t, x


def _grid_slots(t: np.ndarray, period: float) -> np.ndarray:
    """Grid slot of every sample (increasing times), by :func:`grid_step`; at least 1 apart."""
    slots = np.zeros(t.shape[0], dtype=np.int64)
    phase, slot = float(t[0]), 0
    for k, tk in enumerate(t[1:].tolist(), start=1):
        steps, phase = grid_step(phase, tk, period)
        if steps < 1:  # closer than half a period to the last grid sample: take the next
            steps, phase = 1, phase + period
        slot += steps
        slots[k] = slot
    return slots


def _stamp_rate_in(t: np.ndarray) -> float:
    """Nominal rate of stamps that may have lost samples: slots counted over the span."""
    if t.shape[0] < 2:
        raise DataError("one time stamp gives no rate: pass rate_in")
    slots = _grid_slots(t, float(np.median(np.diff(t))))
    rate = float(slots[-1]) / float(t[-1] - t[0])
    # stamps in float seconds carry ~1e-7 s of rounding: 100 Hz reads 100.00000x
    nearest = round(rate)
    if nearest > 0 and abs(rate - nearest) <= 1e-5 * rate:
        rate = float(nearest)
    return rate


def resample_stamped(
    times: object,
    series: object,
    rate_out: float,
    *,
    rate_in: float | None = None,
    max_gap: float = math.inf,
) -> list[StampedSegment]:
    """Resample a series that may have lost samples by its time stamps, not its sample count.

    Each sample goes onto the input grid (rate ``rate_in``) by
    :func:`mtshapelets._clock.grid_step`, so the jitter of single stamps moves nothing and a
    clock that runs a little off is followed; slots left empty by lost samples are filled by
    linear interpolation; the series is cut where two consecutive samples
    lie more than ``max_gap`` seconds apart; and each stretch is brought to
    ``rate_out`` with :func:`resample` (anti-aliased).  Samples out of order
    are sorted into place and repeated times dropped, each with a
    :class:`~mtshapelets.errors.TimeStampWarning`.

    Parameters
    ----------
    times : array_like of shape (n,)
        Time of each sample in seconds.
    series : array_like of shape (n,) or (n, D)
        The samples.
    rate_out : float
        Rate of the result in Hz.
    rate_in : float, optional
        Nominal rate of the samples in Hz.  Default: estimated as the grid
        slots (lost samples included) over the time span, with the median
        spacing as the slot width, and snapped to whole Hz within rounding
        noise.
    max_gap : float, default inf
        Longest time in seconds between two consecutive samples that is
        filled in.

    Returns
    -------
    list of StampedSegment
        The stretches in time order, each with its first grid index (at
        ``rate_out``, from the first stamp), its times and values ``(m, D)``.

    Raises
    ------
    DataError
        On non-finite or mismatched input, a non-positive rate or
        ``max_gap``, or a single sample without ``rate_in``.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(400) / 100.0
    >>> x = np.sin(2 * np.pi * 1.0 * t)
    >>> keep = np.ones(400, dtype=bool)
    >>> keep[[7, 50, 51, 130]] = False                 # lost messages
    >>> keep[200:260] = False                          # a 0.6 s burst
    >>> segs = resample_stamped(t[keep], x[keep], 25.0, max_gap=0.5)
    >>> [(s.index, s.values.shape[0]) for s in segs]
    [(0, 50), (65, 35)]
    >>> y = np.concatenate([s.values[:, 0] for s in segs])
    >>> ty = np.concatenate([s.times for s in segs])
    >>> bool(np.abs(y - np.sin(2 * np.pi * ty)).max() < 0.02)
    True
    """
    t, x = _stamped_input(times, series)
    r_out = _check_rate(rate_out, "rate_out")
    if not max_gap > 0:
        raise DataError(f"max_gap must be a positive number of seconds, got {max_gap!r}")
    t, x = _in_order(t, x)
    r_in = _stamp_rate_in(t) if rate_in is None else _check_rate(rate_in, "rate_in")
    slots = _grid_slots(t, 1.0 / r_in)
    cuts = np.flatnonzero(np.diff(t) > max_gap) + 1
    bounds = [0, *cuts.tolist(), t.shape[0]]
    out: list[StampedSegment] = []
    for a, b in itertools.pairwise(bounds):
        s = slots[a:b] - slots[a]
        full = np.arange(s[-1] + 1, dtype=np.float64)
        values = np.empty((full.shape[0], x.shape[1]))
        for c in range(x.shape[1]):
            values[:, c] = np.interp(full, s, x[a:b, c])
        tfull = np.interp(full, s, t[a:b])
        if r_in != r_out:
            values = resample(values, r_in, r_out)
            pos = np.arange(values.shape[0]) * (r_in / r_out)
            tfull = np.where(
                pos <= full[-1], np.interp(pos, full, tfull), tfull[-1] + (pos - full[-1]) / r_in
            )
        index = round(float(t[a] - t[0]) * r_out)
        out.append(StampedSegment(index, tfull, np.ascontiguousarray(values)))
    return out
