"""Where users run (issue 22): data that is not our default set, and a machine under load.

Two benchmarks of ``benchmarks.run``:

* ``scenarios``: the fit of the paper's method (``method="paper"``) and of
  the default learner on BasicMotions (aeon's 40 training cases, 6 channels;
  ``sl_max=30, n_lengths=3, sigma_min=0.1``), on 90 % of the hard scenario
  and of the 6-D default scenario (``simulate_wiping(460, seed=0, ...)``).
  One fresh process per data set; each learner warmed up, then best of up to
  :data:`REPEAT`; seconds and candidates of both, and their ratio.
* ``load``: with two busy processes holding the machine's cores, the fit
  with the default threads against ``n_jobs=1`` under the same load, timed
  in alternation (best of :data:`REPEAT` each), on the 90 % default set and
  on BasicMotions (paper mode, whose fit is the shortest and so the most
  sensitive to waiting threads).

Targets (issue 22): default learner within 1.5x of paper mode on each data
set and under 2 s on the hard scenario; under load the default threads
within 1.5x of ``n_jobs=1``.
"""

from __future__ import annotations

import subprocess
import sys
import time
from typing import Any

from benchmarks._common import (
    DEFAULT_MEM_LIMIT_MB,
    DEFAULT_TIMEOUT_S,
    dataset_file,
    fmt_s,
    log,
    row,
    run_isolated,
)

#: timed fits per learner and case (best counts)
REPEAT = 3

#: BasicMotions' parameters (issue 22's measurements)
BMD_PARAMS: dict[str, Any] = {"sl_max": 30, "n_lengths": 3, "sigma_min": 0.1}

LEARNERS: dict[str, dict[str, Any]] = {"paper": {"method": "paper"}, "default": {}}

TARGET_RATIO = 1.5
TARGET_HARD_S = 2.0
TARGET_LOAD_RATIO = 1.5


