"""The node's per-tick output: the contract topics, as CDR bytes, published and recorded."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from functools import partial
from typing import Any

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from skidsteer_sim.model import Observables
from skidsteer_sim.ros import cdr
from skidsteer_sim.runtime import NS_PER_S, SIDES, Health, NodeParameters, Simulator

RecordSink = Callable[[str, int, bytes], None]  # topic, stamp (ns), serialised message


def covariance(diagonal: Sequence[float]) -> list[float]:
    """Row-major 6x6 covariance with ``diagonal`` (as diff_drive_controller fills it)."""
    matrix = [0.0] * 36
    for index, value in enumerate(diagonal):
        matrix[7 * index] = value
    return matrix


def type_name(message_type: Any) -> str:
    """'nav_msgs/msg/Odometry' of a generated message class."""
    module = message_type.__module__.split(".")  # e.g. nav_msgs.msg._odometry
    return f"{module[0]}/msg/{message_type.__name__}"


class TickPublishers:
    """Publishers of odom, slips, skid, ICRs, joint_states, odom/wheel, /diagnostics (/clock).

    Each message is serialised once; the same bytes go to DDS (if it has a subscriber, or is
    /diagnostics or /clock) and, when ``record`` is set, to the bag.  Frames, covariances and
    joint names come from the node's parameters (:meth:`configure` on a change).
    """

    def __init__(self, node: Node, node_params: NodeParameters) -> None:
        self.record: RecordSink | None = None
        self._node = node
        self._odom = self._create(Odometry, "odom")
        self._slips = [self._create(Float64, f"slip/{side}") for side in SIDES]
        self._skid = self._create(Float64, "skid")
        self._icrs = [
            self._create(PointStamped, f"icr/{name}") for name in ("left", "right", "body")
        ]
        self._diagnostics = self._create(DiagnosticArray, "/diagnostics")
        self._wheel_odom = self._create(Odometry, "odom/wheel")
        self._joints = self._create(JointState, "joint_states")
        self._clock = self._create(Clock, "/clock") if node_params.fast_mode else None
        publishers = (self._odom, self._wheel_odom, self._joints, *self._slips, self._skid,
                      *self._icrs, self._diagnostics, self._clock)  # fmt: skip
        self._names = {publisher: publisher.topic_name for publisher in publishers if publisher}
        self.published = dict.fromkeys(self._names.values(), 0)  # messages handed to DDS
        self.configure(node_params)

    def _create(self, message_type: Any, topic: str) -> Any:
        """A publisher without rclpy's default QoS-event handlers.

        Each handler would join every wait set, and in fast mode the executor builds one
        per tick.
        """
        return self._node.create_publisher(
            message_type, topic, 10,
            event_callbacks=PublisherEventCallbacks(use_default_callbacks=False),
        )  # fmt: skip

    def configure(self, node_params: NodeParameters) -> None:
        """Encoders for the frames and joint names, covariances (at start, on a change)."""
        self._odom_encoder = cdr.OdometryEncoder(
            node_params.odom_frame_id, node_params.base_frame_id
        )
        self._icr_encoder = cdr.PointStampedEncoder(node_params.base_frame_id)
        self._joint_encoder = cdr.JointStateEncoder("", node_params.wheel_joint_names)
        self._pose_covariance = covariance(node_params.pose_covariance_diagonal)
        self._twist_covariance = covariance(node_params.twist_covariance_diagonal)

    def topic_types(self) -> dict[str, str]:
        """Absolute topic name -> message type of every publication (for the bag)."""
        return {name: type_name(publisher.msg_type) for publisher, name in self._names.items()}

    def _emit(
        self, publisher: Any, encode: Callable[[], bytes], stamp_ns: int, *, always: bool = False
    ) -> None:
        """Publish to DDS if someone listens (or ``always``), record if recording.

        A topic nobody subscribes to is neither serialised nor published: rclpy's publish
        costs more than the physics of a tick even with no subscriber.  The bag still gets
        every message of every topic.
        """
        listened = always or publisher.get_subscription_count() > 0
        if not listened and self.record is None:
            return
        data = encode()
        name = self._names[publisher]
        if listened:
            publisher.publish(data)
            self.published[name] += 1
        if self.record is not None:
            self.record(name, stamp_ns, data)

    def _odometry(
        self, stamp_ns: int, pose: tuple[float, float, float], twist: tuple[float, float, float]
    ) -> bytes:
        """An Odometry (x, y, yaw; vx, vy, yaw rate) with the configured frames and covariances."""
        x, y, yaw = pose
        values = (
            x, y, 0.0, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw), *self._pose_covariance,
            twist[0], twist[1], 0.0, 0.0, 0.0, twist[2], *self._twist_covariance,
        )  # fmt: skip
        return self._odom_encoder.encode(*divmod(stamp_ns, NS_PER_S), values)

    def publish_tick(self, stamp_ns: int, simulator: Simulator, seen: Observables) -> None:
        """Odom, slips, skid, the ICRs, the wheels (and /clock, always) at simulated time."""
        sec, nanosec = divmod(stamp_ns, NS_PER_S)
        if self._clock is not None:
            self._emit(self._clock, lambda: cdr.clock(sec, nanosec), stamp_ns, always=True)
        state = simulator.state
        self._emit(self._odom, lambda: self._odometry(
            stamp_ns, (state.x, state.y, state.yaw), (state.vx, state.vy, state.yaw_rate)
        ), stamp_ns)  # fmt: skip
        left_slip, right_slip = self._slips
        self._emit(left_slip, lambda: cdr.float64(seen.slip_left), stamp_ns)
        self._emit(right_slip, lambda: cdr.float64(seen.slip_right), stamp_ns)
        self._emit(self._skid, lambda: cdr.float64(seen.skid), stamp_ns)
        for publisher, icr_y in zip(
            self._icrs, (seen.icr_left_y, seen.icr_right_y, seen.icr_body_y), strict=True
        ):
            self._emit(
                publisher, partial(self._icr, sec, nanosec, (seen.skid, icr_y, 0.0)), stamp_ns
            )
        self._emit(self._joints, lambda: self._joint_state(stamp_ns, simulator), stamp_ns)
        odometry = simulator.wheel_odometry
        self._emit(self._wheel_odom, lambda: self._odometry(
            stamp_ns, (odometry.x, odometry.y, odometry.yaw),
            (odometry.linear, 0.0, odometry.angular),
        ), stamp_ns)  # fmt: skip

    def _icr(self, sec: int, nanosec: int, point: tuple[float, float, float]) -> bytes:
        """An ICR as a PointStamped in the base frame."""
        return self._icr_encoder.encode(sec, nanosec, point)

    def _joint_state(self, stamp_ns: int, simulator: Simulator) -> bytes:
        """joint_states: angle, speed and torque F_i r of wheels 1-4.

        The speeds are the wheels' own (what encoders measure), not the commands.
        """
        forces = simulator.wheel_forces()
        radius = simulator.parameters.wheel_radius
        left_angle, right_angle = simulator.wheel_angles
        left_speed, right_speed = simulator.wheel_speeds()
        return self._joint_encoder.encode(
            *divmod(stamp_ns, NS_PER_S),
            (left_angle, left_angle, right_angle, right_angle),
            (left_speed, left_speed, right_speed, right_speed),
            [force * radius for force in forces.longitudinal],
        )

    def publish_diagnostics(self, stamp_ns: int, health: Health) -> None:
        """/diagnostics: one status named after the node."""
        status = DiagnosticStatus(
            level=bytes([health.level.value]),
            name=f"{self._node.get_name()}: simulation",
            message=health.message,
            hardware_id=self._node.get_fully_qualified_name(),
            values=[KeyValue(key=key, value=value) for key, value in health.values],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp.sec, array.header.stamp.nanosec = divmod(stamp_ns, NS_PER_S)
        self._emit(self._diagnostics, lambda: serialize_message(array), stamp_ns, always=True)
