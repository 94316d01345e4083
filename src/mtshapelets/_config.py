"""Tunables and numba flags, defined in exactly one place.

Nothing here is mutable state: these are constants that every kernel imports.
Thresholds such as ``sigma_min`` are *not* here; they travel as arguments.
"""

from __future__ import annotations

#: Flags for every serial numba kernel.  ``cache=True`` writes the compiled
#: machine code next to the sources so a second process starts at once.
#: ``fastmath`` stays off: results must match the naive twins to 1e-8 and
#: must not depend on how LLVM reassociates a reduction.
#: ``error_model="numpy"``: a division by zero gives inf/nan like numpy
#: instead of raising inside a parallel region (and skips the checks).
NJIT_FLAGS: dict[str, object] = {
    "cache": True,
    "nogil": True,
    "fastmath": False,
    "error_model": "numpy",
}

#: Flags for kernels whose inner loop is a plain sum (distances between two
#: equal-length vectors): reassociation lets LLVM vectorise the reduction.
#: The order of additions then differs from a left-to-right loop by rounding
#: only (~1e-16 relative); it is still fixed at compile time, so results stay
#: deterministic and independent of the number of threads.  No ``nnan`` /
#: ``ninf``: infinities are meaningful data here.
NJIT_REDUCE_FLAGS: dict[str, object] = {**NJIT_FLAGS, "fastmath": {"reassoc", "nsz", "contract"}}

#: Flags for the outer drivers that fan work out over threads with ``prange``.
NJIT_PARALLEL_FLAGS: dict[str, object] = {**NJIT_FLAGS, "parallel": True}

#: Parallel driver with a vectorisable reduction inside.
NJIT_PARALLEL_REDUCE_FLAGS: dict[str, object] = {**NJIT_REDUCE_FLAGS, "parallel": True}

#: Environment of the threads behind numba's parallel kernels, set (where the
#: user has not set it) before numba starts them: waiting threads sleep
#: instead of spinning.  A spinning thread holds a core that another
#: process needs; with every core busy, numba's OpenMP threads then wait for
#: each other at every parallel region and a fit collapsed 12-31 times
#: (``docs/decisions/thread-wait-policy.md``).  ``OMP_WAIT_POLICY`` is read by
#: GNU and LLVM OpenMP, ``KMP_BLOCKTIME`` by Intel's.
THREAD_ENVIRONMENT: dict[str, str] = {"OMP_WAIT_POLICY": "PASSIVE", "KMP_BLOCKTIME": "0"}

#: Default sampling rate of an episode in Hz (the paper downsamples to 25 Hz).
DEFAULT_RATE_HZ: float = 25.0

#: Default names of the dimensions of a force series.
DEFAULT_DIM_NAMES: tuple[str, ...] = ("x", "y", "z")

#: Version of the model JSON schema written by :meth:`ShapeletEventDetector.save`.
MODEL_SCHEMA_VERSION: int = 1
