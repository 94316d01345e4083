"""Tests of ``mtshapelets evaluate`` and the shared learning-parameter options."""

from __future__ import annotations

import inspect
import json

import numpy as np
import pytest

from mtshapelets.cli import cmd_evaluate
from mtshapelets.cli._params import add_learning_arguments, learning_params
from mtshapelets.cli.main import build_parser, main
from mtshapelets.dataset import Dataset
from mtshapelets.detector import ShapeletEventDetector
from test_evaluation import JSON_CLASS_KEYS, MarkerDetector, episode, random_dataset


class FakeDetector(MarkerDetector):
    """MarkerDetector that accepts (and reports) any learning parameter."""

    def __init__(self, **params):
        super().__init__()
        self.params = params

    def get_params(self):
        return dict(self.params)


def run_cli(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:  # argparse errors
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def fake(monkeypatch):
    """Replace the loader and the detector: the CLI plumbing on its own."""
    loaded = []

    def load(path):
        loaded.append(path)
        return random_dataset(15, seed=11, rate=50.0)

    monkeypatch.setattr(cmd_evaluate, "_load_dataset", load)
    monkeypatch.setattr(cmd_evaluate, "_detector_factory", lambda: FakeDetector)
    return loaded


# --------------------------------------------------------------------------
# bad arguments: one line, non-zero exit, no JSON
# --------------------------------------------------------------------------

BAD = [
    (["--folds", "3", "--train-fraction", "0.5"], "not allowed with argument"),
    (["--folds", "1"], "at least 2 folds"),
    (["--folds", "x"], "positive integer"),
    (["--train-fraction", "1.5"], "between 0 and 1"),
    (["--train-fraction", "0"], "between 0 and 1"),
    (["--train-fraction", "nan"], "between 0 and 1"),
    (["--seed", "-1"], "non-negative integer"),
    (["--pruning", "some"], "invalid choice"),
    (["--metric", "cosine"], "invalid choice"),
    (["--sl-max", "0"], "positive integer"),
    (["--d-max", "inf"], "number >= 0"),
    (["--sigma-min", "-0.1"], "positive number"),
    (["--n-jobs", "0"], "non-zero integer"),
    (["--min-class-episodes", "-2"], "non-negative integer"),
]


@pytest.mark.parametrize(("extra", "message"), BAD)
def test_bad_arguments_give_one_line_and_no_json(tmp_path, capsys, fake, extra, message):
    out_json = tmp_path / "out.json"
    code, out, err = run_cli(["evaluate", "db.csv", *extra, "--json", str(out_json)], capsys)
    assert code == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1 and message in err
    assert "Traceback" not in err
    assert not out_json.exists()
    assert fake == []  # nothing was loaded


def test_missing_json_directory_fails_before_loading(tmp_path, capsys, fake):
    code, _, err = run_cli(
        ["evaluate", "db.csv", "--json", str(tmp_path / "no" / "o.json")], capsys
    )
    assert code == 2 and "output directory does not exist" in err
    assert len(err.strip().splitlines()) == 1
    assert fake == []


def test_json_path_that_is_a_directory_fails_before_loading(tmp_path, capsys, fake):
    code, _, err = run_cli(["evaluate", "db.csv", "--json", str(tmp_path)], capsys)
    assert code == 2 and "output path is a directory" in err
    assert len(err.strip().splitlines()) == 1
    assert fake == []


def test_quiet_prints_no_progress_but_the_table(tmp_path, capsys, fake):
    out_json = tmp_path / "res.json"
    argv = ["evaluate", "my.csv", "--folds", "3", "-q", "--json", str(out_json)]
    code, out, err = run_cli(argv, capsys)
    assert code == 0 and err == ""
    assert out.splitlines()[0].split()[:3] == ["label", "number", "prec"]
    assert json.loads(out_json.read_text())["split"] == {"folds": 3, "seed": 0}


def test_too_many_folds_is_a_one_line_error(tmp_path, capsys, fake):
    out_json = tmp_path / "out.json"
    code, out, err = run_cli(
        ["evaluate", "db.csv", "--folds", "16", "--json", str(out_json)], capsys
    )
    assert code == 2 and out == ""
    assert err.strip().splitlines()[-1] == (
        "mtshapelets evaluate: error: cannot split 15 episodes into 16 folds; use at most 15 folds"
    )
    assert not out_json.exists()


def test_failed_run_leaves_an_existing_json_alone(tmp_path, capsys, monkeypatch):
    # labels but no event times at all: evaluation refuses with a DataError
    monkeypatch.setattr(
        cmd_evaluate, "_load_dataset", lambda p: Dataset([episode(50, labels={"a"})] * 4)
    )
    monkeypatch.setattr(cmd_evaluate, "_detector_factory", lambda: FakeDetector)
    out_json = tmp_path / "out.json"
    out_json.write_text("old")
    code, out, err = run_cli(
        ["evaluate", "db.csv", "--folds", "2", "--json", str(out_json)], capsys
    )
    assert code == 2 and out == ""
    assert err.strip().splitlines()[-1].startswith("mtshapelets evaluate: error: the data set has")
    assert out_json.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]  # no temporary left over


