"""The learned objects: :class:`Shapelet` (one per class) and :class:`Event`."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Event", "Shapelet", "by_shape"]


@dataclass(frozen=True, eq=False)
class Shapelet:
    """A multidimensional time-series shapelet ``S = (s, delta, c)``.

    Parameters
    ----------
    label : str
        The event class ``c`` it detects.
    values : ndarray of shape (l, k)
        The z-normalised shapelet ``s``, one column per dimension in ``dims``.
    dims : tuple of int
        Indices of the series dimensions the shapelet uses (sorted).
    delta : float
        Distance threshold: a series with ``BMD < delta`` belongs to ``label``.
    info_gain : float
        Information gain of the split ``BMD < delta`` on the training set.
    density : float
        Tie-breaker: the class-conditional density at ``delta`` (lower wins).
    provenance : dict
        Where the shapelet came from (training episode, offset, ...).

    Examples
    --------
    >>> import numpy as np
    >>> s = Shapelet("push", np.zeros((16, 2)), (0, 2), delta=0.4, info_gain=0.9, density=0.1)
    >>> s.length, s.dims
    (16, (0, 2))
    """

    label: str
    values: np.ndarray
    dims: tuple[int, ...]
    delta: float
    info_gain: float
    density: float
    provenance: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        values = np.ascontiguousarray(np.asarray(self.values, dtype=np.float64))
        if values.ndim != 2 or values.shape[0] < 1:
            raise ValueError(f"shapelet values must have shape (l, k), got {values.shape}")
        dims = tuple(int(d) for d in self.dims)
        if len(dims) != values.shape[1]:
            raise ValueError(f"shapelet has {values.shape[1]} columns but {len(dims)} dims {dims}")
        object.__setattr__(self, "values", values)
        object.__setattr__(self, "dims", dims)
        object.__setattr__(self, "delta", float(self.delta))
        object.__setattr__(self, "info_gain", float(self.info_gain))
        object.__setattr__(self, "density", float(self.density))

    @property
    def length(self) -> int:
        """Shapelet length ``l = len(s)`` in samples."""
        return int(self.values.shape[0])

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Shapelet):
            return NotImplemented
        return (
            self.label == other.label
            and self.dims == other.dims
            and np.array_equal(self.values, other.values)
            and self.delta == other.delta
            and self.info_gain == other.info_gain
            and self.density == other.density
            and self.provenance == other.provenance
        )

    __hash__ = None  # type: ignore[assignment]


def by_shape(shapelets: Sequence[Shapelet]) -> dict[tuple[tuple[int, ...], int], list[int]]:
    """Return the indices of ``shapelets`` by ``(dims, length)``, the shortest length first.

    Shapelets of one group share one kernel call; going length by length lets
    a bank that holds one length's window statistics compute each once.

    Examples
    --------
    >>> s = [Shapelet("a", np.zeros((n, 1)), (0,), 1.0, 0.5, 0.1) for n in (5, 3, 5)]
    >>> by_shape(s)
    {((0,), 3): [1], ((0,), 5): [0, 2]}
    """
    groups: dict[tuple[tuple[int, ...], int], list[int]] = {}
    for k, s in enumerate(shapelets):
        groups.setdefault((s.dims, s.length), []).append(k)
    return dict(sorted(groups.items(), key=lambda kv: kv[0][1]))


@dataclass(frozen=True)
class Event:
    """One detected occurrence of an event class.

    Parameters
    ----------
    label : str
        The event class.
    index : int
        Sample index of the event: the centre of the matched window,
        ``offset + len(s) // 2``.
    distance : float
        The distance-profile value at the match (below the class's ``delta``).
    latency : int or None
        Online detection only: samples between ``index`` and the sample whose
        arrival confirmed the event.  ``None`` for offline detection.

    Examples
    --------
    >>> Event("push", 42, 0.12)
    Event(label='push', index=42, distance=0.12, latency=None)
    """

    label: str
    index: int
    distance: float
    latency: int | None = None
