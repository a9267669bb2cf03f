"""skidsteer_sim_play drives the node through the calibration grid, every command in order.

The node runs in fast mode (the 121 s grid in a second or two) and the player on its /clock
(use_sim_time), as README: fast mode asks of clients; the bag records what the node received.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from skidsteer_sim.node_process import SimulatorProcess, ros_environment
from skidsteer_sim.runtime import load_scenario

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
        "fast_mode": True, "bag_path": str(bag), "powertrain": "ideal"})  # fmt: skip
    simulator.start()
    simulator.wait_for_odom(ros_context)
    played = subprocess.run(
        [str(PLAY), str(GRID), "--top-speed", "10", "--ros-args", "-p", "use_sim_time:=true"],
        capture_output=True, text=True, timeout=300, env=ros_environment(ros_domain_id),
        check=False,
    )  # fmt: skip
    assert played.returncode == 0, played.stderr
    assert simulator.stop() == 0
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
