"""Smoke test of the benchmark suite: every benchmark runs in its --quick configuration.

The figures of a quick run mean nothing; these tests check that the harness
works (isolated children, timeouts, memory cap, RSS, table, JSON) and that
what it reports is consistent.
"""

import json
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # `benchmarks` is a top-level package of the repo
    sys.path.insert(0, str(ROOT))

from benchmarks import (  # noqa: E402
    _common,
    bench_bmd,
    bench_fit,
    bench_startup,
    bench_table2,
    bench_users,
)
from benchmarks import run as bench_run  # noqa: E402


@pytest.fixture(scope="module")
def quick_data():
    return _common.dataset_file(quick=True)


# ------------------------------------------------------------- harness pieces
def test_run_isolated_returns_value_and_child_peak_rss():
    res = _common.run_isolated("benchmarks._common:hold_memory", (80, 0.0), timeout=120)
    assert res.ok, res.error
    assert res.value == 80e6 / 8  # a sum of ones
    # the child's own high-water mark: 80 MB array on top of the interpreter
    assert 80 < res.peak_rss_mb < 80 + 200


def test_run_isolated_timeout_kills_the_child():
    res = _common.run_isolated("time:sleep", (60,), timeout=1.0, heartbeat_s=1e9)
    assert res.status == "timeout"
    assert 1.0 <= res.wall_s < 30
    assert res.describe().startswith("timeout after")


def test_run_isolated_memory_cap_kills_the_child():
    res = _common.run_isolated(
        "benchmarks._common:hold_memory", (600, 30.0), timeout=60, mem_limit_mb=300
    )
    assert res.status == "memory"
    assert res.peak_rss_mb > 300
    assert res.wall_s < 30


def test_run_isolated_reports_errors():
    res = _common.run_isolated("math:sqrt", (-1.0,), timeout=60)
    assert res.status == "error"
    assert "ValueError" in res.error


def test_format_table_groups_rows_and_drops_empty_columns():
    rows = [
        _common.row("a", "m1", "1 s", "<= 2 s", ok=True),
        _common.row("a", "m2", "3 s", "<= 2 s", ok=False),
        _common.row("b", "m3", "x"),
    ]
    lines = _common.format_table(rows).splitlines()
    assert lines[0].split() == ["benchmark", "measurement", "value", "target", "status"]
    assert lines[2].split()[0] == "a" and lines[2].split()[-1] == "ok"
    assert lines[3].startswith(" ") and lines[3].split()[-1] == "FAIL"
    assert lines[4].split() == ["b", "m3", "x"]


def test_write_json_is_strict(tmp_path):
    path = tmp_path / "r.json"
    _common.write_json(path, {"a": float("nan"), "b": np.float64(1.5), "c": (1, np.int64(2))})
    assert json.loads(path.read_text()) == {"a": None, "b": 1.5, "c": [1, 2]}


# ----------------------------------------------------------------- benchmarks
def test_reference_bmd_matches_library_bmd(rng):
    import mtshapelets as mts

    shapelets, series = bench_bmd.make_inputs(5, 4, 12, (0, 2), seed=3, n_range=(20, 40))
    series.append(np.zeros((8, 3)))  # shorter than the shapelets -> +inf
    series[0][5:20, 0] = 1.0  # flat windows (std 0 < sigma_min)
    ref = bench_bmd.reference_bmd_matrix(shapelets, series, (0, 2), 0.4)
    for c in range(5):
        for e in range(4):
            assert ref[c, e] == pytest.approx(
                mts.bmd(shapelets[c], series[e], dims=(0, 2), sigma_min=0.4), abs=1e-12
            )
    assert np.isinf(ref[:, 4]).all()


def test_bench_bmd_quick():
    out = bench_bmd.run(quick=True)
    f = out["figures"]
    assert f["max_abs_diff"] <= 1e-8
    assert f["max_abs_diff_between_thread_counts"] == 0.0
    assert f["ratio"] > 0 and f["reference"]["best_s"] > 0 and f["fast"]["best_s"] > 0
    assert f["ratio"] == pytest.approx(f["reference"]["best_s"] / f["fast"]["best_s"])
    assert "1" in f["threads"]
    assert 0 < f["share_windows_below_sigma_min"] < 1  # both branches of Eq. 2 occur
    assert f["cells"] == f["n_candidates"] * f["n_windows"] * f["length"] * len(f["dims"])
    assert any("speed-up" in r["measurement"] for r in out["rows"])


