"""Private numba kernels.  Nothing here validates input: callers do.

Every kernel has a slow, obvious twin in ``tests/naive.py`` and is checked
against it on random inputs, flat windows and edge lengths.

Importing this package sets :data:`mtshapelets._config.THREAD_ENVIRONMENT`
(values the user has set are kept): the OpenMP runtime behind numba's
parallel kernels reads it once, when the first parallel kernel starts its
threads, which is after this import.
"""

import os

from mtshapelets._config import THREAD_ENVIRONMENT


def _set_thread_environment() -> None:
    for name, value in THREAD_ENVIRONMENT.items():
        os.environ.setdefault(name, value)


_set_thread_environment()
