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

``supervision="auto"`` (issue 23, ``docs/decisions/mixed-supervision.md``)
reads what each episode carries: the times of a class where the episode has
them, its presence (and count, from a label multiset) where it does not.
Candidates come from the labelled times of the stamped episodes and from the
extrema of the other positive episodes; the near-ties and ``delta`` are
scored by one event F1 over every training episode (by place where the times
are known, by count where not: :meth:`Stamps.score`); the cap is the most
labelled events of the class in one training episode.  Without any times it
is ``"presence"``; with times on every labelled class of every episode it is
``"timestamps"``, exactly.

**Counts** (label multisets, ``{"wipe_start": 2}``) without times set the
count cap (the most labelled events in one training episode instead of the
most matches) and what the count selection expects of each episode
(:func:`counted`).
"""

from __future__ import annotations

import dataclasses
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
    "COUNT",
    "DELTA_SCALES",
    "PRESENCE",
    "TIMES",
    "Stamps",
    "add_stamp_candidates",
    "check_events",
    "counted",
    "fit_stamps",
    "place_f1",
    "place_matches",
    "stamp_offsets",
    "stamp_starts",
    "tune_delta",
]

#: factors of Alg. 3's ``delta`` that the place F1 chooses among (1.0 wins ties)
DELTA_SCALES = (1.0, 0.7, 0.8, 0.9, 1.1, 1.2, 1.35, 1.5)

#: what the labels of an episode say of one class: its times (an episode without the
#: class: none, known), how often it occurred, or only that it occurred
TIMES, COUNT, PRESENCE = 2, 1, 0


def check_events(
    events: Sequence[Mapping[str, Iterable[int]]] | None,
    lengths: Sequence[int],
    label_sets: Sequence[frozenset[str]],
    every: bool = True,
) -> list[dict[str, np.ndarray]]:
    """Check the event times of every training episode for ``supervision="timestamps"``.

    Every labelled class of every episode needs at least one time (unless
    ``every`` is false: ``supervision="auto"``), every time an integer inside
    its episode and every label a member of its episode's label set.
    Returns per episode ``label -> sorted unique indices``; each failure is
    one ``DataError`` naming episode, label and index.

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
        for lab in sorted(labs) if every else ():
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
    #: mixed labels (``supervision="auto"``, counts): per class and episode what is
    #: known (:data:`TIMES`, :data:`COUNT`, :data:`PRESENCE`); ``None``: every time
    known: dict[str, np.ndarray] | None = None
    #: with ``known``: per class and episode the events expected where the times
    #: are not known (the count; 1 for presence only; 0 without the class)
    want: dict[str, np.ndarray] | None = None
    #: with ``known``: the extrema candidates of the positive episodes without times
    #: join those at the labelled times (``docs/decisions/mixed-supervision.md``)
    fill: bool = True
    #: with ``known``: the episodes without times count in the F1 of the near-ties
    #: and of ``delta`` (by count); off: the episodes whose times are known alone
    by_count: bool = True
    #: with ``known``: the times choose the shapelet (candidates at them, near-ties
    #: and ``delta`` by :meth:`score`); off: the shapelet is learned from the label
    #: sets, and the times and counts set the count cap alone
    place: bool = True
    #: with ``known``: in an episode known by presence alone (how often is unknown), the
    #: matches after the first are not counted against a candidate (the cap bounds them)
    extra_free: bool = True
    #: with ``known``: a class with fewer positive episodes with times than this keeps
    #: the shapelet of best information gain (near-ties and ``delta`` not re-chosen)
    min_timed: int = 0

    def n_timed(self, c: str) -> int:
        """Return how many training episodes of ``c`` have its times."""
        return int((self.n_true(c) > 0).sum())

    def cap(self, c: str) -> int:
        """Return the most labelled events of ``c`` in one training episode (at least 1).

        With mixed labels: over the episodes whose times or count are known;
        0 where there is none (the cap then comes from the matches).
        """
        if self.known is None:
            return max(1, int(self.n_true(c).max(initial=0)))
        level = self.known[c]
        n = np.where(level == TIMES, self.n_true(c), self.want[c])  # type: ignore[index]
        labelled = n[(level != PRESENCE) & (n > 0)]
        return max(1, int(labelled.max())) if labelled.shape[0] else 0

    @property
    def counted(self) -> bool:
        """Whether any training episode's labels say how often a class occurred."""
        return self.known is not None and any((k == COUNT).any() for k in self.known.values())

    @property
    def has_times(self) -> bool:
        """Whether any training episode has a labelled time."""
        return any(idx.shape[0] for _, idx in self.csr.values())

    def timed(self, c: str) -> np.ndarray:
        """Per episode: whether the times of ``c`` are known (all of them without ``known``)."""
        if self.known is None:
            return np.ones(self.n_true(c).shape[0], dtype=bool)
        return self.known[c] == TIMES

    def score(self, found: np.ndarray, c: str) -> np.ndarray:
        """Event F1 of :func:`place_matches` output ``found`` ``(C, N, 2)`` for class ``c``.

        By place (:func:`place_f1`) where the times are known; where not, by
        count as the count selection scores (``tp = min(m, want)``, ``fp =
        max(m - want, 0)``, ``fn = max(want - m, 0)``), in one F1; where only
        presence is known, matches after the first are no false positives
        (``extra_free``: how often is unknown, and the cap bounds them).

        Examples
        --------
        >>> labels = [frozenset({"a"}), frozenset({"a"})]
        >>> st = counted([{}, {"a": 2}], labels, ["a"], [{"a": np.array([3])}, {}])
        >>> found = np.array([[[2, 1], [2, 0]]])  # 1 of 2 matches right; 2 of the 2 counted
        >>> st.score(found, "a").round(3).tolist()
        [0.857]
        """
        n_true = self.n_true(c)
        if self.known is None:
            return place_f1(found, n_true)
        t = self.timed(c)
        m, h = found[:, :, 0], found[:, :, 1]
        want = self.want[c][~t][None, :]  # type: ignore[index]
        mu = m[:, ~t]
        extra = np.maximum(mu - want, 0)
        if self.extra_free:
            extra = np.where(self.known[c][~t][None, :] == PRESENCE, 0, extra)  # type: ignore[index]
        if not self.by_count:
            want, mu, extra = want[:, :0], mu[:, :0], extra[:, :0]
        tp = h[:, t].sum(axis=1) + np.minimum(mu, want).sum(axis=1)
        fp = (m - h)[:, t].sum(axis=1) + extra.sum(axis=1)
        fn = (n_true[None, t] - h[:, t]).sum(axis=1) + np.maximum(want - mu, 0).sum(axis=1)
        denom = 2 * tp + fp + fn
        return np.where(denom > 0, 2 * tp / np.maximum(denom, 1), 0.0)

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
    score: Any = None,
) -> tuple[Shapelet, np.ndarray, float]:
    """Re-choose ``shp.delta`` among :data:`DELTA_SCALES` times it by place F1 (first on ties).

    Returns the shapelet (``delta_scale`` and ``place_f1`` in its
    provenance), its matches per training episode and its F1.  ``score``:
    the F1 of :func:`place_matches` output (default :func:`place_f1` against
    ``n_true``; mixed labels: :meth:`Stamps.score`).
    """
    trial = [
        Shapelet(shp.label, shp.values, shp.dims, shp.delta * f, shp.info_gain, shp.density)
        for f in DELTA_SCALES
    ]
    found = place_matches(bank, trial, rule, events, cap)
    f1 = place_f1(found, n_true) if score is None else score(found)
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
    elif stamps.known is not None and stamps.fill:  # the extrema of episodes without times
        keep = ~stamps.timed(c)[cs.episodes]
        eps = np.concatenate([cs.episodes[keep], eps])
        starts = np.concatenate([cs.starts[keep], starts])
    return CandidateSet(cs.dims, cs.length, eps, starts, int(eps.shape[0]))


