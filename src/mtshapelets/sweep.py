"""Parameter sweeps (Fig. 6): grid points x cross-validation folds as independent tasks.

Every (parameter setting, fold) pair is one task: fit a fresh detector on the
fold's training episodes, time the fit, score detection on its test episodes
-- exactly what :func:`mtshapelets.evaluation.cross_validate` does for one
fold.  The tasks run through joblib, on local worker processes
(``backend="loky"``) or on a Dask cluster (``backend="dask"``: the scheduler
at ``scheduler``, or a :class:`dask.distributed.LocalCluster` started and
stopped here).  Results are put back in task order, so a sweep gives the same
numbers on every backend and for any number of workers; only the fit times
reflect the load.

Inside a task the detector runs its numba kernels on one thread
(``n_jobs=1``, unless the base parameters say otherwise): the parallelism is
the tasks', and numba's default threading layer must not be entered from two
threads of one process at once (so Dask workers here are processes with one
thread each).

Examples
--------
>>> parse_param("d_max=0.3,0.5")
('d_max', [0.3, 0.5])
>>> grid_points({"d_max": [0.3, 0.5], "sl_max": [40, 50]}, "one-at-a-time")
[{'d_max': 0.3}, {'d_max': 0.5}, {'sl_max': 40}, {'sl_max': 50}]
"""

from __future__ import annotations

import inspect
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtshapelets._params import param
from mtshapelets.evaluation.crossval import CrossValidationResult, FoldResult, _run_fold, _shown
from mtshapelets.evaluation.metrics import check_event_times
from mtshapelets.evaluation.splits import kfold_indices

__all__ = [
    "BACKENDS",
    "DESIGNS",
    "SweepPoint",
    "SweepResult",
    "SweepRunner",
    "grid_points",
    "parse_param",
    "sweep",
]

BACKENDS = ("loky", "dask")
DESIGNS = ("grid", "one-at-a-time")

#: Other spellings of detector parameters (the paper's names among them).
ALIASES: dict[str, str] = {"N_max": "n_lengths", "n_max": "n_lengths", "nmax": "n_lengths"}

#: Parameters that change how fast, not what, a model learns: not sweepable.
_EXECUTION = frozenset({"n_jobs"})


def _detector_defaults() -> dict[str, Any]:
    from mtshapelets.detector import ShapeletEventDetector

    sig = inspect.signature(ShapeletEventDetector.__init__)
    return {n: p.default for n, p in sig.parameters.items() if n != "self"}


def canonical_name(name: str) -> str:
    """Detector parameter behind ``name`` (``d-max``, ``N_max``, ... accepted).

    Examples
    --------
    >>> canonical_name("N_max"), canonical_name("d-max")
    ('n_lengths', 'd_max')
    """
    raw = name.strip()
    key = ALIASES.get(raw, raw.replace("-", "_"))
    key = ALIASES.get(key, key)
    defaults = _detector_defaults()
    if key in _EXECUTION:
        raise ValueError(f"{name!r} changes only the speed of learning; it cannot be swept")
    if key not in defaults:
        valid = ", ".join(sorted(set(defaults) - _EXECUTION))
        raise ValueError(f"unknown parameter {name!r}; parameters that can be swept: {valid}")
    return key


def _convert(name: str, text: str) -> Any:
    """One swept value, parsed as its command-line option is (the parameter table's domain)."""
    t = text.strip()
    if name == "sigma_min" and t.lower() in ("none", "auto", "estimate"):
        return None
    try:
        return param(name).domain.parse(t)
    except ValueError as exc:
        raise ValueError(f"{name}: {exc}") from None


