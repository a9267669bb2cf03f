"""Clocks that jump, on real rclpy/DDS: a /clock restart, a jump forward, use_sim_time off.

The watchdog is safety-relevant: across a restarted /clock (a looping bag player) the robot
must stop within cmd_timeout of the last command, and /diagnostics must go on.
"""

from __future__ import annotations

from typing import Any

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from ros_harness import Harness, harness, stamp_seconds

pytestmark = pytest.mark.ros
NS = 1_000_000_000


class SimulatedClock:
    """/clock from the test node: advances 10 ms every 10 ms of wall time from ``start``."""

    def __init__(self, h: Harness, start: float) -> None:
        self.now_ns = round(start * NS)
        self._publisher = h.node.create_publisher(Clock, "/clock", 10)
        h.node.create_timer(0.01, self._tick)

    def _tick(self) -> None:
        self.now_ns += 10_000_000
        message = Clock()
        message.clock.sec, message.clock.nanosec = divmod(self.now_ns, NS)
        self._publisher.publish(message)

    def set(self, seconds: float) -> None:
        self.now_ns = round(seconds * NS)


def _collect(h: Harness, message_type: Any, topic: str) -> list[Any]:
    messages: list[Any] = []
    h.node.create_subscription(message_type, topic, messages.append, 100)
    return messages


def test_the_watchdog_stops_the_robot_within_cmd_timeout_across_a_clock_restart() -> None:
    with harness() as h:
        clock = SimulatedClock(h, start=1000.0)
        joints = _collect(h, JointState, "/joint_states")
        diagnostics = _collect(h, DiagnosticArray, "/diagnostics")
        h.add_simulator(parameter_overrides=[Parameter("use_sim_time", value=True),
                                             Parameter("powertrain", value="ideal")])  # fmt: skip
        driving = h.drive(20.0, 20.0)
        assert h.spin_until(lambda: bool(joints) and joints[-1].velocity[0] == 20.0)
        h.node.destroy_timer(driving)  # the last command has been sent
        clock.set(0.0)  # the bag player loops
        assert h.spin_until(lambda: 1.5 < stamp_seconds(joints[-1]) < 100.0, timeout=30)
        restarted = [joint for joint in joints if stamp_seconds(joint) < 100.0]
        assert restarted, "no joint_states on the restarted clock"
        # cmd_timeout is 0.5 s; the last command was at most one 20 Hz period before the
        # restart, so from 0.5 s + one tick on the new time line every wheel is at rest.
        late = [joint.velocity[0] for joint in restarted if stamp_seconds(joint) > 0.52]
        assert late and all(speed == 0.0 for speed in late), late[:5]
        assert h.spin_until(lambda: any(stamp_seconds(d) < 100.0 for d in diagnostics))
        report = next(d for d in diagnostics if stamp_seconds(d) < 100.0).status[0]
        assert "clock jumped" in report.message


def test_a_clock_jumping_forward_an_hour_is_not_caught_up() -> None:
    with harness() as h:
        clock = SimulatedClock(h, start=10.0)
        joints = _collect(h, JointState, "/joint_states")
        h.add_simulator(parameter_overrides=[Parameter("use_sim_time", value=True)])
        assert h.spin_until(lambda: len(joints) > 20)
        clock.set(3610.0)
        assert h.spin_until(lambda: stamp_seconds(joints[-1]) >= 3610.2, timeout=30)
        stale = [joint for joint in joints if 12.0 < stamp_seconds(joint) < 3610.0]
        assert stale == []  # re-anchored: no hour of ticks published with old stamps


def test_use_sim_time_switched_off_follows_the_system_clock_without_catching_up() -> None:
    with harness() as h:
        SimulatedClock(h, start=5.0)
        joints = _collect(h, JointState, "/joint_states")
        simulator = h.add_simulator(parameter_overrides=[Parameter("use_sim_time", value=True)])
        assert h.spin_until(lambda: len(joints) > 20)
        simulator.set_parameters([Parameter("use_sim_time", value=False)])
        wall = h.node.get_clock().now().nanoseconds / NS
        assert h.spin_until(lambda: stamp_seconds(joints[-1]) > wall + 0.2, timeout=30)
        between = [joint for joint in joints if 100.0 < stamp_seconds(joint) < wall - 1.0]
        assert between == []
        assert simulator.real_time_factor() < 10.0  # not decades of catching up
