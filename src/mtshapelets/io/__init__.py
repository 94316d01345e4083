"""Reading and writing data: ``db.csv`` files and ROS bags of wrench messages.

``rosbags`` (the ``bags`` extra) is imported only when a bag is read, so
this package works without it.
"""

from __future__ import annotations

from mtshapelets.io.bags import WrenchRecording, read_wrench_bag, wrench_topic
from mtshapelets.io.dbcsv import load_db_csv, save_db_csv

__all__ = ["WrenchRecording", "load_db_csv", "read_wrench_bag", "save_db_csv", "wrench_topic"]
