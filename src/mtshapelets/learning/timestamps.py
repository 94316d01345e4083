"""Time-stamp supervision of ``fit`` (issue 12, ``docs/decisions/timestamp-supervision.md``).

With ``supervision="timestamps"`` the learner reads, besides the label set of
each training episode, the sample indices of its events (db.csv
``time_stamps``, :attr:`mtshapelets.Episode.events`):

* **candidates at the labelled times**: for an event of class ``c`` at
  sample ``t`` and candidate length ``l``, the windows whose centre
  ``start + l // 2`` lies within ``l // 4`` samples of ``t``, every
  ``max(1, l // 8)`` samples (:func:`stamp_offsets`), are the candidates of
  ``c``, instead of the extrema candidates of Alg. 5; clustering (Alg. 6)
  and information gain (Alg. 2-3) treat them like any other candidate;
* **matches scored by place**: among the near-ties of information gain
  (``gain_slack``, ``pool_size``) the candidate whose matches in the
  training episodes best hit the labelled times wins: event F1 with the
  matching of evaluation (Alg. 7: a match counts only within ``len(s)``
  samples of a labelled time of its class), summed over the training
  episodes; its threshold is then re-chosen from a small grid around
  Alg. 3's ``delta`` to maximise the same F1 (:data:`DELTA_SCALES`).

``supervision="presence"`` (the default) is the paper's weak supervision:
only the label sets are read and the event times are ignored.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np

from mtshapelets._bank import SeriesBank, pad_block, znorm_candidates
from mtshapelets._kernels import sweep as _ksw
from mtshapelets.dataset import Dataset
from mtshapelets.errors import DataError
from mtshapelets.learning.candidates import CandidateSet
from mtshapelets.shapelet import Shapelet

__all__ = [
    "DELTA_SCALES",
    "Stamps",
    "add_stamp_candidates",
    "check_events",
    "fit_stamps",
    "place_f1",
    "place_matches",
    "stamp_offsets",
    "stamp_starts",
    "tune_delta",
]

#: factors of Alg. 3's ``delta`` that the place F1 chooses among (1.0 wins ties)
DELTA_SCALES = (1.0, 0.7, 0.8, 0.9, 1.1, 1.2, 1.35, 1.5)


def check_events(
    events: Sequence[Mapping[str, Iterable[int]]] | None,
    lengths: Sequence[int],
    label_sets: Sequence[frozenset[str]],
) -> list[dict[str, np.ndarray]]:
    """Check the event times of every training episode for ``supervision="timestamps"``.

    Every labelled class of every episode needs at least one time, every
    time an integer inside its episode and every label a member of its
    episode's label set.  Returns per episode ``label -> sorted unique
    indices``; each failure is one ``DataError`` naming episode, label and index.

    Examples
    --------
    >>> check_events([{"a": [3, 1]}, {}], [10, 10], [frozenset({"a"}), frozenset()])
    [{'a': array([1, 3])}, {}]
    >>> check_events([{"a": [12]}], [10], [frozenset({"a"})])
    Traceback (most recent call last):
    ...
    mtshapelets.errors.DataError: events of episode 0: index 12 of 'a' is outside the episode (0..9)
    """
    if events is None:
        raise DataError(
            "supervision='timestamps' needs event times: fit a Dataset whose episodes carry "
            "them (db.csv time_stamps) or pass events=[{label: [indices]}, ...] to fit"
        )
    events = list(events)
    if len(events) != len(label_sets):
        raise DataError(
            f"events has {len(events)} entries for {len(label_sets)} episodes; they must pair up"
        )
    out = []
    for i, (ev, n, labs) in enumerate(zip(events, lengths, label_sets, strict=True)):
        where = f"events of episode {i}"
        if not isinstance(ev, Mapping):
            raise DataError(f"{where}: expected a mapping label -> indices, got {ev!r}")
        got: dict[str, np.ndarray] = {}
        for lab, idx in ev.items():
            if lab not in labs:
                raise DataError(
                    f"{where}: times for {lab!r}, a label the episode lacks "
                    f"(its labels: {sorted(labs)})"
                )
            vals = []
            for v in idx:
                if isinstance(v, bool | np.bool_) or not isinstance(v, int | np.integer):
                    raise DataError(f"{where}: index {v!r} of {lab!r} is not an integer")
                if not 0 <= int(v) < n:
                    raise DataError(
                        f"{where}: index {int(v)} of {lab!r} is outside the episode (0..{n - 1})"
                    )
                vals.append(int(v))
            if vals:
                got[lab] = np.unique(np.array(vals, dtype=np.int64))
        for lab in sorted(labs):
            if lab not in got:
                raise DataError(
                    f"{where}: class {lab!r} is labelled but has no event times "
                    "(supervision='timestamps' needs times for every labelled class)"
                )
        out.append(got)
    return out


@dataclass(frozen=True, eq=False)
class Stamps:
    """The checked event times of the training episodes, per class as CSR ``(ptr, idx)``."""

    csr: dict[str, tuple[np.ndarray, np.ndarray]]
    #: keep the extrema candidates beside those at the labelled times
    #: (measured worse: ``docs/decisions/timestamp-supervision.md``)
    extrema: bool = False
    #: the count cap is on: at most the most labelled events of a training episode
    capped: bool = False

    def cap(self, c: str) -> int:
        """Return the most labelled events of ``c`` in one training episode (at least 1)."""
        return max(1, int(self.n_true(c).max(initial=0)))

    @classmethod
    def build(cls, events: list[dict[str, np.ndarray]], classes: Iterable[str]) -> Stamps:
        """Return the per-class CSR of ``events`` (:func:`check_events`' output)."""
        csr = {}
        for c in classes:
            rows = [ev.get(c, np.zeros(0, dtype=np.int64)) for ev in events]
            ptr = np.zeros(len(rows) + 1, dtype=np.int64)
            ptr[1:] = np.cumsum([r.shape[0] for r in rows])
            idx = np.concatenate(rows) if rows else np.zeros(0, dtype=np.int64)
            csr[c] = (ptr, idx.astype(np.int64))
        return cls(csr)

    def n_true(self, c: str) -> np.ndarray:
        """Labelled events of ``c`` per episode."""
        return np.diff(self.csr[c][0])


def stamp_offsets(length: int) -> np.ndarray:
    """Offsets of the candidate centres from a labelled time: ``±l // 4`` every ``l // 8``.

    Examples
    --------
    >>> stamp_offsets(16).tolist(), stamp_offsets(50).tolist()
    ([-4, -2, 0, 2, 4], [-12, -6, 0, 6, 12])
    >>> stamp_offsets(3).tolist()
    [0]
    """
    half = length // 4
    step = max(1, length // 8)
    right = np.arange(0, half + 1, step)
    return np.concatenate([-right[:0:-1], right]).astype(np.int64)


def stamp_starts(
    stamps: Stamps, c: str, positives: np.ndarray, lengths: np.ndarray, length: int
) -> tuple[np.ndarray, np.ndarray]:
    """Episodes and window starts of the candidates of ``c`` at its labelled times.

    Windows are clipped into their episode; duplicates in one episode are
    dropped; episodes shorter than ``length`` give none.

    Examples
    --------
    >>> st = Stamps.build([{"a": np.array([10])}], ["a"])
    >>> eps, starts = stamp_starts(st, "a", np.array([0]), np.array([40]), 8)
    >>> eps.tolist(), starts.tolist()
    ([0, 0, 0, 0, 0], [4, 5, 6, 7, 8])
    """
    ptr, idx = stamps.csr[c]
    offs = stamp_offsets(length)
    eps_out, starts_out = [], []
    for e in positives:
        n = int(lengths[e])
        if n < length:
            continue
        t = idx[ptr[e] : ptr[e + 1]]
        s = (t[:, None] + offs[None, :]).ravel() - length // 2
        s = np.unique(np.clip(s, 0, n - length))
        eps_out.append(np.full(s.shape[0], e, dtype=np.int64))
        starts_out.append(s)
    if not eps_out:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    return np.concatenate(eps_out), np.concatenate(starts_out).astype(np.int64)


def place_matches(
    bank: SeriesBank,
    shapelets: list[Shapelet],
    rule: tuple[int, int, bool],
    events: tuple[np.ndarray, np.ndarray],
    cap: int = 0,
) -> np.ndarray:
    """Return the matches and matched labelled events ``(len(shapelets), N, 2)`` per series.

    The shapelets share dims and length; ``rule`` is
    ``MatchRule.kernel_rule(length, euclid)``; ``events`` the CSR of the
    labelled times of their class; ``cap > 0``: at most ``cap`` matches per
    series, the smallest distances.  Values are z-normalised again as
    detection does, so the matches are the events detection finds.
    """
    first = shapelets[0]
    values = np.stack([s.values for s in shapelets])
    q = pad_block(znorm_candidates(values, bank.sigma_min))
    deltas = np.array([s.delta for s in shapelets])
    deltas = np.concatenate([deltas, np.full(q.shape[0] - deltas.shape[0], deltas[-1])])
    kind, param, euclid = rule
    out = _ksw.place_bank(
        q,
        np.array(first.dims, dtype=np.int64),
        bank.data,
        bank.stats(first.length),
        (bank.offsets, bank.lengths),
        deltas,
        (int(kind), int(param), bool(euclid)),
        events,
        int(cap),
        numba.get_num_threads(),
    )
    return out[: len(shapelets)]


def place_f1(found: np.ndarray, n_true: np.ndarray) -> np.ndarray:
    """Event F1 per shapelet of :func:`place_matches` output ``(C, N, 2)`` against ``n_true``.

    Examples
    --------
    >>> found = np.array([[[1, 1], [2, 0]]])  # one right match; two wrong ones
    >>> place_f1(found, np.array([1, 0])).round(3).tolist()
    [0.5]
    """
    tp = found[:, :, 1].sum(axis=1)
    fp = (found[:, :, 0] - found[:, :, 1]).sum(axis=1)
    fn = (n_true[None, :] - found[:, :, 1]).sum(axis=1)
    denom = 2 * tp + fp + fn
    return np.where(denom > 0, 2 * tp / np.maximum(denom, 1), 0.0)


def tune_delta(
    bank: SeriesBank,
    shp: Shapelet,
    rule: tuple[int, int, bool],
    events: tuple[np.ndarray, np.ndarray],
    n_true: np.ndarray,
    cap: int = 0,
) -> tuple[Shapelet, np.ndarray, float]:
    """Re-choose ``shp.delta`` among :data:`DELTA_SCALES` times it by place F1 (first on ties).

    Returns the shapelet (``delta_scale`` and ``place_f1`` in its
    provenance), its matches per training episode and its F1.
    """
    trial = [
        Shapelet(shp.label, shp.values, shp.dims, shp.delta * f, shp.info_gain, shp.density)
        for f in DELTA_SCALES
    ]
    found = place_matches(bank, trial, rule, events, cap)
    f1 = place_f1(found, n_true)
    k = int(np.argmax(f1))
    prov = dict(shp.provenance)
    prov.update(selection="place", place_f1=float(f1[k]), delta_scale=DELTA_SCALES[k])
    out = Shapelet(
        shp.label, shp.values, shp.dims, trial[k].delta, shp.info_gain, shp.density, prov
    )
    return out, found[k, :, 0].copy(), float(f1[k])


def add_stamp_candidates(
    cs: CandidateSet, stamps: Stamps, c: str, positives: np.ndarray, lengths: np.ndarray
) -> CandidateSet:
    """Return the candidates of ``c`` at its labelled times (:func:`stamp_starts`).

    The extrema candidates ``cs`` are dropped, unless ``stamps.extrema``
    keeps them beside the new ones.
    """
    eps, starts = stamp_starts(stamps, c, positives, lengths, cs.length)
    if stamps.extrema:
        eps = np.concatenate([cs.episodes, eps])
        starts = np.concatenate([cs.starts, starts])
    return CandidateSet(cs.dims, cs.length, eps, starts, int(eps.shape[0]))


def fit_stamps(supervision: str, series_list: object, events: object, data: Any) -> Stamps | None:
    """Return the checked labelled times of ``fit`` (``None`` with ``supervision="presence"``).

    ``events`` given to ``fit`` wins; else a :class:`~mtshapelets.Dataset`
    brings its episodes' events.  ``data`` is the checked ``TrainingData``.
    """
    if supervision != "timestamps":
        return None
    if events is None and isinstance(series_list, Dataset):
        events = series_list.events
    lengths = [s.shape[0] for s in data.series]
    checked = check_events(events, lengths, data.label_sets)  # type: ignore[arg-type]
    return Stamps.build(checked, data.classes)