def test_bench_fit_quick(quick_data):
    out = bench_fit.run_fit(True, quick_data, timeout=300)
    f = out["figures"]
    assert f["status"] == "ok", f.get("error")
    assert f["n_train"] == round(0.9 * quick_data.n_episodes)
    assert f["fit_s"] > 0 and f["fit_s"] == min(f["fit_times_s"])
    assert 0 < f["n_candidates"] <= f["n_windows"]
    assert f["idle_rss_mb"] > 0 and f["rss_peak_mb"] >= f["rss_before_fit_mb"]
    assert f["rss_fit_minus_idle_mb"] == pytest.approx(f["rss_peak_mb"] - f["idle_rss_mb"])
    assert f["sigma_min"] > 0


def test_bench_fit6d_quick(quick_data):
    out = bench_fit.run_fit6d(True, quick_data, timeout=300)
    f = out["figures"]
    assert f["status"] == "ok", f.get("error")
    assert f["n_dims"] == [3, 6]
    assert f["fit6_s"] == min(f["fit6_times_s"]) and f["fit3_s"] == min(f["fit3_times_s"])
    assert f["ratio_6d_3d"] == pytest.approx(f["fit6_s"] / f["fit3_s"])
    assert f["rss_peak_both_mb"] >= f["rss_peak_mb"] > 0
    assert any("6-D / 3-D" in r["measurement"] for r in out["rows"])


def test_bench_scenarios_quick():
    out = bench_users.run_scenarios(True, timeout=300)
    got = out["figures"]["default"]
    for learner in ("paper", "default"):
        assert got[learner]["fit_s"] == min(got[learner]["fit_times_s"]) > 0
        assert got[learner]["n_candidates"] > 0
    ratio = got["default"]["fit_s"] / got["paper"]["fit_s"]
    assert any(f"{ratio:.2f}x time" in r["value"] for r in out["rows"])


def test_bench_load_quick():
    out = bench_users.run_load(True, timeout=300)
    got = out["figures"]["default"]
    assert len(got["threads"]["fit_times_s"]) == len(got["one"]["fit_times_s"]) == 3
    assert got["threading_layer"]
    assert any("n_jobs=1" in r["measurement"] for r in out["rows"])


def test_bench_cv_quick(quick_data):
    out = bench_fit.run_cv(True, quick_data, timeout=300)
    f = out["figures"]
    assert f["status"] == "ok", f.get("error")
    assert len(f["fit_seconds"]) == f["folds"] == 3
    assert f["wall_s"] >= f["fit_total_s"] > 0
    assert 0 <= f["average"]["precision"] <= 1 and 0 <= f["average"]["recall"] <= 1
    events = sum(m["events"] for m in f["classes"].values())
    assert events == sum(len(v) for ep in quick_data.load().events for v in ep.values())


def test_bench_table2_quick_rows_and_timeout(quick_data):
    rows = [(0.1, "none"), (0.9, "both")]
    out = bench_table2.run(True, quick_data, only_rows=rows, timeout=300)
    got = {(r["train_fraction"], r["pruning"]): r for r in out["figures"]["rows"]}
    assert set(got) == set(rows)
    none, both = got[(0.1, "none")], got[(0.9, "both")]
    assert none["status"] == both["status"] == "ok"
    assert none["candidates"] == none["n_windows"]  # no pruning: every window
    assert 0 < both["candidates"] < both["n_windows"]
    assert none["n_train"] == round(0.1 * quick_data.n_episodes)
    assert [r["measurement"].split(" [")[0] for r in out["rows"]] == [
        "10% train, none",
        "90% train, both",
    ]
    # a row that cannot finish in time says so instead of hanging
    slow = bench_table2.run(True, quick_data, only_rows=[(0.9, "both")], timeout=0.5)
    assert slow["figures"]["rows"][0]["status"] == "timeout"
    assert slow["rows"][0]["value"].startswith("timeout after")


