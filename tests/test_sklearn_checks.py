"""scikit-learn manners (issue 13.3), checked with sklearn.utils.estimator_checks.

The checks that do not fit or that fit nothing run as scikit-learn wrote them
(``APPLICABLE``).  Every other check of ``check_estimator`` feeds a 2-D
feature matrix ``X`` of shape (n_samples, n_features) with 1-D class labels
``y``; this estimator learns from a *list of variable-length series*, each of
shape (n_i, D), labelled with *sets* of event classes, so those checks cannot
apply as written (``NOT_APPLICABLE``, with the reason; the same list is in
docs/decisions/sklearn-checks.md).  Where such a check states a contract that
does hold for our input (fit returns self, fit leaves the parameters alone,
check_is_fitted before and after fit, pickling keeps predictions, clone
drops the fitted state), a test below checks it on our own data with
scikit-learn's functions.
"""

import pickle
import warnings

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError as SklearnNotFittedError
from sklearn.utils import estimator_checks as ec
from sklearn.utils import get_tags
from sklearn.utils.validation import check_is_fitted

import mtshapelets as mts
from mtshapelets.errors import NotFittedError
from toydata import bump_pairs

# checks that run unchanged on the estimator
APPLICABLE = (
    "check_estimator_cloneable",
    "check_estimator_tags_renamed",
    "check_valid_tag_types",
    "check_estimator_repr",
    "check_no_attributes_set_in_init",
    "check_estimators_unfitted",
    "check_transformers_unfitted",
    "check_do_not_raise_errors_in_init_or_set_params",
    "check_mixin_order",
    "check_parameters_default_constructible",
    "check_get_params_invariance",
    "check_set_params",
)

_TABULAR = (
    "fits on a 2-D feature matrix with 1-D class labels; the estimator learns from a "
    "list of (n_i, D) series labelled with sets of event classes"
)
_COVERED = _TABULAR + "; the contract is checked on series below"

# check -> why it cannot run as scikit-learn wrote it
NOT_APPLICABLE = {
    "check_fit_score_takes_y": _TABULAR + " (and there is no score method)",
    "check_estimators_overwrite_params": _COVERED,
    "check_dont_overwrite_parameters": _COVERED,
    "check_estimators_fit_returns_self": _COVERED,
    "check_readonly_memmap_input": _TABULAR,
    "check_n_features_in_after_fitting": _TABULAR
    + "; the number of dimensions is n_dims_, not n_features_in_",
    "check_positive_only_tag_during_fit": _TABULAR,
    "check_estimators_dtypes": _TABULAR,
    "check_complex_data": _TABULAR,
    "check_dtype_object": _TABULAR,
    "check_estimators_empty_data_messages": _TABULAR,
    "check_pipeline_consistency": _TABULAR,
    "check_estimators_nan_inf": _TABULAR + "; NaN/inf in a series is refused (test_detector)",
    "check_estimator_sparse_tag": "sparse input has no meaning for dense sensor series",
    "check_estimator_sparse_array": "sparse input has no meaning for dense sensor series",
    "check_estimator_sparse_matrix": "sparse input has no meaning for dense sensor series",
    "check_estimators_pickle": _COVERED,
    "check_array_api_input": _TABULAR + "; no array-API support (numba kernels need numpy)",
    "check_f_contiguous_array_estimator": _TABULAR,
    "check_transformer_data_not_an_array": _TABULAR,
    "check_transformer_general": _TABULAR,
    "check_transformer_n_iter": "no iterative solver (no max_iter / n_iter_)",
    "check_methods_sample_order_invariance": _TABULAR,
    "check_methods_subset_invariance": _TABULAR,
    "check_fit2d_1sample": _TABULAR,
    "check_fit2d_1feature": _TABULAR,
    "check_dict_unchanged": _TABULAR,
    "check_fit_idempotent": _TABULAR + "; determinism is checked in test_detector",
    "check_fit_check_is_fitted": _COVERED,
    "check_n_features_in": _TABULAR,
    "check_fit1d": _TABULAR,
    "check_fit2d_predict1d": _TABULAR,
    "check_requires_y_none": _TABULAR + "; fit without labels names the problem (DataError)",
}


