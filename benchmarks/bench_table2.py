"""Table II of the paper: the four pruning combinations x 10 % and 90 % training.

Every row is one :func:`mtshapelets.evaluation.table2_row` (the builder
the report and the demo use too): a
:func:`~mtshapelets.evaluation.cross_validate` with ``train_fraction`` 0.1
or 0.9 (seed 0, every class in at least 3 training
episodes, as the paper ensured), so all rows of a fraction use the same
training and test episodes.  Parameters are the paper's (the detector's
defaults) with ``pruning`` set per row.  Columns as in the paper: S left
(candidates that reached Alg. 2, and their share of all windows of the
positive episodes, ``det.n_windows_``), runtime (wall time of ``fit``),
average precision and recall on the test part.

Each row runs once, in a fresh interpreter with a wall-clock limit and a
memory cap (:func:`benchmarks._common.run_isolated`), so a slow row reports
``timeout after X s`` instead of hanging.  Rows run cheapest first and are
printed in the paper's order.  The no-pruning 90 % row (millions of
candidates) runs only with ``--full``.

Acceptance (issue 4): the extrema-only 90 % row <= 5 min; the no-pruning
90 % row finishes, with memory bounded.
"""

from __future__ import annotations

from typing import Any

from benchmarks._common import (
    DEFAULT_MEM_LIMIT_MB,
    DEFAULT_TIMEOUT_S,
    DataRef,
    fmt_num,
    fmt_s,
    learning_params,
    log,
    row,
    run_isolated,
    warm_up_fit,
)

NAME = "table2"
FRACTIONS = (0.1, 0.9)
#: printed in the paper's order (none, extrema only, cluster only, both) ...
PAPER_ORDER = ("none", "extrema", "cluster", "both")
#: ... and run cheapest first, so a time limit hits the expensive rows
RUN_ORDER = ("both", "cluster", "extrema", "none")

TARGET_EXTREMA_90_S = 300.0

#: Table II of the paper: (S left %, S left, runtime s, avg prec, avg recall).
PAPER: dict[tuple[float, str], tuple[str, str, str, str, str]] = {
    (0.1, "none"): ("100%", "641,361", "736.418", ".932", ".967"),
    (0.1, "extrema"): ("10.9%", "69,895", "90.106", ".926", ".967"),
    (0.1, "cluster"): (".418%", "2,678", "7.624", ".984", ".998"),
    (0.1, "both"): (".264%", "1,695", "3.385", ".988", ".965"),
    (0.9, "none"): ("100%", "5,788,041", "n/a", "n/a", "n/a"),
    (0.9, "extrema"): ("11.1%", "640,171", "4000-5000", "n/a", "n/a"),
    (0.9, "cluster"): (".05%", "2,893", "85.926", ".957", "1.0"),
    (0.9, "both"): (".0342%", "1,982", "27.737", "1.0", ".967"),
}


def row_case(
    data: dict[str, Any],
    pruning: str,
    train_fraction: float,
    seed: int = 0,
    min_class_episodes: int = 3,
    quick: bool = False,
) -> dict[str, Any]:
    """Child target: warm up, then the row of :func:`mtshapelets.evaluation.table2_row`."""
    from mtshapelets.evaluation import table2_row, train_test_split

    ds = DataRef(**data).load()
    params = learning_params(quick)
    train, _ = train_test_split(ds, train_fraction, seed, min_class_episodes=min_class_episodes)
    # warm up on a few training episodes; a small no-pruning fit is still small
    warm = warm_up_fit(train, {**params, "pruning": pruning}, n=12)
    res = table2_row(
        ds,
        params,
        train_fraction,
        pruning,
        full=True,
        seed=seed,
        min_class_episodes=min_class_episodes,
    )
    if res.result is None:
        raise RuntimeError(f"Table II row not run: {res.skipped}")
    fold = res.result.folds[0]
    avg = res.result.average
    return {
        "pruning": pruning,
        "train_fraction": train_fraction,
        "n_train": len(fold.train),
        "n_test": len(fold.test),
        "candidates": int(fold.n_candidates),
        "n_windows": int(res.windows),
        "share": fold.n_candidates / max(int(res.windows), 1),
        "fit_s": fold.fit_seconds,
        "warmup_s": warm,
        "sigma_min": fold.sigma_min,
        "precision": avg["precision"],
        "recall": avg["recall"],
        "delta_time_s": avg["delta_time_s"],
    }


