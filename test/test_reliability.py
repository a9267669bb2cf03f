"""Bad input, watchdog, numerical guard and reset, overload, determinism — through real topics."""

from __future__ import annotations

import math
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from bag_helpers import canonical_messages
from ros_harness import harness
from skidsteer_sim.model import rpm, simulate
from skidsteer_sim.runtime import load_scenario
from skidsteer_sim.testing.process import SimulatorProcess, play_scenario

pytestmark = pytest.mark.ros
SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def values_of(array: Any) -> dict[str, str]:
    return {value.key: value.value for value in array.status[0].values}


def test_non_finite_commands_are_refused_and_the_last_valid_one_stays() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("cmd_timeout", value=0.0)])
        h.wait_for_messages("/odom", 1)
        h.command(rpm(90), rpm(90))
        h.wait_for_sim_time(0.5)
        left = h.publisher("/wheel_speed_cmd/left")
        for bad in (math.nan, math.inf, -math.inf):
            left.publish(Float64(data=bad))
        h.wait_for_sim_time(2.5)
        odom = h.received["/odom"][-1]
        assert odom.twist.twist.linear.x == pytest.approx(0.08 * rpm(90), rel=1e-6)
        assert all(math.isfinite(m.twist.twist.linear.x) for m in h.received["/odom"])
        warned = [
            a
            for a in h.received["/diagnostics"]
            if "non-finite command(s) refused" in a.status[0].message
        ]
        assert warned and values_of(h.received["/diagnostics"][-1])["refused_commands"] == "3"


def test_commands_beyond_max_wheel_speed_are_clamped_and_reported() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(
            parameter_overrides=[
                Parameter("max_wheel_speed", value=5.0),
                Parameter("cmd_timeout", value=0.0),
            ]
        )
        h.wait_for_messages("/odom", 1)
        h.command(100.0, -100.0)
        h.wait_for_sim_time(2.5)
        assert h.received["/odom"][-1].twist.twist.linear.x == pytest.approx(
            0.0, abs=1e-9
        )  # +5 / -5: a spin
        assert h.received["/odom"][-1].twist.twist.angular.z < 0.0
        messages = [a.status[0].message for a in h.received["/diagnostics"]]
        assert any("2 command(s) clamped to max_wheel_speed" in message for message in messages)
        h.command(100.0, 100.0)
        h.wait_for_sim_time(4.0)
        assert h.received["/odom"][-1].twist.twist.linear.x == pytest.approx(0.08 * 5.0, rel=1e-4)


def test_watchdog_stops_and_the_next_command_resumes() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(parameter_overrides=[Parameter("cmd_timeout", value=0.2)])
        h.wait_for_messages("/odom", 1)
        odometry = h.received["/odom"]

        def moving() -> bool:
            return bool(odometry[-1].twist.twist.linear.x > 0.3)

        h.command(rpm(90), rpm(90))
        assert h.spin_until(moving, 10.0)
        h.wait_for_sim_time(1.6)
        assert abs(odometry[-1].twist.twist.linear.x) < 1e-3
        assert "cmd_timeout" in h.received["/diagnostics"][-1].status[0].message
        h.command(rpm(90), rpm(90))
        assert h.spin_until(moving, 10.0)  # the next command resumes


def test_numerical_guard_reports_error_keeps_finite_state_and_recovers_on_reset() -> None:
    # Within the allowed ranges the integrator no longer produces a numerical fault (every
    # tick is integrated to its tolerance), so the guard's physical bound is lowered below
    # the robot's speed: the real guard trips, and the node must report, hold and recover.
    with harness() as h:
        h.listen()
        sim = h.add_simulator(parameter_overrides=[Parameter("cmd_timeout", value=0.0)])
        h.wait_for_messages("/odom", 1)
        h.command(rpm(120), rpm(120))
        h.spin_until(lambda: h.received["/odom"][-1].twist.twist.linear.x > 0.8)
        sim.simulator.speed_limit = 0.5  # m/s: the robot drives at 1 m/s
        statuses = h.received["/diagnostics"]

        def errored() -> bool:
            return bool(statuses) and statuses[-1].status[0].level == b"\x02"

        assert h.spin_until(errored, 10.0), statuses[-1]
        assert "numerical guard" in statuses[-1].status[0].message
        count = len(h.received["/odom"])
        held = h.wait_for_messages("/odom", count + 20)[count:]
        assert all(math.isfinite(m.twist.twist.linear.x) for m in held)
        assert len({m.pose.pose.position.x for m in held}) == 1  # halted: the last good state
        answer = h.call(Trigger, "/skidsteer_sim/reset", Trigger.Request())
        assert answer.success and "cleared: numerical guard" in answer.message

        def recovered() -> bool:
            return values_of(statuses[-1])["fault"] == "none"

        assert h.spin_until(recovered, 10.0)
        assert statuses[-1].status[0].level != b"\x02"


