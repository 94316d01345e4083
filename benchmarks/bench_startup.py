"""Start-up of the command line: is numba's compilation cached between runs?

``mtshapelets fit`` runs in fresh processes on a small ``db.csv``: once
cold, then ``REPEATS`` times from the cache.  The parent timestamps every
progress line of the child's stderr as it arrives (its own clock, from just
before the process is started):

* ``loaded`` -- imports done and the data read (``[t s] loaded N episodes``);
* ``learning`` -- the first ``step 1/..`` line: the first (dimensions,
  length) step of learning finished, so every kernel it needs has been
  compiled or loaded from the cache (on this tiny set the step itself takes
  milliseconds);
* ``total`` -- the process exited.

All runs share a fresh ``NUMBA_CACHE_DIR``, so the first is a cold start
(compiles and writes the cache) and the later ones are what a user sees
every time after that; the best of them is the figure (load only ever adds
time; each run is listed).  With ``quick`` the default cache location is
used (no cold compile; the runs only prove the plumbing).

The reference, measured in the same run with the same interpreter and
environment, interleaved with the cached runs: a script that imports numpy
and numba and calls one cached ``njit(cache=True)`` function (compiled once
on its own fresh cache first).  That is the least any numba program pays
before its first compiled call: the imports, numba's one-time target set-up
and one cache load.  The row "above bare numba" is the best cached run's
``learning`` minus the best reference: what this library adds on top.

Acceptance (issue 4): a run after the first starts learning within 2 s.

First run on a new data shape (issue 13): the same ``fit`` on 3-D data and
on 6-D data (the 3-D channels and a scaled, permuted copy of them, the
layout of a wrench), each in a fresh process

* with an empty cache of its own (what a user meets on the very first run;
  the 3-D figure is run 1 above), and
* with a fresh cache filled only by ``mtshapelets warmup`` (run once, timed);
  then the 3-D fit and the 6-D fit follow, neither of which has run before.

Their ``learning`` is reported as a ratio to the bare-numba reference of the
same run, and the empty-cache figure as a ratio to the after-warm-up one.
The 6-D fits use the small parameters of ``quick`` (the kernels are the same;
only the work is smaller).  With ``quick`` the default cache is used and the
rows prove only the plumbing.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks._common import fmt_s, log, row, synthetic_dataset

NAME = "startup"
TARGET_SECOND_RUN_S = 2.0

#: cached runs after the first (each followed by a bare-numba run)
REPEATS = 3


def _command() -> list[str]:
    exe = Path(sys.executable).with_name("mtshapelets")
    if exe.exists():
        return [str(exe)]
    return [sys.executable, "-m", "mtshapelets.cli.main"]


def time_cli_run(
    args: list[str],
    env: dict[str, str],
    timeout: float = 600.0,
    command: list[str] | None = None,
) -> dict[str, Any]:
    """Run ``mtshapelets ARGS`` (or ``command ARGS``); arrival times of its progress lines."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [*(command or _command()), *args],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
        bufsize=1,
    )
    lines: list[tuple[float, str]] = []

    def read_stderr() -> None:
        assert proc.stderr is not None
        for line in proc.stderr:
            lines.append((time.perf_counter() - t0, line.rstrip("\n")))

    reader = threading.Thread(target=read_stderr, daemon=True)
    reader.start()
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        proc.kill()  # our own child, by its handle
        proc.wait()
    total = time.perf_counter() - t0
    reader.join(5.0)
    loaded = next((t for t, s in lines if "loaded" in s), None)
    learning = next((t for t, s in lines if "step 1/" in s), None)
    return {
        "returncode": proc.returncode,
        "loaded_s": loaded,
        "learning_s": learning,
        "total_s": total,
        "stderr_tail": [s for _, s in lines[-3:]],
    }


#: The reference program: numpy + numba imported, one cached njit call, then a line.
_BARE_NUMBA = """\
import sys
import numpy as np
import numba

@numba.njit(cache=True)
def total(a):
    s = 0.0
    for v in a:
        s += v
    return s

total(np.ones(3))
print("step 1/1 called", file=sys.stderr, flush=True)
"""


def _bare_script(work: Path) -> list[str]:
    script = work / "bare_numba.py"
    script.write_text(_BARE_NUMBA)
    return [sys.executable, str(script)]


