"""mtshapelets: multidimensional time-series shapelets for contact events.

Learns one interpretable shapelet and distance threshold per event class from
episodes labelled only with *which* events happened, then finds every
occurrence in new recordings, offline and online (Stelter, Bartels and Beetz,
RA-L 2017).

Public names are imported lazily, so ``import mtshapelets`` is cheap and the
optional parts (plotting, ROS bags) cost nothing until used.

Examples
--------
Learn from 20 simulated wiping episodes, then find the events of the first:

>>> import mtshapelets as mts
>>> ds = mts.simulate_wiping(n_episodes=20, seed=0)
>>> det = mts.ShapeletEventDetector().fit(ds.series, ds.labels)
>>> found = {event.label for event in det.detect(ds.series[0])}
>>> found == set(ds.labels[0])
True
"""

from __future__ import annotations

import importlib
from typing import Any

__version__ = "0.1.0"

# public name -> module that defines it
_LAZY: dict[str, str] = {
    "Dataset": "mtshapelets.dataset",
    "Episode": "mtshapelets.dataset",
    "DataError": "mtshapelets.errors",
    "LayoutError": "mtshapelets.errors",
    "ModelError": "mtshapelets.errors",
    "MtsError": "mtshapelets.errors",
    "NotFittedError": "mtshapelets.errors",
    "znorm": "mtshapelets.distance",
    "distance_profile": "mtshapelets.distance",
    "bmd": "mtshapelets.distance",
    "bmd_matrix": "mtshapelets.distance",
    "Shapelet": "mtshapelets.shapelet",
    "Event": "mtshapelets.shapelet",
    "ShapeletEventDetector": "mtshapelets.detector",
    "StreamingDetector": "mtshapelets.streaming",
    "TimedEvent": "mtshapelets.streaming",
    "Gap": "mtshapelets.streaming",
    "TimeStampWarning": "mtshapelets.errors",
    "load_db_csv": "mtshapelets.io.dbcsv",
    "save_db_csv": "mtshapelets.io.dbcsv",
    "read_wrench_bag": "mtshapelets.io.bags",
    "from_aeon": "mtshapelets.io.aeon",
    "to_aeon": "mtshapelets.io.aeon",
    "from_dataframe": "mtshapelets.io.dataframe",
    "load_csv_dir": "mtshapelets.io.csvdir",
    "cross_validate": "mtshapelets.evaluation",
    "FoldRunner": "mtshapelets.evaluation",
    "evaluate_detector": "mtshapelets.evaluation",
    "match_events": "mtshapelets.evaluation",
    "simulate_wiping": "mtshapelets.simulation",
    "to_motion_frame": "mtshapelets.preprocessing",
    "resample": "mtshapelets.preprocessing",
    "resample_stamped": "mtshapelets.preprocessing",
    "warmup": "mtshapelets._warmup",
}

__all__ = sorted([*_LAZY, "__version__"])


def __getattr__(name: str) -> Any:
    try:
        module = _LAZY[name]
    except KeyError:
        raise AttributeError(f"module 'mtshapelets' has no attribute {name!r}") from None
    value = getattr(importlib.import_module(module), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