def test_bench_startup_quick():
    out = bench_startup.run(quick=True)
    for key in ("first", "second"):
        r = out["figures"][key]
        assert r["returncode"] == 0, r["stderr_tail"]
        assert 0 < r["loaded_s"] <= r["learning_s"] <= r["total_s"]
    warm = out["figures"]["new_shape"]
    assert warm["warmup"]["returncode"] == 0, warm["warmup"]["stderr_tail"]
    for key in ("cold6", "after3", "after6"):
        assert 0 < warm[key]["loaded_s"] <= warm[key]["learning_s"] <= warm[key]["total_s"]
    assert any("after the warm-up" in r["measurement"] for r in out["rows"])


def test_run_main_quick_writes_table_and_json(tmp_path, capsys):
    out = tmp_path / "results.json"
    assert bench_run.main(["--quick", "--only", "bmd", "--output", str(out)]) == 0
    doc = json.loads(out.read_text())
    for key in ("cpu", "cores", "numba_threads", "numpy", "numba", "date", "threading_layer"):
        assert key in doc["machine"]
    assert doc["args"]["quick"] is True and doc["args"]["only"] == ["bmd"]
    assert doc["benchmarks"]["bmd"]["max_abs_diff"] <= 1e-8
    assert all(r["benchmark"] == "bmd" for r in doc["rows"])
    table = capsys.readouterr().out
    assert table.splitlines()[0].startswith("benchmark") and "speed-up" in table


def test_streaming_rows_are_converted():
    rows = bench_run._streaming_rows(
        {"rows": [{"measure": "update median", "value": "3.7", "unit": "µs"}, ("a", "b", "c")]}
    )
    assert rows[0]["benchmark"] == "streaming"
    assert rows[0]["measurement"] == "update median" and rows[0]["value"] == "3.7 µs"
    assert (rows[1]["measurement"], rows[1]["value"], rows[1]["target"]) == ("a", "b", "c")


def test_compare_cv_flags_changed_counts():
    cv = {
        "data": {"key": "k"},
        "params": {"p": 1},
        "folds": 10,
        "average": {"precision": 1.0, "recall": 1.0},
        "classes": {"a": {"tp": 3, "fp": 0, "fn": 0}},
    }
    prev = {"benchmarks": {"cv": {**cv, "date": "yesterday"}}}
    assert bench_run._compare_cv(prev, cv)["status"] == "ok"
    moved = {**cv, "classes": {"a": {"tp": 2, "fp": 1, "fn": 1}}}
    assert bench_run._compare_cv(prev, moved)["status"] == "changed"
    other_data = {**cv, "data": {"key": "other"}}
    assert bench_run._compare_cv(prev, other_data) is None


def test_ros2_rows_and_verdict():
    from benchmarks import bench_ros2

    def fig(rate, tail, complete=True, achieved=None):
        return bench_ros2._verdict(
            {
                "rate_hz": rate,
                "achieved_hz": rate if achieved is None else achieved,
                "events": 10,
                "events_expected": 10,
                "complete": complete,
                "lost": False,
                "latency_ms_median": 0.7,
                "latency_ms_p99": 3.0,
                "latency_ms_tail_median": tail,
                "node_cpu_percent": 12.0,
            }
        )

    assert fig(1000.0, 0.8)["sustained"]
    assert not fig(4000.0, 80.0)["sustained"]  # a backlog that grew
    assert not fig(4000.0, 0.8, complete=False)["sustained"]
    assert fig(32000.0, 0.8, achieved=20000.0)["publisher_limited"]
    steps = [fig(1000.0, 0.8), fig(2000.0, 0.9), fig(4000.0, 80.0)]
    main = {"latency": [fig(1000.0, 0.8), fig(2000.0, 0.9)], "ladder": steps}
    rows = bench_ros2._rows({"classes": 10, "block64": main, "relay": main})
    assert all(r["benchmark"] == "ros2" for r in rows)
    top = next(r for r in rows if r["measurement"].startswith("highest input rate sustained, 10"))
    assert top["value"] == "2,000 Hz" and top["status"] == "ok"
    assert "at 4,000 Hz" in top["measurement"]
    assert sum(r["status"] == "ok" for r in rows) == 5  # 2 medians, 2 p99s, the rate
