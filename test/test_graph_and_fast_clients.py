"""What the graph and the clock tell the user: duplicate names, a missing /clock, fast mode.

Real rclpy and DDS on loopback; the fast-mode case runs the installed executable.
"""

from __future__ import annotations

import time
from typing import Any

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from ros_harness import harness
from skidsteer_sim.testing.process import SimulatorProcess

pytestmark = pytest.mark.ros


def test_two_nodes_with_the_same_name_are_warned_about() -> None:
    with harness() as h:
        first = h.add_simulator()
        h.add_simulator()
        watch = first._name_watch

        def seen() -> bool:
            watch.check()
            return watch.duplicates > 0

        assert h.spin_until(seen)
        assert watch.duplicates == 1


def test_use_sim_time_without_clock_says_once_that_it_waits(
    ros_domain_id: int, ros_context: Any
) -> None:
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={"use_sim_time": True})
    simulator.start()
    deadline = time.monotonic() + 15.0
    while "waiting for /clock" not in simulator.output() and time.monotonic() < deadline:
        time.sleep(0.1)
    time.sleep(1.0)
    assert simulator.stop() == 0
    assert simulator.output().count("waiting for /clock") == 1


def test_fast_mode_clients_on_the_simulated_clock_keep_the_watchdog_fed(
    ros_domain_id: int, ros_context: Any
) -> None:
    """A controller on /clock (use_sim_time) commands every 50 ms of simulated time.

    On wall time it would command every 50 ms of wall time, i.e. every few simulated
    seconds at a real-time factor of 50-100, and the 0.5 s watchdog would stop the robot
    between its commands (README: fast mode).
    """
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "fast_mode": True, "powertrain": "ideal"})  # fmt: skip
    simulator.start()
    client = Node("sim_time_controller", context=ros_context,
                  parameter_overrides=[Parameter("use_sim_time", value=True)])  # fmt: skip
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(client)
    try:
        left = client.create_publisher(Float64, "/wheel_speed_cmd/left", 10)
        right = client.create_publisher(Float64, "/wheel_speed_cmd/right", 10)

        def command() -> None:
            left.publish(Float64(data=10.0))
            right.publish(Float64(data=10.0))

        client.create_timer(0.05, command)
        joints: list[JointState] = []
        client.create_subscription(JointState, "/joint_states", joints.append, 1000)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.01)
            moving = [index for index, joint in enumerate(joints) if joint.velocity[0] != 0.0]
            if moving and len(joints) - moving[0] > 2000:
                break
        moving_from = next(index for index, joint in enumerate(joints) if joint.velocity[0])
        after = joints[moving_from : moving_from + 2000]
        assert len(after) == 2000
        fed = sum(joint.velocity[0] == 10.0 for joint in after) / len(after)
        # A client on wall time would feed it in a fifth of the ticks or less (a command every
        # 2.5-5 s simulated, 0.5 s watchdog); a loaded machine delays a few of these commands.
        assert fed > 0.8, f"the robot moved in only {fed:.0%} of the ticks"
    finally:
        executor.shutdown()
        client.destroy_node()
        simulator.stop()