def test_reset_returns_to_the_initial_pose_at_rest() -> None:
    with harness() as h:
        h.listen()
        h.add_simulator(
            parameter_overrides=[
                Parameter("initial_x", value=2.0),
                Parameter("initial_yaw", value=1.0),
            ]
        )
        odometry = h.wait_for_messages("/odom", 1)
        driver = h.drive(rpm(60), rpm(120))
        h.wait_for_sim_time(1.0)
        assert odometry[-1].pose.pose.position.x != pytest.approx(2.0, abs=0.05)
        driver.cancel()  # the reset forgets the commands; none may follow it
        assert h.call(Trigger, "/skidsteer_sim/reset", Trigger.Request()).success

        def at_rest_at_the_initial_pose() -> bool:
            pose, twist = odometry[-1].pose.pose, odometry[-1].twist.twist
            yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
            return (pose.position.x, pose.position.y, twist.linear.x) == (2.0, 0.0, 0.0) and (
                yaw == pytest.approx(1.0, abs=1e-12)
            )

        assert h.spin_until(at_rest_at_the_initial_pose, 10.0), odometry[-1]
        count = len(odometry)
        h.wait_for_messages("/odom", count + 10)
        assert at_rest_at_the_initial_pose()  # and it stays there: the commands are forgotten


def read_bag(bag: Path) -> list[tuple[str, int, bytes]]:
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        return [
            (connection.topic, timestamp, bytes(raw))
            for connection, timestamp, raw in reader.messages()
        ]


def odom_states(messages: list[tuple[str, int, bytes]]) -> list[tuple[int, Any]]:
    return [
        (timestamp, TYPESTORE.deserialize_cdr(raw, "nav_msgs/msg/Odometry"))
        for topic, timestamp, raw in messages
        if topic == "/odom"
    ]


def test_late_ticks_under_a_cpu_hog_skip_no_physics(
    tmp_path: Path, ros_domain_id: int, ros_context: Any
) -> None:
    bag = tmp_path / "overloaded"
    rate = 500.0
    simulator = SimulatorProcess(
        domain_id=ros_domain_id,
        parameters={
            "scenario_file": str(SCENARIOS / "reversal.yaml"),
            "update_rate": rate,
            "bag_path": str(bag),
        },
    ).start()
    simulator.wait_for_odom(ros_context)
    assert simulator.process is not None
    # The node and two busy loops share one CPU, whatever the machine has.
    cpu = {min(os.sched_getaffinity(0))}
    os.sched_setaffinity(simulator.process.pid, cpu)
    hog = [
        sys.executable,
        "-c",
        "import time\nend = time.monotonic() + 4\nwhile time.monotonic() < end: pass",
    ]
    started = time.monotonic()
    hogs = [subprocess.Popen(hog) for _ in range(2)]
    for process in hogs:
        os.sched_setaffinity(process.pid, cpu)
    for process in hogs:
        process.wait(timeout=30)
    wall = time.monotonic() - started
    assert simulator.stop() == 0, simulator.output()
    messages = read_bag(bag)
    odometry = odom_states(messages)
    stamps = [timestamp for timestamp, _ in odometry]
    step = round(1e9 / rate)
    assert stamps == [stamps[0] + index * step for index in range(len(stamps))]  # no gap, no double
    assert (stamps[-1] - stamps[0]) * 1e-9 >= wall - 0.5  # kept up with the wall clock overall
    diagnostics: list[Any] = [
        TYPESTORE.deserialize_cdr(raw, "diagnostic_msgs/msg/DiagnosticArray")
        for topic, _t, raw in messages
        if topic == "/diagnostics"
    ]
    late = int({v.key: v.value for v in diagnostics[-1].status[0].values}["late_ticks"])
    assert late > 0, "the hog did not delay any tick; the test did not test overload"
    # The same inputs through the batch simulation give the same trajectory, tick for tick.
    profile = load_scenario(SCENARIOS / "reversal.yaml").profile
    ticks = len(stamps) - 1
    batch = simulate(profile, tick=1.0 / rate)
    index = min(ticks, len(batch.x) - 1)
    final = odometry[index][1]
    assert final.pose.pose.position.x == batch.x[index]
    assert final.twist.twist.linear.x == batch.vx[index]
    print(f"\noverload: {late} late tick callbacks in {wall:.1f} s at {rate:g} Hz, {ticks} ticks")


def _record_fast(bag: Path, scenario: str) -> None:
    result = play_scenario(SCENARIOS / f"{scenario}.yaml", bag=bag, timeout=120)
    assert result.returncode == 0, result.stderr


def test_same_scenario_twice_gives_bit_identical_odometry_and_bags(tmp_path: Path) -> None:
    first, second = tmp_path / "first", tmp_path / "second"
    _record_fast(first, "accelerate_brake")
    _record_fast(second, "accelerate_brake")
    one = canonical_messages(first)
    # Twelve topics of 801 ticks, 9 diagnostics, both command inputs at each change (the 200
    # ticks of the ramp, the cruise and the brake), and robot_description with tick 0.
    assert len(one) == 12 * 801 + 9 + 2 * 202 + 1
    assert one == canonical_messages(second)  # every field of every message, bit for bit
    batch = simulate(load_scenario(SCENARIOS / "accelerate_brake.yaml").profile)
    recorded = odom_states(read_bag(first))
    assert [m.pose.pose.position.x for _t, m in recorded] == list(batch.x)
