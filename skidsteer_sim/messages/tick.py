"""The per-tick messages of the contract as CDR, from one record of a tick's numbers.

The node publishes (only what someone listens to) and the bag writer process records
(everything) from the same :class:`TickSample` with the same :class:`TickEncoder`, so the
bytes on DDS and in the bag are the same, and recording costs the node one record per tick
instead of ten encoded messages.  The slips, skid, ICRs and joint efforts are derived from the
sample's motion by the function the encoder is given (the model's ``motion_outputs``), once
per sample and only when one of those topics is encoded: in the node only for a subscriber,
in the writer process for the bag.  The CDR encoders and the runtime's clock constants only.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, NamedTuple

from skidsteer_sim.messages import cdr
from skidsteer_sim.runtime.schedule import NS_PER_S

if TYPE_CHECKING:
    from skidsteer_sim.model.observables import MotionOutputs


class TickTopic(NamedTuple):
    """One per-tick topic of the contract: its name and its ROS message type."""

    name: str  # relative, but /tf (tf2 listeners expect it in the root namespace)
    message_type: str


# The per-tick topics, in the order they are published and recorded: the one table the
# publishers (their message classes), the recorder (its types) and the encoders follow.
# /tf and imu can be switched off.
TICK_TOPIC_TABLE = (
    TickTopic("odom", "nav_msgs/msg/Odometry"),
    TickTopic("slip/left", "std_msgs/msg/Float64"),
    TickTopic("slip/right", "std_msgs/msg/Float64"),
    TickTopic("skid", "std_msgs/msg/Float64"),
    TickTopic("icr/left", "geometry_msgs/msg/PointStamped"),
    TickTopic("icr/right", "geometry_msgs/msg/PointStamped"),
    TickTopic("icr/body", "geometry_msgs/msg/PointStamped"),
    TickTopic("joint_states", "sensor_msgs/msg/JointState"),
    TickTopic("odom/wheel", "nav_msgs/msg/Odometry"),
    TickTopic("/tf", "tf2_msgs/msg/TFMessage"),
    TickTopic("imu", "sensor_msgs/msg/Imu"),
)
TICK_TOPICS = tuple(topic.name for topic in TICK_TOPIC_TABLE)


class TickMotion(NamedTuple):
    """The true motion of a tick, which the slips, skid, ICRs and efforts are derived from."""

    vx: float
    vy: float
    yaw_rate: float
    omega_left: float  # the wheel speeds in force, rad/s
    omega_right: float


class TickSample(NamedTuple):
    """What one tick publishes, as numbers (SI units, body frame, wheels 1..2n)."""

    stamp_ns: int
    pose: tuple[float, float, float]  # x, y, yaw in the odom frame
    twist: tuple[float, float, float]  # vx, vy, yaw rate in the base frame, as reported
    motion: TickMotion
    wheel_angles: tuple[float, float]  # left, right
    wheel_speeds: tuple[float, float]  # left, right: what encoders measure
    wheel_odometry: tuple[float, float, float, float, float]  # x, y, yaw, linear, angular
    imu: tuple[float, float, float, float, float, float, float]  # yaw; wx, wy, wz; ax, ay, az


@dataclass(frozen=True)
class TickFrames:
    """The fixed parts of the per-tick messages (from the node's parameters)."""

    odom_frame_id: str
    base_frame_id: str
    joint_names: tuple[str, ...]
    pose_covariance: tuple[float, ...]  # 6x6, row-major
    twist_covariance: tuple[float, ...]
    odom_tf: bool = True  # odom -> base in /tf
    wheel_frames: tuple[tuple[str, float, float], ...] = ()  # base -> wheel i: frame, x, y
    imu_frame_id: str = ""
    imu_covariances: tuple[float, ...] = (0.0,) * 27  # orientation, angular, linear (3x3 each)


def covariance(diagonal: Sequence[float]) -> tuple[float, ...]:
    """Row-major 6x6 covariance with ``diagonal`` (as diff_drive_controller fills it)."""
    matrix = [0.0] * 36
    for index, value in enumerate(diagonal):
        matrix[7 * index] = value
    return tuple(matrix)


MotionOutputsOf = Callable[[float, float, float, float, float], "MotionOutputs"]


class TickEncoder:
    """Encodes the per-tick topics of a :class:`TickSample` (one method per message shape).

    ``outputs_of(vx, vy, yaw_rate, omega_left, omega_right)`` derives a motion's slips, skid,
    ICRs and efforts (the model's ``motion_outputs``, bound to the vehicle model).
    """

    def __init__(self, frames: TickFrames, outputs_of: MotionOutputsOf) -> None:
        self.frames = frames
        self._outputs_of = outputs_of
        self._derived: tuple[TickSample, MotionOutputs] | None = None  # the last sample's
        self._joints_per_side = len(frames.joint_names) // 2  # the left side's wheels first
        self._wheel_frames_per_side = len(frames.wheel_frames) // 2
        self._odometry_encoder = cdr.OdometryEncoder(frames.odom_frame_id, frames.base_frame_id)
        self._point_encoder = cdr.PointStampedEncoder(frames.base_frame_id)
        self._joint_encoder = cdr.JointStateEncoder("", frames.joint_names)
        pairs = [(frames.odom_frame_id, frames.base_frame_id)] if frames.odom_tf else []
        pairs += [(frames.base_frame_id, frame) for frame, _x, _y in frames.wheel_frames]
        self._transforms_encoder = cdr.TransformsEncoder(pairs)
        self._imu_encoder = cdr.ImuEncoder(frames.imu_frame_id or frames.base_frame_id)

    def odometry(
        self, stamp_ns: int, pose: tuple[float, float, float], twist: tuple[float, float, float]
    ) -> bytes:
        """An Odometry (x, y, yaw; vx, vy, yaw rate) with the frames and covariances."""
        x, y, yaw = pose
        values = (
            x, y, 0.0, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw),
            *self.frames.pose_covariance, twist[0], twist[1], 0.0, 0.0, 0.0, twist[2],
            *self.frames.twist_covariance,
        )  # fmt: skip
        return self._odometry_encoder.encode(*divmod(stamp_ns, NS_PER_S), values)

    def encoders(self) -> dict[str, Callable[[TickSample], bytes]]:
        """Relative topic name -> the function that encodes it, in :data:`TICK_TOPICS` order."""
        return {
            "odom": self._odom,
            "slip/left": lambda sample: cdr.float64(self.outputs(sample).slips[0]),
            "slip/right": lambda sample: cdr.float64(self.outputs(sample).slips[1]),
            "skid": lambda sample: cdr.float64(self.outputs(sample).skid),
            "icr/left": lambda sample: self._icr(sample, 0),
            "icr/right": lambda sample: self._icr(sample, 1),
            "icr/body": lambda sample: self._icr(sample, 2),
            "joint_states": self._joint_states,
            "odom/wheel": self._wheel_odometry,
            "/tf": self._transforms,
            "imu": self._imu,
        }

    def outputs(self, sample: TickSample) -> MotionOutputs:
        """The slips, skid, ICRs and efforts of ``sample``'s motion (derived once per sample)."""
        if self._derived is None or self._derived[0] is not sample:
            self._derived = sample, self._outputs_of(*sample.motion)
        return self._derived[1]

    def _odom(self, sample: TickSample) -> bytes:
        return self.odometry(sample.stamp_ns, sample.pose, sample.twist)

    def _icr(self, sample: TickSample, which: int) -> bytes:
        derived = self.outputs(sample)
        point = (derived.skid, derived.icr_y[which], 0.0)
        return self._point_encoder.encode(*divmod(sample.stamp_ns, NS_PER_S), point)

    def _joint_states(self, sample: TickSample) -> bytes:
        per_side = self._joints_per_side
        angles, speeds = sample.wheel_angles, sample.wheel_speeds
        return self._joint_encoder.encode(
            *divmod(sample.stamp_ns, NS_PER_S),
            (angles[0],) * per_side + (angles[1],) * per_side,
            (speeds[0],) * per_side + (speeds[1],) * per_side, self.outputs(sample).efforts,
        )  # fmt: skip

    def _wheel_odometry(self, sample: TickSample) -> bytes:
        x, y, yaw, linear, angular = sample.wheel_odometry
        return self.odometry(sample.stamp_ns, (x, y, yaw), (linear, 0.0, angular))

    def _transforms(self, sample: TickSample) -> bytes:
        """The transforms odom -> base (the pose), then base -> wheel i (about y at its angle)."""
        transforms: list[tuple[float, ...]] = []
        if self.frames.odom_tf:
            x, y, yaw = sample.pose
            transforms.append((x, y, 0.0, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw)))
        left, right = sample.wheel_angles
        per_side = self._wheel_frames_per_side
        for index, (_frame, x, y) in enumerate(self.frames.wheel_frames):
            half = 0.5 * (left if index < per_side else right)
            transforms.append((x, y, 0.0, 0.0, math.sin(half), 0.0, math.cos(half)))
        return self._transforms_encoder.encode(*divmod(sample.stamp_ns, NS_PER_S), transforms)

    def _imu(self, sample: TickSample) -> bytes:
        yaw, wx, wy, wz, ax, ay, az = sample.imu
        covariances = self.frames.imu_covariances
        values = (
            0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw), *covariances[:9],
            wx, wy, wz, *covariances[9:18], ax, ay, az, *covariances[18:],
        )  # fmt: skip
        return self._imu_encoder.encode(*divmod(sample.stamp_ns, NS_PER_S), values)
