"""Run the benchmark suite: ``python -m benchmarks.run [--full] [--quick] [--only NAME ...]``.

Prints one table (stdout; progress on stderr) and writes
``benchmarks/results.json`` (machine, versions, date and every figure).

Benchmarks (``--only`` names):

* ``bmd`` -- ``bmd_matrix`` vs the paper's cdist reference, ratio in one run;
* ``fit`` -- one 90 % fit of the default simulated set: time, candidates, RSS;
* ``fit6d`` -- the 90 % fit of the 6-D simulated wrench beside the 3-D one,
  one process: both times, their ratio, peak RSS;
* ``scenarios`` -- paper mode and the default learner on BasicMotions, the
  hard and the 6-D scenario: seconds, candidates, their ratio (issue 22);
* ``load`` -- the fit with two busy processes on the machine, default threads
  against ``n_jobs=1`` under the same load (issue 22);
* ``cv`` -- a full 10-fold cross-validation: wall time, precision, recall;
* ``cv-tune`` -- ``evaluate --tune`` (the ``auto`` grid): nested 10-fold, wall
  time (issue 12: under 10 minutes on 2 cores), precision, recall, choices;
* ``table2`` -- Table II, four prunings x 10 % / 90 % training (the
  no-pruning 90 % row only with ``--full``);
* ``startup`` -- second ``mtshapelets fit`` starts learning from the numba cache;
* ``streaming`` -- online detection (``benchmarks/bench_streaming.py``), if present;
* ``ros2`` -- the ROS 2 node live over DDS (``benchmarks/bench_ros2.py``): added
  latency, the highest input rate it keeps up with (skipped without cyclonedds).

``--quick`` uses tiny sizes (seconds; the smoke test runs it) and writes to a
temporary file unless ``--output`` is given, so it never replaces real figures.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import json
import sys
import time
import traceback
from pathlib import Path
from typing import Any

from benchmarks import _common
from benchmarks._common import format_table, log, row

NAMES = (
    "bmd",
    "fit",
    "fit6d",
    "scenarios",
    "load",
    "cv",
    "cv-tune",
    "table2",
    "startup",
    "streaming",
    "ros2",
)
NEEDS_DATA = frozenset({"fit", "fit6d", "cv", "cv-tune", "table2"})


def _streaming_rows(result: dict[str, Any]) -> list[dict[str, str]]:
    """Rows of ``bench_streaming.run`` (its own row format) in the common format."""
    out = []
    for r in result.get("rows", []):
        if isinstance(r, dict) and "benchmark" in r:
            out.append({c: str(r.get(c, "")) for c in _common.TABLE_COLUMNS})
            continue
        if isinstance(r, dict):
            measure = str(r.get("measure", r.get("measurement", "")))
            value = " ".join(str(r[k]) for k in ("value", "unit") if r.get(k) not in (None, ""))
            out.append(
                row(
                    "streaming",
                    measure,
                    value,
                    str(r.get("target", "")),
                    status=str(r.get("status", "")) or None,
                )
            )
        else:  # a sequence: measurement, value, [target]
            cells = [str(c) for c in r]
            out.append(row("streaming", *cells[:3]))
    return out


def _run_streaming(quick: bool, **_: Any) -> dict[str, Any]:
    if importlib.util.find_spec("benchmarks.bench_streaming") is None:
        return {
            "figures": {"status": "absent"},
            "rows": [
                row("streaming", "benchmarks/bench_streaming.py", "not present", status="skipped")
            ],
        }
    mod = importlib.import_module("benchmarks.bench_streaming")
    result = mod.run(quick)
    figures = result.get("figures", {k: v for k, v in result.items() if k != "rows"})
    return {"figures": figures, "rows": _streaming_rows(result)}


def _run_ros2(quick: bool, **_: Any) -> dict[str, Any]:
    from benchmarks.bench_ros2 import run

    result = run(quick)
    return {"figures": result["figures"], "rows": result["rows"]}


def _runner(name: str) -> Any:
    if name == "bmd":
        from benchmarks.bench_bmd import run
    elif name == "fit":
        from benchmarks.bench_fit import run_fit as run
    elif name == "fit6d":
        from benchmarks.bench_fit import run_fit6d as run
    elif name == "scenarios":
        from benchmarks.bench_users import run_scenarios as run
    elif name == "load":
        from benchmarks.bench_users import run_load as run
    elif name == "cv":
        from benchmarks.bench_fit import run_cv as run
    elif name == "cv-tune":
        from benchmarks.bench_fit import run_cv_tune as run
    elif name == "table2":
        from benchmarks.bench_table2 import run
    elif name == "startup":
        from benchmarks.bench_startup import run
    elif name == "ros2":
        run = _run_ros2
    else:
        run = _run_streaming
    return run


def _compare_cv(previous: dict[str, Any] | None, cv: dict[str, Any]) -> dict[str, str] | None:
    """A row saying whether CV precision/recall moved since the last results.json."""
    if not previous or "average" not in cv:
        return None
    old = previous.get("benchmarks", {}).get("cv", {})
    if (
        "average" not in old
        or old.get("data", {}).get("key") != cv.get("data", {}).get("key")
        or old.get("params") != cv.get("params")
        or old.get("folds") != cv.get("folds")
    ):
        return None
    changed = []
    for c, m in cv["classes"].items():
        o = old.get("classes", {}).get(c)
        if o is None or any(o.get(k) != m.get(k) for k in ("tp", "fp", "fn")):
            changed.append(c)
    changed += [c for c in old.get("classes", {}) if c not in cv["classes"]]
    was = old["average"]
    if not changed:
        return row(
            "cv",
            f"precision/recall vs previous run ({old.get('date', '?')})",
            "unchanged (every class's TP/FP/FN equal)",
            ok=True,
        )
    return row(
        "cv",
        f"precision/recall vs previous run ({old.get('date', '?')})",
        f"CHANGED in {', '.join(sorted(changed))}; was "
        f"{_common.fmt_num(was.get('precision'))} / {_common.fmt_num(was.get('recall'))}",
        status="changed",
    )


def _table2_row(text: str) -> tuple[float, str]:
    """Parse ``F:PRUNING`` (``0.9:extrema``) for ``--rows``."""
    from benchmarks.bench_table2 import FRACTIONS, PAPER_ORDER

    f, _, p = text.partition(":")
    try:
        frac = float(f)
    except ValueError:
        frac = float("nan")
    if frac not in FRACTIONS or p not in PAPER_ORDER:
        raise argparse.ArgumentTypeError(
            f"expected FRACTION:PRUNING with FRACTION in {FRACTIONS} and PRUNING in "
            f"{PAPER_ORDER}, got {text!r}"
        )
    return frac, p


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m benchmarks.run", description=__doc__.splitlines()[0]
    )
    parser.add_argument(
        "--full",
        action="store_true",
        help="also the no-pruning 90 %% row of Table II (millions of candidates)",
    )
    parser.add_argument(
        "--quick",
        action="store_true",
        help="tiny sizes: checks the harness in seconds, figures mean nothing",
    )
    parser.add_argument(
        "--only",
        nargs="+",
        choices=NAMES,
        metavar="NAME",
        help=f"run only these benchmarks ({', '.join(NAMES)})",
    )
    parser.add_argument(
        "--profile",
        action="store_true",
        help="print a cProfile of one 90 %% fit (top cumulative functions)",
    )
    parser.add_argument(
        "--row-timeout",
        type=float,
        default=_common.DEFAULT_TIMEOUT_S,
        metavar="S",
        help="wall-clock limit of each isolated case "
        "(fit, cv, each Table II row), default %(default)g s",
    )
    parser.add_argument(
        "--mem-limit-mb",
        type=float,
        default=_common.DEFAULT_MEM_LIMIT_MB,
        metavar="MB",
        help="kill an isolated case whose RSS passes this, default %(default)g MB",
    )
    parser.add_argument(
        "--rows",
        nargs="+",
        metavar="F:PRUNING",
        type=_table2_row,
        help="Table II: run only these rows, e.g. 0.9:extrema 0.1:none "
        "(a listed 90 %% no-pruning row runs without --full)",
    )
    parser.add_argument(
        "--output",
        metavar="PATH",
        help="results file (default benchmarks/results.json; with --quick a temporary file)",
    )
    parser.add_argument(
        "--no-cache",
        action="store_true",
        help="regenerate the simulated data set instead of reusing the cached one",
    )
    args = parser.parse_args(argv)

    names = list(args.only) if args.only else list(NAMES)
    if args.output:
        out_path = Path(args.output)
    elif args.quick:
        out_path = _common.cache_dir() / "results-quick.json"
    else:
        out_path = _common.RESULTS_PATH
    previous = None
    if out_path.exists():
        try:
            previous = json.loads(out_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            previous = None

    t_start = time.perf_counter()
    machine = _common.machine_info()
    log(
        f"{machine['cpu']}, {machine['usable_cores']} cores, numba threads "
        f"{machine['numba_threads']}, load {machine['load_average']}"
    )
    data = None
    if NEEDS_DATA & set(names) or args.profile:
        data = _common.dataset_file(args.quick, use_cache=not args.no_cache)
        log(f"data: {data.source} {data.n_episodes} episodes ({data.path})")

    kw = {
        "data": data,
        "full": args.full,
        "timeout": args.row_timeout,
        "mem_limit_mb": args.mem_limit_mb,
        "only_rows": args.rows,
    }
    rows: list[dict[str, str]] = []
    figures: dict[str, Any] = {}
    for name in names:
        log(f"== {name}")
        t0 = time.perf_counter()
        try:
            result = _runner(name)(args.quick, **kw)
        except Exception as exc:  # one broken benchmark must not lose the others
            log(f"{name} failed:\n{traceback.format_exc()}")
            result = {
                "figures": {"status": "error", "error": f"{type(exc).__name__}: {exc}"},
                "rows": [
                    row(
                        name,
                        "benchmark",
                        f"error: {type(exc).__name__}: {exc}"[:140],
                        status="error",
                    )
                ],
            }
        result["figures"]["elapsed_s"] = time.perf_counter() - t0
        figures[name] = result["figures"]
        rows.extend(result["rows"])
        if name == "cv":
            figures[name]["date"] = machine["date"]
            cmp_row = _compare_cv(previous, figures[name])
            if cmp_row is not None:
                rows.append(cmp_row)

    if args.profile and data is not None:
        from benchmarks.bench_fit import profile_fit

        log("profiling one 90 % fit")
        print(profile_fit(data, _common.learning_params(args.quick)))

    end = _common.machine_info()
    machine["load_average_end"] = end["load_average"]
    machine["threading_layer"] = end["threading_layer"]  # known once a kernel ran
    doc = {
        "machine": machine,
        "args": {
            "full": args.full,
            "quick": args.quick,
            "only": names,
            "rows": args.rows,
            "row_timeout_s": args.row_timeout,
            "mem_limit_mb": args.mem_limit_mb,
        },
        "data": None if data is None else data.to_dict(),
        "elapsed_s": time.perf_counter() - t_start,
        "rows": rows,
        "benchmarks": figures,
    }
    _common.write_json(out_path, doc)
    print(format_table(rows))
    load = machine["load_average"]
    print(
        f"\n{machine['cpu']}, {machine['usable_cores']} cores, numba "
        f"{machine['numba']} ({machine['numba_threads']} threads), numpy {machine['numpy']}; "
        f"load {load[0]:.1f} -> {machine['load_average_end'][0]:.1f}; "
        f"{doc['elapsed_s']:.0f} s in all; wrote {out_path}"
        if load
        else f"wrote {out_path}"
    )
    # a missed target is a measurement, not a failure of the suite: exit 1 only
    # when a benchmark could not run at all
    return 1 if any(r["status"] == "error" for r in rows) else 0


if __name__ == "__main__":
    sys.exit(main())
