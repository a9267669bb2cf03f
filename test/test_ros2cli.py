"""The node as a user drives it with the upstream ``ros2`` command line.

Runs where ``ros2`` is installed next to this Python (``../shared/ros2cli/install.sh``,
which .ci/run uses when that folder exists) and skips otherwise: a user's clone has no
../shared.  Every command talks to the fixture's node on the test's own domain, without the
ros2 daemon (which would outlive the test).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from skidsteer_sim.testing.process import SimulatorProcess, ros_environment

pytestmark = pytest.mark.ros
ROS2 = Path(sys.executable).with_name("ros2")
if not ROS2.exists():
    pytest.skip("the ros2 CLI is not installed here", allow_module_level=True)


def ros2(simulator: SimulatorProcess, *arguments: str) -> str:
    """Run ``ros2 ARGS`` on the simulator's domain; its stdout (asserting success)."""
    environment = ros_environment(simulator.domain_id)
    environment["AMENT_PREFIX_PATH"] = sys.prefix
    environment.pop("PYTHONPATH", None)
    result = subprocess.run([str(ROS2), *arguments], capture_output=True, text=True,
                            timeout=60, env=environment, check=False)  # fmt: skip
    assert result.returncode == 0, f"ros2 {' '.join(arguments)}: {result.stdout}{result.stderr}"
    return result.stdout


def test_ros2_topic_echo_shows_tf_imu_and_the_latched_robot_description(
    skidsteer_sim: SimulatorProcess, ros_context: Any
) -> None:
    skidsteer_sim.wait_for_odom(ros_context)
    transforms = ros2(skidsteer_sim, "topic", "echo", "--once", "/tf", "tf2_msgs/msg/TFMessage")
    assert "frame_id: odom" in transforms and "child_frame_id: base_link" in transforms
    imu = ros2(skidsteer_sim, "topic", "echo", "--once", "--field", "linear_acceleration.z",
               "/imu", "sensor_msgs/msg/Imu")  # fmt: skip
    assert "9.81" in imu.splitlines()  # (echo may first report "A message was lost")
    description = ros2(skidsteer_sim, "topic", "echo", "--once", "--qos-durability",
                       "transient_local", "--qos-reliability", "reliable", "--field", "data",
                       "/robot_description",
                       "std_msgs/msg/String")  # fmt: skip
    assert "<robot name=" in description and 'type="continuous"' in description


def test_ros2_interface_show_reads_the_built_tf2_msgs() -> None:
    environment = dict(os.environ, AMENT_PREFIX_PATH=sys.prefix)
    shown = subprocess.run([str(ROS2), "interface", "show", "tf2_msgs/msg/TFMessage"],
                           capture_output=True, text=True, timeout=60, env=environment,
                           check=True).stdout  # fmt: skip
    assert shown.splitlines()[0] == "geometry_msgs/TransformStamped[] transforms"


def test_ros2_param_set_and_service_call_set_pose(
    skidsteer_sim: SimulatorProcess, ros_context: Any
) -> None:
    skidsteer_sim.wait_for_odom(ros_context)
    offline = ("--no-daemon", "--spin-time", "3")
    answer = ros2(skidsteer_sim, "param", "set", *offline, "/skidsteer_sim",
                  "linear.x.max_acceleration", "0.5")  # fmt: skip
    assert "Set parameter successful" in answer
    shown = ros2(skidsteer_sim, "param", "get", *offline, "/skidsteer_sim",
                 "linear.x.max_acceleration")  # fmt: skip
    assert "0.5" in shown
    request = "{pose: {header: {frame_id: odom}, pose: {pose: {position: {x: 2.5, y: -1.0}}}}}"
    ros2(skidsteer_sim, "service", "call", "/skidsteer_sim/set_pose",
         "robot_localization/srv/SetPose", request)  # fmt: skip
    position = ros2(skidsteer_sim, "topic", "echo", "--once", "--field", "pose.pose.position",
                    "/odom", "nav_msgs/msg/Odometry")  # fmt: skip
    assert "x: 2.5" in position and "y: -1.0" in position
