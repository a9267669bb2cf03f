"""Reliability, round three (issue 19): a closed terminal, hostile clocks, ROS's own parameters.

Real processes, real signals, real DDS on loopback.
"""

from __future__ import annotations

import math
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import warnings
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from nav_msgs.msg import Odometry
from rosbags.highlevel import AnyReader
from rosbags.rosbag2 import Writer
from rosbags.typesys import Stores, get_typestore
from rosgraph_msgs.msg import Clock

from ros_harness import probe, stamp_ns
from skidsteer_sim.bag import read_run
from skidsteer_sim.cli.analyze import main as analyze
from skidsteer_sim.cli.recover_bag import main as recover_main
from skidsteer_sim.ros.clock_guard import LATEST_CLOCK_SEC, refusal
from skidsteer_sim.runtime import ScenarioError, load_scenario
from skidsteer_sim.runtime.commands import finite_wheel_speeds_for_twist
from skidsteer_sim.testing.process import (
    SimulatorProcess,
    executable_path,
    play_scenario,
    ros_environment,
)

pytestmark = pytest.mark.ros
PLAY = Path(sys.executable).with_name("skidsteer_sim_play")
CONFIG = Path(__file__).resolve().parent.parent / "config"
STRAIGHT = CONFIG / "scenarios" / "straight.yaml"
PAPER = CONFIG / "robots" / "paper.yaml"


