"""One parameter table (issue 14.2) and models that mean something (issue 13.6).

The table ``mtshapelets._params.PARAMS`` is the one declaration of every
hyperparameter; these tests hold the estimator's signature, its docstring,
the command line, model loading and docs/formats.md to it, and check that
the three places that accept a value agree on every probe value.
"""

import argparse
import copy
import importlib.util
import inspect
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

import mtshapelets as mts
from mtshapelets._bank import METRICS
from mtshapelets._params import GROUPS, PARAMS, param, params_markdown, validate_params
from mtshapelets.cli import main
from mtshapelets.cli._params import add_learning_arguments, learning_params
from mtshapelets.errors import ModelError
from mtshapelets.io import save_db_csv
from mtshapelets.learning.candidates import PRUNING
from mtshapelets.model_io import model_from_dict
from toydata import bump_pairs

ROOT = Path(__file__).resolve().parents[1]
NAMES = [p.name for p in PARAMS]


@pytest.fixture(scope="module")
def fitted():
    series, labels = bump_pairs()
    det = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5)
    return det.fit(series, labels, rate=25.0), series, labels


# --------------------------------------------------------------- the table itself
def test_signature_is_the_table():
    sig = inspect.signature(mts.ShapeletEventDetector.__init__).parameters
    params = [p for name, p in sig.items() if name != "self"]
    assert [p.name for p in params] == NAMES
    for p, row in zip(params, PARAMS, strict=True):
        assert p.kind is inspect.Parameter.KEYWORD_ONLY, p.name
        assert p.default == row.default and type(p.default) is type(row.default), p.name
        row.check(row.default)  # every default is in its own domain


def test_docstring_lists_every_parameter_with_its_default():
    doc = mts.ShapeletEventDetector.__doc__
    section = doc.split("Parameters\n    ----------\n", 1)[1].split("\n\n    Attributes", 1)[0]
    listed = re.findall(r"^    (\w+) : .*default (.+)$", section, flags=re.M)
    shown = {
        p.name: f'"{p.default}"' if isinstance(p.default, str) else repr(p.default) for p in PARAMS
    }
    assert dict(listed) == shown


def test_docstring_and_docs_group_the_parameters_alike():
    doc = mts.ShapeletEventDetector.__doc__
    section = doc.split("Parameters\n    ----------\n")[1].split("Attributes\n")[0]
    listed = re.findall(r"^    (\w+) : ", section, flags=re.M)
    grouped = [name for _, names in GROUPS for name in names]
    assert listed == grouped
    assert sorted(grouped) == sorted(p.name for p in PARAMS)
    table = params_markdown().splitlines()
    heads = [k for k, row in enumerate(table) if row.startswith("| **")]
    assert [table[k].split("**")[1] for k in heads] == [title for title, _ in GROUPS]
    for k, (_, names) in zip(heads, GROUPS, strict=True):
        rows = table[k + 1 : k + 1 + len(names)]
        assert [re.match(r"\| `(\w+)`", r).group(1) for r in rows] == list(names)


def test_choices_are_the_codes_choices():
    by_name = {p.name: p for p in PARAMS}
    assert by_name["pruning"].domain.choices == tuple(PRUNING)
    assert by_name["metric"].domain.choices == METRICS


def test_model_json_params_follow_the_table(fitted):
    det = fitted[0]
    params = det.to_dict()["params"]
    assert list(params) == [p.key for p in PARAMS if p.written(p.default)]
    given = {k: v for k, v in det.get_params().items() if k in params}
    # a parameter left to the method is written as the method's value
    assert given["d_max"] is None and params["d_max"] == det.rules()["d_max"] == 0.3
    assert params == {**given, "d_max": 0.3}


def test_a_value_left_to_the_method_loads_as_left_to_it(fitted, tmp_path):
    """``d_max``: None is written as the method's value and read back as None."""
    _, series, labels = fitted
    for method, d_max in [("paper", 0.5), ("default", 0.3)]:
        det = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, method=method)
        det.fit(series, labels)
        assert det.to_dict()["params"]["d_max"] == det.rules()["d_max"] == d_max
        p = tmp_path / f"{method}.json"
        det.save(p)
        back = mts.ShapeletEventDetector.load(p)
        assert back.get_params() == det.get_params() and back.d_max is None
    # a value other than the method's stays as given
    other = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, d_max=0.5)
    other.fit(series, labels)
    other.save(tmp_path / "other.json")
    assert mts.ShapeletEventDetector.load(tmp_path / "other.json").d_max == 0.5


