"""One full ``fit`` on 90 % of the default data set, and a full 10-fold cross-validation.

* ``fit``: the default simulated set (460 episodes, seed 0), split 90 / 10
  with :func:`mtshapelets.evaluation.train_test_split` (seed 0, 414 training
  episodes), paper parameters (the detector's defaults: ``sl_max=50``,
  ``n_lengths=3``, ``d_max=0.5``, ``w_ext=25``, ``pruning="both"``,
  ``sigma_min`` estimated).  It runs in a fresh interpreter: load, JIT
  warm-up with a small fit of the same parameters, then the timed fit; the
  child reports its peak RSS, and an idle child (package imported, nothing
  done) gives the baseline that is subtracted.
* ``cv``: :func:`mtshapelets.evaluation.cross_validate` with 10 folds (seed
  0), after a JIT warm-up, in its own child: total wall time, fit times per
  fold, average precision and recall.
* ``fit6d``: the same 90 % fit on the 6-D simulated wrench
  (``simulate_wiping(460, seed=0, dims=6)``, 63 dimension subsets) and on
  the default 3-D set, in one fresh process: the 6-D data loaded, warmed
  up and fitted first (the peak RSS read after it is the 6-D fit's), then
  the same for the 3-D set, then the two interleaved (best of each, up to
  5 rounds within the budget); the 6-D / 3-D ratio of the best times is the
  figure to compare across machines.
* ``profile_fit``: cProfile of one fit, top functions by cumulative time
  (``python -m benchmarks.run --only fit --profile``).

Acceptance (issue 4): fit <= 1.5 s after warm-up, peak RSS of a fit
<= 300 MB, 10-fold cross-validation <= 20 s.  Issue 13: the 6-D fit <= 3 s
and <= 300 MB on a quiet 2-core machine, the 3-D fit beside it not slower.
"""

from __future__ import annotations

import time
from typing import Any

from benchmarks._common import (
    DEFAULT_MEM_LIMIT_MB,
    DEFAULT_TIMEOUT_S,
    PAPER_PARAMS,
    DataRef,
    fmt_num,
    fmt_s,
    learning_params,
    log,
    maxrss_mb,
    row,
    run_isolated,
    warm_up_fit,
)

TARGET_FIT_S = 1.5

#: timed fits after the warm-up (while they stay within the budget); the best
#: counts: other load only ever adds time, and on this shared 2-core machine
#: it comes and goes within seconds
MAX_REPEAT = 5
TARGET_CV_S = 20.0
TARGET_CV_TUNE_S = 600.0  # issue 12: evaluate --tune under 10 minutes on 2 cores
TARGET_FIT6D_S = 3.0
TARGET_RSS_MB = 300.0

#: the learners timed with their own defaults beside the paper-parameter fit (issue 12)
LEARNERS: dict[str, dict[str, Any]] = {"default": {}, "paper": {"method": "paper"}}
LEARNER_TEXT = {
    "default": "the default learner with its own defaults (d_max 0.3)",
    "paper": 'method="paper" with its own defaults (d_max 0.5)',
}
#: issue 12: the default learner <= 2 s, the paper's method no slower than before (0.65 s)
LEARNER_TARGETS_S = {"default": 2.0, "paper": 0.65}

#: What the paper / its released code took (issue 4 and Table IIb).
PAPER_FIT = "27.7 s, 1,982 cand.; released code here: 35-60 s, 860 MB"
PAPER_CV = "released code here: 6.5 min"


def _split(ds: Any, fraction: float, seed: int, min_class_episodes: int) -> tuple[Any, Any]:
    from mtshapelets.evaluation import train_test_split

    return train_test_split(ds, fraction, seed, min_class_episodes=min_class_episodes)


