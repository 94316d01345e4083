"""Shared machinery of the benchmark suite: timing, isolated runs, data, tables, JSON.

Nothing here is part of the library.  The pieces:

* :func:`time_calls` -- best-of-N and median wall times with ``time.perf_counter``.
* :func:`run_isolated` -- run ``module:function`` in a fresh interpreter
  (``multiprocessing`` spawn context) with a wall-clock limit and a memory
  cap; returns the value, the wall time and the child's peak RSS
  (``getrusage(RUSAGE_SELF).ru_maxrss`` taken in the child after the work).
  A slow case reports ``timeout after X s`` instead of hanging the suite.
* :func:`dataset_file` -- the benchmark data set as a ``db.csv`` file that
  every child loads: the default simulated set (460 episodes, seed 0; cached
  on disk, keyed by a hash of the simulator's sources) or, with ``quick`` or
  when the simulator is missing, a small synthetic set.
* :func:`row`, :func:`format_table` -- the one combined results table.
* :func:`machine_info`, :func:`write_json` -- ``benchmarks/results.json``.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib
import json
import math
import multiprocessing as mp
import os
import platform
import statistics
import sys
import tempfile
import time
import traceback
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

REPO_ROOT = Path(__file__).resolve().parent.parent
RESULTS_PATH = REPO_ROOT / "benchmarks" / "results.json"

#: The paper's learning parameters (Table I/II captions); they are the
#: detector's defaults, ``sigma_min=None`` estimates it from event-free episodes.
PAPER_PARAMS: dict[str, Any] = {
    "sl_max": 50,
    "n_lengths": 3,
    "d_max": 0.5,
    "w_ext": 25,
    "pruning": "both",
    "sigma_min": None,
}

#: ``--quick``: tiny parameters for tiny data (checks the harness, not the learner).
QUICK_PARAMS: dict[str, Any] = {**PAPER_PARAMS, "sl_max": 24, "n_lengths": 2, "w_ext": 6}

#: ``--quick`` data: episodes and their length range.
QUICK_EPISODES = 40
QUICK_LENGTHS = (60, 90)


def learning_params(quick: bool) -> dict[str, Any]:
    """The detector parameters of a benchmark (paper's, or tiny with ``quick``)."""
    return dict(QUICK_PARAMS if quick else PAPER_PARAMS)


#: Size and seed of the default simulated data set (the paper's 460 episodes).
DEFAULT_EPISODES = 460
DEFAULT_SEED = 0

#: Wall-clock limit of one isolated case, seconds (``--row-timeout``).
DEFAULT_TIMEOUT_S = 900.0

#: A child whose resident memory grows past this is killed (``--mem-limit-mb``).
DEFAULT_MEM_LIMIT_MB = 8192.0


# --------------------------------------------------------------------- output
def log(msg: str) -> None:
    """Progress line on stderr (the table itself goes to stdout)."""
    sys.stderr.write(f"[bench {time.strftime('%H:%M:%S')}] {msg}\n")
    sys.stderr.flush()


def fmt_s(seconds: float | None) -> str:
    """Seconds with 3 significant digits (``n/a`` for None/NaN)."""
    if seconds is None or (isinstance(seconds, float) and math.isnan(seconds)):
        return "n/a"
    if seconds >= 100:
        return f"{seconds:.0f} s"
    if seconds >= 0.01:
        return f"{seconds:.3g} s"
    return f"{seconds * 1e3:.3g} ms"


def fmt_num(x: float | None, digits: int = 3) -> str:
    """A metric like precision (``n/a`` for None/NaN)."""
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f"{x:.{digits}f}"


def row(
    bench: str,
    measurement: str,
    value: str,
    target: str = "",
    ok: bool | None = None,
    paper: str = "",
    status: str | None = None,
) -> dict[str, str]:
    """One line of the combined table.

    ``ok`` True/False prints ``ok``/``FAIL`` in the status column (None: empty);
    ``status`` overrides it (``timeout``, ``skipped``, ``synthetic`` ...).
    """
    if status is None:
        status = "" if ok is None else ("ok" if ok else "FAIL")
    return {
        "benchmark": bench,
        "measurement": measurement,
        "value": value,
        "target": target,
        "status": status,
        "paper": paper,
    }


TABLE_COLUMNS = ("benchmark", "measurement", "value", "target", "status", "paper")


def format_table(rows: Sequence[dict[str, str]]) -> str:
    """Plain-text table of :func:`row` dicts; empty columns are dropped."""
    cols = [c for c in TABLE_COLUMNS if any(r.get(c) for r in rows) or c == "benchmark"]
    widths = {c: max([len(c)] + [len(str(r.get(c, ""))) for r in rows]) for c in cols}
    lines = ["  ".join(c.ljust(widths[c]) for c in cols).rstrip()]
    lines.append("  ".join("-" * widths[c] for c in cols))
    last = None
    for r in rows:
        cells = dict(r)
        if cells.get("benchmark") == last:
            cells["benchmark"] = ""  # group rows of one benchmark visually
        else:
            last = cells.get("benchmark")
        lines.append("  ".join(str(cells.get(c, "")).ljust(widths[c]) for c in cols).rstrip())
    return "\n".join(lines)


# --------------------------------------------------------------------- timing
@dataclass(frozen=True)
class Timing:
    """Wall times of repeated calls: ``best`` (min), ``median`` and all ``times``."""

    best: float
    median: float
    times: tuple[float, ...]

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"best_s": self.best, "median_s": self.median, "times_s": list(self.times)}


