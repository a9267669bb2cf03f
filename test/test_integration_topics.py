"""What ROS users plug in: cmd_vel, joint_states, encoder odometry, the track table."""

from __future__ import annotations

from pathlib import Path

import pytest
from geometry_msgs.msg import Twist, TwistStamped
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState

from ros_harness import harness, stamp_seconds
from skidsteer_sim.bag import read_run
from skidsteer_sim.cli.analyze import summarize
from skidsteer_sim.model import (
    ModelParameters,
    rpm,
    solve_steady_state,
    wheel_speeds_for_twist,
)
from skidsteer_sim.testing.process import play_scenario

pytestmark = pytest.mark.ros
RESOURCES = Path(__file__).parent / "resources"
SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"


def test_cmd_vel_twist_drives_by_inverse_kinematics_and_joint_states_follow() -> None:
    with harness() as h:
        h.listen()
        joints: list[JointState] = []
        h.node.create_subscription(JointState, "/joint_states", joints.append, 100)
        h.add_simulator(parameter_overrides=[Parameter("wheel_separation_multiplier", value=1.5)])
        h.wait_for_messages("/odom", 1)
        publisher = h.node.create_publisher(Twist, "/cmd_vel", 10)
        command = Twist()
        command.linear.x, command.angular.z = 0.4, 0.8
        h.node.create_timer(0.05, lambda: publisher.publish(command))
        # From the first tick that applied the command (discovery of the new publisher takes
        # a variable time), 1.5 s of simulated time: the turn is then steady.
        assert h.spin_until(lambda: any(joint.velocity[0] != 0.0 for joint in joints))
        moving = next(joint for joint in joints if joint.velocity[0] != 0.0)
        assert h.spin_until(lambda: stamp_seconds(joints[-1]) - stamp_seconds(moving) >= 1.5)
        expected = wheel_speeds_for_twist(0.4, 0.8, wheel_radius=0.08, track=0.43 * 1.5)
        last = joints[-1]
        assert list(last.name) == [
            "front_left_wheel_joint",
            "rear_left_wheel_joint",
            "front_right_wheel_joint",
            "rear_right_wheel_joint",
        ]
        assert list(last.velocity) == pytest.approx(
            [expected[0], expected[0], expected[1], expected[1]]
        )
        steady = solve_steady_state(*expected)
        assert h.received["/odom"][-1].twist.twist.angular.z == pytest.approx(
            steady.yaw_rate, abs=1e-4
        )
        # position = integrated wheel angle; effort = F_i r, opposite on the two sides in a turn
        duration = stamp_seconds(last) - stamp_seconds(moving)
        turned = last.position[2] - moving.position[2]
        assert turned == pytest.approx(expected[1] * duration, rel=0.05)
        assert last.effort[0] < 0.0 < last.effort[2]
        assert abs(last.effort[0]) < 0.08 * ModelParameters().normal_load


def test_cmd_vel_stamped_and_the_latest_interface_wins() -> None:
    with harness() as h:
        h.listen()
        joints: list[JointState] = []
        h.node.create_subscription(JointState, "/joint_states", joints.append, 100)
        h.add_simulator(
            parameter_overrides=[
                Parameter("cmd_vel_stamped", value=True),
                Parameter("cmd_timeout", value=0.0),
            ]
        )
        h.wait_for_messages("/odom", 1)
        publisher = h.node.create_publisher(TwistStamped, "/cmd_vel", 10)
        stamped = TwistStamped()
        stamped.twist.linear.x = 0.4
        publisher.publish(stamped)
        h.wait_for_sim_time(0.3)
        assert list(joints[-1].velocity) == pytest.approx([5.0] * 4)
        h.command(2.0, 3.0)  # per-side topics now
        h.wait_for_sim_time(0.6)
        assert list(joints[-1].velocity) == pytest.approx([2.0, 2.0, 3.0, 3.0])
        publisher.publish(stamped)  # and cmd_vel again
        h.wait_for_sim_time(0.9)
        assert list(joints[-1].velocity) == pytest.approx([5.0] * 4)


def test_watchdog_covers_cmd_vel() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("cmd_timeout", value=0.2)])
        h.wait_for_messages("/odom", 1)
        publisher = h.node.create_publisher(Twist, "/cmd_vel", 10)
        command = Twist()
        command.linear.x = 0.5
        publisher.publish(command)
        h.wait_for_sim_time(0.15)
        assert h.received["/odom"][-1].twist.twist.linear.x > 0.2
        h.wait_for_sim_time(1.5)
        assert abs(h.received["/odom"][-1].twist.twist.linear.x) < 1e-3


def test_encoder_odometry_drifts_unless_the_multiplier_is_the_slip_one() -> None:
    wheels = (rpm(60), rpm(120))
    steady = solve_steady_state(*wheels)
    rates = {}
    for multiplier in (1.0, steady.effective_track_multiplier):
        with harness() as h:
            h.listen()
            from nav_msgs.msg import Odometry  # noqa: PLC0415

            encoder: list[Odometry] = []
            h.node.create_subscription(Odometry, "/odom/wheel", encoder.append, 100)
            h.add_simulator(
                parameter_overrides=[
                    Parameter("wheel_separation_multiplier", value=multiplier),
                    Parameter("cmd_timeout", value=0.0),
                ]
            )
            h.wait_for_messages("/odom", 1)
            h.command(*wheels)
            h.wait_for_sim_time(1.0)
            assert (
                encoder[-1].header.frame_id == "odom" and encoder[-1].child_frame_id == "base_link"
            )
            rates[multiplier] = encoder[-1].twist.twist.angular.z
    assert rates[1.0] == pytest.approx(0.08 * (wheels[1] - wheels[0]) / 0.43)  # kinematic: too fast
    assert rates[1.0] > 1.4 * steady.yaw_rate
    assert rates[steady.effective_track_multiplier] == pytest.approx(steady.yaw_rate, rel=1e-9)


def test_analysis_shows_encoder_drift(tmp_path: Path) -> None:
    bag = tmp_path / "turn"
    result = play_scenario(SCENARIOS / "paper_left_turn.yaml", bag=bag, timeout=120)
    assert result.returncode == 0, result.stderr
    run = read_run(bag)
    summary = summarize(run)
    steady = solve_steady_state(rpm(60), rpm(120))
    kinematic_rate = 0.08 * (rpm(120) - rpm(60)) / 0.43
    heading_error = (kinematic_rate - steady.yaw_rate) * 20.0  # the encoders over-count the turn
    assert summary.encoder_heading_error == pytest.approx(heading_error, rel=0.02)
    assert summary.encoder_drift > 0.5  # metres off after 20 s


def test_joint_names_from_parameters() -> None:
    names = ["wl1", "wl2", "wr1", "wr2"]
    with harness() as h:
        joints: list[JointState] = []
        h.node.create_subscription(JointState, "/joint_states", joints.append, 100)
        h.add_simulator(parameter_overrides=[Parameter("wheel_joint_names", value=names)])
        assert h.spin_until(lambda: bool(joints))
        assert list(joints[-1].name) == names
        assert list(joints[-1].position) == [0.0] * 4 and list(joints[-1].effort) == [0.0] * 4
        assert all(isinstance(value, float) for value in joints[-1].velocity)