def fit_case(
    data: dict[str, Any],
    params: dict[str, Any],
    train_fraction: float = 0.9,
    seed: int = 0,
    min_class_episodes: int = 3,
    repeat_budget_s: float = 10.0,
    max_repeat: int = 3,
    learners: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Child target: load, warm up, time the fit (repeated while cheap), report RSS.

    ``learners``: further parameter sets (by name) timed after it in the same
    process, each warmed up and fitted up to ``max_repeat`` times.
    """
    from mtshapelets.detector import ShapeletEventDetector

    rss_imported = maxrss_mb()
    ds = DataRef(**data).load()
    train, _ = _split(ds, train_fraction, seed, min_class_episodes)
    warm = warm_up_fit(train, params)
    rss_before = maxrss_mb()
    times = []
    det = None
    while True:
        det = ShapeletEventDetector(**params)
        t0 = time.perf_counter()
        det.fit(train.series, train.labels)
        times.append(time.perf_counter() - t0)
        if len(times) == 1:
            rss_after = maxrss_mb()  # the peak of the first fit (later ones reuse memory)
        if len(times) >= max_repeat or sum(times) + times[-1] > repeat_budget_s:
            break
    learned = _time_learners(train, learners or {}, max_repeat, repeat_budget_s)
    return {
        "n_train": len(train),
        "fit_s": min(times),
        "fit_times_s": times,
        "warmup_s": warm,
        "n_candidates": int(det.n_candidates_),
        "n_windows": int(det.n_windows_),
        "sigma_min": float(det.sigma_min_),
        "classes": list(det.classes_),
        "rss_imported_mb": rss_imported,
        "rss_before_fit_mb": rss_before,
        "rss_peak_mb": rss_after,
        "learners": learned,
    }


def _time_learners(
    train: Any, learners: dict[str, dict[str, Any]], max_repeat: int, budget_s: float
) -> dict[str, dict[str, Any]]:
    """Warm up and time each parameter set of ``learners`` on ``train`` (best of a few)."""
    learned = {}
    for name, params in learners.items():
        warm_up_fit(train, params)
        ts: list[float] = []
        while len(ts) < max_repeat and sum(ts) + (ts[-1] if ts else 0.0) <= budget_s:
            t, fitted = _fit_once(train, params)
            ts.append(t)
        learned[name] = {
            "fit_s": min(ts),
            "fit_times_s": ts,
            "n_candidates": int(fitted.n_candidates_),
        }
    return learned


def _learner_rows(
    bench: str,
    learned: dict[str, Any],
    check: bool | None,
    lead: str,
    targets: dict[str, float] | None = None,
) -> list:
    """One row of ``bench`` per timed learner (:data:`LEARNERS`), ``lead`` before its name.

    ``targets``: seconds per learner, checked (none: the rows only inform).
    """
    rows = []
    for name, got in learned.items():
        target = (targets or {}).get(name)
        rows.append(
            row(
                bench,
                f"{lead}{LEARNER_TEXT[name]}",
                f"{fmt_s(got['fit_s'])} (best of {len(got['fit_times_s'])}), "
                f"{got['n_candidates']:,} candidates",
                "" if target is None else f"<= {target:g} s",
                ok=None if target is None else check and got["fit_s"] <= target,
            )
        )
    return rows


def _fit_once(train: Any, params: dict[str, Any]) -> tuple[float, Any]:
    from mtshapelets.detector import ShapeletEventDetector

    det = ShapeletEventDetector(**params)
    t0 = time.perf_counter()
    det.fit(train.series, train.labels)
    return time.perf_counter() - t0, det


def fit6d_case(
    data3: dict[str, Any],
    data6: dict[str, Any],
    params: dict[str, Any],
    min_class_episodes: int = 3,
    repeat_budget_s: float = 30.0,
    max_repeat: int = 5,
    learners: dict[str, dict[str, Any]] | None = None,
) -> dict[str, Any]:
    """Child target: the 3-D and the 6-D 90 % fit in one process, interleaved.

    ``learners``: parameter sets timed on the 6-D data afterwards (best of 3).
    """
    rss_imported = maxrss_mb()
    train6, _ = _split(DataRef(**data6).load(), 0.9, 0, min_class_episodes)
    warm6 = warm_up_fit(train6, params)
    t6, det6 = _fit_once(train6, params)
    rss6 = maxrss_mb()  # the 6-D fit's peak: nothing 3-D is loaded yet
    train3, _ = _split(DataRef(**data3).load(), 0.9, 0, min_class_episodes)
    warm3 = warm_up_fit(train3, params)
    t3, det3 = _fit_once(train3, params)
    rss_both = maxrss_mb()
    times3, times6 = [t3], [t6]
    while len(times6) < max_repeat and sum(times3) + sum(times6) + t3 + t6 <= repeat_budget_s:
        times6.append(_fit_once(train6, params)[0])
        times3.append(_fit_once(train3, params)[0])
    learned = _time_learners(train6, learners or {}, 3, repeat_budget_s)
    return {
        "n_train": [len(train3), len(train6)],
        "n_dims": [train3.series[0].shape[1], train6.series[0].shape[1]],
        "fit3_s": min(times3),
        "fit6_s": min(times6),
        "fit3_times_s": times3,
        "fit6_times_s": times6,
        "ratio_6d_3d": min(times6) / min(times3),
        "warmup_s": [warm3, warm6],
        "n_candidates": [int(det3.n_candidates_), int(det6.n_candidates_)],
        "rss_imported_mb": rss_imported,
        "rss_peak_mb": rss6,
        "rss_peak_both_mb": rss_both,
        "learners6": learned,
    }


def cv_case(
    data: dict[str, Any], params: dict[str, Any], folds: int = 10, seed: int = 0
) -> dict[str, Any]:
    """Child target: warm up, then time a full k-fold cross-validation."""
    from mtshapelets.evaluation import cross_validate

    ds = DataRef(**data).load()
    warm = warm_up_fit(ds, {k: v for k, v in params.items() if k != "tune"})  # same kernels
    t0 = time.perf_counter()
    cv = cross_validate(ds, params, folds=folds, seed=seed, progress=lambda m: log(f"cv: {m}"))
    wall = time.perf_counter() - t0
    doc = cv.to_json_dict()
    return {
        "wall_s": wall,
        "warmup_s": warm,
        "folds": folds,
        "fit_seconds": doc["fit_seconds"],
        "fit_total_s": float(sum(doc["fit_seconds"])),
        "candidates": doc["candidates"],
        "average": doc["average"],
        "classes": {
            c: {k: m[k] for k in ("events", "tp", "fp", "fn", "precision", "recall")}
            for c, m in doc["classes"].items()
        },
        "sigma_min": [f.sigma_min for f in cv.folds],
        "tuned": doc.get("tuned"),
    }


def profile_fit(data: DataRef, params: dict[str, Any] | None = None, top: int = 30) -> str:
    """cProfile of one 90 % fit (after warm-up), top ``top`` functions by cumulative time."""
    import cProfile
    import io
    import pstats

    from mtshapelets.detector import ShapeletEventDetector

    params = dict(PAPER_PARAMS if params is None else params)
    ds = data.load()
    train, _ = _split(ds, 0.9, 0, 3 if data.source == "simulated" else 1)
    warm_up_fit(train, params)
    det = ShapeletEventDetector(**params)
    prof = cProfile.Profile()
    prof.runcall(det.fit, train.series, train.labels)
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(top)
    return out.getvalue()


def _tag(data: DataRef) -> str:
    return "" if data.source == "simulated" else f" [{data.source} data]"


def run_fit(
    quick: bool,
    data: DataRef,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    **_: Any,
) -> dict[str, Any]:
    """The ``fit`` benchmark: wall time, candidates, peak RSS of one 90 % fit."""
    params = learning_params(quick)
    mce = 3 if data.source == "simulated" else 1
    idle = run_isolated("benchmarks._common:idle_baseline", timeout=120, label="fit: idle")
    log(
        f"fit: one {'quick ' if quick else ''}90 % fit in a fresh process (limit {timeout:.0f} s)"
        if timeout
        else "fit: one 90 % fit in a fresh process"
    )
    res = run_isolated(
        "benchmarks.bench_fit:fit_case",
        (data.to_dict(), params),
        {
            "min_class_episodes": mce,
            "repeat_budget_s": 1.0 if quick else 10.0,
            "max_repeat": 2 if quick else MAX_REPEAT,
            "learners": {} if quick else LEARNERS,
        },
        timeout=timeout,
        mem_limit_mb=mem_limit_mb,
        label="fit",
    )
    idle_mb = idle.value["peak_rss_mb"] if idle.ok else float("nan")
    tag = _tag(data)
    figures: dict[str, Any] = {
        "data": data.to_dict(),
        "params": params,
        "status": res.status,
        "idle_rss_mb": idle_mb,
        "child_wall_s": res.wall_s,
    }
    if not res.ok:
        figures["error"] = res.error or res.describe()
        return {
            "figures": figures,
            "rows": [
                row(
                    "fit",
                    f"one 90 % fit, both prunings{tag}",
                    res.describe(),
                    f"<= {TARGET_FIT_S:g} s",
                    status=res.status,
                    paper=PAPER_FIT,
                )
            ],
        }
    v = res.value
    figures.update(v)
    peak = v["rss_peak_mb"]
    figures["rss_fit_minus_idle_mb"] = peak - idle_mb
    check = None if quick else True
    rows = [
        row(
            "fit",
            f"one 90 % fit ({v['n_train']} episodes), both prunings{tag}",
            f"{fmt_s(v['fit_s'])} (best of {len(v['fit_times_s'])})",
            f"<= {TARGET_FIT_S:g} s",
            ok=check and v["fit_s"] <= TARGET_FIT_S,
            paper=PAPER_FIT,
        ),
        row("fit", "  each timed fit", " / ".join(fmt_s(t) for t in v["fit_times_s"])),
        row(
            "fit",
            "candidates reaching Alg. 2",
            f"{v['n_candidates']:,} of {v['n_windows']:,} windows "
            f"({100 * v['n_candidates'] / max(v['n_windows'], 1):.3g} %)",
            paper="1,982 (.0342 %)",
        ),
        row("fit", "JIT warm-up (small fit, same parameters)", fmt_s(v["warmup_s"])),
        row(
            "fit",
            "peak RSS of the fitting process",
            f"{peak:.0f} MB",
            f"<= {TARGET_RSS_MB:g} MB",
            ok=check and peak <= TARGET_RSS_MB,
            paper="released code: 860 MB",
        ),
        row("fit", "  of which idle interpreter + package", f"{idle_mb:.0f} MB"),
        row("fit", "  fit alone (peak - idle)", f"{peak - idle_mb:.0f} MB"),
    ]
    rows += _learner_rows("fit", v.get("learners", {}), check, "one 90 % fit, ", LEARNER_TARGETS_S)
    return {"figures": figures, "rows": rows}


def run_fit6d(
    quick: bool,
    data: DataRef,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    **_: Any,
) -> dict[str, Any]:
    """The ``fit6d`` benchmark: the 6-D and the 3-D 90 % fit in one process."""
    from benchmarks._common import dataset_file

    params = learning_params(quick)
    mce = 3 if data.source == "simulated" else 1
    data6 = dataset_file(quick, data.n_episodes, data.seed, dims=6)
    log("fit6d: the 3-D and the 6-D 90 % fit in one fresh process")
    res = run_isolated(
        "benchmarks.bench_fit:fit6d_case",
        (data.to_dict(), data6.to_dict(), params),
        {
            "min_class_episodes": mce,
            "repeat_budget_s": 2.0 if quick else 30.0,
            "max_repeat": 2 if quick else MAX_REPEAT,
            "learners": {} if quick else {"default": LEARNERS["default"]},
        },
        timeout=timeout,
        mem_limit_mb=mem_limit_mb,
        label="fit6d",
    )
    tag = _tag(data)
    figures: dict[str, Any] = {
        "data": data.to_dict(),
        "data6": data6.to_dict(),
        "params": params,
        "status": res.status,
    }
    what = f"one 90 % fit, 6-D wrench (63 subsets){tag}"
    if not res.ok:
        figures["error"] = res.error or res.describe()
        return {
            "figures": figures,
            "rows": [
                row("fit6d", what, res.describe(), f"<= {TARGET_FIT6D_S:g} s", status=res.status)
            ],
        }
    v = res.value
    figures.update(v)
    check = None if quick else True
    rows = [
        row(
            "fit6d",
            f"{what}, {v['n_train'][1]} episodes",
            f"{fmt_s(v['fit6_s'])} (best of {len(v['fit6_times_s'])})",
            f"<= {TARGET_FIT6D_S:g} s",
            ok=check and v["fit6_s"] <= TARGET_FIT6D_S,
        ),
        row(
            "fit6d",
            "  the 3-D fit in the same process",
            f"{fmt_s(v['fit3_s'])} (best of {len(v['fit3_times_s'])})",
        ),
        row("fit6d", "  6-D / 3-D (best times, same process)", f"{v['ratio_6d_3d']:.2f}"),
        row(
            "fit6d",
            "  each timed fit, 6-D | 3-D",
            " / ".join(fmt_s(t) for t in v["fit6_times_s"])
            + " | "
            + " / ".join(fmt_s(t) for t in v["fit3_times_s"]),
        ),
        row(
            "fit6d",
            "  candidates reaching Alg. 2, 6-D | 3-D",
            f"{v['n_candidates'][1]:,} | {v['n_candidates'][0]:,}",
        ),
        row(
            "fit6d",
            "peak RSS of the 6-D fit (process with the 6-D data only)",
            f"{v['rss_peak_mb']:.0f} MB",
            f"<= {TARGET_RSS_MB:g} MB",
            ok=check and v["rss_peak_mb"] <= TARGET_RSS_MB,
        ),
        row("fit6d", "  with the 3-D data and fit added", f"{v['rss_peak_both_mb']:.0f} MB"),
    ]
    if v.get("learners6"):
        rows.append(row("fit6d", "the 6-D fit with a learner's own defaults:", ""))
        rows += _learner_rows("fit6d", v["learners6"], check, "  ")
    return {"figures": figures, "rows": rows}


def _isolated_cv(
    data: DataRef,
    params: dict[str, Any],
    folds: int,
    timeout: float | None,
    mem_limit_mb: float | None,
    label: str,
) -> tuple[Any, dict[str, Any]]:
    """Run ``cv_case`` in a fresh process; return its result and the benchmark's figures."""
    res = run_isolated(
        "benchmarks.bench_fit:cv_case",
        (data.to_dict(), params),
        {"folds": folds},
        timeout=timeout,
        mem_limit_mb=mem_limit_mb,
        label=label,
    )
    figures: dict[str, Any] = {
        "data": data.to_dict(),
        "params": params,
        "status": res.status,
        "folds": folds,
        "peak_rss_mb": res.peak_rss_mb,
    }
    return res, figures


def run_cv(
    quick: bool,
    data: DataRef,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    **_: Any,
) -> dict[str, Any]:
    """The ``cv`` benchmark: a full k-fold cross-validation (10; 3 with ``quick``)."""
    params = learning_params(quick)
    folds = 3 if quick else 10
    log(
        f"cv: {folds}-fold cross-validation in a fresh process"
        + (f" (limit {timeout:.0f} s)" if timeout else "")
    )
    res, figures = _isolated_cv(data, params, folds, timeout, mem_limit_mb, "cv")
    what = f"{folds}-fold cross-validation{_tag(data)}"
    if not res.ok:
        figures["error"] = res.error or res.describe()
        return {
            "figures": figures,
            "rows": [
                row(
                    "cv",
                    what,
                    res.describe(),
                    f"<= {TARGET_CV_S:g} s",
                    status=res.status,
                    paper=PAPER_CV,
                )
            ],
        }
    v = res.value
    figures.update(v)
    avg = v["average"]
    fits = v["fit_seconds"]
    rows = [
        row(
            "cv",
            f"{what}: wall time",
            fmt_s(v["wall_s"]),
            f"<= {TARGET_CV_S:g} s",
            ok=None if quick else v["wall_s"] <= TARGET_CV_S,
            paper=PAPER_CV,
        ),
        row(
            "cv",
            "  of which fit",
            f"{fmt_s(v['fit_total_s'])} ({fmt_s(min(fits))} - {fmt_s(max(fits))} per fold)",
        ),
        row("cv", "candidates per fold (mean)", f"{v['candidates']:,.0f}"),
        row(
            "cv",
            "avg precision / recall",
            f"{fmt_num(avg['precision'])} / {fmt_num(avg['recall'])}",
            paper="real data: 0.975 / 0.993",
        ),
        row("cv", "peak RSS of the process", f"{res.peak_rss_mb:.0f} MB"),
    ]
    return {"figures": figures, "rows": rows}


def run_cv_tune(
    quick: bool,
    data: DataRef,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    **_: Any,
) -> dict[str, Any]:
    """The ``cv-tune`` benchmark: ``evaluate --tune`` (the ``auto`` grid), nested 10-fold."""
    params = {**learning_params(quick), "tune": "auto"}
    folds = 3 if quick else 10
    log(f"cv-tune: nested {folds}-fold cross-validation with tune='auto' in a fresh process")
    res, figures = _isolated_cv(data, params, folds, timeout, mem_limit_mb, "cv-tune")
    what = f"{folds}-fold evaluate --tune{_tag(data)}"
    target = f"<= {TARGET_CV_TUNE_S:g} s"
    if not res.ok:
        figures["error"] = res.error or res.describe()
        return {
            "figures": figures,
            "rows": [row("cv-tune", what, res.describe(), target, status=res.status)],
        }
    v = res.value
    figures.update(v)
    avg = v["average"]
    chosen = sorted({" ".join(f"{k}={x}" for k, x in t.items()) for t in v["tuned"] or []})
    rows = [
        row(
            "cv-tune",
            f"{what}: wall time",
            fmt_s(v["wall_s"]),
            target,
            ok=None if quick else v["wall_s"] <= TARGET_CV_TUNE_S,
        ),
        row(
            "cv-tune",
            "avg precision / recall (nested)",
            f"{fmt_num(avg['precision'])} / {fmt_num(avg['recall'])}",
        ),
        row("cv-tune", "grid points chosen by the folds", "; ".join(chosen)),
    ]
    return {"figures": figures, "rows": rows}


def run(quick: bool = False, data: DataRef | None = None, **kw: Any) -> dict[str, Any]:
    """Both benchmarks of this module (``fit`` then ``cv``)."""
    from benchmarks._common import dataset_file

    data = data or dataset_file(quick)
    fit = run_fit(quick, data, **kw)
    cv = run_cv(quick, data, **kw)
    return {
        "figures": {"fit": fit["figures"], "cv": cv["figures"]},
        "rows": fit["rows"] + cv["rows"],
    }