def time_calls(fn: Callable[[], Any], repeat: int = 3, warmup: int = 0) -> tuple[Timing, Any]:
    """Call ``fn`` ``warmup`` times untimed, then ``repeat`` times timed.

    Returns the :class:`Timing` and the value of the last call.  Best-of-N is
    the figure to compare on a loaded machine (noise only ever adds time);
    the median is reported next to it.
    """
    value = None
    for _ in range(warmup):
        value = fn()
    times = []
    for _ in range(max(1, repeat)):
        t0 = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t0)
    return Timing(min(times), statistics.median(times), tuple(times)), value


@contextlib.contextmanager
def numba_threads(n: int) -> Iterator[int]:
    """Run the body with ``n`` numba threads (capped at the pool size), then restore."""
    import numba

    n = max(1, min(int(n), numba.config.NUMBA_NUM_THREADS))
    before = numba.get_num_threads()
    numba.set_num_threads(n)
    try:
        yield n
    finally:
        numba.set_num_threads(before)


# -------------------------------------------------------------- isolated runs
def maxrss_mb() -> float:
    """Peak resident set size of this process so far, in MB (1e6 bytes).

    On Linux this is ``VmHWM`` of ``/proc/self/status``: the high-water mark
    of this process's own address space.  ``getrusage().ru_maxrss`` would be
    wrong in a spawned child: Linux carries the parent's peak over the
    fork + exec that starts it, so a child of a 170 MB parent reports at
    least 170 MB whatever it does.  Elsewhere ``ru_maxrss`` is the fallback.
    """
    import resource

    with contextlib.suppress(OSError, ValueError, IndexError):
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1]) * 1024 / 1e6
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    # Linux reports KiB, macOS bytes
    return peak / 1e6 if sys.platform == "darwin" else peak * 1024 / 1e6


def _current_rss_mb(pid: int) -> float | None:
    """Resident memory of process ``pid`` now, MB (None if unknown)."""
    try:
        with open(f"/proc/{pid}/statm") as fh:
            pages = int(fh.read().split()[1])
        return pages * os.sysconf("SC_PAGE_SIZE") / 1e6
    except (OSError, ValueError, IndexError):
        pass
    try:
        import psutil
    except ImportError:
        return None
    try:
        return psutil.Process(pid).memory_info().rss / 1e6
    except psutil.Error:
        return None


def _resolve(target: str) -> Callable[..., Any]:
    module, _, name = target.partition(":")
    if not name:
        raise ValueError(f"target must be 'module:function', got {target!r}")
    return getattr(importlib.import_module(module), name)


def _child_main(conn: Any, target: str, args: tuple, kwargs: dict) -> None:
    """Entry point of an isolated child: run the target, send value and peak RSS."""
    try:
        value = _resolve(target)(*args, **kwargs)
        conn.send(("ok", value, maxrss_mb()))
    except BaseException as exc:  # report everything, including MemoryError
        conn.send(("error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}", maxrss_mb()))
    finally:
        conn.close()


@dataclass
class Isolated:
    """Outcome of :func:`run_isolated`.

    ``status`` is ``"ok"``, ``"timeout"``, ``"memory"`` (killed at the memory
    cap), ``"error"`` (the target raised; ``error`` holds the traceback) or
    ``"crashed"`` (the child died without answering).  ``peak_rss_mb`` is the
    child's own ``ru_maxrss`` when it answered, else the largest RSS the
    parent saw while polling.
    """

    status: str
    value: Any = None
    wall_s: float = float("nan")
    peak_rss_mb: float = float("nan")
    error: str = ""
    limits: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """True when the target returned normally."""
        return self.status == "ok"

    def describe(self) -> str:
        """Short human text of a non-ok outcome."""
        if self.status == "timeout":
            return f"timeout after {self.wall_s:.0f} s"
        if self.status == "memory":
            return f"killed at {self.limits.get('mem_limit_mb', float('nan')):.0f} MB RSS"
        if self.status == "error":
            return "error: " + self.error.splitlines()[0][:120]
        if self.status == "crashed":
            return f"crashed ({self.error})"
        return "ok"


