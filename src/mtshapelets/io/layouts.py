"""The data layouts users bring, one call each, to a :class:`~mtshapelets.Dataset`.

=====================  ==============================================  ======================
Layout                 What it is                                      Call
=====================  ==============================================  ======================
aeon ``numpy3D``       array ``(n_cases, n_channels, n_timepoints)``   :func:`from_aeon`
aeon ``np-list``       list of ``(n_channels, n_timepoints_i)``        :func:`from_aeon`
aeon ``numpy2D``       array ``(n_cases, n_timepoints)``, one channel  :func:`from_aeon`
pandas long format     one row per sample, an episode-id column        :func:`from_dataframe`
folder of CSV files    one CSV per episode plus ``labels.csv``         :func:`load_csv_dir`
=====================  ==============================================  ======================

:func:`to_aeon` goes back to aeon's layouts.  Each loader returns a
:class:`~mtshapelets.Dataset`, which :meth:`ShapeletEventDetector.fit
<mtshapelets.ShapeletEventDetector.fit>`, ``predict`` and ``transform`` take
as it is; its ``series`` are ``(n_timepoints, n_channels)`` arrays.

Every layout reads labels the same way (:mod:`mtshapelets.io.labels`): each
comes back as a ``str``, a collection of labels is a *set* (the episode had
several events), and a missing value or an empty collection means no event.

pandas is needed by :func:`from_dataframe` only and imported there (the
``pandas`` extra); aeon is never imported: its collections are numpy arrays.

Each layout has its own module, :mod:`mtshapelets.io.aeon`,
:mod:`mtshapelets.io.dataframe` and :mod:`mtshapelets.io.csvdir`; this one
re-exports their calls, with :func:`label_set` and :data:`LABEL_SEPARATOR`.
"""

from __future__ import annotations

from mtshapelets.io.aeon import from_aeon, to_aeon
from mtshapelets.io.csvdir import load_csv_dir
from mtshapelets.io.dataframe import from_dataframe
from mtshapelets.io.labels import LABEL_SEPARATOR, label_set

__all__ = [
    "LABEL_SEPARATOR",
    "from_aeon",
    "from_dataframe",
    "label_set",
    "load_csv_dir",
    "to_aeon",
]