def test_a_paper_model_is_the_model_from_before_the_learner(fitted, tmp_path):
    """``method="paper"`` writes none of the learner's keys; a file without them is paper."""
    _, series, labels = fitted
    paper = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, method="paper")
    data = paper.fit(series, labels).to_dict()
    later = {"method", "selection", "detection", "count_cap", "merge_window", "gain_slack"}
    assert not later & set(data["params"]) and "pool_size" not in data["params"]
    p = tmp_path / "paper.json"
    paper.save(p)
    assert mts.ShapeletEventDetector.load(p).method == "paper"
    assert mts.ShapeletEventDetector.load(p).rules()["selection"] == "gain"


def test_a_later_parameter_is_written_only_when_it_is_not_its_default(fitted, tmp_path):
    det, series, labels = fitted
    assert "max_subset_size" not in det.to_dict()["params"]
    limited = mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, max_subset_size=1)
    limited.fit(series, labels)
    assert limited.to_dict()["params"]["max_subset_size"] == 1
    assert all(len(s.dims) == 1 for s in limited.shapelets_.values())
    p = tmp_path / "m.json"
    limited.save(p)
    assert mts.ShapeletEventDetector.load(p).max_subset_size == 1


def test_docs_table_is_generated_from_the_table():
    spec = importlib.util.spec_from_file_location("params_doc", ROOT / "scripts/params_doc.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    text = (ROOT / "docs/formats.md").read_text(encoding="utf-8")
    assert mod.documented_table(text) == params_markdown(), "run scripts/params_doc.py"
    assert mod.main(["--check"]) == 0


def test_cli_has_every_flag_with_the_table_help():
    p = argparse.ArgumentParser()
    add_learning_arguments(p)
    actions = {a.dest: a for a in p._actions}
    for row in PARAMS:
        if row.flag is None:
            continue
        a = actions[row.name]
        assert row.flag in a.option_strings
        assert a.help == row.cli_help()
        assert a.default is None  # left out: the detector's default applies
    assert learning_params(p.parse_args([])) == {}


# ------------------------------------------------- one domain, three places agree
PROBES = {
    "int": ["0", "1", "-1", "2", "2.5", "x", ""],
    "float": ["0", "-0.1", "0.5", "1", "inf", "nan", "-inf", "x"],
    "choice": ["bogus", ""],
}


def _python_value(text):
    """What a Python caller would pass for the command-line ``text``."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return text


def _probes(row):
    if row.domain.choices is not None:
        return [*row.domain.choices, *PROBES["choice"]]
    if isinstance(row.default, float) or row.name == "sigma_min":
        return PROBES["float"]
    return PROBES["int"]


def _cli_accepts(row, text):
    p = argparse.ArgumentParser(exit_on_error=False)
    add_learning_arguments(p)
    try:
        args = p.parse_args([f"{row.flag}={text}"])
    except (argparse.ArgumentError, SystemExit):
        return False, None
    return True, learning_params(args)[row.name]


def _estimator_accepts(value, name):
    try:
        validate_params({name: value})
    except ValueError as exc:
        assert name in str(exc)
        return False
    return True


def _loader_accepts(good, name, value):
    bad = copy.deepcopy(good)
    bad["params"][name] = value
    try:
        model_from_dict(json.loads(json.dumps(bad)), mts.ShapeletEventDetector)
    except ModelError as exc:
        assert name in str(exc) and "\n" not in str(exc)
        return False
    return True


@pytest.mark.parametrize("name", NAMES)
def test_cli_estimator_and_loader_agree(fitted, name):
    row = next(p for p in PARAMS if p.name == name)
    good = fitted[0].to_dict()
    for text in _probes(row):
        value = _python_value(text)
        est = _estimator_accepts(value, name)
        if row.flag is not None:
            cli, parsed = _cli_accepts(row, text)
            assert cli == est, (name, text)
            if cli:
                assert parsed == value
        if isinstance(value, float) and not math.isfinite(value):
            continue  # not valid JSON
        assert _loader_accepts(good, name, value) == est, (name, text)


def test_sigma_min_is_positive_everywhere(fitted):
    """The drift this table fixed: the CLI wanted > 0, the estimator took 0."""
    assert not _estimator_accepts(0.0, "sigma_min")
    assert not _estimator_accepts(0, "sigma_min")
    row = next(p for p in PARAMS if p.name == "sigma_min")
    assert _cli_accepts(row, "0") == (False, None)
    assert _estimator_accepts(None, "sigma_min") and _estimator_accepts(1e-9, "sigma_min")
    series, labels = fitted[1], fitted[2]
    with pytest.raises(ValueError, match="sigma_min"):
        mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5, sigma_min=0.0).fit(
            series, labels
        )


def test_constant_free_space_cannot_estimate_sigma_min(fitted):
    series, labels = list(fitted[1]), list(fitted[2])
    series = [s if lab else np.ones_like(s) for s, lab in zip(series, labels, strict=True)]
    with pytest.raises(mts.DataError, match="sigma_min > 0"):
        mts.ShapeletEventDetector(sl_max=12, n_lengths=1, w_ext=5).fit(series, labels)


def test_model_without_a_param_takes_its_default(fitted, tmp_path):
    good = fitted[0].to_dict()
    del good["params"]["tie_density"]
    p = tmp_path / "m.json"
    p.write_text(json.dumps(good))
    assert mts.ShapeletEventDetector.load(p).tie_density == "positive"


def test_saved_params_are_byte_identical(fitted, tmp_path):
    """The params object is written exactly as before the table (get_params order, values)."""
    det = fitted[0]
    p = tmp_path / "m.json"
    det.save(p)
    text = p.read_text()
    before = {k: v for k, v in det.get_params().items() if param(k).written(v)}
    before["d_max"] = 0.3  # left to the method: written as the method's value
    want = json.dumps({"params": before}, indent=1)[2:-2].strip()
    assert want in text


# ------------------------------------------------- models that mean something
def _set(path, value):
    def edit(d):
        obj = d
        for k in path[:-1]:
            obj = obj[k]
        obj[path[-1]] = value

    return edit


def _cls(key, value):
    return _set(("classes", "bump", key), value)


HOSTILE = {
    "delta negative": (_cls("delta", -0.5), "delta"),
    "delta infinite": (_cls("delta", math.inf), "delta"),
    "delta nan": (_cls("delta", math.nan), "delta"),
    "sigma_min zero": (_set(("sigma_min",), 0.0), "sigma_min"),
    "sigma_min negative": (_set(("sigma_min",), -0.3), "sigma_min"),
    "sigma_min nan": (_set(("sigma_min",), math.nan), "sigma_min"),
    "param sigma_min zero": (_set(("params", "sigma_min"), 0.0), "sigma_min"),
    "param d_max negative": (_set(("params", "d_max"), -1.0), "d_max"),
    "param n_jobs zero": (_set(("params", "n_jobs"), 0), "n_jobs"),
    "param pruning": (_set(("params", "pruning"), "all"), "pruning"),
    "dims out of range": (_cls("dims", [2]), "dims"),
    "dims negative": (_cls("dims", [-1]), "dims"),
    "dims repeated": (_cls("dims", [1, 1]), "dims"),
    "dims empty": (_cls("dims", []), "dims"),
    "empty shapelet": (
        lambda d: d["classes"]["bump"].update(length=0, values=[]),
        "length",
    ),
    "no values": (_cls("values", []), "values"),
    "empty value rows": (
        lambda d: d["classes"]["bump"].update(values=[[]] * d["classes"]["bump"]["length"]),
        "values",
    ),
    "value nan": (
        lambda d: d["classes"]["bump"]["values"][0].__setitem__(0, math.nan),
        "values",
    ),
    "rate zero": (_set(("rate",), 0.0), "rate"),
    "rate negative": (_set(("rate",), -25.0), "rate"),
    "density nan": (_cls("density", math.nan), "density"),
    "density negative": (_cls("density", -1.0), "density"),
    "density -inf": (_cls("density", "-inf"), "density"),
    "n_dims zero": (_set(("n_dims",), 0), "n_dims"),
    "lengths empty": (_set(("lengths",), []), "lengths"),
    "lengths zero": (_set(("lengths",), [0]), "lengths"),
}


def _hostile_file(fitted, tmp_path, case):
    edit, _ = HOSTILE[case]
    d = copy.deepcopy(fitted[0].to_dict())
    edit(d)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))  # allow_nan: NaN/Infinity as Python's json reads them
    return p


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_hostile_model_is_refused_naming_the_field(fitted, tmp_path, case):
    p = _hostile_file(fitted, tmp_path, case)
    with pytest.raises(ModelError) as info:
        mts.ShapeletEventDetector.load(p)
    msg = str(info.value)
    assert HOSTILE[case][1] in msg and str(p) in msg
    assert "\n" not in msg


def test_good_model_still_loads(fitted, tmp_path):
    p = tmp_path / "good.json"
    fitted[0].save(p)
    loaded = mts.ShapeletEventDetector.load(p)
    assert loaded.shapelets_ == fitted[0].shapelets_


@pytest.mark.parametrize("case", ["delta negative", "sigma_min zero", "dims repeated"])
def test_detect_with_a_hostile_model_prints_one_line_and_exits_2(fitted, tmp_path, capsys, case):
    series, labels = fitted[1][:2], fitted[2][:2]
    data = tmp_path / "data.csv"
    eps = [mts.Episode(s, lab) for s, lab in zip(series, labels, strict=True)]
    save_db_csv(mts.Dataset(eps, dim_names=("x", "y"), rate=25.0), data)
    model = _hostile_file(fitted, tmp_path, case)
    assert main(["detect", str(model), str(data)]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip().splitlines()
    assert len(err) == 1 and HOSTILE[case][1] in err[0] and "Traceback" not in captured.err
    assert captured.out == ""
