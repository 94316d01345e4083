"""Compile every numba kernel once, so that no later run waits for the compiler.

The kernels are compiled with ``cache=True``: the first process that needs
one compiles it (tens of seconds in all, see ``docs/decisions/compile-time.md``)
and writes the machine code to numba's cache; every later process loads it
in milliseconds.  :func:`warmup` does that first compilation up front:

1. every kernel that the library calls from Python is compiled (or loaded
   from the cache) for its one canonical signature -- float64 and int64
   arrays, C-contiguous and writeable, as :func:`mtshapelets._bank.kernel_array`
   makes every input -- so the cache holds all of them whatever data and
   options a later fit meets;
2. the simulator's kernel is compiled by simulating two short recordings;
3. with ``check=True``, a tiny fit, detection, prediction and stream on
   synthetic 3-D and 6-D data prove that nothing is left to compile: any
   kernel they still compile is listed in :attr:`WarmupReport.check_compiled`
   (it should be empty).

The data shape does not matter: a 6-D fit calls the same kernels with the
same argument types as a 3-D fit, so one warm-up serves every data set.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["KernelTiming", "WarmupReport", "kernel_signatures", "warmup"]


@dataclass(frozen=True)
class KernelTiming:
    """One kernel of :func:`warmup`: its name, the seconds it took, and how.

    ``how`` is ``"compiled"`` (numba compiled it and wrote the cache),
    ``"cached"`` (loaded from numba's cache) or ``"loaded"`` (already in
    this process).
    """

    name: str
    seconds: float
    how: str


@dataclass(frozen=True)
class WarmupReport:
    """What :func:`warmup` did.

    Attributes
    ----------
    kernels : tuple of KernelTiming
        The kernels compiled by signature, in order.
    kernel_seconds : float
        Wall time of compiling (or loading) them.
    cpu_seconds : float
        CPU time of this process over the whole warm-up (compiling is
        single-threaded, so on a busy machine this is the steadier figure).
    simulate_seconds : float
        Wall time of the two simulated recordings (the simulator's kernel).
    check_seconds : float
        Wall time of the end-to-end check (0 without it).
    check_compiled : tuple of str
        Kernels the check still had to compile (should be empty).
    cache_dir : str
        Where numba keeps the compiled kernels (``NUMBA_CACHE_DIR`` or a
        ``__pycache__`` folder next to the sources).
    jit : bool
        False under ``NUMBA_DISABLE_JIT=1`` (nothing to compile).
    """

    kernels: tuple[KernelTiming, ...]
    kernel_seconds: float
    simulate_seconds: float
    check_seconds: float
    check_compiled: tuple[str, ...]
    cpu_seconds: float = 0.0
    cache_dir: str = ""
    jit: bool = True

    @property
    def total_seconds(self) -> float:
        """Wall time of the whole warm-up."""
        return self.kernel_seconds + self.simulate_seconds + self.check_seconds

    def count(self, how: str) -> int:
        """Count the kernels handled ``how`` (``"compiled"``, ``"cached"``, ``"loaded"``)."""
        return sum(1 for k in self.kernels if k.how == how)

    def summary(self) -> str:
        """Say in a few lines what was compiled, loaded and checked, and how long it took."""
        if not self.jit:
            return "numba's JIT is disabled (NUMBA_DISABLE_JIT=1): nothing to compile"
        lines = [
            f"{len(self.kernels)} kernels in {self.kernel_seconds:.1f} s: "
            f"{self.count('compiled')} compiled, {self.count('cached')} loaded from numba's "
            f"cache, {self.count('loaded')} already loaded",
            f"simulator kernel in {self.simulate_seconds:.1f} s",
        ]
        if self.check_seconds:
            left = ", ".join(self.check_compiled) if self.check_compiled else "nothing"
            lines.append(
                f"check (fit, detect, predict, stream on 3-D and 6-D data) in "
                f"{self.check_seconds:.1f} s; still compiled: {left}"
            )
        lines.append(
            f"total {self.total_seconds:.1f} s ({self.cpu_seconds:.1f} s CPU); "
            f"numba's cache: {self.cache_dir}"
        )
        return "\n".join(lines)


def kernel_signatures() -> tuple[tuple[str, Any, Any], ...]:
    """Every kernel the library calls from Python, with its one canonical signature.

    Returns ``(name, dispatcher, signature)`` triples; a signature is a tuple
    of argument types, or a full numba signature where the library compiles
    the kernel with one.  Arrays are
    float64, int64 or bool, C-contiguous and writeable (what
    :func:`mtshapelets._bank.kernel_array` makes of any input); scalars are
    float64, int64 or bool.  Kernels called only from other kernels are
    compiled with their callers.

    Examples
    --------
    >>> names = [name for name, _, _ in kernel_signatures()]
    >>> "sweep.bmd_bank" in names and "threshold.train_many" in names
    True
    """
    from numba import types as nt

    from mtshapelets._kernels import (
        cluster,
        distance,
        extrema,
        matches,
        stats,
        streaming,
        sweep,
        threshold,
        windows,
    )
    from mtshapelets.streaming.detector import _SIG_ONE

    f8, i8, b1 = nt.float64, nt.int64, nt.boolean
    f1, f2, f3 = nt.float64[::1], nt.float64[:, ::1], nt.float64[:, :, ::1]
    i1, i2 = nt.int64[::1], nt.int64[:, ::1]
    y1, y2 = nt.boolean[::1], nt.boolean[:, ::1]
    # (mean, inv), (offsets, lengths) or (ptr, idx), (RULE_*, param, euclid)
    s2, o2, rule = nt.UniTuple(f2, 2), nt.UniTuple(i1, 2), nt.Tuple((i8, i8, b1))
    return (
        ("stats.bank_stats", stats.bank_stats, (f2, i1, i1, i8, f8)),
        ("stats.bank_stats_serial", stats.bank_stats_serial, (f2, i1, i1, i8, f8)),
        ("stats.max_window_std", stats.max_window_std, (f2, i1, i1, i8)),
        ("stats.znorm_1d", stats.znorm_1d, (f1, f8)),
        ("extrema.extrema_centres", extrema.extrema_centres, (f1, i8)),
        ("extrema.bank_extrema", extrema.bank_extrema, (f2, i1, i1, i8)),
        ("extrema.candidate_starts", extrema.candidate_starts, (i1, i1, i8, i1, i1, i1, i8, b1)),
        ("extrema.candidate_marks", extrema.candidate_marks, (i1, i1, i8, i1, i1, i1, i8, b1)),
        ("windows.gather_znorm", windows.gather_znorm, (f2, f2, f2, i1, i1, i8)),
        ("cluster.leader_cluster", cluster.leader_cluster, (f2, f2, f2, i1, i1, i8, f8, f8, b1)),
        (
            "cluster.cluster_groups",
            cluster.cluster_groups,
            (f2, f2, f2, i1, i1, i1, i1, i8, f8, f8, b1),
        ),
        (
            "cluster.cluster_subsets",
            cluster.cluster_subsets,
            (f2, f2, f2, i1, i1, i1, nt.UniTuple(i1, 3), i1, i8, f8, f8, b1),
        ),
        ("sweep.bmd_bank", sweep.bmd_bank, (f3, i1, f2, f2, f2, i1, i1, b1, i8)),
        ("sweep.count_bank", sweep.count_bank, (f3, i1, f2, s2, o2, f1, rule, i8)),
        ("sweep.place_bank", sweep.place_bank, (f3, i1, f2, s2, o2, f1, rule, o2, i8, i8)),
        ("distance.profile_one", distance.profile_one, (f3, i1, f2, f2, f2, i8, i8, b1)),
        ("threshold.info_gain", threshold.info_gain, (f8, f8, f8, f8)),
        ("threshold.train_one", threshold.train_one, (f1, y1, b1, f8)),
        ("threshold.train_many", threshold.train_many, (f2, y1, b1, f8)),
        ("threshold.train_many_serial", threshold.train_many_serial, (f2, y1, b1, f8)),
        (
            "threshold.gain_upper_bounds_owned",
            threshold.gain_upper_bounds_owned,
            (f2, i1, y2, f1, f1, f1),
        ),
        (
            "threshold.gain_upper_bounds_serial",
            threshold.gain_upper_bounds_serial,
            (f2, i1, y2, f1, f1, f1),
        ),
        ("matches.minima_offsets", matches.minima_offsets, (f1, i8)),
        ("matches.excursion_offsets", matches.excursion_offsets, (f1, f8, i8)),
        # compiled by StreamingDetector with this full signature (numba's cache
        # keys on it, return type included)
        ("streaming.update_one", streaming.update_one, _SIG_ONE),
        ("streaming.update_block", streaming.update_block, (f2, f1, i1, i2, f1)),
        ("streaming.finish", streaming.finish, (f1, i1, i2, f1)),
    )


@contextlib.contextmanager
def _compile_log(with_args: bool = False) -> Iterator[list[str]]:
    """Collect the names of the kernels numba compiles (top level only) inside the block.

    numba's ``"numba:compile"`` event fires only when it really compiles,
    not when it loads a kernel from its cache.  ``with_args``: each name is
    followed by the (first 60 characters of the) argument types it was
    compiled for.
    """
    from numba.core import event

    names: list[str] = []
    depth = [0]

    class _Listener(event.Listener):
        def on_start(self, ev: Any) -> None:
            depth[0] += 1

        def on_end(self, ev: Any) -> None:
            depth[0] -= 1
            if depth[0] == 0:
                fn = ev.data["dispatcher"].py_func
                args = str(ev.data["args"])[:60] if with_args else ""
                names.append(f"{fn.__module__}.{fn.__qualname__}{args}")

    with event.install_listener("numba:compile", _Listener()):
        yield names


def _compile_one(dispatcher: Any, sig: Any) -> str:
    """Compile (or load) one signature; say how it came."""
    args = tuple(getattr(sig, "args", sig))
    if args in dispatcher.overloads:
        return "loaded"
    with _compile_log() as compiled:
        dispatcher.compile(sig)
    return "compiled" if compiled else "cached"


def _check_data(n_dims: int, seed: int) -> tuple[list[np.ndarray], list[frozenset[str]]]:
    """Make a dozen short episodes with a bump, a dip or neither, in ``n_dims`` dimensions."""
    rng = np.random.default_rng(seed)
    series, labels = [], []
    for i in range(12):
        x = rng.normal(0.0, 0.05, size=(40, n_dims))
        lab: set[str] = set()
        if i % 3 == 0:
            x[12:20, 0] += np.hanning(8) * 3.0
            lab.add("bump")
        elif i % 3 == 1:
            x[18:26, n_dims - 1] -= np.hanning(8) * 3.0
            lab.add("dip")
        series.append(x)
        labels.append(frozenset(lab))
    return series, labels


def _use(series: list[np.ndarray], labels: list[frozenset[str]]) -> Any:
    """Fit, detect, predict and stream once on ``series`` (every public kernel path)."""
    from mtshapelets.detector import ShapeletEventDetector

    det = ShapeletEventDetector(sl_max=10, n_lengths=2, w_ext=3).fit(series, labels)
    det.detect(series[0])
    det.predict(series[:2])
    stream = det.stream()
    stream.update(series[1][:20])
    for row in series[1][20:25]:
        stream.update(row)
    stream.finish()
    return det


def _exercise(n_dims: int) -> None:
    """:func:`_use` on tiny synthetic data of ``n_dims`` dimensions."""
    _use(*_check_data(n_dims, seed=n_dims))


def warmup(check: bool = True, progress: Callable[[str], None] | None = None) -> WarmupReport:
    """Compile every numba kernel once (or load it from numba's cache).

    Run once after installing or upgrading, e.g. ``mtshapelets warmup`` or
    ``python -c "import mtshapelets; mtshapelets.warmup()"``; afterwards the
    first fit of every process, on data of any shape and dtype, starts at
    once.  With a warm cache it takes about a second.

    Parameters
    ----------
    check : bool, default True
        Also fit, detect and stream on tiny synthetic 3-D and 6-D data and
        record whatever that still compiles (nothing, unless a kernel's
        signature is missing from :func:`kernel_signatures`).
    progress : callable, optional
        Called with one line per kernel as it is done.

    Returns
    -------
    WarmupReport

    Examples
    --------
    >>> report = warmup(check=False)
    >>> len(report.kernels) == len(kernel_signatures()), report.check_compiled
    (True, ())
    """
    from numba.core import config

    if config.DISABLE_JIT:
        return WarmupReport((), 0.0, 0.0, 0.0, (), jit=False)
    timings = []
    cpu0 = time.process_time()
    t_all = time.perf_counter()
    table = kernel_signatures()
    for name, dispatcher, sig in table:
        t0 = time.perf_counter()
        how = _compile_one(dispatcher, sig)
        timing = KernelTiming(name, time.perf_counter() - t0, how)
        timings.append(timing)
        if progress is not None:
            progress(f"{name}: {how} in {timing.seconds:.2f} s")
    kernel_s = time.perf_counter() - t_all

    from mtshapelets.simulation import simulate_wiping

    t0 = time.perf_counter()
    simulate_wiping(n_episodes=2, seed=0, mix={"free": 1})
    sim_s = time.perf_counter() - t0

    check_s, left = 0.0, ()
    if check:
        t0 = time.perf_counter()
        with _compile_log() as compiled:
            for n_dims in (3, 6):
                _exercise(n_dims)
        check_s = time.perf_counter() - t0
        left = tuple(dict.fromkeys(compiled))
    cache_dir = str(getattr(table[0][1].stats, "cache_path", ""))
    cpu = time.process_time() - cpu0
    return WarmupReport(tuple(timings), kernel_s, sim_s, check_s, left, cpu, cache_dir)