def run_isolated(
    target: str,
    args: Sequence[Any] = (),
    kwargs: dict[str, Any] | None = None,
    *,
    timeout: float | None = DEFAULT_TIMEOUT_S,
    mem_limit_mb: float | None = DEFAULT_MEM_LIMIT_MB,
    label: str = "",
    heartbeat_s: float = 60.0,
    poll_s: float = 0.2,
) -> Isolated:
    """Run ``target`` (``"module:function"``) in a fresh spawned interpreter.

    The child imports the target's module, calls it and sends back its value
    (which must pickle) with its peak RSS.  The parent waits at most
    ``timeout`` seconds and kills the child (its own, by pid) if it runs out of
    time or its RSS passes ``mem_limit_mb``.  Every ``heartbeat_s`` a line on
    stderr says the case is still running.
    """
    ctx = mp.get_context("spawn")
    parent, child = ctx.Pipe(duplex=False)
    proc = ctx.Process(
        target=_child_main, args=(child, target, tuple(args), dict(kwargs or {})), daemon=True
    )
    limits = {}
    if timeout is not None:
        limits["timeout_s"] = float(timeout)
    if mem_limit_mb is not None:
        limits["mem_limit_mb"] = float(mem_limit_mb)
    t0 = time.perf_counter()
    proc.start()
    child.close()
    seen_rss = 0.0
    next_beat = t0 + heartbeat_s
    result: Isolated | None = None
    try:
        while True:
            if parent.poll(poll_s):
                try:
                    kind, value, rss = parent.recv()
                except EOFError:
                    result = Isolated("crashed", error=f"exit code {proc.exitcode}")
                    break
                wall = time.perf_counter() - t0
                if kind == "ok":
                    result = Isolated("ok", value=value, wall_s=wall, peak_rss_mb=rss)
                else:
                    result = Isolated("error", wall_s=wall, peak_rss_mb=rss, error=str(value))
                break
            now = time.perf_counter()
            rss_now = _current_rss_mb(proc.pid) if proc.pid is not None else None
            if rss_now is not None:
                seen_rss = max(seen_rss, rss_now)
            if not proc.is_alive() and not parent.poll(0):
                result = Isolated(
                    "crashed",
                    wall_s=now - t0,
                    peak_rss_mb=seen_rss or math.nan,
                    error=f"exit code {proc.exitcode}",
                )
                break
            if timeout is not None and now - t0 > timeout:
                result = Isolated("timeout", wall_s=now - t0, peak_rss_mb=seen_rss or math.nan)
                break
            if mem_limit_mb is not None and rss_now is not None and rss_now > mem_limit_mb:
                result = Isolated("memory", wall_s=now - t0, peak_rss_mb=seen_rss)
                break
            if now >= next_beat:
                mem = f", RSS {rss_now:.0f} MB" if rss_now is not None else ""
                log(f"{label or target}: still running after {now - t0:.0f} s{mem}")
                next_beat = now + heartbeat_s
    finally:
        if proc.is_alive():
            proc.join(5.0 if result is not None and result.ok else 0.0)
        if proc.is_alive():
            proc.kill()  # our own child, by pid
        proc.join()
        parent.close()
    result.limits = limits
    return result


def hold_memory(mb: float, seconds: float) -> float:
    """Allocate and touch ``mb`` megabytes, hold them ``seconds``; return the sum.

    A test target for the memory cap of :func:`run_isolated`.
    """
    block = np.ones(int(mb * 1e6 / 8))
    time.sleep(seconds)
    return float(block.sum())


def idle_baseline() -> dict[str, float]:
    """Target: import the package and its learner, nothing else; report peak RSS.

    The baseline a fit's memory is measured against (an interpreter with
    numpy, scipy, numba and mtshapelets loaded).
    """
    import mtshapelets
    import mtshapelets.detector  # the learner and its kernels
    import mtshapelets.evaluation

    return {"peak_rss_mb": maxrss_mb(), "version": mtshapelets.__version__}


