"""The installed executable as a user runs it, and the package as colcon builds it."""

from __future__ import annotations

import itertools
import math
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

import pytest
from nav_msgs.msg import Odometry
from rclpy.task import Future
from std_msgs.msg import Float64

from ros_harness import probe
from skidsteer_sim.model import rpm, solve_steady_state
from skidsteer_sim.testing.process import SimulatorProcess, executable_path, ros_environment

pytestmark = pytest.mark.ros
REPOSITORY = Path(__file__).resolve().parent.parent
RESOURCES = Path(__file__).parent / "resources"


def drive_and_collect(
    context: Any, simulator: SimulatorProcess, left: float, right: float, seconds: float
) -> list[Odometry]:
    """Publish commands at 20 Hz; record odom for ``seconds`` of simulated time after it moves.

    The window opens at the first odom that shows motion, not at the first odom: under load the
    commands can reach the node some ticks after its odom reaches us (discovery), and those
    still ticks would otherwise eat into the window.
    """
    odometry: list[Odometry] = []
    done: Future = Future()

    def stamp_of(message: Odometry) -> float:
        return float(message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec)

    def record(message: Odometry) -> None:
        moving = message.twist.twist.linear.x != 0.0 or message.twist.twist.angular.z != 0.0
        if not odometry and not moving:
            return
        odometry.append(message)
        if stamp_of(message) - stamp_of(odometry[0]) >= seconds:
            done.done() or done.set_result(True)

    with probe(context, "controller_under_test") as controller:
        node = controller.node
        node.create_subscription(Odometry, simulator.topic("odom"), record, 100)
        publishers = [
            node.create_publisher(Float64, simulator.topic(f"wheel_speed_cmd/{side}"), 10)
            for side in ("left", "right")
        ]

        def command() -> None:
            for publisher, value in zip(publishers, (left, right), strict=True):
                publisher.publish(Float64(data=value))

        node.create_timer(0.05, command)
        controller.executor.spin_until_future_complete(done, timeout_sec=seconds + 20.0)
    assert done.done(), (f"odom stopped after {len(odometry)} messages of motion (none: the "
                         f"commands never moved it):\n{simulator.output()}")  # fmt: skip
    return odometry


def test_fixture_runs_the_installed_node_and_a_controller_turns_it(
    skidsteer_sim: SimulatorProcess, ros_context: Any
) -> None:
    steady = solve_steady_state(rpm(60), rpm(120))
    odometry = drive_and_collect(ros_context, skidsteer_sim, rpm(60), rpm(120), 2.0)
    last = odometry[-1]
    assert last.header.frame_id == "odom" and last.child_frame_id == "base_link"
    assert last.twist.twist.angular.z == pytest.approx(steady.yaw_rate, abs=1e-4)
    assert skidsteer_sim.stop() == 0  # SIGINT: a clean exit


@pytest.mark.skidsteer_sim(
    namespace="/robot1", parameters={"odom_frame_id": "map", "update_rate": 50.0}
)
def test_fixture_with_namespace_and_parameters(
    skidsteer_sim: SimulatorProcess, ros_context: Any
) -> None:
    assert skidsteer_sim.topic("odom") == "/robot1/odom"
    odometry = drive_and_collect(ros_context, skidsteer_sim, rpm(90), rpm(90), 0.5)
    assert odometry[-1].header.frame_id == "map"
    # Per-side topics: the first left and right commands may land a tick or two (20 ms each)
    # apart, and under the bounded tyre law one side alone pivots the robot freely meanwhile
    # (one tick: 0.013 rad, 4 mm sideways after 0.5 s; the paper's law: 0.003 rad);
    # after that both sides are equal.
    assert odometry[-1].pose.pose.position.x > 0.1
    assert abs(odometry[-1].pose.pose.position.y) < 0.02


def test_params_file_as_a_user_passes_it(ros_domain_id: int, ros_context: Any) -> None:
    simulator = SimulatorProcess(
        domain_id=ros_domain_id, params_file=RESOURCES / "custom_robot.yaml"
    ).start()
    try:
        odom = simulator.wait_for_odom(ros_context)
        assert (odom.header.frame_id, odom.child_frame_id) == ("world", "robot")
    finally:
        assert simulator.stop() == 0


@pytest.mark.parametrize(
    ("arguments", "expected"),
    [
        (
            ["-p", "friction_stiffness:=0.0"],
            "'friction_stiffness' = 0.0 is invalid: allowed is 0 < value <= 50",
        ),
        (
            ["-p", "model:=kinematic"],
            "'model' = 'kinematic' is invalid: allowed is one of 'full', 'reduced'",
        ),
        (["-p", "model:=reduced", "-p", "reduced_model_skid:=0.3"], "0 < S < wheelbase/2 = 0.14 m"),
        (["-p", "pose_covariance_diagonal:=[1.0,2.0]"], "'pose_covariance_diagonal'"),
    ],
)
def test_invalid_parameter_at_start_exits_non_zero_with_the_reason(
    ros_domain_id: int, arguments: list[str], expected: str
) -> None:
    result = subprocess.run(
        [executable_path(), "--ros-args", *arguments],
        env=ros_environment(ros_domain_id), capture_output=True, text=True, timeout=30, check=False,
    )  # fmt: skip
    assert result.returncode == 2
    assert expected in result.stderr


