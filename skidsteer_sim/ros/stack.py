"""What a ROS stack expects around the simulation, beyond the per-tick topics.

robot_description, initialpose and ~/set_pose, and a warning when cmd_vel is published
with the other message type.  Wiring only: the URDF comes from
:mod:`skidsteer_sim.description`, the pose is applied by the node's callback.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from typing import Any

from geometry_msgs.msg import PoseWithCovarianceStamped, TransformStamped, Twist, TwistStamped
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from std_msgs.msg import Float64, String

from skidsteer_sim.description import frame, robot_description
from skidsteer_sim.model import ModelParameters
from skidsteer_sim.ros.publishers import type_name
from skidsteer_sim.runtime import SIDES, NodeParameters
from skidsteer_sim.runtime.arbiter import CommandArbiter
from skidsteer_sim.runtime.parameters import pose_refusal

# What robot_state_publisher offers: one message, kept for late subscribers.
DESCRIPTION_QOS = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
TYPE_CHECK_PERIOD = 2.0  # s between looks at cmd_vel's publishers in the graph
CLOCK_WAIT_NOTICE = 1.0  # s of wall time without /clock before the node says it waits

PlacePose = Callable[[float, float, float], str]  # x, y, yaw -> what was done, or why not


class DescriptionPublisher:
    """robot_description and, standing in for robot_state_publisher, /tf_static.

    Both are transient local (what robot_state_publisher offers: kept for late subscribers)
    and republished when a parameter changes them.  /tf_static carries the URDF's fixed
    joint, base -> footprint, when the node publishes the wheels' transforms itself
    (``publish_wheel_tf``) and tf2_msgs is importable.
    """

    def __init__(self, node: Node, tf_type: Any) -> None:
        self._node = node
        self._publisher = node.create_publisher(String, "robot_description", DESCRIPTION_QOS)
        self._tf_type = tf_type
        self._static = (
            node.create_publisher(tf_type, "/tf_static", DESCRIPTION_QOS) if tf_type else None
        )
        self.topic = self._publisher.topic_name
        self.urdf = ""
        self.message = String()
        self.static_message: Any = None  # the /tf_static message in force, if any

    def topic_types(self) -> dict[str, str]:
        """The latched topics, for the bag."""
        topics = {self.topic: "std_msgs/msg/String"}
        if self._static is not None:
            topics[self._static.topic_name] = "tf2_msgs/msg/TFMessage"
        return topics

    def latched(self) -> list[tuple[str, Any]]:
        """(topic, message) of what is in force, to record."""
        messages: list[tuple[str, Any]] = [(self.topic, self.message)]
        if self._static is not None and self.static_message is not None:
            messages.append((self._static.topic_name, self.static_message))
        return messages

    def update(self, model_params: ModelParameters, node_params: NodeParameters) -> bool:
        """Publish the URDF of these parameters if it differs from the last one; True if so."""
        urdf = robot_description(model_params, node_params)
        static = self._static is not None and bool(
            node_params.publish_wheel_tf and node_params.footprint_frame_id
        )
        if urdf == self.urdf and static == (self.static_message is not None):
            return False
        if urdf != self.urdf:
            self.urdf = urdf
            self.message = String(data=urdf)
            self._publisher.publish(self.message)
        self.static_message = None
        if static:
            self._publish_static(model_params, node_params)
        return True

    def _publish_static(self, model_params: ModelParameters, node_params: NodeParameters) -> None:
        assert self._static is not None
        transform = TransformStamped()
        transform.header.stamp = self._node.get_clock().now().to_msg()
        transform.header.frame_id = frame(node_params, node_params.base_frame_id)
        transform.child_frame_id = frame(node_params, node_params.footprint_frame_id)
        transform.transform.translation.z = -model_params.wheel_radius
        transform.transform.rotation.w = 1.0
        self.static_message = self._tf_type(transforms=[transform])
        self._static.publish(self.static_message)


def planar_pose(message: PoseWithCovarianceStamped) -> tuple[float, float, float] | None:
    """(x, y, yaw) of a pose message, or None when it is not finite or not a rotation."""
    position, q = message.pose.pose.position, message.pose.pose.orientation
    values = (position.x, position.y, q.x, q.y, q.z, q.w)
    norm = math.sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w)
    if not all(math.isfinite(value) for value in values) or norm < 1e-9:
        return None
    yaw = math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))
    return position.x, position.y, yaw


class PoseInputs:
    """``initialpose`` (Nav2, RViz's 2D Pose Estimate) and ``~/set_pose``.

    ~/set_pose has robot_localization's type ``robot_localization/srv/SetPose``; where that
    is not importable (skidsteer_sim_build_interfaces builds it) only the topic is offered and
    ``unavailable`` says why.  Both hand (x, y, yaw) to ``place`` and the robot is put at
    rest there; a pose in another frame than odom is refused with a warning.
    """

    def __init__(self, node: Node, place: PlacePose, odom_frame: Callable[[], str]) -> None:
        self._node, self._place, self._odom_frame = node, place, odom_frame
        self._log = node.get_logger()
        node.create_subscription(PoseWithCovarianceStamped, "initialpose", self._on_topic, 10)
        self.unavailable = ""
        try:
            from robot_localization.srv import SetPose  # noqa: PLC0415 (optional interface)
        except ImportError as error:
            self.unavailable = (
                f"~/set_pose is off: robot_localization/srv/SetPose is not importable ({error}); "
                "initialpose works; skidsteer_sim_build_interfaces builds the type"
            )
            return
        node.create_service(SetPose, "~/set_pose", self._on_service)

    def _apply(self, message: PoseWithCovarianceStamped, source: str) -> None:
        frame = message.header.frame_id
        if frame and frame.lstrip("/") != self._odom_frame():
            self._log.warn(
                f"{source}: pose in frame '{frame}' ignored: give it in '{self._odom_frame()}'"
            )
            return
        pose = planar_pose(message)
        if pose is None:
            self._log.warn(f"{source}: pose ignored: not finite, or a zero quaternion")
            return
        refused = pose_refusal(pose[0], pose[1])
        if refused:
            self._log.warn(f"{source}: pose ignored: {refused}")
            return
        self._log.info(f"{source}: {self._place(*pose)}")

    def _on_topic(self, message: PoseWithCovarianceStamped) -> None:
        self._apply(message, "initialpose")

    def _on_service(self, request: Any, response: Any) -> Any:
        self._apply(request.pose, "~/set_pose")
        return response


class CmdVelTypeWatch:
    """Warns (throttled) when a publisher of cmd_vel uses the other Twist type.

    DDS never matches them, so without this the commands are silently lost.
    """

    def __init__(self, node: Node, topic: str, expected: str, parameter_hint: str) -> None:
        self._node, self._topic, self._expected = node, topic, expected
        self._hint = parameter_hint
        self._log = node.get_logger()
        self.mismatched: list[str] = []
        node.create_timer(TYPE_CHECK_PERIOD, self.check)

    def check(self) -> None:
        """Look at the graph; warn about every publisher of the wrong type."""
        wrong = [
            f"{_node_of(info)} ({info.topic_type})"
            for info in self._node.get_publishers_info_by_topic(self._topic)
            if info.topic_type != self._expected
        ]
        self.mismatched = wrong
        if wrong:
            self._log.warn(
                f"{self._topic}: ignoring {', '.join(wrong)}: this node subscribes "
                f"{self._expected} ({self._hint})",
                throttle_duration_sec=10.0,
            )


def _node_of(info: Any) -> str:
    """The publisher's node, or what is known of it while discovery completes."""
    if info.node_name == "_NODE_NAME_UNKNOWN_":
        return "a node not yet discovered"
    return f"{info.node_namespace.rstrip('/')}/{info.node_name}"


class DuplicateNameWatch:
    """Warns (throttled) when another node in the graph has this node's full name.

    Two nodes named alike make parameter and service calls ambiguous (ros2 param, ~/reset
    reach either); the graph shows it, nothing else would.
    """

    def __init__(self, node: Node) -> None:
        self._node = node
        self._log = node.get_logger()
        self.duplicates = 0
        node.create_timer(TYPE_CHECK_PERIOD, self.check)

    def check(self) -> None:
        """Count the nodes with this node's name and namespace; warn if there are others."""
        me = (self._node.get_name(), self._node.get_namespace())
        self.duplicates = self._node.get_node_names_and_namespaces().count(me) - 1
        if self.duplicates > 0:
            self._log.warn(
                f"{self._node.get_fully_qualified_name()}: {self.duplicates} other node(s) "
                "have this name: parameter and service calls may reach either; give each "
                "its own name (-r __node:=...) or namespace (-r __ns:=...)",
                throttle_duration_sec=10.0,
            )


class ClockWaitNotice:
    """Says once, a second after start, that use_sim_time is on and no /clock has come."""

    def __init__(self, node: Node, after: float = CLOCK_WAIT_NOTICE) -> None:
        self._node, self._after = node, after
        self._created_at, self._said = time.monotonic(), False

    def check(self, started: bool) -> None:
        """Called from the spin loop until the first tick."""
        if self._said or started or time.monotonic() - self._created_at < self._after:
            return
        self._said = True
        if self._node.get_parameter("use_sim_time").value:
            self._node.get_logger().warn(
                "use_sim_time is true and no /clock message has arrived: waiting for /clock "
                "before the first tick (publish it, e.g. from a bag player, or set "
                "use_sim_time:=false)"
            )


class CommandInputs:
    """wheel_speed_cmd/left|right and cmd_vel: handed to the arbiter, recorded as received.

    Until :meth:`subscribe` (never, when a scenario drives the robot) only the topic names are
    resolved: the scenario's commands are recorded under them.
    """

    def __init__(
        self,
        node: Node,
        arbiter: CommandArbiter,
        record: Callable[[str, int, Any], None],
        now_ns: Callable[[], int],
        *,
        stamped: bool,
    ) -> None:
        self._arbiter, self._record, self._now_ns = arbiter, record, now_ns
        self._log = node.get_logger()
        self.wheel_topics = [node.resolve_topic_name(f"wheel_speed_cmd/{s}") for s in SIDES]
        self.cmd_vel_topic = node.resolve_topic_name("cmd_vel")
        self.cmd_vel_type = TwistStamped if stamped else Twist

    def subscribe(self, node: Node) -> None:
        """Listen to the command topics.

        The node calls this last, once its bag is open: a publisher that waits for a
        subscriber (skidsteer_sim_play) then knows its first command is followed and recorded.
        """
        for side, topic in zip(SIDES, self.wheel_topics, strict=True):
            node.create_subscription(Float64, f"wheel_speed_cmd/{side}",
                                     self._wheel_callback(side, topic), 10)  # fmt: skip
        node.create_subscription(self.cmd_vel_type, "cmd_vel", self._on_cmd_vel, 10)
        stamped = str(self.cmd_vel_type is TwistStamped).lower()
        self.type_watch = CmdVelTypeWatch(node, self.cmd_vel_topic, type_name(self.cmd_vel_type),
                                          f"cmd_vel_stamped: {stamped}")  # fmt: skip

    def topic_types(self) -> dict[str, str]:
        """The command topics, for the bag."""
        topics = dict.fromkeys(self.wheel_topics, type_name(Float64))
        topics[self.cmd_vel_topic] = type_name(self.cmd_vel_type)
        return topics

    def _wheel_callback(self, side: str, topic: str) -> Callable[[Float64], None]:
        def receive(message: Float64) -> None:
            now_ns = self._now_ns()
            if warning := self._arbiter.receive_wheel(side, message.data, now_ns):
                self._log.warn(warning, throttle_duration_sec=1.0)
            self._record(topic, now_ns, message)

        return receive

    def _on_cmd_vel(self, message: Twist | TwistStamped) -> None:
        twist = message.twist if isinstance(message, TwistStamped) else message
        now_ns = self._now_ns()
        if warning := self._arbiter.receive_twist(twist.linear.x, twist.angular.z, now_ns):
            self._log.warn(warning, throttle_duration_sec=1.0)
        self._record(self.cmd_vel_topic, now_ns, message)  # every command received
