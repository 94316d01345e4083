"""Private numba kernels.  Nothing here validates input: callers do.

Every kernel has a slow, obvious twin in ``tests/naive.py`` and is checked
against it on random inputs, flat windows and edge lengths.
"""