def counted(
    counts: Sequence[Mapping[str, int]],
    label_sets: Sequence[frozenset[str]],
    classes: Iterable[str],
    events: Sequence[Mapping[str, np.ndarray]] | None = None,
) -> Stamps:
    """Return the mixed labels of the training episodes: times, counts, presence.

    Per class and episode: :data:`TIMES` where ``events`` has all its times
    (an episode without the class too), else :data:`COUNT` where ``counts``
    says how often, else :data:`PRESENCE`; ``want`` the count (1 for
    presence, 0 without the class).  Incomplete times (fewer than the count)
    are dropped: the class counts there.

    Examples
    --------
    >>> st = counted([{"a": 3}, {}], [frozenset({"a"}), frozenset({"a"})], ["a"])
    >>> st.known["a"].tolist(), st.want["a"].tolist(), st.cap("a"), st.has_times
    ([1, 0], [3, 1], 3, False)
    """
    classes = tuple(classes)
    n = len(label_sets)
    events = [{} for _ in range(n)] if events is None else events
    kept: list[dict[str, np.ndarray]] = []
    for ev, cnt in zip(events, counts, strict=True):
        kept.append({c: t for c, t in ev.items() if t.shape[0] >= cnt.get(c, 0)})
    out = Stamps.build(kept, classes)
    known, want = {}, {}
    for c in classes:
        pos = np.array([c in labs for labs in label_sets])
        timed = ~pos | np.array([c in ev for ev in kept])
        cnt = np.array([cnt.get(c, 0) for cnt in counts], dtype=np.int64)
        known[c] = np.where(timed, TIMES, np.where(cnt > 0, COUNT, PRESENCE)).astype(np.int8)
        want[c] = np.where(pos & ~timed, np.maximum(cnt, 1), 0).astype(np.int64)
    return dataclasses.replace(out, known=known, want=want)


def fit_stamps(supervision: str, series_list: object, events: object, data: Any) -> Stamps | None:
    """Return the checked labels ``fit`` learns from beyond the label sets (``None``: none).

    ``"timestamps"``: the times of every labelled class.  ``"auto"``: the
    times where an episode has them, the counts and presence elsewhere
    (:func:`counted`); every class of every episode timed gives exactly
    ``"timestamps"``' labels, no time at all ``"presence"``'s.
    ``"presence"``: the counts of label multisets, if any (without times).
    ``events`` given to ``fit`` wins; else a :class:`~mtshapelets.Dataset`
    brings its episodes' events.  ``data`` is the checked ``TrainingData``.
    """
    n = len(data.series)
    counts = data.counts or [{} for _ in range(n)]
    if supervision == "presence":
        return None if data.counts is None else counted(counts, data.label_sets, data.classes)
    if events is None and isinstance(series_list, Dataset):
        events = series_list.events
    lengths = [s.shape[0] for s in data.series]
    if supervision == "timestamps":
        checked = check_events(events, lengths, data.label_sets)  # type: ignore[arg-type]
        return Stamps.build(checked, data.classes)
    if events is None:
        events = [{} for _ in range(n)]
    checked = check_events(events, lengths, data.label_sets, every=False)  # type: ignore[arg-type]
    mixed = counted(counts, data.label_sets, data.classes, checked)
    if not mixed.has_times:
        return None if data.counts is None else mixed
    if all((lvl == TIMES).all() for lvl in mixed.known.values()):  # type: ignore[union-attr]
        return Stamps.build(checked, data.classes)  # every time known: "timestamps"
    return mixed
