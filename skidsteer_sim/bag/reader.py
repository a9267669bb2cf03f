"""Read a skidsteer_sim bag (rosbags, Jazzy typestore) into per-tick series.

Every series is joined on the odom ticks; commands are held (zero-order) between their
messages.  The run's parameters come from the bag's metadata (custom_data).  No ROS.
"""

from __future__ import annotations

import bisect
import math
import struct
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import yaml
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag2 import ReaderError
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.bag.writer import PARAMETERS_KEY
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import ModelParameters
from skidsteer_sim.parameter_spec import ParameterError, declared_parameters

FloatArray = npt.NDArray[np.float64]
SERIES = (
    "time", "x", "y", "yaw", "vx", "vy", "yaw_rate", "slip_left", "slip_right", "skid",
    "icr_left_y", "icr_right_y", "icr_body_y", "omega_left", "omega_right",
    "wheel_x", "wheel_y", "wheel_yaw",
)  # fmt: skip
_SCALAR_TOPICS = {"slip/left": "slip_left", "slip/right": "slip_right", "skid": "skid"}
_ICR_TOPICS = {"icr/left": "icr_left_y", "icr/right": "icr_right_y", "icr/body": "icr_body_y"}
_COMMAND_TOPICS = {"wheel_speed_cmd/left": 0, "wheel_speed_cmd/right": 1}


class BagReadError(InputError, RuntimeError):
    """The bag cannot be read as a skidsteer_sim run; the message says why."""


_MODEL_PARAMETER_NAMES = tuple(item.name for item in declared_parameters(ModelParameters))


@dataclass
class Run:
    """A recorded run: one value of every series per odom tick, and the run's parameters."""

    series: dict[str, FloatArray]
    parameters: dict[str, Any]
    namespace: str
    message_count: int

    @property
    def model_parameters(self) -> ModelParameters:
        """The model parameters recorded with the run (defaults for any not recorded)."""
        names = set(_MODEL_PARAMETER_NAMES)
        try:
            return ModelParameters(**{k: v for k, v in self.parameters.items() if k in names})
        except ParameterError as error:
            raise BagReadError(f"the bag's recorded parameters are invalid: {error}") from error

    @property
    def assumed_defaults(self) -> list[str]:
        """The model parameters the bag does not record (:attr:`model_parameters` defaults)."""
        return [name for name in _MODEL_PARAMETER_NAMES if name not in self.parameters]


@dataclass
class _Collector:
    """Raw samples by log time, per series, as read from the bag."""

    odom: list[tuple[int, float, float, float, float, float, float]] = field(default_factory=list)
    wheel_odom: dict[int, tuple[float, float, float]] = field(default_factory=dict)
    scalars: dict[str, dict[int, float]] = field(
        default_factory=lambda: {
            name: {} for name in (*_SCALAR_TOPICS.values(), *_ICR_TOPICS.values())
        }
    )
    commands: tuple[list[tuple[int, float]], list[tuple[int, float]]] = field(
        default_factory=lambda: ([], [])
    )


def _odom_namespace(topics: dict[str, str], namespace: str | None) -> str:
    candidates = sorted(
        topic[: -len("odom")].rstrip("/")
        for topic, msgtype in topics.items()
        if topic.endswith("/odom") and msgtype == "nav_msgs/msg/Odometry"
    )
    if namespace is not None:
        wanted = namespace.rstrip("/")
        if wanted not in candidates:
            raise BagReadError(
                f"no odom topic in namespace '{namespace}'; the bag has: {candidates}"
            )
        return wanted
    if not candidates:
        raise BagReadError(
            "not a skidsteer_sim bag: it has no nav_msgs/msg/Odometry topic named .../odom "
            f"(topics: {sorted(topics) or 'none'})"
        )
    if len(candidates) > 1:
        raise BagReadError(
            f"the bag holds several robots {candidates}; choose one with --namespace"
        )
    return candidates[0]


def read_run(
    path: str | Path,
    *,
    namespace: str | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> Run:
    """Read a skidsteer_sim bag into per-tick series; BagReadError if missing/empty/foreign."""
    bag = Path(path)
    reader = open_bag(bag)
    try:
        topics = topic_types(reader)
        if not topics:  # topics are declared with their first message
            raise _empty_run(bag)
        prefix = _odom_namespace(topics, namespace)
        collector = _collect(reader, bag, prefix, progress)
        parameters = _recorded_parameters(bag)
        message_count = reader.message_count
    finally:
        reader.close()
    if not collector.odom:
        raise _empty_run(bag)
    return Run(_join(collector), parameters, prefix, message_count)


def open_bag(bag: Path) -> AnyReader:
    """An opened reader of the rosbag2 at ``bag`` (Jazzy types), or BagReadError saying why."""
    if not bag.exists():
        raise BagReadError(f"BAG '{bag}' does not exist")
    storage = [*bag.glob("*.mcap"), *bag.glob("*.db3")] if bag.is_dir() else []
    if storage and not (bag / "metadata.yaml").exists():
        raise BagReadError(
            f"BAG '{bag}' has no metadata.yaml: its writer did not close it (a killed "
            f"recording); recover it with: skidsteer_sim_recover_bag {bag} {bag}_recovered"
        )
    try:
        reader = AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY))
        reader.open()
    except (AnyReaderError, OSError, ValueError, KeyError) as error:
        raise BagReadError(f"BAG '{bag}' is not a readable rosbag2: {error}") from error
    return reader


