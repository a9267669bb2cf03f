"""What the graph and the clock tell the user: duplicate names, a missing /clock, fast mode.

Real rclpy and DDS on loopback; the fast-mode case runs the installed executable.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from std_msgs.msg import Float64

from bag_helpers import TYPESTORE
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


def joint_speeds(bag: Path) -> list[float]:
    """The left front wheel's speed in each /joint_states message of ``bag``, in order."""
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        joints = [c for c in reader.connections if c.topic == "/joint_states"]
        messages = (reader.deserialize(raw, connection.msgtype)
                    for connection, _stamp, raw in reader.messages(connections=joints))  # fmt: skip
        return [float(message.velocity[0]) for message in messages]  # type: ignore[attr-defined]


def test_fast_mode_clients_on_the_simulated_clock_keep_the_watchdog_fed(
    ros_domain_id: int, ros_context: Any, tmp_path: Path
) -> None:
    """A controller on /clock (use_sim_time) commands every 50 ms of simulated time.

    On wall time it would command every 50 ms of wall time, i.e. every few simulated
    seconds at a real-time factor of 50-100, and the 0.5 s watchdog would stop the robot
    between its commands (README: fast mode).  The wheels are read from the node's bag
    afterwards: a subscriber in the controller's process, taking every tick's joint_states,
    would keep the controller itself from its timer.
    """
    bag = tmp_path / "run"
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "fast_mode": True, "powertrain": "ideal", "bag_path": str(bag)})  # fmt: skip
    simulator.start()
    client = Node("sim_time_controller", context=ros_context,
                  parameter_overrides=[Parameter("use_sim_time", value=True)])  # fmt: skip
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(client)
    try:
        left = client.create_publisher(Float64, "/wheel_speed_cmd/left", 10)
        right = client.create_publisher(Float64, "/wheel_speed_cmd/right", 10)

        clock = client.get_clock()
        first: list[int] = []  # the simulated time of the first command the node can get

        def command() -> None:
            if left.get_subscription_count() and right.get_subscription_count():
                left.publish(Float64(data=10.0))
                right.publish(Float64(data=10.0))
                first[:] = first or [clock.now().nanoseconds]

        def commanded_for(seconds: float) -> bool:
            return bool(first) and clock.now().nanoseconds - first[0] > seconds * 1e9

        client.create_timer(0.05, command)
        deadline = time.monotonic() + 60.0
        while not commanded_for(25.0) and time.monotonic() < deadline:  # 2500 ticks at 100 Hz
            executor.spin_once(timeout_sec=0.01)
    finally:
        executor.shutdown()
        client.destroy_node()
        assert simulator.stop() == 0
    speeds = joint_speeds(bag)
    moving_from = next(index for index, speed in enumerate(speeds) if speed)
    after = speeds[moving_from : moving_from + 2000]
    assert len(after) == 2000
    fed = sum(speed == 10.0 for speed in after) / len(after)
    # A client on wall time feeds it in a fifth to a third of the ticks, loaded or not; a
    # loaded machine may delay a few of these commands.
    assert fed > 0.8, f"the robot moved in only {fed:.0%} of the ticks"
