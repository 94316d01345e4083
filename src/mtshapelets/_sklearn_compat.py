"""The pieces of the scikit-learn contract that need scikit-learn itself.

Imported only when scikit-learn is available (and, for the error, already
loaded): scikit-learn is not a dependency of mtshapelets.
"""

from __future__ import annotations

from sklearn.exceptions import NotFittedError as _SklearnNotFittedError
from sklearn.utils import InputTags, Tags, TargetTags, TransformerTags

from mtshapelets.errors import NotFittedError

__all__ = ["SklearnNotFittedError", "detector_tags"]


class SklearnNotFittedError(NotFittedError, _SklearnNotFittedError):
    """:class:`mtshapelets.NotFittedError` that is also scikit-learn's ``NotFittedError``."""


def detector_tags() -> Tags:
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