# --------------------------------------------------------------------------
# a run with the fake detector
# --------------------------------------------------------------------------


def test_run_prints_table_progress_and_writes_json(tmp_path, capsys, fake):
    out_json = tmp_path / "res.json"
    argv = ["evaluate", "my.csv", "--folds", "3", "--seed", "5", "--sl-max", "40"]
    code, out, err = run_cli([*argv, "--pruning", "cluster", "--json", str(out_json)], capsys)
    assert code == 0, err
    assert fake == ["my.csv"]
    lines = out.splitlines()
    assert lines[0].split()[:3] == ["label", "number", "prec"]
    assert any(ln.startswith("average ") for ln in lines)
    assert "3-fold cross-validation (seed 5)" in lines[-1]
    progress = [ln for ln in err.splitlines() if ln.startswith("evaluate: fold ")]
    assert [ln.split(":")[1].strip() for ln in progress] == ["fold 1/3", "fold 2/3", "fold 3/3"]
    doc = json.loads(out_json.read_text())
    assert list(doc) == ["params", "split", "fit_seconds", "candidates", "classes", "average"]
    assert doc["params"] == {"sl_max": 40, "pruning": "cluster"}
    assert doc["split"] == {"folds": 3, "seed": 5}
    assert len(doc["fit_seconds"]) == 3
    for entry in doc["classes"].values():
        assert set(entry) == JSON_CLASS_KEYS
    # the same numbers as the library gives
    from mtshapelets.evaluation import FoldRunner, cross_validate

    lib = cross_validate(
        random_dataset(15, seed=11, rate=50.0),
        {"sl_max": 40, "pruning": "cluster"},
        folds=3,
        seed=5,
        runner=FoldRunner(detector_factory=FakeDetector),
    ).to_json_dict()
    assert doc["classes"] == lib["classes"] and doc["average"] == lib["average"]


def test_run_with_train_fraction_and_markdown(tmp_path, capsys, fake):
    out_json = tmp_path / "res.json"
    argv = ["evaluate", "d.csv", "--train-fraction", "0.6", "--format", "markdown"]
    code, out, err = run_cli([*argv, "--json", str(out_json)], capsys)
    assert code == 0, err
    assert out.startswith("| label | number | prec | recall | Δ time [s] |\n|:--|--:|--:|--:|--:|")
    assert "train fraction 0.6" in out
    doc = json.loads(out_json.read_text())
    assert doc["split"] == {"train_fraction": 0.6, "seed": 0}
    assert len(doc["fit_seconds"]) == 1


def test_default_is_ten_folds_without_json(tmp_path, capsys, monkeypatch, fake):
    monkeypatch.chdir(tmp_path)
    code, out, err = run_cli(["evaluate", "d.csv"], capsys)
    assert code == 0, err
    assert "10-fold cross-validation (seed 0)" in out
    assert list(tmp_path.iterdir()) == []


def test_help_lists_every_option(capsys):
    code, out, _ = run_cli(["evaluate", "--help"], capsys)
    assert code == 0
    for opt in (
        "--folds", "--train-fraction", "--seed", "--json", "--sl-max", "--n-lengths",
        "--d-max", "--sigma-min", "--w-ext", "--pruning", "--metric", "--minima-window",
        "--n-jobs", "--format", "--min-class-episodes",
    ):  # fmt: skip
        assert opt in out


def test_learning_params_only_returns_given_options():
    import argparse

    p = argparse.ArgumentParser()
    add_learning_arguments(p)
    assert learning_params(p.parse_args([])) == {}
    args = p.parse_args(
        "--sl-max 30 --n-lengths 2 --d-max 0 --sigma-min 0.4 --w-ext 9 --pruning none "
        "--metric euclidean --minima-window 1 --n-jobs -1".split()
    )
    assert learning_params(args) == {
        "sl_max": 30, "n_lengths": 2, "d_max": 0.0, "sigma_min": 0.4, "w_ext": 9,
        "pruning": "none", "metric": "euclidean", "minima_window": 1.0, "n_jobs": -1,
    }  # fmt: skip


# --------------------------------------------------------------------------
# with the real loader and detector
# --------------------------------------------------------------------------