@pytest.fixture(scope="module")
def data():
    return bump_pairs()


def _estimator(**kw):
    return mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, **kw)


@pytest.mark.parametrize("name", APPLICABLE)
def test_sklearn_check(name):
    check = getattr(ec, name)
    with warnings.catch_warnings():
        # not a sklearn.base.BaseEstimator subclass (scikit-learn stays optional)
        warnings.simplefilter("ignore", UserWarning)
        check(type(_estimator()).__name__, _estimator())


def test_every_check_of_check_estimator_is_listed():
    """A new check in scikit-learn fails here until it is sorted into one of the lists."""
    yield_all = getattr(ec, "_yield_all_checks", None)
    name_of = getattr(ec, "_check_name", None)
    if yield_all is None or name_of is None:
        pytest.skip("this scikit-learn has no _yield_all_checks to list its checks")

    class Tabular(mts.ShapeletEventDetector):
        def __sklearn_tags__(self):
            tags = super().__sklearn_tags__()
            tags.input_tags.two_d_array = True  # what check_estimator needs to yield anything
            return tags

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        names = {name_of(c) for c in yield_all(Tabular(), legacy=True)}
    names.add("check_estimator_cloneable")  # check_estimator runs it before the others
    listed = set(APPLICABLE) | set(NOT_APPLICABLE)
    assert names - listed == set(), "unlisted scikit-learn checks"
    assert listed - names == set(), "listed checks that scikit-learn no longer has"
    assert set(APPLICABLE).isdisjoint(NOT_APPLICABLE)


def test_decision_record_lists_the_same_checks():
    from pathlib import Path

    text = (Path(__file__).resolve().parents[1] / "docs/decisions/sklearn-checks.md").read_text()
    for name in (*APPLICABLE, *NOT_APPLICABLE):
        assert f"`{name}`" in text, name


def test_check_estimator_skips_a_non_tabular_estimator():
    # the tags say X is not a 2-D matrix, so scikit-learn's generic suite runs nothing
    with pytest.warns(ec.SkipTestWarning, match="requires input"):
        ec.check_estimator(_estimator())


def test_tags():
    tags = get_tags(_estimator())
    assert tags.requires_fit and tags.target_tags.required
    assert not tags.input_tags.two_d_array and not tags.input_tags.three_d_array
    assert tags.estimator_type is None  # predict returns label sets, not a classifier's y


def test_keyword_only_init():
    with pytest.raises(TypeError, match="positional"):
        mts.ShapeletEventDetector(40)


def test_not_fitted_error_is_sklearns():
    det = _estimator()
    with pytest.raises(SklearnNotFittedError, match="not fitted"):
        det.predict([np.zeros((20, 2))])
    with pytest.raises(NotFittedError) as info:
        det.detect(np.zeros((20, 2)))
    assert isinstance(info.value, ValueError) and isinstance(info.value, AttributeError)
    assert issubclass(NotFittedError, ValueError) and issubclass(NotFittedError, AttributeError)


def test_check_is_fitted_before_and_after_fit(data):
    det = _estimator()
    with pytest.raises(SklearnNotFittedError):
        check_is_fitted(det)
    assert det.fit(*data) is det  # fit returns self
    check_is_fitted(det)


def test_fit_leaves_parameters_alone(data):
    det = _estimator(sigma_min=0.2)
    before = det.get_params()
    det.fit(*data)
    after = det.get_params()
    assert before.keys() == after.keys()
    assert all(after[k] is before[k] for k in before)
    public = {k for k in vars(det) if not k.startswith("_")}
    assert {k for k in public if not k.endswith("_")} == set(before)


def test_clone_and_pickle(data):
    det = _estimator().fit(*data)
    fresh = clone(det)
    assert fresh.get_params() == det.get_params()
    with pytest.raises(SklearnNotFittedError):
        fresh.predict(data[0])
    back = pickle.loads(pickle.dumps(det))
    assert back.predict(data[0]) == det.predict(data[0])
    np.testing.assert_array_equal(back.transform(data[0]), det.transform(data[0]))