def parse_param(text: str) -> tuple[str, list[Any]]:
    """Parse ``NAME=V1,V2,...`` into the detector parameter and its values.

    Every value is parsed as the parameter's command-line option is (the
    parameter table's domain: ``sl_max`` an integer or seconds, ``d_max`` a
    finite number, ``pruning`` one of its choices, ``count_cap=on,off``);
    ``sigma_min`` also takes ``none`` (estimate it) and ``per-channel`` (one
    robust estimate per channel; a per-channel list cannot be swept).
    Duplicates are refused.

    Examples
    --------
    >>> parse_param("N_max=2,3")
    ('n_lengths', [2, 3])
    >>> parse_param("sigma_min=none,0.4")
    ('sigma_min', [None, 0.4])
    >>> parse_param("w_ext=15,1s")
    ('w_ext', [15, '1s'])
    >>> parse_param("max_shapelets=1,2"), parse_param("count_cap=on,off")
    (('max_shapelets', [1, 2]), ('count_cap', [True, False]))
    """
    name, sep, values = text.partition("=")
    if not sep or not name.strip() or not values.strip():
        raise ValueError(f"expected NAME=V1,V2,... (e.g. d_max=0.3,0.5,0.7), got {text!r}")
    key = canonical_name(name)
    out = [_convert(key, v) for v in values.split(",")]
    if len(set(map(repr, out))) != len(out):
        raise ValueError(f"{key}: duplicate values in {values!r}")
    return key, out


def grid_points(grid: Mapping[str, Sequence[Any]], design: str = "grid") -> list[dict[str, Any]]:
    """List the varied parameters of every point of a sweep.

    ``"grid"``: the Cartesian product, the first parameter varying slowest.
    ``"one-at-a-time"`` (Fig. 6): each parameter's values in turn, the other
    parameters at their base values.

    Examples
    --------
    >>> grid_points({"d_max": [0.3, 0.5], "w_ext": [10, 25]})
    [{'d_max': 0.3, 'w_ext': 10}, {'d_max': 0.3, 'w_ext': 25}, {'d_max': 0.5, 'w_ext': 10}, \
{'d_max': 0.5, 'w_ext': 25}]
    """
    if design not in DESIGNS:
        raise ValueError(f"design must be one of {DESIGNS}, got {design!r}")
    if not grid:
        raise ValueError("the grid is empty: give at least one parameter with values")
    for name, values in grid.items():
        if len(values) == 0:
            raise ValueError(f"parameter {name!r} has no values")
    names = list(grid)
    if design == "grid":
        return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*grid.values())]
    return [{name: v} for name in names for v in grid[name]]


