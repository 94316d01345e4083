"""Reading and writing data: db.csv, ROS bags and the layouts users bring.

The layouts are aeon collections, pandas long frames and CSV folders
(:mod:`mtshapelets.io.layouts`), one module each (``io.aeon``,
``io.dataframe``, ``io.csvdir``), whose labels ``io.labels`` reads.

``rosbags`` (the ``bags`` extra) is imported only when a bag is read and
pandas (the ``pandas`` extra) only by :func:`from_dataframe`, so this
package works without them.
"""

from __future__ import annotations

from mtshapelets.io.aeon import from_aeon, to_aeon
from mtshapelets.io.bags import WrenchRecording, read_wrench_bag, wrench_topic
from mtshapelets.io.csvdir import load_csv_dir
from mtshapelets.io.dataframe import from_dataframe
from mtshapelets.io.dbcsv import load_db_csv, save_db_csv

__all__ = [
    "WrenchRecording",
    "from_aeon",
    "from_dataframe",
    "load_csv_dir",
    "load_db_csv",
    "read_wrench_bag",
    "save_db_csv",
    "to_aeon",
    "wrench_topic",
]