def test_closing_the_terminal_keeps_the_recorded_run(
    ros_domain_id: int, ros_context: Any, tmp_path: Path
) -> None:
    """SIGHUP to the process group (what a closed terminal sends) reaches the writer too.

    The writer ignores it as it ignores Ctrl-C; the node closes the bag as for Ctrl-C, so
    every odom message a subscriber saw before the signal is in the bag.
    """
    bag = tmp_path / "b1"
    log = tempfile.TemporaryFile(mode="w+")  # noqa: SIM115
    process = subprocess.Popen(
        [executable_path(), "--ros-args", "-p", f"bag_path:={bag}", "-p", "cmd_timeout:=0.0"],
        env=ros_environment(ros_domain_id), stdout=log, stderr=subprocess.STDOUT, text=True,
        start_new_session=True,
    )  # fmt: skip
    try:
        with probe(ros_context, "terminal_watcher") as watcher:
            seen: list[Odometry] = []
            watcher.node.create_subscription(Odometry, "/odom", seen.append, 1000)
            assert watcher.spin_until(lambda: len(seen) >= 100)
            os.killpg(process.pid, signal.SIGHUP)
            assert process.wait(timeout=30) == 0
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    log.seek(0)
    output = log.read()
    assert (bag / "metadata.yaml").is_file(), output
    assert "incomplete" not in output and "bag closed" in output, output
    with AnyReader([bag], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        odom = [c for c in reader.connections if c.topic == "/odom"]
        recorded = {stamp for _c, stamp, _raw in reader.messages(connections=odom)}
    seen_stamps = {stamp_ns(message) for message in seen}
    assert seen_stamps <= recorded  # what was published before the signal is in the bag
    assert len(read_run(bag).series["time"]) == len(recorded)


def test_a_clock_no_ros_time_can_hold_is_ignored_and_the_simulation_goes_on(
    ros_domain_id: int, ros_context: Any
) -> None:
    """Sec = -1 and sec = 2**31 (which arrives negative) were fatal in rclpy's time source."""
    simulator = SimulatorProcess(domain_id=ros_domain_id, parameters={"use_sim_time": True})
    simulator.start()
    with probe(ros_context, "hostile_clock") as clock:
        publisher = clock.node.create_publisher(Clock, "/clock", 10)
        odoms: list[Odometry] = []
        clock.node.create_subscription(Odometry, "/odom", odoms.append, 100)
        now = [5_000_000_000]

        def publish(sec: int, nanosec: int = 0) -> None:
            message = Clock()
            message.clock.sec, message.clock.nanosec = sec, nanosec
            publisher.publish(message)

        def advance() -> None:
            now[0] += 10_000_000
            publish(*divmod(now[0], 1_000_000_000))

        timer = clock.node.create_timer(0.01, advance)
        assert clock.spin_until(lambda: len(odoms) > 20), simulator.output()
        timer.cancel()
        for _ in range(5):
            publish(-1)
            publish(-(2**31))  # 2**31 as the int32 field carries it
            clock.executor.spin_once(timeout_sec=0.02)
        timer.reset()
        count = len(odoms)
        assert clock.spin_until(lambda: len(odoms) > count + 20), simulator.output()
        assert simulator.process is not None and simulator.process.poll() is None
    assert simulator.stop() == 0
    output = simulator.output()
    assert "Traceback" not in output
    # One warning for the ten (throttled); rclpy keeps only the newest /clock (depth 1).
    assert output.count("/clock message ignored: sec = -") == 1, output


def test_the_clock_guard_refuses_only_what_a_stamp_cannot_hold() -> None:
    assert refusal(0, 0) == "" and refusal(LATEST_CLOCK_SEC, 999_999_999) == ""
    assert "negative" in refusal(-1, 0)
    assert "nanosec" in refusal(1, 1_000_000_000)
    assert "no room" in refusal(LATEST_CLOCK_SEC + 1, 0)


@pytest.mark.parametrize("name", ["use_sim_time", "start_type_description_service"])
@pytest.mark.parametrize("program", ["node", "play"])
def test_a_bad_value_of_a_ros_parameter_is_one_line_and_exit_code_2(
    ros_domain_id: int, name: str, program: str
) -> None:
    command = [executable_path()] if program == "node" else [str(PLAY), str(STRAIGHT)]
    result = subprocess.run([*command, "--ros-args", "-p", f"{name}:=abc"],
                            capture_output=True, text=True, timeout=60, check=False,
                            env=ros_environment(ros_domain_id))  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert f"invalid ROS parameter: Trying to set parameter '{name}' to 'abc'" in result.stderr


TOOLS = {
    "calibrate": ["skidsteer_sim_calibrate", "no_bag"],
    "play": ["skidsteer_sim_play", str(STRAIGHT), "--cmd-vel"],
    "urdf": ["skidsteer_sim_urdf"],
    "track_table": ["skidsteer_sim_track_table"],
    "analyze": ["skidsteer_sim_analyze", "no_bag"],
}
BAD_PARAMS_FILES = {
    "not UTF-8": (b"/**:\n  ros__parameters:\n    mass: 5.0  # \xff\xfe\n",
                  "cannot read it: 'utf-8'"),
    "a key twice": (b"/**:\n  ros__parameters:\n    mass: 5.0\n    mass: 6.0\n",
                    ":4: 'mass' is given twice"),
    "a typo": (b"/**:\n  ros__parameters:\n    wheel_radus: 0.1\n",
               "unknown parameter 'wheel_radus' — did you mean 'wheel_radius'?"),
}


@pytest.mark.parametrize("problem", sorted(BAD_PARAMS_FILES))
@pytest.mark.parametrize("tool", sorted(TOOLS))
def test_every_tool_refuses_a_bad_params_file_in_one_line(
    tool: str, problem: str, tmp_path: Path
) -> None:
    """As the node does: a non-UTF-8 file traced back in five tools, a typo passed in play."""
    content, says = BAD_PARAMS_FILES[problem]
    params = tmp_path / "robot.yaml"
    params.write_bytes(content)
    program, *arguments = TOOLS[tool]
    command = [str(Path(sys.executable).with_name(program)), *arguments, "--params-file",
               str(params)]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, timeout=60, check=False,
                            cwd=tmp_path)  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and says in result.stderr, result.stderr