def _json_value(v: Any) -> Any:
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, tuple):
        return list(v)
    return v


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep: the varied parameters and its cross-validation.

    Parameters
    ----------
    varied : dict
        The parameters this point sets (the rest are the base parameters).
    result : CrossValidationResult
        Folds, fit times, candidates and metrics at this point.
    """

    varied: dict[str, Any]
    result: CrossValidationResult

    def to_json_dict(self) -> dict[str, Any]:
        """``{"varied": ..., **result.to_json_dict(), "mean_fit_seconds": ...}``."""
        doc = {"varied": {k: _json_value(v) for k, v in self.varied.items()}}
        doc.update(self.result.to_json_dict())
        doc["mean_fit_seconds"] = self.result.mean_fit_seconds
        return doc


@dataclass(frozen=True)
class SweepResult:
    """All points of a sweep, in grid order.

    Parameters
    ----------
    grid : dict
        Parameter -> values swept.
    design : str
        ``"grid"`` or ``"one-at-a-time"``.
    base_params : dict
        Parameters common to every point.
    split : dict
        ``{"folds": K, "seed": S}``.
    backend : str
        Where the tasks ran (``"loky"`` or ``"dask"``).
    points : tuple of SweepPoint
        One per grid point, in :func:`grid_points` order.
    """

    grid: dict[str, list[Any]]
    design: str
    base_params: dict[str, Any]
    split: dict[str, Any]
    backend: str
    points: tuple[SweepPoint, ...]

    def to_json_dict(self) -> dict[str, Any]:
        """Return the sweep as JSON-ready dict (``points``: §5.1 documents plus ``varied``)."""
        return {
            "grid": {k: [_json_value(v) for v in vs] for k, vs in self.grid.items()},
            "design": self.design,
            "base_params": {k: _json_value(v) for k, v in self.base_params.items()},
            "split": dict(self.split),
            "backend": self.backend,
            "points": [p.to_json_dict() for p in self.points],
        }

    def table(self, fmt: str = "text") -> str:
        """One row per point: varied values, candidates, fit time, average metrics."""
        from mtshapelets.evaluation.tables import format_table

        names = list(self.grid)
        rows = []
        for p in self.points:
            avg = p.result.average
            cells = [_cell(p.varied.get(n, _BASE)) for n in names]
            rows.append(
                [
                    *cells,
                    f"{p.result.candidates:,.0f}",
                    f"{p.result.mean_fit_seconds:.2f}",
                    _num(avg["precision"]),
                    _num(avg["recall"]),
                    _num(avg["delta_time_s"]),
                ]
            )
        header = [*names, "candidates", "fit [s]", "avg prec", "avg recall", "Δ time [s]"]
        align = "r" * len(header)
        return format_table(header, rows, fmt, align=align)


class _BaseMarker:
    def __repr__(self) -> str:
        return "base"


_BASE = _BaseMarker()


def _cell(v: Any) -> str:
    if v is _BASE:
        return "(base)"
    if v is None:
        return "none"
    return f"{v:g}" if isinstance(v, float) else str(v)


def _num(x: float) -> str:
    return "n/a" if x is None or math.isnan(x) else f"{x:.3f}"


def _task(
    task_id: int,
    factory: Callable[..., Any],
    params: dict[str, Any],
    dataset: Any,
    train: np.ndarray,
    test: np.ndarray,
    fold: int,
    n_folds: int,
) -> tuple[int, FoldResult, dict[str, Any]]:
    """One (setting, fold): runs in a worker process (loky or Dask)."""
    fold_result, used = _run_fold(factory, params, dataset, train, test, fold, n_folds)
    return task_id, fold_result, used


def _default_factory() -> Callable[..., Any]:
    from mtshapelets.detector import ShapeletEventDetector

    return ShapeletEventDetector


def _check_params(
    factory: Callable[..., Any], params: Mapping[str, Any], where: str
) -> dict[str, Any]:
    """Validate one setting; return its full parameters (defaults filled in)."""
    det = factory(**params)
    validate = getattr(det, "_validate_params", None)
    if validate is not None:
        try:
            validate()
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    full = det.get_params() if hasattr(det, "get_params") else dict(params)
    return {k: v for k, v in full.items() if k not in _EXECUTION}


@dataclass(frozen=True)
class SweepRunner:
    """Where the tasks of :func:`sweep` run, and which detector they fit.

    Attributes
    ----------
    backend : {"loky", "dask"}, default "loky"
        Local worker processes, or a Dask cluster.
    n_workers : int, optional
        loky: parallel worker processes (default: one per core; 1 runs the
        tasks here, one after another).  dask without ``scheduler``: workers
        of the :class:`~dask.distributed.LocalCluster` (default 2).  Ignored
        with ``scheduler``.
    scheduler : str, optional
        With ``backend="dask"``: address of a running scheduler
        (``tcp://host:8786``).  Without it a ``LocalCluster`` of processes
        with one thread each is started and stopped by :func:`sweep`.
    detector_factory : callable, optional
        Builds a detector from ``**params`` (default
        :class:`~mtshapelets.ShapeletEventDetector`); must be picklable.

    Raises
    ------
    ValueError
        If the backend is unknown, a scheduler is given without
        ``backend="dask"``, or ``n_workers`` is not a positive integer.

    Examples
    --------
    >>> SweepRunner(n_workers=1)
    SweepRunner(backend='loky', n_workers=1, scheduler=None, detector_factory=None)
    """

    backend: str = "loky"
    n_workers: int | None = None
    scheduler: str | None = None
    detector_factory: Callable[..., Any] | None = None

    def __post_init__(self) -> None:
        if self.backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {self.backend!r}")
        if self.scheduler is not None and self.backend != "dask":
            raise ValueError("a scheduler address needs backend='dask'")
        n = self.n_workers
        if n is not None and (isinstance(n, bool) or not isinstance(n, int) or n < 1):
            raise ValueError(f"n_workers must be a positive integer, got {n!r}")


def sweep(
    dataset: Any,
    grid: Mapping[str, Sequence[Any]],
    *,
    base_params: Mapping[str, Any] | None = None,
    design: str = "grid",
    folds: int = 10,
    seed: int = 0,
    progress: Callable[[str], None] | None = None,
    runner: SweepRunner | None = None,
) -> SweepResult:
    """Cross-validate every point of a parameter grid, folds and points as parallel tasks.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times.
    grid : mapping of str to sequence
        Parameter -> values (names as in :class:`~mtshapelets.ShapeletEventDetector`;
        ``N_max`` and dashed spellings accepted).
    base_params : mapping, optional
        Parameters shared by every point (missing ones: the detector's
        defaults).  ``n_jobs`` here sets the numba threads inside each task
        (default 1).
    design : {"grid", "one-at-a-time"}, default "grid"
        Cartesian product, or each parameter varied alone around the base
        (Fig. 6).  Points with identical parameters are computed once.
    folds : int, default 10
        k of the k-fold split (the same split for every point).
    seed : int, default 0
        Seed of the split.
    progress : callable, optional
        Called with one line after each task and each completed point.
    runner : SweepRunner, optional
        Backend, workers, scheduler and detector factory (default: local
        worker processes, one per core, fitting
        :class:`~mtshapelets.ShapeletEventDetector`).

    Returns
    -------
    SweepResult
        One :class:`SweepPoint` per grid point, in :func:`grid_points` order.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> rng = np.random.default_rng(0)
    >>> def episode(i):
    ...     x = rng.normal(0, 0.05, size=(80, 2))
    ...     if i % 2:
    ...         x[30:42, 1] += 5 * np.hanning(12)
    ...     return Episode(x, events={"bump": [36]} if i % 2 else {})
    >>> ds = Dataset([episode(i) for i in range(12)], dim_names=("x", "z"))
    >>> res = sweep(ds, {"w_ext": [3, 5]}, base_params={"sl_max": 12, "n_lengths": 1},
    ...             folds=2, runner=SweepRunner(n_workers=1))
    >>> [(p.varied["w_ext"], p.result.classes["bump"].recall) for p in res.points]
    [(3, 1.0), (5, 1.0)]
    """
    runner = SweepRunner() if runner is None else runner
    backend = runner.backend
    clean_grid: dict[str, list[Any]] = {}
    for name, values in grid.items():
        key = canonical_name(name)
        if key in clean_grid:
            raise ValueError(f"parameter {key!r} is given twice")
        clean_grid[key] = list(values)
    varied = grid_points(clean_grid, design)
    base = dict(base_params or {})
    overlap = sorted(set(base) & set(clean_grid))
    if design == "grid" and overlap:
        raise ValueError(f"{', '.join(overlap)} is both swept and fixed in base_params")
    base.setdefault("n_jobs", 1)
    factory = runner.detector_factory
    if factory is None:
        factory = _default_factory()
    check_event_times(dataset)
    splits = kfold_indices(len(dataset), folds, seed)
    n_folds = len(splits)

    settings: list[dict[str, Any]] = []
    keys: list[str] = []
    point_setting: list[int] = []
    for i, v in enumerate(varied):
        params = {**base, **v}
        full = _check_params(factory, params, f"grid point {i + 1} ({_describe(v)})")
        key = repr(sorted(full.items()))  # equal after defaults: computed once
        if key in keys:
            point_setting.append(keys.index(key))
        else:
            point_setting.append(len(settings))
            settings.append(params)
            keys.append(key)
    tasks = [
        (s * n_folds + f, factory, settings[s], dataset, tr, te, f, n_folds)
        for s in range(len(settings))
        for f, (tr, te) in enumerate(splits)
    ]
    if progress is not None:
        progress(
            f"{len(varied)} grid points ({len(settings)} distinct) x {n_folds} folds = "
            f"{len(tasks)} tasks on {backend}"
        )
    outputs: dict[int, tuple[FoldResult, dict[str, Any]]] = {}
    done = [0] * len(settings)
    for task_id, fold, used in _run_tasks(tasks, runner, dataset):
        outputs[task_id] = (fold, used)
        s, f = divmod(task_id, n_folds)
        done[s] += 1
        if progress is None:
            continue
        what = _describe(_varied_of(settings[s], base))
        ev = fold.evaluation.average
        progress(
            f"task {len(outputs)}/{len(tasks)}: {what} fold {f + 1}/{n_folds}: "
            f"fit {fold.fit_seconds:.2f} s, {fold.n_candidates} candidates, "
            f"avg prec {_num(ev['precision'])} recall {_num(ev['recall'])}"
        )
        if done[s] == n_folds:
            folds_s = [outputs[s * n_folds + k][0] for k in range(n_folds)]
            from mtshapelets.evaluation.metrics import EvaluationResult

            avg = EvaluationResult.sum([x.evaluation for x in folds_s]).average
            progress(
                f"point {what} done ({sum(d == n_folds for d in done)}/{len(settings)}): "
                f"avg prec {_num(avg['precision'])} recall {_num(avg['recall'])}, "
                f"fit {np.mean([x.fit_seconds for x in folds_s]):.2f} s per fold"
            )
    results: list[CrossValidationResult] = []
    for s in range(len(settings)):
        fs = [outputs[s * n_folds + f] for f in range(n_folds)]
        used = fs[0][1]
        clean = {k: _json_value(v) for k, v in used.items() if _shown(k, v)}
        results.append(
            CrossValidationResult(
                params=clean,
                split={"folds": int(n_folds), "seed": int(seed)},
                folds=tuple(f for f, _ in fs),
            )
        )
    points = tuple(
        SweepPoint(varied=dict(v), result=results[point_setting[i]]) for i, v in enumerate(varied)
    )
    base_out = {k: _json_value(v) for k, v in base.items() if k not in _EXECUTION}
    return SweepResult(
        grid=clean_grid,
        design=design,
        base_params=base_out,
        split={"folds": int(n_folds), "seed": int(seed)},
        backend=backend,
        points=points,
    )


def _varied_of(params: Mapping[str, Any], base: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in params.items() if k not in base or base[k] != v} or {"base": ""}


def _describe(varied: Mapping[str, Any]) -> str:
    if list(varied) == ["base"]:
        return "base parameters"
    return ", ".join(f"{k}={_cell(v)}" for k, v in varied.items())


def _run_tasks(tasks: list[tuple[Any, ...]], runner: SweepRunner, dataset: Any):
    """Yield ``(task_id, FoldResult, params)`` as tasks finish (any order)."""
    backend, n_workers, scheduler = runner.backend, runner.n_workers, runner.scheduler
    try:
        from joblib import Parallel, delayed, parallel_config
    except ImportError:  # pragma: no cover - joblib ships with the sweep extra
        raise ImportError("sweeps need joblib: pip install 'mtshapelets[sweep]'") from None
    calls = (delayed(_task)(*t) for t in tasks)
    if backend == "loky":
        n = -1 if n_workers is None else n_workers
        if n == 1:
            for t in tasks:
                yield _task(*t)
            return
        yield from Parallel(
            n_jobs=n, backend="loky", batch_size=1, return_as="generator_unordered"
        )(calls)
        return
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - dask ships with the sweep extra
        raise ImportError(
            "backend='dask' needs dask.distributed: pip install 'mtshapelets[sweep]'"
        ) from None
    import logging

    cluster = None
    if scheduler is None:
        cluster = LocalCluster(
            n_workers=n_workers or 2,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        )
        client = Client(cluster, set_as_default=False)
    else:
        client = Client(scheduler, set_as_default=False)
    try:
        with parallel_config(backend="dask", client=client, scatter=[dataset]):
            yield from Parallel(batch_size=1, return_as="generator_unordered")(calls)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
