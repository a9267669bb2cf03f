"""skidsteer_sim_drive drives the running node from a terminal, and leaves it at rest.

The plain-Python path's answer to ``ros2 topic pub`` (README quick start): real processes,
real DDS on loopback, Ctrl-C as a real SIGINT.
"""

from __future__ import annotations

import signal
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from sensor_msgs.msg import JointState

from ros_harness import probe
from skidsteer_sim.model import rpm
from skidsteer_sim.testing.process import SimulatorProcess, ros_environment

pytestmark = pytest.mark.ros
DRIVE = Path(sys.executable).with_name("skidsteer_sim_drive")
PLAY = Path(sys.executable).with_name("skidsteer_sim_play")


def _driver(domain_id: int, *arguments: str) -> subprocess.Popen[str]:
    return subprocess.Popen([str(DRIVE), *arguments], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True,
                            env=ros_environment(domain_id))  # fmt: skip


def _wheel_speeds(joints: JointState) -> tuple[float, float]:
    return joints.velocity[0], joints.velocity[2]  # left-front, right-front


@pytest.mark.parametrize("how", ["duration", "Ctrl-C"])
def test_drive_moves_the_node_then_sends_rest(
    ros_domain_id: int, ros_context: Any, how: str
) -> None:
    """60/120 rpm reach the wheels; at the end (or at Ctrl-C) rest does, the watchdog being off.

    cmd_timeout 0 holds the last command forever: only the tool's own rest stops the wheels.
    """
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "cmd_timeout": 0.0, "powertrain": "ideal"}).start()  # fmt: skip
    extra = ["--duration", "1.5"] if how == "duration" else []
    with probe(ros_context, "drive_watcher") as watcher:
        speeds: list[tuple[float, float]] = []
        watcher.node.create_subscription(
            JointState, "/joint_states", lambda joints: speeds.append(_wheel_speeds(joints)), 100
        )
        simulator.wait_for_odom(ros_context)
        driver = _driver(ros_domain_id, "60", "120", "--units", "rpm", *extra)
        try:
            commanded = pytest.approx((rpm(60), rpm(120)))
            assert watcher.spin_until(lambda: commanded in speeds), simulator.output()
            if how == "Ctrl-C":
                driver.send_signal(signal.SIGINT)
            assert driver.wait(timeout=30) == 0, driver.communicate()[1]
            moved = next(index for index, pair in enumerate(speeds) if pair == commanded)
            assert watcher.spin_until(lambda: (0.0, 0.0) in speeds[moved:])
            _out, errors = driver.communicate()
            assert "Traceback" not in errors
        finally:
            if driver.poll() is None:
                driver.kill()
            assert simulator.stop() == 0, simulator.output()


def test_drive_with_stamped_cmd_vel_reaches_a_node_that_takes_twist_stamped(
    ros_domain_id: int, ros_context: Any
) -> None:
    """--cmd-vel --stamped: what Jazzy's diff_drive_controller and Clearpath's platforms take."""
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={
        "cmd_vel_stamped": True, "powertrain": "ideal"}).start()  # fmt: skip
    with probe(ros_context, "stamped_watcher") as watcher:
        speeds: list[tuple[float, float]] = []
        watcher.node.create_subscription(
            JointState, "/joint_states", lambda joints: speeds.append(_wheel_speeds(joints)), 100
        )
        simulator.wait_for_odom(ros_context)
        driver = _driver(ros_domain_id, "5", "10", "--cmd-vel", "--stamped", "--duration", "3")
        try:
            assert watcher.spin_until(lambda: pytest.approx((5.0, 10.0)) in speeds)
            assert driver.wait(timeout=30) == 0, driver.communicate()[1]
        finally:
            if driver.poll() is None:
                driver.kill()
            assert simulator.stop() == 0, simulator.output()


@pytest.mark.parametrize(
    ("command", "says"),
    [
        ([str(DRIVE), "nan", "1"], "LEFT = nan rad/s is invalid"),
        ([str(DRIVE), "1", "1", "--duration", "-1"], "--duration -1 is invalid"),
        ([str(DRIVE), "1", "1", "--rate", "0"], "--rate 0 is invalid"),
        ([str(PLAY), "config/scenarios/calibration_grid.yaml", "--top-speed", "inf"],
         "--top-speed inf is invalid"),
    ],
    ids=["nan speed", "negative duration", "zero rate", "play top speed inf"],
)
def test_bad_arguments_are_one_line_and_exit_code_2(command: list[str], says: str) -> None:
    result = subprocess.run(command, capture_output=True, text=True, check=False, timeout=60,
                            cwd=Path(__file__).resolve().parent.parent)  # fmt: skip
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and says in result.stderr, result.stderr
