"""Read the calibration's streams from a rosbag2 (MCAP or sqlite3): wheels, reference, commands.

Any bag, not only the simulator's: the topics are named by the caller.  Messages are read one
at a time and only their numbers kept, so memory grows with the samples, not the messages.
Stamped messages are placed at their header stamp (the log time if the stamps are all zero);
commands at their log time.  A sample with a non-finite value is skipped and counted.  A
JointState that carries no velocities gives the wheel speeds by differentiating its angles.
"""

from __future__ import annotations

import math
from array import array
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.highlevel import AnyReader

from skidsteer_sim.bag.reader import BagReadError, messages_of, open_bag, topic_types
from skidsteer_sim.calibration.recording import Streams
from skidsteer_sim.model import wheel_speeds_for_twist

JOINT_STATE = "sensor_msgs/msg/JointState"
ODOMETRY = "nav_msgs/msg/Odometry"
FLOAT64 = "std_msgs/msg/Float64"
TWISTS = ("geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped")
NS = 1e-9


@dataclass(frozen=True)
class Topics:
    """What to read: topic names (with or without the leading slash) and the robot's facts.

    ``commands`` is a prefix with ``/left`` and ``/right`` Float64 topics, or a Twist /
    TwistStamped topic (then ``wheel_radius`` and ``track`` turn it into wheel speeds).
    """

    wheels: str
    reference: str
    joint_names: Sequence[str]
    commands: str | None = None
    wheel_radius: float = 1.0
    track: float = 1.0


def absolute(topic: str) -> str:
    """The topic with exactly one leading slash."""
    return "/" + topic.strip().lstrip("/")


def read_streams(path: Path, topics: Topics) -> Streams:
    """The streams of ``topics`` in the bag at ``path`` (BagReadError naming what is wrong)."""
    reader = open_bag(path)
    try:
        return _read(reader, path, topics)
    finally:
        reader.close()


def _require(
    types: dict[str, str], path: Path, option: str, topic: str, wanted: Sequence[str]
) -> None:
    if topic not in types:
        raise BagReadError(
            f"BAG '{path}' has no topic {topic} ({option}); its topics: "
            f"{', '.join(sorted(types)) or 'none'}"
        )
    if types[topic] not in wanted:
        raise BagReadError(
            f"BAG '{path}': {topic} ({option}) is {types[topic]}, expected {' or '.join(wanted)}"
        )


class _Collected:
    """Times and values per stream, as read."""

    def __init__(self) -> None:
        # Flat arrays of doubles (8 bytes a number): stamp, log time, then the values.
        self.wheels = array("d")  # ..., left, right
        self.angles = array("d")  # ..., left, right: a driver that publishes no velocity
        self.twist = array("d")  # ..., vx, vy, yaw rate
        self.left: list[tuple[float, float]] = []
        self.right: list[tuple[float, float]] = []
        self.skipped = 0


def _read(reader: AnyReader, path: Path, topics: Topics) -> Streams:
    types = topic_types(reader)
    wheels, reference = absolute(topics.wheels), absolute(topics.reference)
    _require(types, path, "--wheels", wheels, (JOINT_STATE,))
    _require(types, path, "--reference", reference, (ODOMETRY,))
    command_topics = _command_topics(types, path, topics.commands)
    names = {wheels, reference, *command_topics}
    connections = [connection for connection in reader.connections if connection.topic in names]
    collected = _Collected()
    indices: list[int] | None = None
    for connection, timestamp, raw in messages_of(reader, path, connections):
        message: Any = reader.deserialize(raw, connection.msgtype)
        topic, log_time = connection.topic, timestamp * NS
        if topic == wheels:
            if indices is None:
                indices = _joint_indices(list(message.name), topics.joint_names, wheels)
            _wheel_sample(collected, message, indices, log_time)
        elif topic == reference:
            _reference_sample(collected, message, log_time)
        else:
            _command_sample(collected, message, command_topics[topic], log_time, topics)
    return _streams(path, collected, topics.commands is not None, (wheels, reference))


def _command_topics(types: dict[str, str], path: Path, prefix: str | None) -> dict[str, str]:
    """Topic -> 'left', 'right' or 'twist' for the commands (empty without them)."""
    if prefix is None:
        return {}
    base = absolute(prefix)
    if types.get(base) in TWISTS:
        return {base: "twist"}
    if base in types:
        raise BagReadError(f"BAG '{path}': {base} (--commands) is {types[base]}, expected a "
                           f"prefix of {base}/left and {base}/right or a Twist topic")  # fmt: skip
    sides = {f"{base}/left": "left", f"{base}/right": "right"}
    for topic in sides:
        _require(types, path, "--commands", topic, (FLOAT64,))
    return sides


def _joint_indices(names: list[str], wanted: Sequence[str], topic: str) -> list[int]:
    unknown = [name for name in wanted if name not in names]
    if unknown:
        raise BagReadError(
            f"{topic} has no joint {', '.join(unknown)} (wheel_joint_names in the params file: "
            f"{list(wanted)}); its joints: {names}"
        )
    return [names.index(name) for name in wanted]


