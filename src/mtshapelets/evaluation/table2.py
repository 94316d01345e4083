"""Table II of the paper: every pruning combination on a 10 % and a 90 % split.

The one builder of Table II, used by the report, the demo and the
benchmarks: :func:`table2_rows` runs every row, :func:`table2_row` one (the
benchmarks run each row in a child process of its own).  Every row is one
:func:`~mtshapelets.evaluation.cross_validate` with ``train_fraction`` set,
so all rows of a fraction share one training and test split (as the paper
did).  A row that cannot run -- the split cannot give every class enough
training episodes, or the fit refuses the data -- comes back marked *not
run* with the reason instead of aborting the table.
:func:`~mtshapelets.evaluation.tables.pruning_table` lays the rows out.

Examples
--------
>>> row = Table2Row(0.1, "both", None, None, "too few episodes", failed=True)
>>> row.status, row.to_json_dict()["skipped"]
('not run', 'too few episodes')
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from mtshapelets.errors import MtsError

__all__ = [
    "PRUNING_ORDER",
    "TABLE2_PARAMS",
    "Table2Row",
    "count_windows",
    "table2_row",
    "table2_rows",
]

#: Rows of Table II in the paper's order: (extrema, cluster) off/on.
PRUNING_ORDER: tuple[str, ...] = ("none", "extrema", "cluster", "both")

#: The paper's Table II parameters (its caption).
TABLE2_PARAMS: dict[str, Any] = {
    "d_max": 0.5,
    "sigma_min": 0.4,
    "n_lengths": 3,
    "w_ext": 25,
    "sl_max": 50,
}

#: Why the no-pruning row of a large split is left out by default.
ONLY_WITH_FULL = "only with --full"

_Progress = Callable[[str], None] | None


def count_windows(
    series: Sequence[np.ndarray], labels: Sequence[Any], params: Mapping[str, Any]
) -> int:
    """Candidates there are without any pruning: every window of every positive episode.

    Summed over classes, dimension subsets and candidate lengths -- the same
    count as :attr:`ShapeletEventDetector.n_windows_` after ``fit`` on these
    episodes, and the 100 % of Table II's "S left".

    Examples
    --------
    >>> import numpy as np
    >>> series = [np.zeros((20, 2)), np.zeros((30, 2))]
    >>> # lengths 5 and 10 in the positive episode: 16 + 11 windows, 3 dimension subsets
    >>> count_windows(series, [{"a"}, set()], {"sl_max": 10, "n_lengths": 2})
    81
    """
    from mtshapelets.detector import ShapeletEventDetector, candidate_lengths

    defaults = ShapeletEventDetector().get_params()
    sl_max = int(params.get("sl_max", defaults["sl_max"]))
    n_lengths = int(params.get("n_lengths", defaults["n_lengths"]))
    lengths = candidate_lengths(sl_max, n_lengths)
    n = np.array([s.shape[0] for s in series], dtype=np.int64)
    n_dims = int(series[0].shape[1]) if len(series) else 0
    subsets = 2**n_dims - 1
    sets = [frozenset(lab) for lab in labels]
    total = 0
    for c in sorted(set().union(*sets)) if sets else []:
        pos = n[[c in s for s in sets]]
        for length in lengths:
            total += int(np.maximum(pos - length + 1, 0).sum())
    return total * subsets


@dataclass(frozen=True)
class Table2Row:
    """One row of Table II.

    Parameters
    ----------
    train_fraction : float
        Share of the episodes used for training.
    pruning : str
        ``"none"``, ``"extrema"``, ``"cluster"`` or ``"both"``.
    windows : int or None
        Candidates without pruning on this training set (the 100 %);
        ``None`` when the split itself could not be made.
    result : CrossValidationResult or None
        The run; ``None`` if the row was not run.
    skipped : str
        Why the row was not run (empty if it was).
    failed : bool
        ``True`` when the row could not run (see ``skipped``), ``False`` when
        it was left out on purpose (the no-pruning row of a large split
        without ``full``).
    min_class_episodes : int
        The least number of training episodes of every class in the split.
    """

    train_fraction: float
    pruning: str
    windows: int | None
    result: Any = None
    skipped: str = ""
    failed: bool = False
    min_class_episodes: int = 3

    @property
    def status(self) -> str:
        """``"ok"``, ``"skipped"`` (left out on purpose) or ``"not run"`` (could not run)."""
        if self.result is not None:
            return "ok"
        return "not run" if self.failed else "skipped"

    @property
    def candidates(self) -> float:
        """Candidates that reached Alg. 2 (``nan`` if not run)."""
        return float("nan") if self.result is None else float(self.result.candidates)

    @property
    def share(self) -> float:
        """Candidates as a fraction of :attr:`windows`."""
        return self.candidates / self.windows if self.windows else float("nan")

    @property
    def fit_seconds(self) -> float:
        """Wall time of the fit (``nan`` if not run)."""
        return float("nan") if self.result is None else float(self.result.mean_fit_seconds)

    @property
    def precision(self) -> float:
        """Average precision on the test part."""
        return float("nan") if self.result is None else float(self.result.average["precision"])

    @property
    def recall(self) -> float:
        """Average recall on the test part."""
        return float("nan") if self.result is None else float(self.result.average["recall"])

    def to_json_dict(self) -> dict[str, Any]:
        """Return the row as JSON-ready dict (``null`` for undefined values)."""

        def f(x: float) -> float | None:
            return None if math.isnan(x) else float(x)

        return {
            "train_fraction": self.train_fraction,
            "pruning": self.pruning,
            "status": self.status,
            "windows": None if self.windows is None else int(self.windows),
            "candidates": f(self.candidates),
            "share": f(self.share),
            "fit_seconds": f(self.fit_seconds),
            "precision": f(self.precision),
            "recall": f(self.recall),
            "skipped": self.skipped or None,
            "split": None if self.result is None else dict(self.result.split),
        }


def _base_params(params: Mapping[str, Any] | None) -> dict[str, Any]:
    base = dict(TABLE2_PARAMS if params is None else params)
    base.pop("pruning", None)
    return base


def _split(
    dataset: Any, fraction: float, base: Mapping[str, Any], seed: int, min_class_episodes: int
) -> tuple[int | None, str]:
    """Windows of the training part of the split, or ``(None, reason)`` if it cannot be made."""
    from mtshapelets.evaluation.splits import train_test_indices

    try:
        train, _ = train_test_indices(
            dataset.labels, fraction, seed, min_class_episodes=min_class_episodes
        )
    except ValueError as exc:
        return None, str(exc)
    sub = dataset.subset(train)
    return count_windows(sub.series, sub.labels, base), ""


def _run_row(
    dataset: Any,
    base: Mapping[str, Any],
    fraction: float,
    mode: str,
    split: tuple[int | None, str],
    seed: int,
    min_class_episodes: int,
    full: bool,
) -> Table2Row:
    from mtshapelets.evaluation import cross_validate

    windows, reason = split
    row = {"windows": windows, "min_class_episodes": min_class_episodes}
    if reason:
        return Table2Row(fraction, mode, skipped=reason, failed=True, **row)
    if mode == "none" and fraction > 0.5 and not full:
        return Table2Row(fraction, mode, skipped=ONLY_WITH_FULL, **row)
    try:
        res = cross_validate(
            dataset,
            {**base, "pruning": mode},
            train_fraction=fraction,
            seed=seed,
            min_class_episodes=min_class_episodes,
        )
    except (MtsError, ValueError) as exc:
        return Table2Row(fraction, mode, skipped=str(exc), failed=True, **row)
    return Table2Row(fraction, mode, result=res, **row)


def table2_row(
    dataset: Any,
    params: Mapping[str, Any] | None,
    fraction: float,
    mode: str,
    *,
    full: bool = False,
    seed: int = 0,
    min_class_episodes: int = 3,
) -> Table2Row:
    """One row of Table II: ``mode`` pruning on the ``fraction`` training split.

    Parameters and result as :func:`table2_rows`, for one row.

    Examples
    --------
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> import numpy as np
    >>> ds = Dataset([Episode(np.zeros((30, 1)), events={"a": [5]}) for _ in range(4)],
    ...              dim_names=("x",))
    >>> row = table2_row(ds, {"sl_max": 10}, 0.5, "both")
    >>> row.status, row.skipped.startswith("train_fraction 0.5 gives 2 training episodes")
    ('not run', True)
    """
    base = _base_params(params)
    split = _split(dataset, fraction, base, seed, min_class_episodes)
    return _run_row(dataset, base, fraction, mode, split, seed, min_class_episodes, full)


def _describe(row: Table2Row) -> str:
    """One progress line on a finished row."""
    if row.status == "skipped":
        return "skipped (every window is a candidate; needs --full)"
    if row.status == "not run":
        return f"not run: {row.skipped}"
    from mtshapelets.evaluation.tables import format_number, format_share

    return (
        f"{row.candidates:,.0f} candidates ({format_share(row.share)}), "
        f"fit {row.fit_seconds:.1f} s, avg prec {format_number(row.precision)} "
        f"recall {format_number(row.recall)}"
    )


def table2_rows(
    dataset: Any,
    params: Mapping[str, Any] | None = None,
    *,
    fractions: Sequence[float] = (0.1, 0.9),
    modes: Sequence[str] = PRUNING_ORDER,
    full: bool = False,
    seed: int = 0,
    min_class_episodes: int = 3,
    progress: _Progress = None,
) -> list[Table2Row]:
    """Table II: every pruning combination on one 10 % and one 90 % training split.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times.
    params : mapping, optional
        Detector parameters except ``pruning`` (default: the paper's Table II
        caption, :data:`TABLE2_PARAMS`).
    fractions : sequence of float, default (0.1, 0.9)
        Training fractions; each gives one split, shared by all its rows.
    modes : sequence of str, default ("none", "extrema", "cluster", "both")
        Pruning combinations, in row order.
    full : bool, default False
        Also run ``pruning="none"`` for fractions above 0.5 (every window of
        90 % of the episodes is a candidate: hours, and the paper's run ran
        out of memory); otherwise that row is listed as skipped.
    seed : int, default 0
        Seed of the splits.
    min_class_episodes : int, default 3
        Each class is in at least this many training episodes (as the paper
        ensured for its 10 % split).
    progress : callable, optional
        Called with one line before and after each row.

    Returns
    -------
    list of Table2Row
        In order fraction-major, then ``modes``.  A row that cannot run (a
        split too small for every class to be in ``min_class_episodes``
        training episodes, or a fit that refuses the data) has status
        ``"not run"`` and the reason in ``skipped``.

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> noise = np.random.default_rng(0).normal(0, 0.05, size=(20, 60, 2))
    >>> noise[1::2, 20:32, 1] += 5 * np.hanning(12)  # a bump in every odd episode
    >>> ds = Dataset([Episode(x, events={"bump": [26]} if i % 2 else {})
    ...               for i, x in enumerate(noise)], dim_names=("x", "z"))
    >>> params = {"sl_max": 12, "n_lengths": 1, "w_ext": 5, "sigma_min": 0.1}
    >>> rows = table2_rows(ds, params, fractions=(0.1, 0.5))
    >>> [(f"{r.train_fraction:.0%}", r.pruning, r.status) for r in rows[3:5]]
    [('10%', 'both', 'not run'), ('50%', 'none', 'ok')]
    >>> rows[4].candidates == rows[4].windows  # no pruning: every window is a candidate
    True
    >>> all(r.windows == rows[4].windows for r in rows[4:])  # one split for all rows
    True
    >>> bool(rows[7].candidates < rows[4].candidates)
    True
    """
    base = _base_params(params)
    out: list[Table2Row] = []
    total = len(fractions) * len(modes)
    for frac in fractions:
        split = _split(dataset, frac, base, seed, min_class_episodes)
        for mode in modes:
            where = f"Table II row {len(out) + 1}/{total} (train {frac:.0%}, pruning {mode})"
            ready = not split[1] and not (mode == "none" and frac > 0.5 and not full)
            if progress is not None and ready:
                progress(f"{where}: fitting ({split[0]:,} windows)")
            row = _run_row(dataset, base, frac, mode, split, seed, min_class_episodes, full)
            out.append(row)
            if progress is not None:
                progress(f"{where}: {_describe(row)}")
    return out