@pytest.fixture(scope="module")
def damaged_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A recorded run whose MCAP has its middle third zeroed (a disk error, a torn copy)."""
    bag = tmp_path_factory.mktemp("damaged") / "run"
    assert play_scenario(STRAIGHT, bag=bag).returncode == 0
    (mcap,) = bag.glob("*.mcap")
    size = mcap.stat().st_size
    with mcap.open("r+b") as stream:
        stream.seek(size // 3)
        stream.write(bytes(size // 3))
    return bag


@pytest.mark.parametrize("tool", ["analyze", "calibrate"])
def test_a_damaged_bag_is_one_line_naming_the_recovery(
    damaged_bag: Path, tool: str, tmp_path: Path
) -> None:
    program = {"analyze": [str(damaged_bag), "--no-figures", "--output", str(tmp_path / "o")],
               "calibrate": [str(damaged_bag), "--params-file", str(PAPER)]}[tool]  # fmt: skip
    command = [str(Path(sys.executable).with_name(f"skidsteer_sim_{tool}")), *program]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120, check=False)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1, result.stderr
    assert "is damaged" in result.stderr
    assert f"skidsteer_sim_recover_bag {damaged_bag} {damaged_bag}_recovered" in result.stderr


def test_recover_bag_keeps_what_precedes_the_damage(damaged_bag: Path, tmp_path: Path) -> None:
    copy = tmp_path / "copy"
    shutil.copytree(damaged_bag, copy)
    (copy / "metadata.yaml").unlink()  # as a writer that died mid-run leaves it
    recovered = tmp_path / "recovered"
    assert recover_main([str(copy), str(recovered)]) == 0
    run = read_run(recovered)
    ticks = len(run.series["time"])
    assert 50 < ticks < 1001  # a prefix of the 10 s run: what precedes the zeros
    np.testing.assert_allclose(np.diff(run.series["time"]), 0.01, atol=1e-9)  # no gap in it


@pytest.mark.parametrize(
    ("arguments", "says"),
    [
        (["--plot", "fit.xyz"], "--plot fit.xyz: 'xyz' is not an image format matplotlib writes"),
        (["--output", "."], "--output .: is a folder; give a file name in it"),
        (["--same-bag-twice"], "is given twice (also as"),
    ],
    ids=["plot format", "output folder", "same bag twice"],
)
def test_calibrate_refuses_before_the_fit_what_would_fail_after_it(
    damaged_bag: Path, tmp_path: Path, arguments: list[str], says: str
) -> None:
    """The bag is damaged: a refusal that names the option came before any reading."""
    bags = [str(damaged_bag)]
    if arguments == ["--same-bag-twice"]:
        arguments, bags = [], [str(damaged_bag), str(damaged_bag / ".." / damaged_bag.name)]
    command = [str(Path(sys.executable).with_name("skidsteer_sim_calibrate")), *bags,
               "--params-file", str(PAPER), *arguments]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, timeout=60, check=False,
                            cwd=tmp_path)  # fmt: skip
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert says in result.stderr and "is damaged" not in result.stderr, result.stderr


def test_a_huge_flow_style_scenario_is_refused_before_parsing(tmp_path: Path) -> None:
    """150,000 segments in 5 MB: PyYAML took 21 s and 484 MB to reach the count."""
    path = tmp_path / "huge.yaml"
    path.write_text("segments: [" + ", ".join(["{duration: 1, left: 1, right: 1}"] * 150_000)
                    + "]\n")  # fmt: skip
    with pytest.raises(ScenarioError, match="150000 'duration' keys.*refused before parsing"):
        load_scenario(path)


@pytest.mark.parametrize(
    ("override", "says"),
    [
        ("wheel_radius:=", "-p 'wheel_radius:=': a parameter override is NAME:=VALUE"),
        ("bag_path:=' '", "parameter 'bag_path' = ' ' is invalid: allowed is a path without"),
        ("base_frame_id:=odom", "parameter 'base_frame_id' = 'odom' is invalid"),
    ],
    ids=["empty value", "blank bag path", "base frame is odom"],
)
def test_a_bad_start_parameter_is_one_line_of_the_nodes_own(
    ros_domain_id: int, override: str, says: str
) -> None:
    """Rcl printed an [ERROR] [rcl] line of its own before the node's for an empty value."""
    result = subprocess.run([executable_path(), "--ros-args", "-p", override],
                            capture_output=True, text=True, timeout=60, check=False,
                            env=ros_environment(ros_domain_id))  # fmt: skip
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and says in result.stderr, result.stderr


