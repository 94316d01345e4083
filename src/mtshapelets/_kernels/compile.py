"""One kernel source, compiled twice: over threads and in the calling thread.

A small call is faster in the calling thread than on numba's thread pool
(waking the pool costs more than the work on a busy machine), so some kernels
come in two builds of the same source: :func:`parallel_and_serial` compiles
a function whose outer loop is a ``prange`` once with
:data:`~mtshapelets._config.NJIT_PARALLEL_FLAGS` and once with
:data:`~mtshapelets._config.NJIT_FLAGS`, where the ``prange`` runs as a
plain ``range``.  Each row is computed by the same code either way, so the
two builds give the same results.
"""

from __future__ import annotations

import types
from collections.abc import Callable
from typing import Any

from numba import njit

from mtshapelets._config import NJIT_FLAGS, NJIT_PARALLEL_FLAGS


def parallel_and_serial(fn: Callable[..., Any], serial_name: str = "") -> tuple[Any, Any]:
    """Compile ``fn`` over threads and, as ``serial_name``, in the calling thread.

    numba's cache keys a compiled kernel on the qualified name of its Python
    function (not on its flags), so the serial build compiles a copy of
    ``fn`` named ``serial_name`` (default ``<name>_serial``): the two builds
    never load each other's machine code.

    Examples
    --------
    >>> from mtshapelets._kernels import threshold
    >>> threshold.train_many.targetoptions["parallel"], threshold.train_many_serial.py_func.__name__
    (True, 'train_many_serial')
    >>> "parallel" in threshold.train_many_serial.targetoptions
    False
    """
    name = serial_name or f"{fn.__name__}_serial"
    twin = types.FunctionType(fn.__code__, fn.__globals__, name, fn.__defaults__, fn.__closure__)
    twin.__qualname__ = fn.__qualname__.removesuffix(fn.__name__) + name
    twin.__doc__ = f"Compute :func:`{fn.__name__}` in the calling thread (the same code per row)."
    twin.__kwdefaults__ = fn.__kwdefaults__
    twin.__annotations__ = dict(fn.__annotations__)
    twin.__module__ = fn.__module__
    return njit(**NJIT_PARALLEL_FLAGS)(fn), njit(**NJIT_FLAGS)(twin)


def serial_below(parallel: Any, serial: Any, below: int) -> Callable[..., Any]:
    """Call ``serial`` when the first argument has fewer than ``below`` elements, else ``parallel``.

    For the two builds of :func:`parallel_and_serial`: the same results,
    without waking the thread pool for a small call.

    Examples
    --------
    >>> from mtshapelets._kernels import threshold
    >>> threshold.train_rows.__doc__.startswith(":func:`train_many`, in the calling thread")
    True
    """

    def run(first: Any, *args: Any) -> Any:
        kern = serial if first.size < below else parallel
        return kern(first, *args)

    name = parallel.py_func.__name__ if hasattr(parallel, "py_func") else parallel.__name__
    run.__doc__ = (
        f":func:`{name}`, in the calling thread for fewer than {below} elements; same results."
    )
    return run