def _train(case: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
    """The training set of ``case`` and its parameters (in the child)."""
    if case["name"] == "basicmotions":
        from benchmarks.bench_basicmotions import _load

        loaded = _load(from_wheel=True)
        if loaded is None:
            raise RuntimeError("BasicMotions is not available (no aeon, no package index)")
        return loaded[0], dict(BMD_PARAMS)
    from benchmarks._common import DataRef
    from benchmarks.bench_fit import _split

    ds = DataRef(**case["data"]).load()
    return _split(ds, 0.9, 0, 3)[0], {}


def _best_fit(train: Any, params: dict[str, Any]) -> tuple[float, list[float], int]:
    from benchmarks._common import warm_up_fit
    from benchmarks.bench_fit import _fit_once

    warm_up_fit(train, params)
    times, det = [], None
    for _ in range(REPEAT):
        t, det = _fit_once(train, params)
        times.append(t)
    return min(times), times, int(det.n_candidates_)


def learners_case(case: dict[str, Any]) -> dict[str, Any]:
    """Child target: every learner of :data:`LEARNERS` on ``case``, best of :data:`REPEAT`."""
    train, base = _train(case)
    out: dict[str, Any] = {"n_train": len(train)}
    for name, params in LEARNERS.items():
        best, times, cand = _best_fit(train, {**base, **params})
        out[name] = {"fit_s": best, "fit_times_s": times, "n_candidates": cand}
    return out


#: a process that keeps one core busy for at most 10 minutes
_BUSY = "import time\nend = time.time() + 600\nwhile time.time() < end: pass\n"


def load_case(case: dict[str, Any]) -> dict[str, Any]:
    """Child target: default threads against ``n_jobs=1``, both under two busy processes."""
    train, base = _train(case)
    params = {**base, "method": "paper"}
    from benchmarks._common import warm_up_fit

    for n_jobs in (None, 1):
        warm_up_fit(train, {**params, "n_jobs": n_jobs})
    # plain processes: the benchmark runs in a daemonic one, which may not fork children
    busy = [subprocess.Popen([sys.executable, "-c", _BUSY]) for _ in range(2)]
    try:
        time.sleep(0.5)
        from benchmarks.bench_fit import _fit_once

        got: dict[str, list[float]] = {"threads": [], "one": []}
        for _ in range(REPEAT):  # alternating: both see the same load
            got["threads"].append(_fit_once(train, params)[0])
            got["one"].append(_fit_once(train, {**params, "n_jobs": 1})[0])
    finally:
        for p in busy:
            p.kill()
            p.wait()
    import numba

    return {
        "n_train": len(train),
        "threads": {"fit_s": min(got["threads"]), "fit_times_s": got["threads"]},
        "one": {"fit_s": min(got["one"]), "fit_times_s": got["one"]},
        "numba_threads": int(numba.config.NUMBA_NUM_THREADS),
        "threading_layer": numba.threading_layer(),
    }


def _cases(quick: bool, names: tuple[str, ...]) -> list[dict[str, Any]]:
    out = []
    for name in names:
        if name == "basicmotions":
            out.append({"name": name})
            continue
        dims, scenario = {"default": (3, "default"), "hard": (3, "hard"), "6d": (6, "default")}[
            name
        ]
        data = dataset_file(quick, dims=dims, scenario=scenario)
        out.append({"name": name, "data": data.to_dict()})
    return out


def _run_cases(
    bench: str, target: str, names: tuple[str, ...], quick: bool, limits: dict[str, Any], rows_of
) -> dict[str, Any]:
    """Run ``target`` in a fresh process per case of ``names``; ``rows_of(name, value)``: rows."""
    figures: dict[str, Any] = {}
    rows = []
    for case in _cases(quick, names):
        name = case["name"]
        log(f"{bench}: {name}: {target} in a fresh process")
        res = run_isolated(
            f"benchmarks.bench_users:{target}", (case,), label=f"{bench} {name}", **limits
        )
        if not res.ok:
            figures[name] = {"error": res.describe()}
            rows.append(row(bench, name, res.describe(), status="error"))
            continue
        figures[name] = res.value
        rows.extend(rows_of(name, res.value))
    return {"figures": figures, "rows": rows}


def run_scenarios(
    quick: bool,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    **_: Any,
) -> dict[str, Any]:
    """The ``scenarios`` benchmark: paper mode and the default learner beside each other."""

    def rows_of(name: str, got: dict[str, Any]) -> list[dict[str, str]]:
        paper, default = got["paper"], got["default"]
        ratio = default["fit_s"] / paper["fit_s"]
        out = []
        for learner in ("paper", "default"):
            g = got[learner]
            checked = name == "hard" and learner == "default"
            out.append(
                row(
                    "scenarios",
                    f"{name}: {learner} fit ({got['n_train']} episodes)",
                    f"{fmt_s(g['fit_s'])}, {g['n_candidates']:,} candidates",
                    f"<= {TARGET_HARD_S:g} s" if checked else "",
                    ok=default["fit_s"] <= TARGET_HARD_S if checked and not quick else None,
                )
            )
        out.append(
            row(
                "scenarios",
                f"{name}: default / paper",
                f"{ratio:.2f}x time, "
                f"{default['n_candidates'] / max(paper['n_candidates'], 1):.2f}x candidates",
                f"<= {TARGET_RATIO:g}x",
                ok=None if quick else ratio <= TARGET_RATIO,
            )
        )
        return out

    names = ("default",) if quick else ("basicmotions", "hard", "6d")
    limits = {"timeout": timeout, "mem_limit_mb": mem_limit_mb}
    return _run_cases("scenarios", "learners_case", names, quick, limits, rows_of)


def run_load(
    quick: bool,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    **_: Any,
) -> dict[str, Any]:
    """The ``load`` benchmark: two busy processes; default threads against one thread."""

    def rows_of(name: str, got: dict[str, Any]) -> list[dict[str, str]]:
        ratio = got["threads"]["fit_s"] / got["one"]["fit_s"]
        return [
            row(
                "load",
                f"{name}: paper fit under 2 busy processes, {got['numba_threads']} threads "
                f"({got['threading_layer']}) / n_jobs=1",
                f"{fmt_s(got['threads']['fit_s'])} / {fmt_s(got['one']['fit_s'])} = {ratio:.2f}x",
                f"<= {TARGET_LOAD_RATIO:g}x",
                ok=None if quick else ratio <= TARGET_LOAD_RATIO,
            )
        ]

    names = ("default",) if quick else ("default", "basicmotions")
    limits = {"timeout": timeout, "mem_limit_mb": mem_limit_mb}
    return _run_cases("load", "load_case", names, quick, limits, rows_of)