def _best(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The run that started learning first (load only ever adds time)."""
    ok = [r for r in runs if r["returncode"] == 0 and r["learning_s"] is not None]
    return min(ok, key=lambda r: r["learning_s"]) if ok else runs[0]


def _exit_text(r: dict[str, Any]) -> str:
    return f"exit {r['returncode']}: {' | '.join(r['stderr_tail'])[:100]}"


def _spread(runs: list[dict[str, Any]]) -> str:
    return " / ".join(fmt_s(r["learning_s"]) for r in runs)


#: parameters of the 6-D fits (and of every fit with ``quick``)
SMALL_PARAMS = ["--sl-max", "24", "--n-lengths", "2", "--w-ext", "6"]

WRENCH = ("fx", "fy", "fz", "tx", "ty", "tz")


def six_d(ds: Any) -> Any:
    """The 3-D data set with three more channels: a scaled copy in another order."""
    from mtshapelets.dataset import Dataset, Episode

    eps = [
        Episode(
            np.hstack([ep.series, 0.05 * ep.series[:, [1, 2, 0]]]), events=ep.events, name=ep.name
        )
        for ep in ds
    ]
    return Dataset(eps, dim_names=WRENCH, rate=ds.rate)


def _warmup_runs(
    work: Path, csv: Path, csv6: Path, params: list[str], quick: bool
) -> dict[str, Any]:
    """Empty-cache 6-D fit; ``mtshapelets warmup`` on a fresh cache, then 3-D and 6-D fits."""

    def env_for(name: str) -> dict[str, str]:
        env = dict(os.environ)
        if not quick:
            env["NUMBA_CACHE_DIR"] = str(work / name)
        return env

    def fit(path: Path, env: dict[str, str], extra: list[str], tag: str) -> dict[str, Any]:
        return time_cli_run(["fit", str(path), "-o", str(work / f"model-{tag}.json"), *extra], env)

    log("startup: mtshapelets fit on 6-D data, empty cache")
    cold6 = fit(csv6, env_for("cache-6d"), SMALL_PARAMS, "cold6")
    warm_env = env_for("cache-warmup")
    log("startup: mtshapelets warmup, empty cache")
    wrun = time_cli_run(["warmup", "-q"], warm_env)
    log("startup: first fits after the warm-up (3-D, then 6-D)")
    after3 = fit(csv, warm_env, params, "after3")
    after6 = fit(csv6, warm_env, SMALL_PARAMS, "after6")
    return {"cold6": cold6, "warmup": wrun, "after3": after3, "after6": after6}


def _ratio(a: float | None, b: float | None) -> str:
    return "n/a" if a is None or b is None or b <= 0 else f"{a / b:.2f}x"


def _warmup_rows(
    w: dict[str, Any], first: dict[str, Any], bare: dict[str, Any], cache: str
) -> list[dict[str, str]]:
    """Rows of the first-run-on-a-new-shape block."""
    failed = [(k, r) for k, r in w.items() if r["returncode"] != 0]
    if failed:
        key, r = failed[0]
        return [row(NAME, f"first run on a new shape ({key})", _exit_text(r), status="error")]
    ref = bare.get("learning_s") if bare.get("returncode") == 0 else None
    rows = [
        row(
            NAME,
            f"6-D fit, first run ({cache})",
            f"learning {fmt_s(w['cold6']['learning_s'])}, exit {fmt_s(w['cold6']['total_s'])}",
        ),
        row(NAME, f"mtshapelets warmup ({cache})", f"exit {fmt_s(w['warmup']['total_s'])}"),
    ]
    for key, what in (("after3", "3-D"), ("after6", "6-D")):
        r = w[key]
        rows.append(
            row(
                NAME,
                f"{what} fit, first run after the warm-up",
                f"learning {fmt_s(r['learning_s'])} ({_ratio(r['learning_s'], ref)} bare numba), "
                f"exit {fmt_s(r['total_s'])}",
            )
        )
    rows.append(
        row(
            NAME,
            "first run: empty cache / after the warm-up (learning)",
            f"3-D {_ratio(first['learning_s'], w['after3']['learning_s'])}, "
            f"6-D {_ratio(w['cold6']['learning_s'], w['after6']['learning_s'])}",
        )
    )
    return rows


def run(quick: bool = False, **_: Any) -> dict[str, Any]:
    """Cold and cached ``mtshapelets fit`` runs and the bare-numba reference."""
    from mtshapelets.io.dbcsv import save_db_csv

    work = Path(tempfile.mkdtemp(prefix="mts-bench-startup-"))
    try:
        csv = work / "db.csv"
        csv6 = work / "db6.csv"
        data = synthetic_dataset(16, seed=1)
        save_db_csv(data, csv)
        save_db_csv(six_d(data), csv6)
        env = dict(os.environ)
        cache = "default location"
        # the kernels are the same whatever the parameters; quick keeps the work tiny
        params = SMALL_PARAMS if quick else []
        if not quick:
            env["NUMBA_CACHE_DIR"] = str(work / "numba-cache")
            cache = "fresh NUMBA_CACHE_DIR"
        bare_cmd = _bare_script(work)
        bare_env = dict(os.environ, NUMBA_CACHE_DIR=str(work / "bare-cache"))

        def fit(i: int) -> dict[str, Any]:
            return time_cli_run(["fit", str(csv), "-o", str(work / f"model{i}.json"), *params], env)

        log(f"startup: mtshapelets fit, run 1 ({cache})")
        first = fit(1)
        time_cli_run([], bare_env, command=bare_cmd)  # the reference's own cold compile
        later, bare = [], []
        for i in range(REPEATS):
            log(f"startup: mtshapelets fit, run {i + 2} ({cache}), then bare numba")
            later.append(fit(i + 2))
            bare.append(time_cli_run([], bare_env, command=bare_cmd))
        cache_files = (
            sum(1 for _ in (work / "numba-cache").rglob("*.nbc"))
            if (work / "numba-cache").exists()
            else None
        )
        warm = _warmup_runs(work, csv, csv6, params, quick)
    finally:
        shutil.rmtree(work, ignore_errors=True)

    second, bare_best = _best(later), _best(bare)
    figures = {
        "cache": cache,
        "first": first,
        "second": second,
        "later_runs": later,
        "cache_files": cache_files,
        "command": _command(),
        "bare_numba": bare_best,
        "bare_numba_runs": bare,
        "new_shape": warm,
    }
    rows = []
    failed = [r for r in [first, *later] if r["returncode"] != 0]
    if failed:
        rows.append(row(NAME, "mtshapelets fit", _exit_text(failed[0]), status="error"))
        return {"figures": figures, "rows": rows}
    rows.append(
        row(
            NAME,
            f"mtshapelets fit, first run ({cache})",
            f"loaded {fmt_s(first['loaded_s'])}, learning {fmt_s(first['learning_s'])}, "
            f"exit {fmt_s(first['total_s'])}",
        )
    )
    ok = (
        None
        if quick or second["learning_s"] is None
        else (second["learning_s"] <= TARGET_SECOND_RUN_S)
    )
    rows.append(
        row(
            NAME,
            f"later runs from the cache, best of {REPEATS}",
            f"loaded {fmt_s(second['loaded_s'])}, learning {fmt_s(second['learning_s'])}, "
            f"exit {fmt_s(second['total_s'])}",
            f"learning <= {TARGET_SECOND_RUN_S:g} s",
            ok=ok,
        )
    )
    rows.append(row(NAME, "  learning, each run", _spread(later)))
    if cache_files is not None:
        rows.append(row(NAME, "numba cache files written by run 1", f"{cache_files}"))
    if bare_best["returncode"] == 0 and bare_best["learning_s"] is not None:
        rows.append(
            row(
                NAME,
                f"reference: bare numba, best of {REPEATS} (interleaved)",
                f"first cached call {fmt_s(bare_best['learning_s'])} ({_spread(bare)})",
            )
        )
        rows.append(
            row(
                NAME,
                "later runs' learning above bare numba (bests)",
                f"{fmt_s(second['learning_s'] - bare_best['learning_s'])} "
                f"({second['learning_s'] / bare_best['learning_s']:.2f}x)",
            )
        )
    else:
        rows.append(row(NAME, "reference: bare numba", _exit_text(bare_best), status="error"))
    rows.extend(_warmup_rows(warm, first, bare_best, cache))
    return {"figures": figures, "rows": rows}
