"""rosbag2 files: recording a run (MCAP or sqlite3) and reading one back, with rosbags.

Imports rosbags and the model, never rclpy or matplotlib; the node imports this part only
when it records.
"""

from skidsteer_sim.bag.reader import SERIES, BagReadError, Run, read_run
from skidsteer_sim.bag.writer import (
    BATCH_AGE,
    BATCH_ENTRIES,
    PARAMETERS_KEY,
    STORAGES,
    BagInfo,
    BagRecorder,
    BagSpec,
    BagWriterProcess,
    RecordingError,
    bag_spec,
    flush_storage,
)

__all__ = [
    "BATCH_AGE",
    "BATCH_ENTRIES",
    "PARAMETERS_KEY",
    "SERIES",
    "STORAGES",
    "BagInfo",
    "BagReadError",
    "BagRecorder",
    "BagSpec",
    "BagWriterProcess",
    "RecordingError",
    "Run",
    "bag_spec",
    "flush_storage",
    "read_run",
]
