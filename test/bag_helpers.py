"""Bags compared field by field (rosbags re-encodes, so CDR padding cannot differ)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def canonical_messages(bag: Path) -> list[tuple[str, int, bytes]]:
    """Every message decoded and re-encoded by rosbags, which zeroes CDR padding.

    The one wall-clock value, diagnostics' real_time_factor, is blanked.  rclpy's serializer
    leaves alignment padding uninitialised (seen here: two bytes after a frame_id differ
    between runs), so raw bytes can differ where no field does.
    """
    canonical = []
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        for connection, timestamp, raw in reader.messages():
            message: Any = reader.deserialize(raw, connection.msgtype)
            if connection.topic == "/diagnostics":
                for value in message.status[0].values:
                    if value.key == "real_time_factor":
                        value.value = ""
            data = bytes(TYPESTORE.serialize_cdr(message, connection.msgtype))
            canonical.append((connection.topic, timestamp, data))
    return canonical
