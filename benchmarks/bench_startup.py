"""Start-up of the command line: is numba's compilation cached between runs?

``mtshapelets fit`` runs twice, each in a fresh process, on a small
``db.csv``.  The parent timestamps every progress line of the child's stderr
as it arrives (its own clock, from just before the process is started):

* ``loaded`` -- imports done and the data read (``[t s] loaded N episodes``);
* ``learning`` -- the first ``step 1/..`` line: the first (dimensions,
  length) step of learning finished, so every kernel it needs has been
  compiled or loaded from the cache (on this tiny set the step itself takes
  milliseconds);
* ``total`` -- the process exited.

Both runs share a fresh ``NUMBA_CACHE_DIR``, so the first is a cold start
(compiles and writes the cache) and the second is what a user sees every
time after that.  With ``quick`` the default cache location is used (no cold
compile; the two runs only prove the plumbing).

The reference, measured in the same run with the same interpreter and
environment: a script that imports numpy and numba and calls one cached
``njit(cache=True)`` function (also run twice on a fresh cache; the second
run counts).  That is the least any numba program pays before its first
compiled call: the imports, numba's one-time target set-up and one cache
load.  The row "above bare numba" is the second run's ``learning`` minus
the reference: what this library adds on top.

Acceptance (issue 4): the second run starts learning within 2 s.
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

from benchmarks._common import fmt_s, log, row, synthetic_dataset

NAME = "startup"
TARGET_SECOND_RUN_S = 2.0


def _command() -> list[str]:
    exe = Path(sys.executable).with_name("mtshapelets")
    if exe.exists():
        return [str(exe)]
    return [sys.executable, "-m", "mtshapelets.cli.main"]


def time_cli_run(
    args: list[str], env: dict[str, str], timeout: float = 600.0,
    command: list[str] | None = None,
) -> dict[str, Any]:
    """Run ``mtshapelets ARGS`` (or ``command ARGS``); arrival times of its progress lines."""
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        [*(command or _command()), *args], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
        text=True, env=env, bufsize=1,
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


def time_bare_numba(work: Path, env: dict[str, str]) -> dict[str, Any]:
    """Second run of :data:`_BARE_NUMBA` on its own fresh cache (the first compiles)."""
    script = work / "bare_numba.py"
    script.write_text(_BARE_NUMBA)
    env = dict(env, NUMBA_CACHE_DIR=str(work / "bare-cache"))
    result: dict[str, Any] = {}
    for _ in (1, 2):
        result = time_cli_run([str(script)], env, command=[sys.executable])
    return result


def run(quick: bool = False, **_: Any) -> dict[str, Any]:
    """Two ``mtshapelets fit`` runs in fresh processes; ``{"figures", "rows"}``."""
    from mtshapelets.io.dbcsv import save_db_csv

    work = Path(tempfile.mkdtemp(prefix="mts-bench-startup-"))
    try:
        csv = work / "db.csv"
        save_db_csv(synthetic_dataset(16, seed=1), csv)
        env = dict(os.environ)
        cache = "default location"
        # the kernels are the same whatever the parameters; quick keeps the work tiny
        params = ["--sl-max", "24", "--n-lengths", "2", "--w-ext", "6"] if quick else []
        if not quick:
            env["NUMBA_CACHE_DIR"] = str(work / "numba-cache")
            cache = "fresh NUMBA_CACHE_DIR"
        runs = []
        for i in (1, 2):
            log(f"startup: mtshapelets fit, run {i} ({cache})")
            runs.append(time_cli_run(
                ["fit", str(csv), "-o", str(work / f"model{i}.json"), *params], env))
        cache_files = (
            sum(1 for _ in (work / "numba-cache").rglob("*.nbc"))
            if (work / "numba-cache").exists() else None
        )
        log("startup: bare numba reference (numpy + numba, one cached njit call), 2 runs")
        bare = time_bare_numba(work, dict(os.environ))
    finally:
        shutil.rmtree(work, ignore_errors=True)

    first, second = runs
    ok_runs = all(r["returncode"] == 0 for r in runs)
    figures = {"cache": cache, "first": first, "second": second, "cache_files": cache_files,
               "command": _command(), "bare_numba": bare}
    rows = []
    for name, r in (("first run", first), ("second run", second)):
        if r["returncode"] != 0:
            rows.append(row(NAME, f"mtshapelets fit, {name}",
                            f"exit {r['returncode']}: {' | '.join(r['stderr_tail'])[:100]}",
                            status="error"))
            continue
        target, ok = "", None
        if name == "second run":
            target = f"learning <= {TARGET_SECOND_RUN_S:g} s"
            ok = None if quick or r["learning_s"] is None else (
                r["learning_s"] <= TARGET_SECOND_RUN_S)
        rows.append(row(
            NAME, f"mtshapelets fit, {name} ({cache})",
            f"loaded {fmt_s(r['loaded_s'])}, learning {fmt_s(r['learning_s'])}, "
            f"exit {fmt_s(r['total_s'])}", target, ok=ok))
    if ok_runs and cache_files is not None:
        rows.append(row(NAME, "numba cache files written by run 1", f"{cache_files}"))
    if bare["returncode"] == 0 and bare["learning_s"] is not None:
        rows.append(row(NAME, "reference: bare numba, second run (same run)",
                        f"first cached call {fmt_s(bare['learning_s'])}"))
        if second["returncode"] == 0 and second["learning_s"] is not None:
            rows.append(row(NAME, "second run learning, above bare numba",
                            f"{fmt_s(second['learning_s'] - bare['learning_s'])} "
                            f"({second['learning_s'] / bare['learning_s']:.2f}x)"))
    else:
        rows.append(row(NAME, "reference: bare numba",
                        f"exit {bare['returncode']}: {' | '.join(bare['stderr_tail'])[:100]}",
                        status="error"))
    return {"figures": figures, "rows": rows}