def messages_of(
    reader: AnyReader, bag: Path, connections: list[Any]
) -> Iterator[tuple[Any, int, bytes]]:
    """reader.messages(connections), with damage in the file as a BagReadError.

    A bag with a stretch of zeros or garbage (a disk error, a torn copy) fails part-way
    through in rosbags (ReaderError) or in its decoder (struct.error); the message names
    the tool that recovers what precedes the damage.
    """
    try:
        yield from reader.messages(connections=connections)
    except (ReaderError, struct.error, ValueError, IndexError, EOFError) as error:
        raise BagReadError(
            f"BAG '{bag}' is damaged ({error}); recover the messages before the damage with: "
            f"skidsteer_sim_recover_bag {bag} {bag}_recovered"
        ) from error


def topic_types(reader: AnyReader) -> dict[str, str]:
    """Topic -> message type of every connection of an opened bag."""
    return {connection.topic: connection.msgtype for connection in reader.connections}


def _empty_run(bag: Path) -> BagReadError:
    return BagReadError(f"BAG '{bag}' has no odom messages (an empty run)")


def _recorded_parameters(bag: Path) -> dict[str, Any]:
    """The node's parameters, stored as YAML in metadata.yaml's custom_data."""
    try:
        metadata = yaml.safe_load((bag / "metadata.yaml").read_text())
        text = metadata["rosbag2_bagfile_information"]["custom_data"][PARAMETERS_KEY]
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}
    loaded = yaml.safe_load(text)
    return loaded if isinstance(loaded, dict) else {}


def _collect(
    reader: AnyReader, bag: Path, prefix: str, progress: Callable[[int, int], None] | None
) -> _Collector:
    collector = _Collector()
    wanted = {f"{prefix}/odom", f"{prefix}/odom/wheel"} | {
        f"{prefix}/{name}" for name in (*_SCALAR_TOPICS, *_ICR_TOPICS, *_COMMAND_TOPICS)
    }
    connections = [connection for connection in reader.connections if connection.topic in wanted]
    total = sum(connection.msgcount for connection in connections)
    messages = messages_of(reader, bag, connections)
    for index, (connection, timestamp, raw) in enumerate(messages):
        if progress is not None and index % 20000 == 0:
            progress(index, total)
        name = connection.topic[len(prefix) + 1 :]
        message: Any = reader.deserialize(raw, connection.msgtype)
        if name == "odom":
            pose, twist = message.pose.pose, message.twist.twist
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            collector.odom.append((timestamp, pose.position.x, pose.position.y, yaw,
                                   twist.linear.x, twist.linear.y, twist.angular.z))  # fmt: skip
        elif name == "odom/wheel":
            pose = message.pose.pose
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            collector.wheel_odom[timestamp] = (pose.position.x, pose.position.y, yaw)
        elif name in _SCALAR_TOPICS:
            collector.scalars[_SCALAR_TOPICS[name]][timestamp] = message.data
        elif name in _ICR_TOPICS:
            collector.scalars[_ICR_TOPICS[name]][timestamp] = message.point.y
        else:
            collector.commands[_COMMAND_TOPICS[name]].append((timestamp, message.data))
    if progress is not None:
        progress(total, total)
    return collector


def _held(commands: list[tuple[int, float]], stamps: list[int]) -> FloatArray:
    """The command in force at each stamp (0 before the first), zero-order hold."""
    times = [time for time, _value in commands]
    values = [value for _time, value in commands]
    held = [
        values[index - 1] if (index := bisect.bisect_right(times, stamp)) else 0.0
        for stamp in stamps
    ]
    return np.array(held, dtype=float)


def _join(collector: _Collector) -> dict[str, FloatArray]:
    odom = sorted(collector.odom)
    stamps = [row[0] for row in odom]
    table = np.array([row[1:] for row in odom], dtype=float)
    series: dict[str, FloatArray] = {"time": (np.array(stamps, dtype=float) - stamps[0]) * 1e-9}
    for column, name in enumerate(("x", "y", "yaw", "vx", "vy", "yaw_rate")):
        series[name] = table[:, column]
    series["yaw"] = np.unwrap(series["yaw"])
    for name, values in collector.scalars.items():
        series[name] = np.array([values.get(stamp, math.nan) for stamp in stamps], dtype=float)
    for side, name in enumerate(("omega_left", "omega_right")):
        series[name] = _held(sorted(collector.commands[side]), stamps)
    missing = (math.nan, math.nan, math.nan)
    wheel = np.array([collector.wheel_odom.get(stamp, missing) for stamp in stamps], dtype=float)
    series["wheel_x"], series["wheel_y"] = wheel[:, 0], wheel[:, 1]
    series["wheel_yaw"] = np.unwrap(wheel[:, 2]) if np.isfinite(wheel).all() else wheel[:, 2]
    return series
