"""Exception types raised by mtshapelets.

All of them derive from :class:`MtsError`, so a caller (the CLI, for one) can
catch the library's own errors in one place, and from :class:`ValueError`
where the problem is a bad value, so generic handlers keep working.
"""

from __future__ import annotations

__all__ = [
    "DataError",
    "LayoutError",
    "ModelError",
    "MtsError",
    "NotFittedError",
    "TimeStampWarning",
]


class MtsError(Exception):
    """Base class of every error raised on purpose by mtshapelets."""


class DataError(MtsError, ValueError):
    """A data set, a file or an array is malformed; the message says where."""


class LayoutError(DataError, TypeError):
    """Episodes came in a layout the estimator does not read directly (a 3-D array).

    Both a :class:`DataError` (so a ``ValueError``) and a ``TypeError``;
    the message names the conversion to use (``mts.from_aeon``).
    """


class ModelError(MtsError, ValueError):
    """A model file is malformed or of an unsupported schema version."""


class NotFittedError(MtsError, ValueError, AttributeError):
    """An estimator was used before :meth:`fit` (or :meth:`load`).

    A ``ValueError`` and an ``AttributeError``, like scikit-learn's
    ``sklearn.exceptions.NotFittedError``.  When scikit-learn's exceptions
    module is loaded in the process, the error raised is also an instance of
    scikit-learn's class (see :func:`mtshapelets._estimator.not_fitted_error`),
    so ``except sklearn.exceptions.NotFittedError`` catches it; scikit-learn
    stays optional and is never imported for this.
    """


class TimeStampWarning(UserWarning):
    """A sample's time stamp repeats or goes back; the sample was skipped (or re-sorted)."""
