"""Selection against the nearest other class (issue 12.3): ``selection="nearest"``.

Information gain scores a candidate of class ``c`` against every episode
without ``c`` at once.  When a few of those episodes belong to one similar
class ``c'`` (a force increase and a touch-down share a step), a shapelet
that also fires in them loses little gain: they are a small part of all
negatives.  This selection keeps the near-ties of the best gain (the pool
of the count selection, ``gain_slack`` / ``pool_size``) and picks among them
the one that best separates ``c`` from its nearest other class:

1. the *nearest* class ``c'`` is the class whose episodes without ``c``
   the gain-best candidate fires in at the highest rate (its BMD below its
   ``delta``); none when it fires in no such episode;
2. every near-tie gets the information gain, at its own ``delta``, of the
   split of ``{episodes with c}`` against ``{episodes with c' and not c}``
   (:func:`pair_gain`);
3. the near-tie of highest ``gain + PAIR_WEIGHT * pair gain`` wins; ties:
   gain, density, Alg. 1's order, as the gain selection breaks them.

Without a nearest class the gain-best candidate wins, as with
``selection="gain"``.  Only the choice among candidates changes, never the
thresholds or detection, so streaming equals offline detection as for the
gain selection.  :mod:`mtshapelets.learning.search` calls :func:`select_nearest`
once per class after the search.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from mtshapelets._bank import SeriesBank
from mtshapelets.learning.thresholds import information_gain
from mtshapelets.shapelet import Shapelet, by_shape

__all__ = ["PAIR_WEIGHT", "nearest_class", "pair_gain", "pool_distances", "select_nearest"]

#: weight of the pair gain against the gain on all episodes: the best of the
#: weights 1, 0.25 and 0.1 on the development folds
#: (docs/decisions/nearest-class.md); the pair gains of the near-ties spread
#: over tenths of a bit, their gains over at most ``gain_slack``
PAIR_WEIGHT = 0.1


def nearest_class(
    fired: np.ndarray, y: Mapping[str, np.ndarray], c: str, min_rate: float = 0.0
) -> tuple[str | None, float]:
    """Return the class whose episodes without ``c`` are ``fired`` at the highest rate.

    ``fired`` marks the training episodes where a shapelet of ``c`` matches.
    The rate, not the number: a class present in most episodes (a wipe's
    touch-down) holds most of any shapelet's false matches and is not
    thereby similar.  Ties: more fired episodes, then the name.  Returns
    the class and its rate; ``(None, rate)`` when no class reaches
    ``min_rate`` or it fires in no episode of another class without ``c``.

    Examples
    --------
    >>> import numpy as np
    >>> y = {"a": np.array([1, 1, 0, 0, 0], bool), "b": np.array([0, 0, 1, 1, 0], bool),
    ...      "e": np.array([0, 0, 0, 1, 1], bool)}
    >>> nearest_class(np.array([1, 1, 1, 0, 0], bool), y, "a")
    ('b', 0.5)
    >>> nearest_class(np.array([1, 1, 1, 0, 0], bool), y, "a", min_rate=0.6)
    (None, 0.5)
    >>> nearest_class(np.array([1, 1, 0, 0, 0], bool), y, "a")
    (None, 0.0)
    """
    yc = y[c]
    best: tuple[int, float, str] | None = None
    for other in sorted(y):
        if other == c:
            continue
        neg = y[other] & ~yc
        hits = int((fired & neg).sum())
        if hits == 0:
            continue
        key = (hits / int(neg.sum()), hits, other)
        if best is None or key[:2] > best[:2]:
            best = key
    if best is None:
        return None, 0.0
    return (best[2] if best[0] >= min_rate else None), best[0]


def pair_gain(dist: np.ndarray, delta: float, pos: np.ndarray, neg: np.ndarray) -> float:
    """Information gain (bits) of ``dist < delta`` on the episodes ``pos`` against ``neg``.

    Examples
    --------
    >>> import numpy as np
    >>> d = np.array([0.1, 0.2, 0.3, 0.9, 0.95])
    >>> pos = np.array([1, 1, 0, 0, 0], bool); neg = np.array([0, 0, 1, 1, 0], bool)
    >>> pair_gain(d, 0.25, pos, neg), round(pair_gain(d, 0.5, pos, neg), 3)
    (1.0, 0.311)
    """
    keep = pos | neg
    return information_gain(dist[keep], pos[keep], delta)


def pool_distances(bank: SeriesBank, shapelets: Sequence[Shapelet], euclid: bool) -> np.ndarray:
    """BMD ``(len(shapelets), N)`` of each shapelet to every series of ``bank``.

    The shapelets' values are the z-normalised candidates the search scored,
    so these are the distances their thresholds were trained on.  Computed
    length by length (a bank may hold one length's window statistics).
    """
    out = np.empty((len(shapelets), len(bank)))
    for (dims, _), rows in by_shape(shapelets).items():
        q = np.ascontiguousarray(np.stack([shapelets[k].values.T for k in rows]))
        out[rows] = bank.bmd(q, np.array(dims, dtype=np.int64), euclid)
    return out


def select_nearest(
    bank: SeriesBank,
    y: Mapping[str, np.ndarray],
    c: str,
    entries: Sequence[Any],
    euclid: bool,
    dist: np.ndarray | None = None,
) -> Shapelet:
    """Pick the near-tie of ``c`` that best separates ``c`` from its nearest other class.

    ``entries`` are the near-ties (``ig``, ``dens``, ``rank``, ``shapelet``),
    the gain-best first-ranked by ``(-ig, dens, rank)``.  The chosen
    shapelet's provenance records ``selection``, ``nearest_class``, the
    gain-best candidate's ``nearest_rate`` of matches in it, the chosen
    one's ``pair_gain`` and ``near_ties``.  ``dist``: the
    :func:`pool_distances` of the entries' shapelets, in the order of
    ``entries``, when already computed.
    """
    order = sorted(range(len(entries)), key=lambda k: _gain_key(entries[k]))
    shapelets = [entries[k].shapelet for k in order]
    if dist is None:
        dist = pool_distances(bank, shapelets, euclid)
    else:
        dist = dist[order]
    deltas = np.array([s.delta for s in shapelets])
    near, rate = nearest_class(dist[0] < deltas[0], y, c)
    pick, gain = 0, None
    if near is not None:
        pos, neg = y[c], y[near] & ~y[c]
        pairs = [pair_gain(dist[k], deltas[k], pos, neg) for k in range(len(shapelets))]
        # equal scores keep the gain selection's order (the earlier wins)
        pick = max(range(len(pairs)), key=lambda k: (_score(entries[order[k]].ig, pairs[k]), -k))
        gain = pairs[pick]
    shp = shapelets[pick]
    prov = dict(shp.provenance)
    prov.update(
        selection="nearest",
        nearest_class=near,
        nearest_rate=rate,
        pair_gain=gain,
        near_ties=len(entries),
    )
    return Shapelet(shp.label, shp.values, shp.dims, shp.delta, shp.info_gain, shp.density, prov)


def _score(gain: float, pair: float) -> float:
    """Return what the near-ties compete on: gain on all episodes plus the pair gain."""
    return gain + PAIR_WEIGHT * pair


def _gain_key(entry: Any) -> tuple:
    """Return the gain selection's order: higher gain, lower density, earlier in Alg. 1."""
    return (-entry.ig, entry.dens, entry.rank)
