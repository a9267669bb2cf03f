"""skidsteer_sim_play drives the node through the calibration grid, every command in order.

The node and the player both run on a /clock the test publishes at five times real time (the
121 s grid in about 25 s); the bag records what the node received.  (Fast mode would not
do: it does not wait for its clients, and a player process falls behind its thousands of
/clock messages a second, skipping the 1.5 s rests.)
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock

from skidsteer_sim.runtime import load_scenario
from skidsteer_sim.testing.process import SimulatorProcess, ros_environment

pytestmark = pytest.mark.ros
GRID = Path(__file__).resolve().parent.parent / "config" / "scenarios" / "calibration_grid.yaml"
PLAY = Path(sys.executable).with_name("skidsteer_sim_play")


def _distinct(values: list[float]) -> list[float]:
    """Consecutive repeats removed."""
    return [value for index, value in enumerate(values) if index == 0 or values[index - 1] != value]


def test_play_drives_the_node_through_the_grid_and_the_bag_has_every_command_in_order(
    ros_domain_id: int, ros_context: Any, tmp_path: Path
) -> None:
    bag = tmp_path / "grid"
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "use_sim_time": True, "bag_path": str(bag), "powertrain": "ideal"})  # fmt: skip
    simulator.start()
    clock = Node("test_clock", context=ros_context)
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(clock)
    publisher = clock.create_publisher(Clock, "/clock", 10)
    now = [1_000_000_000]

    def advance() -> None:  # 25 ms of simulated time every 5 ms: five times real time
        now[0] += 25_000_000
        message = Clock()
        message.clock.sec, message.clock.nanosec = divmod(now[0], 1_000_000_000)
        publisher.publish(message)

    clock.create_timer(0.005, advance)
    player = subprocess.Popen(
        [str(PLAY), str(GRID), "--top-speed", "10", "--ros-args", "-p", "use_sim_time:=true"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
        env=ros_environment(ros_domain_id),
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 120.0
        while player.poll() is None and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.001)
        _, errors = player.communicate(timeout=10)
        for _ in range(40):  # the last commands reach the node and its bag
            executor.spin_once(timeout_sec=0.005)
    finally:
        executor.shutdown()
        clock.destroy_node()
        assert simulator.stop() == 0
    assert player.returncode == 0, errors
    expected = load_scenario(GRID, top_speed=10.0).profile.segments
    received: dict[str, list[float]] = {"/wheel_speed_cmd/left": [], "/wheel_speed_cmd/right": []}
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        connections = [c for c in reader.connections if c.topic in received]
        for connection, _stamp, raw in reader.messages(connections=connections):
            message: Any = reader.deserialize(raw, connection.msgtype)
            received[connection.topic].append(message.data)
    left = [segment.omega_left for segment in expected] + [0.0]
    right = [segment.omega_right for segment in expected] + [0.0]
    assert _distinct(received["/wheel_speed_cmd/left"]) == _distinct(left)
    assert _distinct(received["/wheel_speed_cmd/right"]) == _distinct(right)


def test_play_refuses_a_top_speed_file_without_a_top_speed_in_one_line() -> None:
    result = subprocess.run([str(PLAY), str(GRID)], capture_output=True, text=True, check=False,
                            timeout=60)  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and "needs a top wheel speed" in result.stderr
