"""What a ROS stack uses, on real rclpy and DDS.

/tf, robot_description, imu, initialpose, ~/set_pose, cmd_vel limits, the cmd_vel type
warning, encoder quantisation.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import rclpy
from geometry_msgs.msg import PoseWithCovarianceStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile
from sensor_msgs.msg import Imu, JointState

from ros_harness import Harness, harness, probe, stamp_ns, stamp_seconds
from skidsteer_sim.model import solve_steady_state

pytestmark = pytest.mark.ros
tf2_msgs = pytest.importorskip("tf2_msgs.msg", reason="run skidsteer_sim_build_interfaces")
TFMessage = tf2_msgs.TFMessage


def _collect(h: Harness, message_type: Any, topic: str, qos: Any = 100) -> list[Any]:
    messages: list[Any] = []
    h.node.create_subscription(message_type, topic, messages.append, qos)
    return messages


def _yaw(q: Any) -> float:
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def test_tf_carries_odom_to_base_at_the_tick_stamp_with_the_frame_prefix() -> None:
    with harness() as h:
        h.listen()
        transforms = _collect(h, TFMessage, "/tf")
        odoms = _collect(h, Odometry, "/odom")
        h.add_simulator(parameter_overrides=[Parameter("tf_frame_prefix", value="r1/")])
        h.drive(10.0, 14.0)
        h.wait_for_sim_time(1.0)
        assert h.spin_until(lambda: len(transforms) > 50)
        by_stamp = {stamp_ns(odom): odom for odom in odoms}
        matched = [message for message in transforms
                   if stamp_ns(message.transforms[0]) in by_stamp][-1]  # fmt: skip
        (transform,) = matched.transforms
        odom = by_stamp[stamp_ns(transform)]
        assert (transform.header.frame_id, transform.child_frame_id) == ("r1/odom", "r1/base_link")
        assert (odom.header.frame_id, odom.child_frame_id) == ("r1/odom", "r1/base_link")
        pose = odom.pose.pose
        assert transform.transform.translation.x == pose.position.x != 0.0
        assert transform.transform.translation.y == pose.position.y
        assert transform.transform.rotation.z == pose.orientation.z
        assert transform.transform.rotation.w == pose.orientation.w


def test_robot_description_is_latched_and_wheel_tf_turns_the_urdf_wheels(tmp_path: Path) -> None:
    with harness() as h:
        transforms = _collect(h, TFMessage, "/tf")
        h.add_simulator(parameter_overrides=[Parameter("publish_wheel_tf", value=True)])
        h.drive(10.0, 14.0)
        assert h.spin_until(lambda: len(transforms) > 20)
        # A late subscriber, as robot_state_publisher's clients are, still gets the URDF.
        robot = h.robot_description(tmp_path)
        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        children = {joint.child: joint for joint in robot.robot.joints if joint.type != "fixed"}
        last = transforms[-1].transforms
        assert [t.child_frame_id for t in last] == ["base_link", *children]
        # The fixed joint, as robot_state_publisher gives it: once, latched, on /tf_static.
        statics = _collect(h, TFMessage, "/tf_static", latched)
        assert h.spin_until(lambda: bool(statics))
        (footprint,) = statics[0].transforms
        fixed = robot.joint_map["base_footprint_joint"]
        assert (footprint.header.frame_id, footprint.child_frame_id) == (fixed.parent, fixed.child)
        assert footprint.transform.translation.z == pytest.approx(fixed.origin[2, 3])
        for wheel in last[1:]:
            joint = children[wheel.child_frame_id]
            assert wheel.header.frame_id == joint.parent
            assert wheel.transform.translation.x == pytest.approx(joint.origin[0, 3])
            assert wheel.transform.translation.y == pytest.approx(joint.origin[1, 3])
            assert wheel.transform.rotation.y != 0.0  # turned about the axle (y)


def test_imu_reads_gravity_at_rest_and_the_centripetal_acceleration_in_a_steady_turn() -> None:
    with harness() as h:
        h.listen()
        imus = _collect(h, Imu, "/imu")
        h.add_simulator(parameter_overrides=[Parameter("powertrain", value="ideal")])
        assert h.spin_until(lambda: len(imus) > 2)
        rest = imus[-1]
        assert (rest.header.frame_id, rest.linear_acceleration.z) == ("base_link", 9.81)
        assert rest.angular_velocity.z == 0.0
        h.drive(8.0, 16.0)
        h.wait_for_sim_time(4.0)
        steady = solve_steady_state(8.0, 16.0)
        turning = imus[-1]
        assert turning.angular_velocity.z == pytest.approx(steady.yaw_rate, abs=1e-6)
        acceleration, rate = turning.linear_acceleration, steady.yaw_rate
        assert acceleration.y == pytest.approx(steady.vx * rate, abs=1e-4)
        assert acceleration.x == pytest.approx(-steady.vy * rate, abs=1e-4)
        heading = _yaw(h.received["/odom"][-1].pose.pose.orientation)
        assert _yaw(turning.orientation) == pytest.approx(heading, abs=1e-9)
        # REP-145: all zeros reads as "unknown", -1 as "not estimated"; noise-free is known.
        for covariance in (turning.orientation_covariance, turning.angular_velocity_covariance,
                           turning.linear_acceleration_covariance):  # fmt: skip
            matrix = np.reshape(covariance, (3, 3))
            assert np.all(np.diag(matrix) > 0.0) and np.all(matrix == np.diag(np.diag(matrix)))
            assert np.all(np.diag(matrix) <= 1e-6)  # small: the simulation knows them exactly


def test_imu_noise_fills_the_covariances_and_a_seed_repeats_the_noise() -> None:
    noisy = [Parameter("imu_gyro_noise_density", value=[0.01, 0.01, 0.02]),
             Parameter("imu_accel_noise_density", value=[0.1, 0.1, 0.1]),
             Parameter("noise_seed", value=42)]  # fmt: skip
    runs = []
    for _ in range(2):
        with harness() as h:
            imus: list[Any] = _collect(h, Imu, "/imu")
            h.add_simulator(parameter_overrides=noisy)
            assert h.wait_for_list(imus, 31)
            runs.append({stamp_ns(m) - stamp_ns(imus[0]): m.angular_velocity.z for m in imus})
    common = sorted(set(runs[0]) & set(runs[1]))[1:20]
    assert [runs[0][t] for t in common] == [runs[1][t] for t in common]
    assert len({runs[0][t] for t in common}) == len(common)  # noisy, not constant
    sample = imus[-1]
    assert sample.angular_velocity_covariance[8] == pytest.approx(0.02**2 * 100.0)
    assert sample.linear_acceleration_covariance[0] == pytest.approx(0.1**2 * 100.0)


def test_initialpose_and_set_pose_put_the_robot_at_rest_at_the_pose() -> None:
    set_pose = pytest.importorskip("robot_localization.srv", reason="build_interfaces")
    SetPose = set_pose.SetPose  # noqa: N806

    with harness() as h:
        h.listen()
        h.add_simulator()
        h.drive(20.0, 20.0)
        h.wait_for_sim_time(0.5)
        pose = PoseWithCovarianceStamped()
        pose.header.frame_id = "odom"
        pose.pose.pose.position.x, pose.pose.pose.position.y = 3.0, -2.0
        pose.pose.pose.orientation.z, pose.pose.pose.orientation.w = math.sin(0.6), math.cos(0.6)
        publisher = h.node.create_publisher(PoseWithCovarianceStamped, "/initialpose", 10)
        odoms = h.received["/odom"]

        assert h.spin_until(lambda: publisher.get_subscription_count() > 0)
        publisher.publish(pose)  # once: a queued copy would undo the set_pose below
        assert h.spin_until(lambda: abs(odoms[-1].pose.pose.position.x - 3.0) < 0.05)
        assert _yaw(odoms[-1].pose.pose.orientation) == pytest.approx(1.2, abs=0.02)
        request = SetPose.Request()
        request.pose.header.frame_id = "odom"
        request.pose.pose.pose.position.x = -7.0
        h.call(SetPose, "/skidsteer_sim/set_pose", request)
        asked = stamp_seconds(odoms[-1])
        assert h.spin_until(lambda: stamp_seconds(odoms[-1]) > asked)
        assert odoms[-1].pose.pose.position.x == pytest.approx(-7.0, abs=0.05)
        assert _yaw(odoms[-1].pose.pose.orientation) == pytest.approx(0.0, abs=0.02)
        # A pose beyond initial_x's range (+-1e6 m) is refused, not placed for the guard to
        # halt the simulation on the next tick.
        request.pose.pose.pose.position.x = 1e308
        h.call(SetPose, "/skidsteer_sim/set_pose", request)
        asked = stamp_seconds(odoms[-1])
        assert h.spin_until(lambda: stamp_seconds(odoms[-1]) > asked + 0.2)
        assert abs(odoms[-1].pose.pose.position.x) < 10.0  # still where it was, and simulating


def test_cmd_vel_acceleration_limit_ramps_the_wheels() -> None:
    with harness() as h:
        joints = _collect(h, JointState, "/joint_states")
        limited = [Parameter("powertrain", value="ideal"),
                   Parameter("linear.x.max_acceleration", value=0.5)]  # fmt: skip
        h.add_simulator(parameter_overrides=limited)
        publisher = h.node.create_publisher(Twist, "/cmd_vel", 10)
        command = Twist()
        command.linear.x = 1.0
        h.node.create_timer(0.05, lambda: publisher.publish(command))
        assert h.spin_until(lambda: any(joint.velocity[0] > 0.0 for joint in joints))
        first = next(joint for joint in joints if joint.velocity[0] > 0.0)
        assert h.spin_until(lambda: stamp_seconds(joints[-1]) - stamp_seconds(first) >= 1.0)
        at = [j for j in joints if abs(stamp_seconds(j) - stamp_seconds(first) - 1.0) < 1e-4]
        # 0.5 m/s^2 for 1 s after the first limited tick (0.005 m/s): 0.505 m/s at the rims.
        assert at[0].velocity[0] * 0.08 == pytest.approx(0.505, abs=1e-6)
        assert h.spin_until(lambda: stamp_seconds(joints[-1]) - stamp_seconds(first) >= 2.5)
        assert joints[-1].velocity[0] * 0.08 == pytest.approx(1.0)


def test_a_cmd_vel_of_the_other_type_is_named_in_a_warning() -> None:
    # Another process's participant: DDS refuses two types on one topic in one participant.
    with harness() as h:
        simulator = h.add_simulator()
        other = Context()
        rclpy.init(context=other, domain_id=h.context.get_domain_id())
        try:
            with probe(other, "stamped_teleop") as teleop:
                teleop.node.create_publisher(TwistStamped, "/cmd_vel", 10)
                watch = simulator._inputs.type_watch

                def warned() -> bool:
                    watch.check()
                    return any("stamped_teleop" in text for text in watch.mismatched)

                assert h.spin_until(warned)
        finally:
            rclpy.try_shutdown(context=other)
        assert watch.mismatched == ["/stamped_teleop (geometry_msgs/msg/TwistStamped)"]


def test_quantised_encoders_report_whole_counts_in_joint_states() -> None:
    with harness() as h:
        joints = _collect(h, JointState, "/joint_states")
        h.add_simulator(parameter_overrides=[Parameter("encoder_ticks_per_revolution", value=360)])
        h.drive(10.0, -10.0)
        assert h.spin_until(lambda: len(joints) > 60 and joints[-1].position[0] > 0.5)
        step = 2 * math.pi / 360
        for position in joints[-1].position:
            assert position / step == pytest.approx(round(position / step), abs=1e-6)
