"""Parameter sweeps: parsing, grid, equality with cross_validate, loky vs Dask, CLI."""

import json

import numpy as np
import pytest
from dask.distributed import LocalCluster

from mtshapelets.cli.main import main
from mtshapelets.dataset import Dataset, Episode
from mtshapelets.evaluation import cross_validate
from mtshapelets.io.dbcsv import save_db_csv
from mtshapelets.sweep import SweepRunner, grid_points, parse_param, sweep
from toydata import toy_dataset

BASE = {"sl_max": 20, "n_lengths": 2, "w_ext": 5}


@pytest.fixture(scope="module")
def ds():
    series, _labels, events = toy_dataset(seed=1, n=24)
    return Dataset([Episode(s, events=e) for s, e in zip(series, events, strict=True)])


def without_timings(doc):
    doc = json.loads(json.dumps(doc))
    doc.pop("backend")
    for p in doc["points"]:
        assert len(p.pop("fit_seconds")) == doc["split"]["folds"]
        assert p.pop("mean_fit_seconds") > 0
    return doc


@pytest.mark.parametrize(
    ("text", "name", "values"),
    [
        ("d_max=0.3,0.5,0.7", "d_max", [0.3, 0.5, 0.7]),
        ("sl-max=40,50", "sl_max", [40, 50]),
        ("N_max=2,3", "n_lengths", [2, 3]),
        ("sigma_min=none,0.4", "sigma_min", [None, 0.4]),
        ("pruning=both,cluster", "pruning", ["both", "cluster"]),
        (" w_ext = 10 , 25 ", "w_ext", [10, 25]),
        ("max_shapelets=1,2", "max_shapelets", [1, 2]),
        ("count_cap=on,off", "count_cap", [True, False]),
        ("selection=gain,count", "selection", ["gain", "count"]),
    ],
)
def test_parse_param(text, name, values):
    assert parse_param(text) == (name, values)


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("d_max", "NAME=V1,V2"),
        ("bogus=1", "unknown parameter 'bogus'"),
        ("n_jobs=1,2", "cannot be swept"),
        ("sl_max=4.5", "sl_max: expected a positive integer .samples. or seconds"),
        ("d_max=abc", "d_max: expected a finite number >= 0, got 'abc'"),
        ("d_max=inf", "d_max: expected a finite number >= 0, got 'inf'"),
        ("pruning=bogus", "pruning: expected one of both, extrema, cluster, none"),
        ("metric=euclid", "metric: expected one of manhattan, euclidean"),
        ("sigma_min=-1", "sigma_min: expected a positive number"),
        ("d_max=0.5,0.5", "duplicate"),
        ("max_shapelets=0", "max_shapelets: expected a positive integer"),
        ("count_cap=yes", "count_cap: expected on or off"),
        ("selection=best", "selection: expected one of gain, count, nearest"),
        ("count_cap=on,on", "duplicate"),
    ],
)
def test_parse_param_refuses_with_a_clear_message(text, message):
    with pytest.raises(ValueError, match=message):
        parse_param(text)


def test_grid_points_product_and_one_at_a_time():
    g = {"d_max": [0.3, 0.5], "w_ext": [5, 9, 13]}
    pts = grid_points(g)
    assert len(pts) == 6 and pts[0] == {"d_max": 0.3, "w_ext": 5}
    assert pts[1] == {"d_max": 0.3, "w_ext": 9}  # first parameter varies slowest
    assert grid_points(g, "one-at-a-time") == [
        {"d_max": 0.3},
        {"d_max": 0.5},
        {"w_ext": 5},
        {"w_ext": 9},
        {"w_ext": 13},
    ]
    with pytest.raises(ValueError, match="no values"):
        grid_points({"d_max": []})
    with pytest.raises(ValueError, match="design"):
        grid_points(g, "random")


def test_each_point_equals_cross_validate_with_its_parameters(ds):
    res = sweep(
        ds,
        {"d_max": [0.3, 0.7]},
        base_params=BASE,
        folds=3,
        seed=2,
        runner=SweepRunner(n_workers=1),
    )
    assert [p.varied for p in res.points] == [{"d_max": 0.3}, {"d_max": 0.7}]
    for p in res.points:
        cv = cross_validate(ds, {**BASE, **p.varied}, folds=3, seed=2)
        a, b = p.result.to_json_dict(), cv.to_json_dict()
        a.pop("fit_seconds")
        b.pop("fit_seconds")
        assert a == b
    # larger d_max: fewer clusters, fewer candidates
    assert res.points[1].result.candidates < res.points[0].result.candidates
    assert "d_max" in res.table().splitlines()[0]


def test_one_at_a_time_computes_the_shared_base_point_once(ds):
    calls = []

    def factory(**params):
        from mtshapelets.detector import ShapeletEventDetector

        calls.append(params)
        return ShapeletEventDetector(**params)

    res = sweep(
        ds,
        {"w_ext": [5, 9], "n_lengths": [2, 3], "metric": ["manhattan", "euclidean"]},
        base_params=BASE,
        design="one-at-a-time",
        folds=2,
        runner=SweepRunner(n_workers=1, detector_factory=factory),
    )
    # w_ext=5 and n_lengths=2 are the base; metric=manhattan is the detector's default
    assert len(res.points) == 6
    assert res.points[0].result is res.points[2].result is res.points[4].result
    assert res.points[5].result.params["metric"] == "euclidean"
    # 6 detectors built to validate the points, then 4 distinct settings x 2 folds fitted
    assert len(calls) == 6 + 4 * 2


