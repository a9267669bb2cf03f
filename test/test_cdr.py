"""The fixed-layout CDR encoders decode, field by field, to what rclpy would publish."""

from __future__ import annotations

from typing import Any

import pytest
from rclpy.serialization import deserialize_message
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.messages import cdr

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def decode(data: bytes, msgtype: str) -> Any:
    """Decode with rosbags (an implementation independent of rclpy)."""
    return TYPESTORE.deserialize_cdr(data, msgtype)


@pytest.mark.parametrize(
    "frames", [("odom", "base_link"), ("w", "robot_base_footprint_x"), ("", "")]
)
def test_odometry(frames: tuple[str, str]) -> None:
    values = [float(index) + 0.25 for index in range(85)]
    data = cdr.OdometryEncoder(*frames).encode(12, 345, values)
    message = decode(data, "nav_msgs/msg/Odometry")
    assert (message.header.stamp.sec, message.header.stamp.nanosec) == (12, 345)
    assert (message.header.frame_id, message.child_frame_id) == frames
    pose = message.pose.pose
    assert [pose.position.x, pose.position.y, pose.position.z] == values[0:3]
    assert [
        pose.orientation.x,
        pose.orientation.y,
        pose.orientation.z,
        pose.orientation.w,
    ] == values[3:7]
    assert list(message.pose.covariance) == values[7:43]
    twist = message.twist.twist
    assert [
        twist.linear.x,
        twist.linear.y,
        twist.linear.z,
        twist.angular.x,
        twist.angular.y,
        twist.angular.z,
    ] == values[43:49]
    assert list(message.twist.covariance) == values[49:85]
    from nav_msgs.msg import Odometry  # noqa: PLC0415

    assert (
        deserialize_message(data, Odometry).twist.covariance[35] == values[84]
    )  # rclpy reads it too


@pytest.mark.parametrize("frame", ["base_link", "b", "abc"])
def test_point_stamped(frame: str) -> None:
    message = decode(
        cdr.PointStampedEncoder(frame).encode(1, 2, [0.5, -1.5, 2.0]),
        "geometry_msgs/msg/PointStamped",
    )
    assert message.header.frame_id == frame
    assert (message.point.x, message.point.y, message.point.z) == (0.5, -1.5, 2.0)


@pytest.mark.parametrize(
    "names",
    [
        ["a", "bb", "ccc", "dddd"],
        [
            "front_left_wheel_joint",
            "rear_left_wheel_joint",
            "front_right_wheel_joint",
            "rear_right_wheel_joint",
        ],
        ["x"],
    ],
)
def test_joint_state(names: list[str]) -> None:
    count = len(names)
    position, velocity, effort = (
        [float(k + offset) for k in range(count)] for offset in (0.5, 10.0, -3.0)
    )
    data = cdr.JointStateEncoder("", names).encode(7, 8, position, velocity, effort)
    message = decode(data, "sensor_msgs/msg/JointState")
    assert list(message.name) == names
    assert (list(message.position), list(message.velocity), list(message.effort)) == (
        position,
        velocity,
        effort,
    )
    from sensor_msgs.msg import JointState  # noqa: PLC0415

    assert list(deserialize_message(data, JointState).effort) == effort


def test_scalars() -> None:
    assert decode(cdr.float64(-2.5), "std_msgs/msg/Float64").data == -2.5
    clock = decode(cdr.clock(3, 4), "rosgraph_msgs/msg/Clock").clock
    assert (clock.sec, clock.nanosec) == (3, 4)


def test_the_tick_topic_table_drives_the_encoders_and_the_publishers_classes() -> None:
    from skidsteer_sim.messages.tick import TICK_TOPIC_TABLE, TICK_TOPICS, TickEncoder  # noqa: PLC0415
    from skidsteer_sim.model import ModelParameters, motion_outputs, vehicle_model  # noqa: PLC0415
    from skidsteer_sim.ros.publishers import TICK_TYPES, tick_frames, type_name  # noqa: PLC0415
    from skidsteer_sim.runtime import NodeParameters  # noqa: PLC0415

    model = vehicle_model(ModelParameters())
    frames = tick_frames(NodeParameters(), model.parameters)
    encoders = TickEncoder(frames, lambda *motion: motion_outputs(model, *motion)).encoders()
    assert tuple(encoders) == TICK_TOPICS  # one encoder per topic, in the table's order
    for topic in TICK_TOPIC_TABLE:
        if topic.name != "/tf":  # tf2_msgs may be missing: its class comes from elsewhere
            assert type_name(TICK_TYPES[topic.name]) == topic.message_type