def _cells(key: tuple[float, str], res: Any) -> tuple[str, str]:
    """Value text and status of one row."""
    if res is None:
        return "skipped (runs with --full)", "skipped"
    if not res.ok:
        return res.describe(), res.status
    v = res.value
    text = (
        f"{v['candidates']:,} cand. ({100 * v['share']:.3g} % of {v['n_windows']:,}), "
        f"fit {fmt_s(v['fit_s'])}, prec {fmt_num(v['precision'])}, "
        f"recall {fmt_num(v['recall'])}, RSS {res.peak_rss_mb:.0f} MB"
    )
    return text, ""


def _wanted_rows(only_rows: list[tuple[float, str]] | None, big: bool) -> list[tuple[float, str]]:
    """The rows to run, cheapest first: ``only_rows``, or all but 90 % none unless ``big``."""
    if only_rows is not None:
        return [(f, p) for f in FRACTIONS for p in RUN_ORDER if (f, p) in only_rows]
    return [(f, p) for f in FRACTIONS for p in RUN_ORDER if big or (f, p) != (0.9, "none")]


def run(
    quick: bool = False,
    data: DataRef | None = None,
    *,
    full: bool = False,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    only_rows: list[tuple[float, str]] | None = None,
    **_: Any,
) -> dict[str, Any]:
    """Measure every row once; return ``{"figures": ..., "rows": [...]}``.

    ``only_rows`` limits the run to some ``(fraction, pruning)`` rows (the
    others are reported as skipped); ``full`` adds the no-pruning 90 % row.
    """
    from benchmarks._common import dataset_file

    data = data or dataset_file(quick)
    mce = 3 if data.source == "simulated" else 1
    wanted = _wanted_rows(only_rows, full or quick)
    results: dict[tuple[float, str], Any] = {}
    for i, (f, p) in enumerate(wanted):
        label = f"table2 {f:.0%} train, pruning={p}"
        log(
            f"{label} [{i + 1}/{len(wanted)}]: running"
            + (f", limit {timeout:.0f} s" if timeout else "")
        )
        res = run_isolated(
            "benchmarks.bench_table2:row_case",
            (data.to_dict(), p, f),
            {"min_class_episodes": mce, "quick": quick},
            timeout=timeout,
            mem_limit_mb=mem_limit_mb,
            label=label,
        )
        results[(f, p)] = res
        log(f"{label}: {_cells((f, p), res)[0]} (wall {res.wall_s:.0f} s)")

    tag = "" if data.source == "simulated" else f" [{data.source} data]"
    rows = []
    figures: dict[str, Any] = {"data": data.to_dict(), "params": learning_params(quick), "rows": []}
    for f in FRACTIONS:
        for p in PAPER_ORDER:
            key = (f, p)
            if only_rows is not None and key not in only_rows:
                continue
            res = results.get(key)
            text, status = _cells(key, res)
            target = ""
            ok = None
            if key == (0.9, "extrema"):
                target = f"<= {TARGET_EXTREMA_90_S:g} s"
                if res is not None and res.ok and not quick:
                    ok = res.value["fit_s"] <= TARGET_EXTREMA_90_S
            elif key == (0.9, "none"):
                target = "finishes, bounded memory"
                if res is not None and not quick:
                    ok = res.ok
            ref = PAPER[key]
            paper = f"{ref[1]} ({ref[0]}), {ref[2]} s, {ref[3]}/{ref[4]}"
            rows.append(
                row(
                    NAME,
                    f"{f:.0%} train, {p}{tag}",
                    text,
                    target,
                    ok=ok,
                    paper=paper,
                    status=status or None,
                )
            )
            entry: dict[str, Any] = {
                "train_fraction": f,
                "pruning": p,
                "status": "skipped" if res is None else res.status,
                "paper": dict(
                    zip(
                        ("share", "candidates", "runtime_s", "precision", "recall"),
                        ref,
                        strict=True,
                    )
                ),
            }
            if res is not None:
                entry.update(
                    {"wall_s": res.wall_s, "peak_rss_mb": res.peak_rss_mb, "limits": res.limits}
                )
                if res.ok:
                    entry.update(res.value)
                elif res.error:
                    entry["error"] = res.error
            figures["rows"].append(entry)
    return {"figures": figures, "rows": rows}