def test_loky_workers_give_the_same_numbers_as_running_here(ds):
    grid = {"d_max": [0.3, 0.6]}
    here = sweep(ds, grid, base_params=BASE, folds=2, runner=SweepRunner(n_workers=1))
    loky = sweep(ds, grid, base_params=BASE, folds=2, runner=SweepRunner(n_workers=2))
    assert without_timings(here.to_json_dict()) == without_timings(loky.to_json_dict())


def test_dask_local_cluster_gives_results_identical_to_the_default_backend(ds):
    grid = {"d_max": [0.3, 0.6]}
    lines = []
    default = sweep(ds, grid, base_params=BASE, folds=2)
    dask = sweep(
        ds,
        grid,
        base_params=BASE,
        folds=2,
        progress=lines.append,
        runner=SweepRunner(backend="dask", n_workers=2),
    )
    assert dask.backend == "dask" and default.backend == "loky"
    assert without_timings(default.to_json_dict()) == without_timings(dask.to_json_dict())
    assert len([ln for ln in lines if ln.startswith("task ")]) == 4
    assert len([ln for ln in lines if ln.startswith("point ")]) == 2
    assert "on dask" in lines[0]


def test_dask_with_a_scheduler_address_uses_that_cluster(ds):
    with LocalCluster(
        n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster:
        remote = sweep(
            ds,
            {"d_max": [0.4]},
            base_params=BASE,
            folds=2,
            runner=SweepRunner(backend="dask", scheduler=cluster.scheduler_address),
        )
        # the data set was scattered to this cluster's scheduler once
        assert "Dataset" in cluster.scheduler.task_prefixes
    here = sweep(ds, {"d_max": [0.4]}, base_params=BASE, folds=2, runner=SweepRunner(n_workers=1))
    assert without_timings(remote.to_json_dict()) == without_timings(here.to_json_dict())


def test_sweep_refuses_bad_input_before_running(ds):
    with pytest.raises(ValueError, match="backend"):
        sweep(ds, {"d_max": [0.5]}, runner=SweepRunner(backend="spark"))
    with pytest.raises(ValueError, match="scheduler"):
        sweep(ds, {"d_max": [0.5]}, runner=SweepRunner(scheduler="tcp://x:1"))
    with pytest.raises(ValueError, match="grid point 1"):
        sweep(ds, {"d_max": [-1.0]}, base_params=BASE, folds=2, runner=SweepRunner(n_workers=1))
    with pytest.raises(ValueError, match="both swept and fixed"):
        sweep(ds, {"d_max": [0.5]}, base_params={"d_max": 0.3}, folds=2)


def test_cli_sweep_writes_json_and_plot(ds, tmp_path, capsys):
    data = tmp_path / "db.csv"
    save_db_csv(ds, data)
    out = tmp_path / "out"
    rc = main(
        [
            "sweep",
            str(data),
            "--param",
            "d_max=0.3,0.6",
            "--param",
            "w_ext=5,9",
            "--design",
            "one-at-a-time",
            "--folds",
            "2",
            "--workers",
            "1",
            "--sl-max",
            "20",
            "--n-lengths",
            "2",
            "--out",
            str(out),
        ]
    )
    captured = capsys.readouterr()
    assert rc == 0, captured.err
    doc = json.loads((out / "sweep.json").read_text())
    assert doc["grid"] == {"d_max": [0.3, 0.6], "w_ext": [5, 9]}
    assert doc["design"] == "one-at-a-time" and len(doc["points"]) == 4
    assert doc["base_params"] == {"sl_max": 20, "n_lengths": 2}
    assert all(p["params"]["sl_max"] == 20 for p in doc["points"])
    assert (out / "sweep.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "task 8/8" in captured.err  # progress on stderr
    assert captured.out.splitlines()[0].split()[:2] == ["d_max", "w_ext"]
    # --quiet: nothing on stderr
    rc = main(
        [
            "sweep",
            str(data),
            "--param",
            "d_max=0.5",
            "--folds",
            "2",
            "--workers",
            "1",
            "--sl-max",
            "20",
            "--n-lengths",
            "2",
            "--out",
            str(out),
            "--quiet",
        ]
    )
    assert rc == 0 and capsys.readouterr().err == ""


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--param", "d_max=0.5", "--scheduler", "tcp://h:1"], "--scheduler needs --backend dask"),
        (["--param", "d_max=0.5", "--d-max", "0.4"], "both swept"),
        (["--param", "d_max=0.5", "--param", "d-max=0.3"], "given twice"),
    ],
)
def test_cli_sweep_errors_are_one_line(ds, tmp_path, capsys, argv, message):
    data = tmp_path / "db.csv"
    save_db_csv(ds, data)
    rc = main(["sweep", str(data), *argv, "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 2 and message in err and len(err.strip().splitlines()) == 1


def test_cli_sweep_bad_param_is_an_argparse_error(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["sweep", "x.csv", "--param", "bogus=1"])
    assert exc.value.code == 2
    assert "unknown parameter 'bogus'" in capsys.readouterr().err


def test_sweep_json_document_is_plain_json(ds):
    res = sweep(
        ds, {"sigma_min": [None, 0.3]}, base_params=BASE, folds=2, runner=SweepRunner(n_workers=1)
    )
    doc = res.to_json_dict()
    text = json.dumps(doc, allow_nan=False)
    back = json.loads(text)
    assert back["grid"] == {"sigma_min": [None, 0.3]}
    assert [p["varied"]["sigma_min"] for p in back["points"]] == [None, 0.3]
    assert back["points"][0]["params"]["sigma_min"] is None
    assert np.isfinite(back["points"][1]["candidates"])
