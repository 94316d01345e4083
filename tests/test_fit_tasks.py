"""The fit split into joblib tasks (threads, a dask.distributed cluster) equals the local fit."""

import json

import joblib
import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets._bank import SeriesBank
from mtshapelets.learning.lengths import candidate_lengths, dimension_subsets
from mtshapelets.learning.search import merge_results, search, task_groups
from mtshapelets.learning.state import SearchParams

#: the tasks split the gain search (``selection="count"`` runs as one search)
PARAMS = {"sl_max": 30, "n_lengths": 2, "w_ext": 10, "method": "paper"}


def model_text(det):
    data = det.to_dict()
    data.pop("library_version")
    data["training"].pop("fit_seconds")
    return json.dumps(data, sort_keys=True)


@pytest.fixture(scope="module")
def data():
    return mts.simulate_wiping(n_episodes=64, seed=2)


@pytest.fixture(scope="module")
def local(data):
    return model_text(mts.ShapeletEventDetector(**PARAMS).fit(data))


def test_task_groups_cover_every_subset_once():
    for n, k in [(7, 1), (7, 3), (7, 14), (63, 8), (1, 4)]:
        groups = task_groups(n, k)
        assert len(groups) == min(n, k)
        assert sorted(i for g in groups for i in g) == list(range(n))


def test_merging_searches_over_disjoint_subsets_is_exact(data):
    det = mts.ShapeletEventDetector(**PARAMS).fit(data)
    bank = SeriesBank([np.asarray(s) for s in data.series], det.sigma_min_)
    labels = [frozenset(lab) for lab in data.labels]
    classes = tuple(sorted(set().union(*labels)))
    params = SearchParams(candidate_lengths(30, 2), 0.5, 10, "both", False, False)
    whole = search(bank, labels, classes, params)
    n = len(dimension_subsets(bank.n_dims))
    parts = [search(bank, labels, classes, params, subsets=g) for g in task_groups(n, 3)]
    merged = merge_results(parts, classes)
    assert merged.keys == whole.keys
    assert merged.n_candidates == whole.n_candidates == det.n_candidates_
    assert merged.n_windows == whole.n_windows
    for c in classes:
        a, b = merged.shapelets[c], whole.shapelets[c]
        assert a.dims == b.dims and a.delta == b.delta and np.array_equal(a.values, b.values)
    # a search restricted to one subset only finds shapelets on that subset
    one = search(bank, labels, classes, params, subsets=[0])
    assert all(s.dims == (0,) for s in one.shapelets.values())


def test_threading_backend_gives_the_local_model(data, local):
    with joblib.parallel_config(backend="threading", n_jobs=2):
        got = model_text(mts.ShapeletEventDetector(**PARAMS).fit(data))
    assert got == local


@pytest.mark.slow
def test_dask_cluster_runs_the_tasks_and_gives_the_local_model(data, local):
    distributed = pytest.importorskip("distributed")  # the `sweep` extra (in dev)
    with (
        distributed.LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        distributed.Client(cluster) as client,
    ):
        workers = set(client.scheduler_info()["workers"])
        with distributed.get_task_stream(client) as ts, joblib.parallel_config(backend="dask"):
            det = mts.ShapeletEventDetector(**PARAMS).fit(data)
        ran = [t for t in ts.data if "search" in str(t.get("key", ""))]
    assert ran, "no search task ran on the cluster"
    assert {t["worker"] for t in ran} <= workers
    assert model_text(det) == local
