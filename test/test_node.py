"""The node in-process, with real rclpy and DDS on loopback: a Context per test, no mocks."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import pytest
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from ros_harness import Harness, harness, stamp_ns, stamp_seconds
from skidsteer_sim.model import rpm, solve_steady_state
from skidsteer_sim.parameter_spec import ParameterError

pytestmark = pytest.mark.ros
RESOURCES = Path(__file__).parent / "resources"


def yaw_of(odom: object) -> float:
    orientation = odom.pose.pose.orientation  # type: ignore[attr-defined]
    return 2.0 * math.atan2(orientation.z, orientation.w)


def test_odometry_frames_covariance_and_rest_before_any_command() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator()
        odom = h.wait_for_messages("/odom", 20)[-1]
        assert odom.header.frame_id == "odom" and odom.child_frame_id == "base_link"
        assert odom.pose.pose.position.x == 0.0 and odom.twist.twist.linear.x == 0.0
        assert odom.pose.covariance[0] == 0.001 and odom.pose.covariance[35] == 0.01
        assert odom.twist.covariance[7] == 0.001 and odom.twist.covariance[1] == 0.0
        # Stamps are simulated time on the 10 ms grid (early ones may precede discovery).
        stamps = [stamp_ns(message) for message in h.received["/odom"]]
        steps = [later - earlier for earlier, later in itertools.pairwise(stamps)]
        assert steps[-10:] == [10_000_000] * 10, steps


def test_left_turn_matches_steady_state_and_pose_follows_twist() -> None:
    steady = solve_steady_state(rpm(60), rpm(120))
    with harness() as h:
        h.listen()
        h.add_simulator()
        h.wait_for_messages("/odom", 1)
        h.drive(rpm(60), rpm(120))
        last = h.wait_for_sim_time(2.8)
        assert last.twist.twist.linear.x == pytest.approx(steady.vx, abs=1e-5)
        assert last.twist.twist.linear.y == pytest.approx(steady.vy, abs=1e-5)
        assert last.twist.twist.angular.z == pytest.approx(steady.yaw_rate, abs=1e-5)
        assert h.received["/slip/left"][-1].data == pytest.approx(steady.slip_left, abs=1e-5)
        assert h.received["/slip/right"][-1].data == pytest.approx(steady.slip_right, abs=1e-5)
        assert h.received["/skid"][-1].data == pytest.approx(steady.skid, abs=1e-5)
        # The pose advances along the published twist (body frame, REP-103).
        before, after = h.received["/odom"][-11], h.received["/odom"][-1]
        duration = stamp_seconds(after) - stamp_seconds(before)
        yaw = yaw_of(before) + 0.5 * steady.yaw_rate * duration
        dx = math.cos(yaw) * steady.vx - math.sin(yaw) * steady.vy
        dy = math.sin(yaw) * steady.vx + math.cos(yaw) * steady.vy
        assert after.pose.pose.position.x - before.pose.pose.position.x == pytest.approx(
            dx * duration, abs=2e-4
        )
        assert after.pose.pose.position.y - before.pose.pose.position.y == pytest.approx(
            dy * duration, abs=2e-4
        )
        assert math.remainder(
            yaw_of(after) - yaw_of(before) - steady.yaw_rate * duration, math.tau
        ) == pytest.approx(0.0, abs=1e-6)


def test_icr_topics_are_the_icrs_in_the_base_frame() -> None:
    steady = solve_steady_state(rpm(60), rpm(120))
    with harness() as h:
        h.listen()
        h.add_simulator()
        h.wait_for_messages("/odom", 1)
        h.drive(rpm(60), rpm(120))
        h.wait_for_sim_time(1.5)
        for name, expected in (
            ("left", steady.icr_left_y),
            ("right", steady.icr_right_y),
            ("body", steady.icr_body_y),
        ):
            point = h.received[f"/icr/{name}"][-1]
            assert point.header.frame_id == "base_link"
            assert point.point.x == pytest.approx(steady.skid, abs=1e-5)
            assert point.point.y == pytest.approx(expected, abs=1e-4)


def test_equal_speeds_drive_a_straight_line() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator()
        h.wait_for_messages("/odom", 1)
        h.drive(rpm(90), rpm(90))
        last = h.wait_for_sim_time(0.4)
        assert last.pose.pose.position.x > 0.1
        # The first left and right commands may land one tick apart (two topics): under the
        # bounded tyre law one side alone pivots the robot for that tick (0.006 rad at 100 Hz);
        # after that both sides are equal and the yaw rate is zero.
        assert abs(last.pose.pose.position.y) < 0.01 and abs(yaw_of(last)) < 0.02
        assert last.twist.twist.angular.z == pytest.approx(0.0, abs=1e-6)
        assert abs(h.received["/slip/left"][-1].data) < 1e-6
        assert h.received["/icr/body"][-1].point.y > 100.0  # far away, finite


def test_only_one_side_commanded_turns_about_the_stopped_side() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator()
        h.wait_for_messages("/odom", 1)
        h.publisher("/wheel_speed_cmd/right").publish(Float64(data=rpm(120)))
        last = h.wait_for_sim_time(0.4)
        assert yaw_of(last) > 0.0
        assert h.received["/slip/left"][-1].data < 0.0  # dragged: braking


def test_watchdog_stops_the_robot_and_diagnostics_say_so() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("cmd_timeout", value=0.2)])
        h.wait_for_messages("/odom", 1)
        h.command(rpm(90), rpm(90))
        h.wait_for_sim_time(1.5)
        assert abs(h.received["/odom"][-1].twist.twist.linear.x) < 1e-3
        statuses = h.wait_for_messages("/diagnostics", 1)
        status = statuses[-1].status[0]
        assert status.level == b"\x01"  # WARN
        assert "cmd_timeout" in status.message
        assert {value.key for value in status.values} >= {"slip_left", "skid", "refused_commands"}


def test_diagnostics_ok_when_all_is_well() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("update_rate", value=20.0)])
        reports = h.wait_for_messages("/diagnostics", 2)
        status = reports[-1].status[0]
        # Only the machine can make it less than OK here: a tick delayed by a busy CPU.
        if status.level == b"\x01":
            assert all(reason.endswith("ran late") for reason in status.message.split("; "))
        else:
            assert (status.level, status.message) == (b"\x00", "simulating"), status
        values = {value.key: value.value for value in status.values}
        assert values["fault"] == "none" and values["watchdog"] == "none"
        assert float(values["real_time_factor"]) > 0.0  # its value: test_runtime.py
        # Once per second of simulated time (the tick clock), whatever the wall clock does.
        assert stamp_ns(reports[-1]) - stamp_ns(reports[-2]) == 1_000_000_000


def test_params_file_is_loaded() -> None:
    with harness() as h:
        h.listen()
        sim = h.add_simulator(
            cli_args=["--ros-args", "--params-file", str(RESOURCES / "custom_robot.yaml")]
        )
        assert sim.get_parameter("wheel_radius").value == 0.1
        assert sim.get_parameter("mass").value == 12.0  # an integer in the file
        odom = h.wait_for_messages("/odom", 1)[-1]
        assert odom.header.frame_id == "world" and odom.child_frame_id == "robot"
        h.command(rpm(60), rpm(60))
        last = h.wait_for_sim_time(0.5)
        assert last.twist.twist.linear.x == pytest.approx(0.1 * rpm(60), rel=1e-3)


def test_invalid_parameter_at_start_is_refused_with_its_range() -> None:
    with harness() as h, pytest.raises(ParameterError) as caught:
        h.add_simulator(parameter_overrides=[Parameter("peak_slip", value=1.5)])
    assert "'peak_slip' = 1.5" in str(caught.value) and "0 < value < 1" in str(caught.value)


def _set_remotely(h: Harness, name: str, value: object) -> object:
    request = SetParameters.Request(parameters=[Parameter(name, value=value).to_parameter_msg()])
    return h.call(SetParameters, "/skidsteer_sim/set_parameters", request).results[0]


def test_invalid_parameter_at_run_time_is_refused_and_nothing_changes() -> None:
    with harness() as h:
        h.listen()
        sim = h.add_simulator()
        h.wait_for_messages("/odom", 1)
        result = _set_remotely(h, "friction_stiffness", -1.0)
        assert result.successful is False  # type: ignore[attr-defined]
        # Outside the descriptor's range rclpy answers first (name, range and value);
        # inside it (0 < K is exclusive) the table's own message does.
        reason = result.reason  # type: ignore[attr-defined]
        assert "friction_stiffness" in reason and "50" in reason and "-1.0" in reason
        result = _set_remotely(h, "friction_stiffness", 0.0)
        assert result.successful is False  # type: ignore[attr-defined]
        assert "'friction_stiffness' = 0.0 is invalid: allowed is 0 < value <= 50" in result.reason  # type: ignore[attr-defined]
        result = _set_remotely(h, "reduced_model_skid", 0.2)
        assert result.successful is True  # type: ignore[attr-defined]
        result = _set_remotely(h, "model", "reduced")  # S = 0.2 m > wheelbase/2: refused
        assert result.successful is False and "wheelbase/2" in result.reason  # type: ignore[attr-defined]
        assert sim.get_parameter("friction_stiffness").value == 6.0
        count = len(h.received["/odom"])
        h.wait_for_messages("/odom", count + 5)  # still simulating


def test_valid_parameter_change_takes_effect_on_the_next_tick() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("cmd_timeout", value=0.0)])
        h.wait_for_messages("/odom", 1)
        h.command(rpm(60), rpm(60))
        h.wait_for_sim_time(1.0)
        assert h.received["/odom"][-1].twist.twist.linear.x == pytest.approx(
            0.08 * rpm(60), rel=1e-4
        )
        result = _set_remotely(h, "wheel_radius", 0.16)
        assert result.successful is True  # type: ignore[attr-defined]
        start = len(h.received["/odom"])
        h.wait_for_messages("/odom", start + 100)
        assert h.received["/odom"][-1].twist.twist.linear.x == pytest.approx(
            0.16 * rpm(60), rel=1e-3
        )


def test_update_rate_change_restarts_the_tick() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator()
        h.wait_for_messages("/odom", 1)
        assert _set_remotely(h, "update_rate", 50.0).successful is True  # type: ignore[attr-defined]
        start = len(h.received["/odom"])
        messages = h.wait_for_messages("/odom", start + 60)[start:]
        steps = [stamp_ns(b) - stamp_ns(a) for a, b in itertools.pairwise(messages)]
        # The ticks already on their way at the old rate (more of them on a loaded machine),
        # then the new period from one tick on, and never the old one again.
        assert 20_000_000 in steps, steps
        first = steps.index(20_000_000)
        assert first <= 10 and set(steps[first:]) == {20_000_000}, steps


def test_two_namespaced_simulators_side_by_side() -> None:
    with harness() as h:
        h.listen("/robot1")
        h.listen("/robot2")
        h.add_simulator(cli_args=["--ros-args", "-r", "__ns:=/robot1"])
        h.add_simulator(cli_args=["--ros-args", "-r", "__ns:=/robot2"])
        h.wait_for_messages("/robot1/odom", 1)
        h.wait_for_messages("/robot2/odom", 1)
        h.drive(rpm(60), rpm(120), namespace="/robot1")
        h.drive(rpm(120), rpm(60), namespace="/robot2")
        h.wait_for_sim_time(1.0, topic="/robot1/odom")
        h.wait_for_sim_time(1.0, topic="/robot2/odom")
        one, two = h.received["/robot1/odom"][-1], h.received["/robot2/odom"][-1]
        assert one.twist.twist.angular.z > 0.5 and two.twist.twist.angular.z < -0.5
        assert (
            h.received["/robot1/slip/left"][-1].data < 0 < h.received["/robot2/slip/left"][-1].data
        )


def test_use_sim_time_ticks_on_the_clock_topic() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("use_sim_time", value=True)])
        clock = h.node.create_publisher(Clock, "/clock", 10)
        nanoseconds = 100 * 1_000_000_000

        def advance() -> None:
            nonlocal nanoseconds
            nanoseconds += 5_000_000  # 5 ms of simulated time per 1 ms of wall time
            message = Clock()
            message.clock.sec, message.clock.nanosec = divmod(nanoseconds, 1_000_000_000)
            clock.publish(message)

        timer = h.node.create_timer(0.001, advance)
        h.wait_for_messages("/odom", 30)
        h.node.destroy_timer(timer)
        stamps = [stamp_ns(message) for message in h.received["/odom"]]
        assert stamps[0] >= 100_000_000_000
        steps = [b - a for a, b in itertools.pairwise(stamps)]
        assert steps[-10:] == [10_000_000] * 10, steps
