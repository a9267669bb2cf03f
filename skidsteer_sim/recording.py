"""rosbag2 recording with rosbags (Jazzy typestore): raw CDR in, MCAP or sqlite3 out.

The node hands over messages already serialised (rclpy's own CDR serializer), so recording
costs a byte copy and an index entry per message.  Durability: every ``flush_period`` seconds
of simulated time the pending data is made durable (MCAP: the open chunk is closed and the
file flushed; sqlite3: the transaction is committed), so a hard crash loses at most that much;
a clean close (SIGINT, SIGTERM, end of scenario) writes the summary and metadata.yaml.
No ROS imports here.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

from rosbags.rosbag2 import StoragePlugin, Writer, WriterError
from rosbags.typesys import Stores, get_typestore

STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
PARAMETERS_KEY = "skidsteer_sim.parameters"  # custom_data: the run's parameters as YAML


class RecordingError(RuntimeError):
    """The bag cannot be created or written (the message names the path)."""


@dataclass(frozen=True)
class BagInfo:
    """What was written: messages per topic."""

    path: Path
    counts: dict[str, int]


class BagRecorder:
    """Writes messages of declared topics to a new rosbag2 at ``path``.

    An existing ``path`` is refused, never overwritten.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        topics: Mapping[str, str],
        storage: str = "mcap",
        flush_period: float = 1.0,
        custom_data: Mapping[str, str] | None = None,
    ) -> None:
        self.path = Path(path)
        if self.path.exists():
            message = (
                f"bag_path '{self.path}' exists already; refusing to overwrite it "
                "(choose a new bag_path or remove the old bag)"
            )
            raise RecordingError(message)
        if storage not in STORAGES:
            message = f"bag_storage '{storage}' is invalid: allowed is one of {sorted(STORAGES)}"
            raise RecordingError(message)
        self._flush_period_ns = round(flush_period * 1e9)
        self._next_flush_ns: int | None = None
        self._writer = Writer(self.path, version=9, storage_plugin=STORAGES[storage])
        for key, value in (custom_data or {}).items():
            self._writer.set_custom_data(key, value)
        typestore = get_typestore(Stores.ROS2_JAZZY)
        try:
            self._writer.open()
        except (OSError, WriterError) as error:
            raise RecordingError(
                f"bag_path '{self.path}': cannot create the bag: {error}"
            ) from error
        self._connections = {
            topic: self._writer.add_connection(topic, msgtype, typestore=typestore)
            for topic, msgtype in topics.items()
        }
        self.counts = dict.fromkeys(topics, 0)
        self._closed = False

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one serialised message of ``topic``, logged at ``stamp_ns`` (simulated)."""
        self._writer.write(self._connections[topic], stamp_ns, data)
        self.counts[topic] += 1
        if self._next_flush_ns is None:
            self._next_flush_ns = stamp_ns + self._flush_period_ns
        elif stamp_ns >= self._next_flush_ns:
            self.flush()
            self._next_flush_ns = stamp_ns + self._flush_period_ns

    def flush(self) -> None:
        """Make everything written so far durable (see the module docstring)."""
        storage = self._writer.storage
        close_chunk = getattr(storage, "close_chunk", None)
        pending = getattr(getattr(storage, "chunk", None), "bio", None)
        if close_chunk is not None and pending is not None and pending.tell():
            close_chunk()
        for handle in (getattr(storage, "bio", None), getattr(storage, "conn", None)):
            if handle is not None and hasattr(handle, "flush"):
                handle.flush()
            if handle is not None and hasattr(handle, "commit"):
                handle.commit()

    def close(self) -> BagInfo:
        """Write summary and metadata; idempotent."""
        if not self._closed:
            self._closed = True
            self._writer.close()
        return BagInfo(self.path, dict(self.counts))