def test_a_finite_cmd_vel_too_large_is_clamped_like_a_wheel_command() -> None:
    """cmd_vel 1e308 m/s was refused as non-finite while a 1e308 rad/s wheel command is clamped."""
    speeds = finite_wheel_speeds_for_twist(1e308, 0.0, wheel_radius=0.08, track=0.43, beyond=100.0)
    assert speeds == (100.0, 100.0)
    left, right = finite_wheel_speeds_for_twist(1e308, -1e308, wheel_radius=0.08, track=0.43,
                                                beyond=100.0)  # fmt: skip
    assert left == 100.0  # the faster side at the bound, the turn's proportions kept:
    assert right / left == pytest.approx((1.0 - 0.215) / (1.0 + 0.215))  # v = -w, W/2 = 0.215
    nan = finite_wheel_speeds_for_twist(math.nan, 0.0, wheel_radius=0.08, track=0.43, beyond=1.0)
    assert not all(math.isfinite(value) for value in nan)  # non-finite stays refused


def test_track_table_refuses_an_overflowing_wheel_speed_in_one_line() -> None:
    program = str(Path(sys.executable).with_name("skidsteer_sim_track_table"))
    result = subprocess.run([program, "--wheel-speeds=1e308,1 1,2"], capture_output=True,
                            text=True, timeout=60, check=False)  # fmt: skip
    assert result.returncode == 2 and result.stderr.count("\n") == 1, result.stderr
    assert "'1e308,1' is invalid" in result.stderr and "Warning" not in result.stderr


def test_analyze_of_a_foreign_bag_says_n_a_and_why_without_numpy_warnings(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """Odometry alone (another recorder's bag): the rows of missing topics read n/a."""
    bag = tmp_path / "foreign"
    store = get_typestore(Stores.ROS2_JAZZY)
    odometry = store.types["nav_msgs/msg/Odometry"]
    with Writer(bag, version=9) as writer:
        connection = writer.add_connection("/odom", "nav_msgs/msg/Odometry", typestore=store)
        for index in range(200):
            message = odometry(
                header=store.types["std_msgs/msg/Header"](
                    stamp=store.types["builtin_interfaces/msg/Time"](
                        sec=index // 100, nanosec=index % 100 * 10_000_000), frame_id="odom"),
                child_frame_id="base_link",
                pose=store.types["geometry_msgs/msg/PoseWithCovariance"](
                    pose=store.types["geometry_msgs/msg/Pose"](
                        position=store.types["geometry_msgs/msg/Point"](x=0.01 * index, y=0, z=0),
                        orientation=store.types["geometry_msgs/msg/Quaternion"](x=0, y=0, z=0,
                                                                                w=1)),
                    covariance=np.zeros(36)),
                twist=store.types["geometry_msgs/msg/TwistWithCovariance"](
                    twist=store.types["geometry_msgs/msg/Twist"](
                        linear=store.types["geometry_msgs/msg/Vector3"](x=1.0, y=0, z=0),
                        angular=store.types["geometry_msgs/msg/Vector3"](x=0, y=0, z=0)),
                    covariance=np.zeros(36)),
            )  # fmt: skip
            writer.write(connection, index * 10_000_000,
                         store.serialize_cdr(message, "nav_msgs/msg/Odometry"))  # fmt: skip
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # a numpy RuntimeWarning fails the test
        assert analyze([str(bag), "--no-figures", "--output", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    assert "slip left                              n/a" in printed
    assert "the bag has no slip/left, slip/right, skid, odom/wheel" in printed