# ----------------------------------------------------------------------- data
def cache_dir() -> Path:
    """Where generated benchmark data sets are kept (``$MTS_BENCH_CACHE`` overrides)."""
    env = os.environ.get("MTS_BENCH_CACHE")
    path = Path(env) if env else Path(tempfile.gettempdir()) / "mtshapelets-bench"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _simulator_hash() -> str | None:
    """Hash of the simulator's sources (None if there is no simulator)."""
    src = REPO_ROOT / "src" / "mtshapelets"
    files = sorted((src / "simulation").glob("*.py")) + sorted((src / "simulation").glob("*.toml"))
    if not files:
        try:
            import mtshapelets.simulation as sim
        except ImportError:
            return None
        files = sorted(Path(sim.__file__).parent.glob("*.py"))
        src = Path(sim.__file__).parent.parent
    files += [p for p in (src / "preprocessing.py", src / "dataset.py") if p.exists()]
    h = hashlib.sha256()
    for p in files:
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:12]


def synthetic_dataset(
    n_episodes: int = 60, seed: int = 0, lengths: tuple[int, int] = (90, 140), n_dims: int = 3
) -> Any:
    """A small event data set (3 classes, ``n_dims`` dims, ``lengths`` samples per episode).

    The fallback when the simulator is missing, and the ``--quick`` data:
    smooth bumps, dips and steps in noise, like ``tests/toydata.py``; with
    ``n_dims=6`` three more channels of noise (a wrench's torques, untouched by
    the events).
    """
    from mtshapelets.dataset import Dataset, Episode

    rng = np.random.default_rng(seed)
    shapes = {
        "rise": lambda m: np.r_[np.zeros(m // 2), np.ones(m - m // 2)] * 3.0,
        "bump": lambda m: np.hanning(m) * 4.0,
        "dip": lambda m: -np.hanning(m) * 3.0,
    }
    dims = {"rise": 2, "bump": 0, "dip": 1}
    names = list(shapes)
    width = 14
    episodes = []
    n_empty = max(3, n_episodes // 8)
    for i in range(n_episodes):
        m = int(rng.integers(*lengths))
        x = rng.normal(0, 0.08, size=(m, 3)) + rng.normal(0, 1, size=3)
        ev: dict[str, list[int]] = {}
        if i >= n_empty:
            k = 1 + int(rng.integers(0, 2))
            chosen = rng.choice(names, size=k, replace=False)
            slots = np.linspace(10, m - width - 10, k + 1).astype(int)
            for j, c in enumerate(chosen):
                a = int(rng.integers(slots[j], max(slots[j] + 1, slots[j + 1] - width)))
                shape = shapes[c](width) * rng.uniform(0.8, 1.2)
                if c == "rise":
                    x[a:, dims[c]] += shape[-1]
                    x[a : a + width, dims[c]] += shape - shape[-1]
                else:
                    x[a : a + width, dims[c]] += shape
                ev[str(c)] = [a + width // 2]
        if n_dims > 3:
            x = np.hstack([x, rng.normal(0, 0.08, size=(m, n_dims - 3))])
        episodes.append(Episode(x, events=ev, name=f"synthetic {i}"))
    order = rng.permutation(n_episodes)
    if n_dims == 3:
        return Dataset([episodes[i] for i in order])
    return Dataset([episodes[i] for i in order], dim_names=[f"d{k}" for k in range(n_dims)])


@dataclass(frozen=True)
class DataRef:
    """A benchmark data set on disk: ``path`` (db.csv), ``source``, ``key``."""

    path: str
    source: str  # "simulated" or "synthetic"
    n_episodes: int
    seed: int
    key: str

    def load(self) -> Any:
        """Load the data set (in whichever process needs it)."""
        from mtshapelets.io.dbcsv import load_db_csv

        return load_db_csv(self.path)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {
            "path": self.path,
            "source": self.source,
            "n_episodes": self.n_episodes,
            "seed": self.seed,
            "key": self.key,
        }


def _atomic_save(ds: Any, path: Path) -> None:
    from mtshapelets.io.dbcsv import save_db_csv

    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    save_db_csv(ds, tmp)
    os.replace(tmp, path)


def dataset_file(
    quick: bool = False,
    n_episodes: int = DEFAULT_EPISODES,
    seed: int = DEFAULT_SEED,
    *,
    use_cache: bool = True,
    dims: int = 3,
    scenario: str = "default",
) -> DataRef:
    """Make (or reuse) the benchmark data set and return where it lies.

    Full runs use ``mtshapelets.simulate_wiping(n_episodes, seed)``, cached
    under :func:`cache_dir` by a hash of the simulator's sources (simulating
    460 episodes takes tens of seconds); if the simulator is not importable a
    synthetic set of the same size stands in and the rows say "synthetic".
    ``quick`` always uses a small synthetic set (:data:`QUICK_EPISODES`).
    ``dims=6``: the simulated wrench (``simulate_wiping(..., dims=6)``);
    ``scenario="hard"``: the hard scenario (``simulate_wiping(..., scenario="hard")``).
    """
    digest = None if quick else _simulator_hash()
    tag = ("" if dims == 3 else f"-{dims}d") + ("" if scenario == "default" else f"-{scenario}")
    if digest is None:
        n, lengths = (QUICK_EPISODES, QUICK_LENGTHS) if quick else (n_episodes, (90, 140))
        key = f"synthetic-{n}-{lengths[0]}-{lengths[1]}-seed{seed}{tag}"
        path = cache_dir() / f"{key}.csv"
        if not (use_cache and path.exists()):
            _atomic_save(synthetic_dataset(n, seed, lengths, dims), path)
        return DataRef(str(path), "synthetic", n, seed, key)
    key = f"wiping-{n_episodes}-seed{seed}{tag}-{digest}"
    path = cache_dir() / f"{key}.csv"
    if not (use_cache and path.exists()):
        from mtshapelets.simulation import simulate_wiping

        log(
            f"simulating {n_episodes} wiping episodes (seed {seed}, {dims}-D, {scenario}); "
            f"cached as {path}"
        )
        t0 = time.perf_counter()
        ds = simulate_wiping(n_episodes=n_episodes, seed=seed, dims=dims, scenario=scenario)
        _atomic_save(ds, path)
        log(f"simulated in {time.perf_counter() - t0:.1f} s")
    return DataRef(str(path), "simulated", n_episodes, seed, key)


def warm_up_fit(ds: Any, params: dict[str, Any], n: int = 40) -> float:
    """Fit once on a few episodes so every numba kernel is compiled/loaded; seconds.

    Uses the same parameters as the timed fit, so the same specialisations
    are compiled.  Returns the wall time of the warm-up.
    """
    from mtshapelets.detector import ShapeletEventDetector

    # the first n episodes that together hold labelled and event-free ones
    idx = list(range(min(n, len(ds))))
    if not any(not ds.labels[i] for i in idx):
        idx += [i for i in range(len(ds)) if not ds.labels[i]][:3]
    small = ds.subset(idx)
    t0 = time.perf_counter()
    ShapeletEventDetector(**params).fit(small.series, small.labels)
    return time.perf_counter() - t0


# ------------------------------------------------------------------ machine/JSON
#: Environment variables that change how the kernels run; recorded with the results.
_ENV_KEYS = (
    "NUMBA_NUM_THREADS",
    "NUMBA_THREADING_LAYER",
    "NUMBA_CACHE_DIR",
    "NUMBA_DISABLE_JIT",
    "OMP_NUM_THREADS",
    "OMP_WAIT_POLICY",
)


def _threading_layer() -> str:
    """numba's threading layer (``omp``, ``tbb``, ``workqueue``) once a parallel kernel ran."""
    import numba

    try:
        return str(numba.threading_layer())
    except ValueError:  # no parallel kernel has run in this process yet
        return f"not started (configured: {numba.config.THREADING_LAYER})"


def machine_info() -> dict[str, Any]:
    """CPU, cores, numba threads, library versions, date and load: the context of a run."""
    import numba
    import scipy

    import mtshapelets

    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        usable = os.cpu_count()
    try:
        load = list(os.getloadavg())
    except OSError:
        load = None
    try:
        mem_gb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 1e9
    except (ValueError, OSError, AttributeError):
        mem_gb = None
    return {
        "cpu": cpu,
        "cores": os.cpu_count(),
        "usable_cores": usable,
        "memory_gb": mem_gb,
        "numba_threads": numba.config.NUMBA_NUM_THREADS,
        "numba_threads_active": numba.get_num_threads(),
        "python": platform.python_version(),
        "platform": platform.platform(),
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "numba": numba.__version__,
        "mtshapelets": mtshapelets.__version__,
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "load_average": load,
        "threading_layer": _threading_layer(),
        "env": {k: os.environ[k] for k in _ENV_KEYS if k in os.environ},
    }


def _clean(obj: Any) -> Any:
    """Make ``obj`` strict JSON: NaN/inf -> None, numpy scalars -> Python."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_clean(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_json(path: str | Path, doc: dict[str, Any]) -> None:
    """Write ``doc`` as strict JSON (atomic replace)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    tmp.write_text(json.dumps(_clean(doc), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)
