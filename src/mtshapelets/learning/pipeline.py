"""``fit`` from top to bottom: the learner's stages in the order they run.

:meth:`ShapeletEventDetector.fit <mtshapelets.ShapeletEventDetector.fit>`
hands its input to :func:`fit`, which runs the stages one after another; each
stage is one module of :mod:`mtshapelets.learning`:

1. tuning, wrapped around the whole (``tune``: :mod:`~.tuning` runs the rest
   once per grid point and inner fold, then once more on all the data);
2. checks of the input (:mod:`~.checks`);
3. lengths and floors (:mod:`~.lengths`);
4. the time stamps, when the learner reads them (:mod:`~.timestamps`), and
   the method's rules as search parameters (:mod:`~.rules`);
5. the search (:mod:`~.search`): per (dimension subset, length) step the
   candidates (:mod:`~.candidates`), their distances (:mod:`~.distances`),
   their thresholds (:mod:`~.thresholds`) and the selection
   (:mod:`~.selection`, :mod:`~.nearest`);
6. further shapelets per class (:mod:`~.further`), then the per-class count
   caps (:mod:`~.rules`), which count the events of a class's union;
7. the learned state set on the estimator (:func:`~.rules.set_fitted`).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets._estimator import joblib_tasks, numba_threads
from mtshapelets._params import to_samples
from mtshapelets.errors import DataError
from mtshapelets.learning import rules, timestamps
from mtshapelets.learning.checks import TrainingData
from mtshapelets.learning.lengths import fit_lengths, resolve_sigma_min
from mtshapelets.learning.search import search_tasks
from mtshapelets.learning.state import SearchParams
from mtshapelets.learning.tuning import fit_tuned

__all__ = ["fit"]


def fit(
    det: Any,
    series_list: Sequence[np.ndarray],
    labels: Sequence[Iterable[str]] | None,
    rate: float | None,
    dim_names: Sequence[str] | None,
    progress: Callable[[str], None] | None,
    events: Sequence[Mapping[str, Iterable[int]]] | None,
) -> Any:
    """Learn the shapelets of estimator ``det`` (validated parameters) and return ``det``.

    The arguments are those of :meth:`ShapeletEventDetector.fit
    <mtshapelets.ShapeletEventDetector.fit>`; the learned state is set on
    ``det`` (attributes ending in ``_``).

    Examples
    --------
    >>> import mtshapelets as mts
    >>> ds = mts.simulate_wiping(n_episodes=20, seed=0)
    >>> det = fit(mts.ShapeletEventDetector(), ds, None, None, None, None, None)
    >>> sorted(det.shapelets_) == sorted(set().union(*ds.labels))
    True
    """
    t0 = time.perf_counter()
    params = det.get_params()
    if det.tune is not None:  # inner CV over the grid, then a refit
        return fit_tuned(det, series_list, labels, rate, dim_names, progress)
    data = TrainingData.check(series_list, labels, rate, dim_names)
    sl_max = to_samples("sl_max", det.sl_max, data.rate)
    lengths = fit_lengths(sl_max, det.n_lengths, data.series)
    sigma_min = resolve_sigma_min(det.sigma_min, data.series, data.label_sets, lengths[0])
    search = SearchParams(
        lengths=lengths,
        d_max=float(rules.rules(params)["d_max"]),  # the method's unless given
        w_ext=to_samples("w_ext", det.w_ext, data.rate),
        pruning=det.pruning,
        euclid=det.metric == "euclidean",
        dens_neg=det.tie_density == "negative",
        max_subset_size=det.max_subset_size,
    )
    stamps = timestamps.fit_stamps(det.supervision, series_list, events, data)
    search = rules.search_params(search, params, stamps)
    n_tasks = joblib_tasks()
    with numba_threads(det.n_jobs):
        bank = SeriesBank(data.series, sigma_min, max_lengths=1)  # search: length by length
        found = search_tasks(bank, data.label_sets, data.classes, search, n_tasks, progress)
        more, union = rules.fit_more(det, bank, data, found, search)
        caps = rules.fit_caps(bank, data.label_sets, found, params, stamps, union)
    if not found.shapelets:
        raise DataError(
            "no class could be learned: every episode with a label is shorter than "
            f"the shortest candidate length {lengths[0]}"
        )
    rules.set_fitted(det, found, data, sigma_min, lengths, caps, more)
    det.fit_seconds_ = time.perf_counter() - t0
    return det
