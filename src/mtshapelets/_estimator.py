"""The scikit-learn estimator contract, without depending on scikit-learn.

The pieces that need scikit-learn itself (its tags, its ``NotFittedError``)
import it inside the function that needs them, only when scikit-learn is
available (and, for the error, already loaded): it is not a dependency.
"""

from __future__ import annotations

import contextlib
import functools
import inspect
import sys
from collections.abc import Iterator
from typing import Any

from mtshapelets.errors import NotFittedError


class ParamsMixin:
    """``get_params``/``set_params`` read from the ``__init__`` signature."""

    @classmethod
    def _param_names(cls) -> list[str]:
        sig = inspect.signature(cls.__init__)
        return [p for p in sig.parameters if p != "self"]

    def get_params(self, deep: bool = True) -> dict[str, Any]:
        """Return the hyperparameters as a dict (``deep`` is accepted for compatibility)."""
        return {name: getattr(self, name) for name in self._param_names()}

    def set_params(self, **params: Any):
        """Set hyperparameters; unknown names raise ``ValueError``."""
        valid = set(self._param_names())
        for name, value in params.items():
            if name not in valid:
                raise ValueError(
                    f"invalid parameter {name!r} for {type(self).__name__}; "
                    f"valid parameters: {sorted(valid)}"
                )
            setattr(self, name, value)
        return self

    def __repr__(self) -> str:
        defaults = {
            n: p.default for n, p in inspect.signature(type(self).__init__).parameters.items()
        }
        changed = [
            f"{n}={getattr(self, n)!r}"
            for n in self._param_names()
            if not _same(getattr(self, n), defaults.get(n))
        ]
        return f"{type(self).__name__}({', '.join(changed)})"

    def __sklearn_tags__(self):
        """Return scikit-learn's ``Tags`` of this estimator (needs scikit-learn >= 1.6).

        Examples
        --------
        >>> from mtshapelets import ShapeletEventDetector
        >>> ShapeletEventDetector().__sklearn_tags__().requires_fit
        True
        """
        return detector_tags()


def _same(value: object, default: object) -> bool:
    """``value`` is the default (arrays and other odd values set by hand count as changed)."""
    if value is default:
        return True
    if type(value) is not type(default):
        return False
    try:
        return bool(value == default)
    except (TypeError, ValueError):
        return False


def not_fitted_error(message: str) -> NotFittedError:
    """Return a :class:`NotFittedError` for ``message``.

    When ``sklearn.exceptions`` is already loaded, the error is also an
    instance of scikit-learn's ``NotFittedError``: code that can name that
    class has imported it, so it catches ours, and a process without
    scikit-learn never pays for importing it (about 3 s on a loaded 2-core
    machine, see ``docs/decisions/sklearn-checks.md``).

    Examples
    --------
    >>> err = not_fitted_error("not fitted")
    >>> isinstance(err, ValueError) and isinstance(err, AttributeError)
    True
    """
    if "sklearn.exceptions" in sys.modules:
        return sklearn_not_fitted_error()(message)
    return NotFittedError(message)


@functools.cache
def sklearn_not_fitted_error() -> type[NotFittedError]:
    """:class:`mtshapelets.NotFittedError` that is also scikit-learn's ``NotFittedError``.

    Built once, on first use (it needs scikit-learn).

    Examples
    --------
    >>> from sklearn.exceptions import NotFittedError as SklearnNotFitted
    >>> cls = sklearn_not_fitted_error()
    >>> issubclass(cls, SklearnNotFitted) and issubclass(cls, NotFittedError)
    True
    """
    from sklearn.exceptions import NotFittedError as SklearnNotFitted

    return type(
        "SklearnNotFittedError",
        (NotFittedError, SklearnNotFitted),
        {
            "__doc__": "mtshapelets' NotFittedError that is also scikit-learn's.",
            "__module__": __name__,
        },
    )


def check_is_fitted(estimator: object, attribute: str) -> None:
    """Raise :class:`NotFittedError` unless ``estimator`` has ``attribute``."""
    if not hasattr(estimator, attribute):
        raise not_fitted_error(
            f"this {type(estimator).__name__} is not fitted yet: call fit() or load() first"
        )


@contextlib.contextmanager
def numba_threads(n_jobs: int | None) -> Iterator[int]:
    """Run the body with ``n_jobs`` numba threads, restoring the count afterwards.

    ``None`` or ``-1`` uses every thread numba was started with; other negative
    values count back from there (``-2``: all but one).
    """
    import numba

    top = numba.config.NUMBA_NUM_THREADS
    if n_jobs is None:
        n = top
    elif n_jobs < 0:
        n = max(1, top + 1 + n_jobs)
    else:
        n = min(int(n_jobs), top)
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield n
    finally:
        numba.set_num_threads(before)


def joblib_tasks() -> int:
    """How many tasks the search is split into under joblib's active backend.

    ``1`` (one search in this process, on numba threads) unless the caller
    chose a joblib backend with ``joblib.parallel_config`` (for example
    ``backend="dask"`` with a dask.distributed client, or ``"threading"``):
    then twice the backend's workers, so that the tasks balance over them.

    Examples
    --------
    >>> joblib_tasks()
    1
    >>> import joblib
    >>> with joblib.parallel_config(backend="threading", n_jobs=2):
    ...     joblib_tasks()
    4
    """
    from joblib.parallel import get_active_backend

    backend, n_jobs = get_active_backend()
    if type(backend).__name__ == "LokyBackend" and n_jobs is None:
        return 1  # nothing configured
    return max(2, 2 * int(backend.effective_n_jobs(n_jobs)))


def detector_tags() -> Any:
    """Return the scikit-learn tags of :class:`~mtshapelets.ShapeletEventDetector`.

    ``X`` is a list of variable-length ``(n_i, D)`` series, neither a 2-D
    feature matrix nor a 3-D array, so every input tag is off (scikit-learn's
    generic checks, which feed 2-D matrices, then skip the estimator); ``y`` is
    required and is a sequence of label *sets*, one per series (several binary
    outputs).  Not a classifier in scikit-learn's sense: ``predict`` returns
    sets, not the label-indicator matrix a scorer expects.

    Examples
    --------
    >>> tags = detector_tags()
    >>> tags.requires_fit, tags.input_tags.two_d_array, tags.target_tags.required
    (True, False, True)
    """
    from sklearn.utils import InputTags, Tags, TargetTags, TransformerTags

    return Tags(
        estimator_type=None,
        target_tags=TargetTags(
            required=True,
            one_d_labels=False,
            two_d_labels=False,
            multi_output=True,
            single_output=False,
        ),
        transformer_tags=TransformerTags(preserves_dtype=[]),
        input_tags=InputTags(two_d_array=False, allow_nan=False),
        requires_fit=True,
        non_deterministic=False,
    )