def test_sigterm_exits_cleanly(ros_domain_id: int, ros_context: Any) -> None:
    simulator = SimulatorProcess(domain_id=ros_domain_id).start()
    simulator.wait_for_odom(ros_context)
    assert simulator.process is not None
    simulator.process.terminate()
    assert simulator.process.wait(timeout=10) == 0
    assert "Traceback" not in simulator.output()


def test_first_odom_is_the_initial_pose_at_rest(ros_domain_id: int, ros_context: Any) -> None:
    pose = {"initial_x": 1.5, "initial_y": -0.25, "initial_yaw": 0.5}
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters=pose).start()
    try:
        first = simulator.wait_for_odom(ros_context)
        startup = time.monotonic() - simulator.started_at
    finally:
        assert simulator.stop() == 0
    print(f"\nstart-up to first odom: {startup:.2f} s (bench/ measures it against rclpy)")
    position, orientation = first.pose.pose.position, first.pose.pose.orientation
    assert (position.x, position.y) == (1.5, -0.25)
    assert 2.0 * math.atan2(orientation.z, orientation.w) == pytest.approx(0.5, abs=1e-12)
    twist = first.twist.twist
    assert (twist.linear.x, twist.linear.y, twist.angular.z) == (0.0, 0.0, 0.0)


@pytest.fixture(scope="module")
def colcon_install(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``colcon build`` of this package into a temporary workspace; its install space."""
    colcon = Path(sys.executable).with_name("colcon")
    if not colcon.exists():
        colcon = Path(shutil.which("colcon") or "colcon")
    workspace = tmp_path_factory.mktemp("colcon_ws")
    result = subprocess.run(
        [str(colcon), "build", "--base-paths", str(REPOSITORY),
         "--build-base", str(workspace / "build"), "--install-base", str(workspace / "install"),
         "--packages-select", "skidsteer_sim"],
        cwd=workspace, capture_output=True, text=True, timeout=300, check=False,
    )  # fmt: skip
    assert result.returncode == 0, result.stdout + result.stderr
    return workspace / "install"


def test_colcon_build_installs_the_ros2_run_layout(colcon_install: Path) -> None:
    prefix = colcon_install / "skidsteer_sim"
    assert (prefix / "lib/skidsteer_sim/skidsteer_sim_node").is_file()
    assert (prefix / "share/ament_index/resource_index/packages/skidsteer_sim").is_file()
    assert (prefix / "share/skidsteer_sim/package.xml").is_file()
    assert (prefix / "share/skidsteer_sim/config/skidsteer_sim.yaml").is_file()
    script = (
        "from ament_index_python.packages import get_package_prefix, get_package_share_directory\n"
        "print(get_package_prefix('skidsteer_sim'))\n"
        "print(get_package_share_directory('skidsteer_sim'))\n"
    )
    environment = {**os.environ, "AMENT_PREFIX_PATH": str(prefix)}
    result = subprocess.run(
        [sys.executable, "-c", script], env=environment, capture_output=True, text=True, check=True
    )
    assert result.stdout.split() == [str(prefix), str(prefix / "share/skidsteer_sim")]


def test_colcon_installed_executable_starts(
    colcon_install: Path, ros_domain_id: int, ros_context: Any
) -> None:
    """What ``ros2 run skidsteer_sim skidsteer_sim_node`` runs, after ``. install/setup.bash``."""
    node_path = colcon_install / "skidsteer_sim/lib/skidsteer_sim/skidsteer_sim_node"
    command = f". {colcon_install}/setup.bash && exec {node_path} --ros-args -p update_rate:=25.0"
    process = subprocess.Popen(
        ["bash", "-c", command], env=ros_environment(ros_domain_id),
        stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
    )  # fmt: skip
    odoms: list[Odometry] = []
    try:
        with probe(ros_context, "colcon_check") as check:
            check.node.create_subscription(Odometry, "/odom", odoms.append, 10)
            check.spin_until(lambda: len(odoms) >= 3)
    finally:
        process.terminate()
        output, _ = process.communicate(timeout=10)
    assert len(odoms) >= 3, output
    # The installed executable took its -p: ticks 40 ms apart (25 Hz), at rest at the origin.
    stamps = [odom.header.stamp.sec * 10**9 + odom.header.stamp.nanosec for odom in odoms]
    assert {b - a for a, b in itertools.pairwise(stamps)} == {40_000_000}, output
    assert (odoms[-1].pose.pose.position.x, odoms[-1].child_frame_id) == (0.0, "base_link")


def test_readme_example_passes(pytester: pytest.Pytester) -> None:
    """The README's "Testing your own code" example, run as another project would."""
    readme = (REPOSITORY / "README.md").read_text()
    example = (
        readme.split("## Testing your own code against it", 1)[1]
        .split("```python", 1)[1]
        .split("```", 1)[0]
    )
    pytester.makepyfile(test_readme_example=example)
    result = pytester.runpytest_subprocess("-p", "no:cacheprovider", timeout=120)
    result.assert_outcomes(passed=1)