def _stamp(message: Any) -> float:
    return float(message.header.stamp.sec) + NS * float(message.header.stamp.nanosec)


def _wheel_sample(collected: _Collected, message: Any, indices: list[int], log_time: float) -> None:
    """Each side's mean wheel speed, and its mean angle where the message has positions.

    A JointState without velocities gives its angles alone.
    """
    has_speeds = len(message.velocity) > max(indices)
    speeds = _sides(message.velocity, indices)
    angles = _sides(message.position, indices)
    if (speeds is None and has_speeds) or (speeds is None and angles is None):
        collected.skipped += 1  # a non-finite (or missing) value: the whole sample
        return
    stamp = _stamp(message)
    if speeds is not None:
        collected.wheels.extend((stamp, log_time, *speeds))
    if angles is not None:
        collected.angles.extend((stamp, log_time, *angles))


def _sides(values: Any, indices: list[int]) -> tuple[float, float] | None:
    """(left, right) means of the joints' values (None: too few, or not finite)."""
    if len(values) <= max(indices):
        return None
    per_side = len(indices) // 2  # the left side's wheels first
    left = sum(float(values[index]) for index in indices[:per_side]) / per_side
    right = sum(float(values[index]) for index in indices[per_side:]) / per_side
    if not (math.isfinite(left) and math.isfinite(right)):
        return None
    return left, right


def _reference_sample(collected: _Collected, message: Any, log_time: float) -> None:
    twist = message.twist.twist
    values = (float(twist.linear.x), float(twist.linear.y), float(twist.angular.z))
    if not all(math.isfinite(value) for value in values):
        collected.skipped += 1
        return
    collected.twist.extend((_stamp(message), log_time, *values))


def _command_sample(
    collected: _Collected, message: Any, kind: str, log_time: float, topics: Topics
) -> None:
    if kind == "twist":
        twist = message.twist if hasattr(message, "header") else message
        linear, angular = float(twist.linear.x), float(twist.angular.z)
        if not (math.isfinite(linear) and math.isfinite(angular)):
            collected.skipped += 1
            return
        left, right = wheel_speeds_for_twist(linear, angular, wheel_radius=topics.wheel_radius,
                                             track=topics.track)  # fmt: skip
        collected.left.append((log_time, left))
        collected.right.append((log_time, right))
        return
    value = float(message.data)
    if not math.isfinite(value):
        collected.skipped += 1
        return
    (collected.left if kind == "left" else collected.right).append((log_time, value))


def _series(
    values: array[float], width: int, topic: str, path: Path
) -> tuple[np.ndarray, np.ndarray]:
    """(times, values) sorted by time: the header stamps, or the log times if all are zero."""
    rows = np.frombuffer(values, dtype=float).reshape(-1, width)
    if len(rows) < 2:
        raise BagReadError(f"BAG '{path}': {topic} has {len(rows)} usable messages, too few")
    column = 0 if np.any(rows[:, 0] != 0.0) else 1
    order = np.argsort(rows[:, column], kind="stable")
    return rows[order, column], rows[order, 2:]


def _streams(
    path: Path, collected: _Collected, with_commands: bool, names: tuple[str, str]
) -> Streams:
    wheel_angles = None
    if not len(collected.wheels) and len(collected.angles):
        angle_time, wheel_angles = _series(collected.angles, 4, names[0], path)
        wheel_time, wheel_speeds = angle_time, _differentiated(angle_time, wheel_angles)
    else:
        wheel_time, wheel_speeds = _series(collected.wheels, 4, names[0], path)
        if len(collected.angles) == len(collected.wheels):  # both in every message
            angle_time, angles = _series(collected.angles, 4, names[0], path)
            if np.array_equal(angle_time, wheel_time) and np.ptp(angles, axis=0).any():
                wheel_angles = angles
    reference_time, twist = _series(collected.twist, 5, names[1], path)
    command_time = commands = None
    if with_commands:
        command_time, commands = _merge_sides(collected.left, collected.right)
    return Streams(path.name, wheel_time, wheel_speeds, reference_time, twist, command_time,
                   commands, collected.skipped, wheel_angles)  # fmt: skip


def _differentiated(time: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Wheel speeds from wheel angles: central differences (one-sided at the ends)."""
    return np.column_stack([np.gradient(angles[:, side], time) for side in range(2)])


def _merge_sides(
    left: list[tuple[float, float]], right: list[tuple[float, float]]
) -> tuple[np.ndarray, np.ndarray]:
    """One (time, left, right) row per command message of either side, the other side held."""
    events = sorted([(time, 0, value) for time, value in left]
                    + [(time, 1, value) for time, value in right])  # fmt: skip
    held = [0.0, 0.0]
    times: list[float] = []
    values: list[tuple[float, ...]] = []
    for time, side, value in events:
        held[side] = value
        if times and time == times[-1]:
            values[-1] = tuple(held)
        else:
            times.append(time)
            values.append(tuple(held))
    return np.array(times, dtype=float).reshape(-1), np.array(values, dtype=float).reshape(-1, 2)