def test_help_defaults_match_the_detector():
    sig = inspect.signature(ShapeletEventDetector.__init__).parameters
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command").choices["evaluate"]
    helps = {a.dest: a.help for a in sub._actions}
    for name in ("sl_max", "n_lengths", "w_ext", "pruning", "metric", "minima_window"):
        assert f"(default {sig[name].default})" in helps[name], name
    # left to the method
    assert sig["d_max"].default is None and "(default: the method's)" in helps["d_max"]
    assert set(learning_params(sub.parse_args(["x"]))) == set()
    assert {"sigma_min", "minima_window", "n_jobs"} <= set(sig)


def _write_db_csv(path, series, labels, events, rate=25.0):
    lines = ["t;x;y;z;label;time_stamps"]
    for x, lab, ev in zip(series, labels, events, strict=True):
        t = (np.arange(len(x)) / rate).tolist()
        names = sorted(lab)
        cells = [repr(t), *(repr(x[:, d].tolist()) for d in range(3))]
        cells += [repr(names), repr([ev.get(n, []) for n in names])]
        lines.append(";".join(cells))
    path.write_text("\n".join(lines) + "\n")


def test_evaluate_end_to_end_with_the_real_detector(tmp_path, capsys):
    from toydata import toy_dataset

    series, labels, events = toy_dataset(seed=3, n=24)
    db = tmp_path / "db.csv"
    _write_db_csv(db, series, labels, events)
    out_json = tmp_path / "cv.json"
    argv = ["evaluate", str(db), "--folds", "2", "--sl-max", "20", "--n-lengths", "2"]
    code, out, err = run_cli([*argv, "--w-ext", "8", "--json", str(out_json)], capsys)
    assert code == 0, err
    doc = json.loads(out_json.read_text())
    assert doc["params"]["sl_max"] == 20 and doc["params"]["w_ext"] == 8
    assert doc["params"]["sigma_min"] is None  # estimated per fold
    assert set(doc["classes"]) == {"rise", "bump", "dip"}
    for label, entry in doc["classes"].items():
        assert entry["events"] == sum(len(ev.get(label, [])) for ev in events)
        assert f"\n{label}" in "\n" + out
    assert len(doc["fit_seconds"]) == 2 and doc["candidates"] > 0
    assert err.count("evaluate: fold ") == 2


def test_missing_data_file_is_a_one_line_error(tmp_path, capsys):
    code, out, err = run_cli(["evaluate", str(tmp_path / "nope.csv")], capsys)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "nope.csv" in err


# --------------------------------------------------------------------------
# --compare: the paper's method and the default learner side by side
# --------------------------------------------------------------------------


def test_compare_prints_both_methods_in_one_table(tmp_path, capsys):
    from toydata import toy_dataset

    series, labels, events = toy_dataset(seed=3, n=24)
    db = tmp_path / "db.csv"
    _write_db_csv(db, series, labels, events)
    small = ["--folds", "2", "--sl-max", "20", "--n-lengths", "2", "--w-ext", "8"]
    code, out, err = run_cli(["evaluate", str(db), *small, "--compare"], capsys)
    assert code == 0, err
    lines = out.splitlines()
    assert lines[0].split() == [
        "label", "number", "prec", "paper", "recall", "paper", "prec", "default", "recall",
        "default",
    ]  # fmt: skip
    notes = ("paper", "default")
    rows = {ln.split()[0]: ln.split() for ln in lines[1:] if ln and not ln.startswith(notes)}
    assert set(rows) == {"rise", "bump", "dip", "average"}
    assert any(ln.startswith("paper: ") for ln in lines)
    assert any(ln.startswith("default: ") and "method=default" in ln for ln in lines)
    # the paper column is the plain evaluate of --method paper on the same folds
    code, alone, _ = run_cli(["evaluate", str(db), *small, "--method", "paper", "-q"], capsys)
    paper = {ln.split()[0]: ln.split()[-3:-1] for ln in alone.splitlines()[1:] if ln.split()}
    for label in ("rise", "bump", "dip", "average"):
        assert rows[label][-4:-2] == paper[label]  # prec, recall (the labels may carry a *)
    assert err.count("evaluate: paper: fold ") == 2 and err.count("evaluate: default: fold ") == 2


@pytest.mark.parametrize("extra", [["--method", "paper"], ["--json", "x.json"]])
def test_compare_refuses_method_and_json(tmp_path, capsys, fake, extra):
    code, out, err = run_cli(["evaluate", "my.csv", "--compare", *extra], capsys)
    assert code == 2 and out == "" and len(err.strip().splitlines()) == 1
    assert "--compare" in err and fake == []
