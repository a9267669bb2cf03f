"""Fixed-layout CDR encoders for the messages the node publishes every tick.

rclpy's ``serialize_message`` walks the Python message objects field by field, which costs
more than the physics of a tick (``bench/`` measures both).  These messages have a layout
fixed by the frame ids and joint names, so each encoder builds the constant part once and
packs the numbers with one ``struct`` call.  The bytes are plain little-endian CDR with the
standard encapsulation header, as rmw_fastrtps and rosbag2 expect, with zero padding (so
runs are byte-identical); the tests decode them with rosbags and compare field by field.
Standard library only.
"""

from __future__ import annotations

import struct
from collections.abc import Sequence

ENCAPSULATION = b"\x00\x01\x00\x00"  # CDR, little endian
_STAMP = struct.Struct("<iI")
_FLOAT64 = struct.Struct("<d")


def _string(text: str, offset: int) -> tuple[bytes, int]:
    """A CDR string at payload ``offset`` (aligned to 4): its bytes and the next offset."""
    data = text.encode() + b"\x00"
    pad = -offset % 4
    chunk = b"\x00" * pad + struct.pack("<I", len(data)) + data
    return chunk, offset + len(chunk)


def _align(offset: int, size: int) -> bytes:
    return b"\x00" * (-offset % size)


def float64(value: float) -> bytes:
    """std_msgs/msg/Float64."""
    return ENCAPSULATION + _FLOAT64.pack(value)


def clock(sec: int, nanosec: int) -> bytes:
    """rosgraph_msgs/msg/Clock."""
    return ENCAPSULATION + _STAMP.pack(sec, nanosec)


class _Stamped:
    """A message that starts with std_msgs/Header, then strings, then doubles."""

    def __init__(self, frame_id: str, strings: Sequence[str], doubles: int) -> None:
        offset = _STAMP.size
        middle = b""
        for text in (frame_id, *strings):
            chunk, offset = _string(text, offset)
            middle += chunk
        self._middle = middle + _align(offset, 8)
        self._doubles = struct.Struct(f"<{doubles}d")

    def encode(self, sec: int, nanosec: int, values: Sequence[float]) -> bytes:
        """The message with this stamp and these doubles (in field order)."""
        return (
            ENCAPSULATION + _STAMP.pack(sec, nanosec) + self._middle + self._doubles.pack(*values)
        )


class OdometryEncoder(_Stamped):
    """nav_msgs/msg/Odometry: pose (7), pose covariance (36), twist (6), twist covariance (36)."""

    def __init__(self, frame_id: str, child_frame_id: str) -> None:
        super().__init__(frame_id, (child_frame_id,), 85)


class PointStampedEncoder(_Stamped):
    """geometry_msgs/msg/PointStamped: point (3)."""

    def __init__(self, frame_id: str) -> None:
        super().__init__(frame_id, (), 3)


class JointStateEncoder:
    """sensor_msgs/msg/JointState with fixed names: position, velocity, effort per joint."""

    def __init__(self, frame_id: str, names: Sequence[str]) -> None:
        count = len(names)
        offset = _STAMP.size
        head, offset = _string(frame_id, offset)
        head += _align(offset, 4) + struct.pack("<I", count)
        offset += -offset % 4 + 4
        for name in names:
            chunk, offset = _string(name, offset)
            head += chunk
        # Each double sequence: uint32 count (aligned 4), then the doubles (aligned 8).
        self._head = head
        self._sequences: list[tuple[bytes, struct.Struct]] = []
        for _field in range(3):
            prefix = _align(offset, 4) + struct.pack("<I", count)
            offset += len(prefix)
            prefix += _align(offset, 8)
            offset += -offset % 8 + 8 * count
            self._sequences.append((prefix, struct.Struct(f"<{count}d")))

    def encode(
        self,
        sec: int,
        nanosec: int,
        position: Sequence[float],
        velocity: Sequence[float],
        effort: Sequence[float],
    ) -> bytes:
        """The message with this stamp and these joint values."""
        parts = [ENCAPSULATION, _STAMP.pack(sec, nanosec), self._head]
        for (prefix, packer), values in zip(
            self._sequences, (position, velocity, effort), strict=True
        ):
            parts.append(prefix)
            parts.append(packer.pack(*values))
        return b"".join(parts)


class ImuEncoder(_Stamped):
    """sensor_msgs/msg/Imu: orientation, angular velocity, linear acceleration (4, 3, 3).

    Each followed by its 3x3 covariance (9 doubles).
    """

    def __init__(self, frame_id: str) -> None:
        super().__init__(frame_id, (), 37)


class TransformsEncoder:
    """tf2_msgs/msg/TFMessage of fixed (parent, child) frame pairs, all with one stamp."""

    def __init__(self, frames: Sequence[tuple[str, str]]) -> None:
        offset = 4  # after the sequence length
        layout = "<I"
        self._middles: list[bytes] = []
        for parent, child in frames:
            middle, end = b"", offset + _STAMP.size  # stamp: aligned 4, as every offset here
            for text in (parent, child):
                chunk, end = _string(text, end)
                middle += chunk
            middle += _align(end, 8)
            end += -end % 8 + 7 * 8  # translation (3) and rotation (4) doubles
            layout += f"iI{len(middle)}s7d"
            self._middles.append(middle)
            offset = end
        self.count = len(frames)
        self._packer = struct.Struct(layout)

    def encode(self, sec: int, nanosec: int, transforms: Sequence[Sequence[float]]) -> bytes:
        """The message: per transform, translation x, y, z and rotation x, y, z, w."""
        values: list[object] = [self.count]
        for middle, transform in zip(self._middles, transforms, strict=True):
            values += (sec, nanosec, middle, *transform)
        return ENCAPSULATION + self._packer.pack(*values)
