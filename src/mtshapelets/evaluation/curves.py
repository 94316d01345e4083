"""What labels buy: quality against the share of training episodes with time stamps.

:func:`label_curve` cross-validates ``supervision="auto"`` on the same folds
once per share: in each training fold that share of the episodes keeps its
event times (drawn per fold with a seed, :func:`~mtshapelets.evaluation.crossval.keep_stamps`),
the others train on their labels alone; the test folds are scored as
always.  0 % is presence-only learning, 100 % ``supervision="timestamps"``
(the same models).  ``evaluate --label-curve`` prints it, ``report
--label-curve`` draws it (:func:`mtshapelets.plotting.plot_label_curve`).
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from mtshapelets.errors import DataError
from mtshapelets.evaluation.crossval import CrossValidationResult, FoldRunner, cross_validate
from mtshapelets.evaluation.tables import Table, format_number, format_share

__all__ = ["LABEL_SHARES", "LabelCurve", "label_curve"]

#: the shares of stamped training episodes of a label curve (issue 23)
LABEL_SHARES = (0.0, 0.1, 0.25, 0.5, 1.0)


@dataclass(frozen=True)
class LabelCurve:
    """The cross-validations of a label curve, one per share of stamped training episodes."""

    shares: tuple[float, ...]
    results: tuple[CrossValidationResult, ...]
    stamped_seed: int = 0

    def rows(self) -> list[dict[str, Any]]:
        """Per share: ``share``, class-averaged ``precision`` and ``recall``, ``fit_seconds``."""
        return [
            {
                "share": share,
                "precision": cv.average["precision"],
                "recall": cv.average["recall"],
                "fit_seconds": cv.mean_fit_seconds,
            }
            for share, cv in zip(self.shares, self.results, strict=True)
        ]

    def table_data(self) -> Table:
        """Return the curve as a :class:`~mtshapelets.evaluation.Table` (one row per share)."""
        cells = tuple(
            (
                format_share(r["share"]),
                format_number(r["precision"]),
                format_number(r["recall"]),
                format_number(r["fit_seconds"], 2),
            )
            for r in self.rows()
        )
        first = self.results[0]
        note = (
            f"{first.split_text} (seed {first.split['seed']}), supervision=auto; the stamped "
            f"training episodes drawn per fold (seed {self.stamped_seed}), the others with "
            "their labels alone"
        )
        return Table(("time stamps", "prec", "recall", "fit [s]"), cells, notes=(note,))

    def table(self, fmt: str = "text") -> str:
        """Return the curve as text or Markdown."""
        return self.table_data().format(fmt)

    def to_json_dict(self) -> dict[str, Any]:
        """Return the ``label_curve`` object of the evaluation JSON (``docs/formats.md``)."""
        return {
            "stamped_seed": self.stamped_seed,
            "points": [
                {"share": share, **cv.to_json_dict()}
                for share, cv in zip(self.shares, self.results, strict=True)
            ],
        }


def label_curve(  # noqa: PLR0913 - cross_validate's options, and the shares
    dataset: Any,
    params: Mapping[str, Any] | None = None,
    *,
    shares: Sequence[float] = LABEL_SHARES,
    folds: int | None = None,
    seed: int = 0,
    stamped_seed: int = 0,
    groups: Sequence[Hashable] | None = None,
    progress: Callable[[str], None] | None = None,
    runner: FoldRunner | None = None,
) -> LabelCurve:
    """Cross-validate ``supervision="auto"`` once per share of stamped training episodes.

    Parameters
    ----------
    dataset : Dataset
        Episodes with event times (every labelled one, ideally).
    params : mapping, optional
        Detector parameters; ``supervision`` is ``"auto"`` (another value is refused).
    shares : sequence of float, default :data:`LABEL_SHARES`
        Shares in 0..1 of each training fold whose times ``fit`` gets.
    folds, seed, groups, runner
        As for :func:`~mtshapelets.evaluation.cross_validate` (the same
        folds for every share).
    stamped_seed : int, default 0
        Seed of the draw of the stamped episodes (per fold).
    progress : callable, optional
        Called with one line per fold, prefixed with the share.

    Returns
    -------
    LabelCurve

    Examples
    --------
    >>> import numpy as np
    >>> from mtshapelets.dataset import Dataset, Episode
    >>> x = np.random.default_rng(0).normal(0, 0.05, size=(12, 80, 1))
    >>> x[::2, 30:42, 0] += 5 * np.hanning(12)  # a bump at sample 36 of every even episode
    >>> ds = Dataset([Episode(x[i], events={"bump": [36]} if i % 2 == 0 else {})
    ...               for i in range(12)])
    >>> curve = label_curve(ds, {"sl_max": 12, "n_lengths": 1, "w_ext": 5},
    ...                     shares=(0.0, 1.0), folds=2)
    >>> [(r["share"], r["recall"]) for r in curve.rows()]
    [(0.0, 1.0), (1.0, 1.0)]
    """
    params = dict(params or {})
    if params.get("supervision", "auto") != "auto":
        raise ValueError(
            f"a label curve learns with supervision='auto', got supervision="
            f"{params['supervision']!r}; leave it out"
        )
    params["supervision"] = "auto"
    if not any(ep.events for ep in dataset):
        raise DataError(
            "a label curve needs event times (db.csv time_stamps) to take away; no episode has any"
        )
    results = []
    for share in shares:
        note = None if progress is None else _prefixed(progress, f"{format_share(share)} stamped")
        split = {"folds": folds, "seed": seed, "groups": groups}
        stamped = {"stamped": float(share), "stamped_seed": stamped_seed}
        cv = cross_validate(dataset, params, **split, progress=note, runner=runner, **stamped)
        results.append(cv)
    return LabelCurve(tuple(float(s) for s in shares), tuple(results), int(stamped_seed))


def _prefixed(progress: Callable[[str], None], prefix: str) -> Callable[[str], None]:
    """Return ``progress`` with ``prefix: `` in front of every line."""

    def note(message: str) -> None:
        progress(f"{prefix}: {message}")

    return note
