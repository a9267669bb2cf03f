"""Recording, fast mode and analysis through the real executable, read back independently."""

from __future__ import annotations

import itertools
import shutil
import signal
import subprocess
import time
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from nav_msgs.msg import Odometry
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from std_msgs.msg import Float64

from ros_harness import probe
from skidsteer_sim.bag import BATCH_ENTRIES, BagReadError, BagRecorder, bag_spec, read_run
from skidsteer_sim.cli.analyze import main as analyze
from skidsteer_sim.cli.analyze import summarize
from skidsteer_sim.description import robot_description
from skidsteer_sim.model import model_parameters, rpm, solve_steady_state
from skidsteer_sim.ros.recorder import FAST_MODE_QUEUE_BATCHES
from skidsteer_sim.runtime import NodeParameters
from skidsteer_sim.testing.process import (
    SimulatorProcess,
    executable_path,
    next_domain_id,
    play_scenario,
    ros_environment,
)

pytestmark = pytest.mark.ros
SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"
TICK_TOPICS = (
    "/odom",
    "/odom/wheel",
    "/joint_states",
    "/slip/left",
    "/slip/right",
    "/skid",
    "/icr/left",
    "/icr/right",
    "/icr/body",
    "/clock",
)
TYPESTORE = get_typestore(Stores.ROS2_JAZZY)


def record(bag: Path, scenario: str, *extra: str) -> subprocess.CompletedProcess[str]:
    """Play a shipped scenario in fast mode into ``bag``; the node exits at its end."""
    return play_scenario(SCENARIOS / f"{scenario}.yaml", bag=bag, arguments=extra, timeout=120)


def rosbags_messages(bag: Path) -> dict[str, list[tuple[int, Any]]]:
    """Every message read with rosbags: topic -> [(log time, decoded message)]."""
    messages: dict[str, list[tuple[int, Any]]] = {}
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        for connection, timestamp, raw in reader.messages():
            messages.setdefault(connection.topic, []).append(
                (timestamp, reader.deserialize(raw, connection.msgtype))
            )
    return messages


@pytest.fixture(scope="module")
def paper_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    bag = tmp_path_factory.mktemp("bags") / "paper_left_turn"
    result = record(bag, "paper_left_turn")
    assert result.returncode == 0, result.stdout + result.stderr
    return bag


def test_bag_holds_every_tick_of_every_topic(paper_bag: Path) -> None:
    messages = rosbags_messages(paper_bag)
    for topic in TICK_TOPICS:
        assert len(messages[topic]) == 2001, topic  # ticks 0..2000 of 20 s at 100 Hz
    assert len(messages["/diagnostics"]) == 21  # every simulated second, 0..20
    stamps = [timestamp for timestamp, _message in messages["/odom"]]
    assert stamps == [index * 10_000_000 for index in range(2001)]
    header_stamps = [
        m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _t, m in messages["/odom"]
    ]
    assert header_stamps == stamps  # log time = simulated stamp
    # Inputs are recorded: the scenario's command, once per change.
    assert [m.data for _t, m in messages["/wheel_speed_cmd/left"]] == pytest.approx([rpm(60)])
    assert [m.data for _t, m in messages["/wheel_speed_cmd/right"]] == pytest.approx([rpm(120)])
    final = messages["/odom"][-1][1]
    steady = solve_steady_state(rpm(60), rpm(120))
    assert final.twist.twist.angular.z == pytest.approx(steady.yaw_rate, abs=1e-6)
    assert messages["/icr/left"][-1][1].header.frame_id == "base_link"


def test_robot_description_is_recorded_once_and_offered_latched(paper_bag: Path) -> None:
    """A played-back bag gives RViz the robot model: the URDF with tick 0, transient local.

    The QoS is in metadata.yaml as ``ros2 bag record`` writes it (offered_qos_profiles), which
    ``ros2 bag play`` reads to offer the topic the same way (late subscribers get it).
    """
    descriptions = rosbags_messages(paper_bag)["/robot_description"]
    assert [stamp for stamp, _m in descriptions] == [0]
    assert descriptions[0][1].data == robot_description(model_parameters(), NodeParameters())
    metadata = yaml.safe_load((paper_bag / "metadata.yaml").read_text())
    topics = {
        entry["topic_metadata"]["name"]: entry["topic_metadata"]
        for entry in metadata["rosbag2_bagfile_information"]["topics_with_message_count"]
    }
    for name, topic in topics.items():
        (profile,) = topic["offered_qos_profiles"]  # Jazzy's version 9: a list of mappings
        assert profile["reliability"] == "reliable" and profile["history"] == "keep_last", name
        latched = name == "/robot_description"
        assert profile["durability"] == ("transient_local" if latched else "volatile"), name
        assert profile["depth"] == (1 if latched else 10), name
        assert profile["deadline"] == {"sec": 9223372036, "nsec": 854775807}, name  # infinite


def test_independent_mcap_reader_agrees(paper_bag: Path) -> None:
    counts: Counter[str] = Counter()
    last_slip = None
    with (paper_bag / f"{paper_bag.name}.mcap").open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            counts[channel.topic] += 1
            if channel.topic == "/slip/left":
                last_slip = decoded.data
    expected = {topic: len(messages) for topic, messages in rosbags_messages(paper_bag).items()}
    assert dict(counts) == expected
    assert last_slip == pytest.approx(solve_steady_state(rpm(60), rpm(120)).slip_left, abs=1e-6)


def test_every_declared_channel_has_messages(paper_bag: Path) -> None:
    """No zero-message channels (an MCAP doctor's STATISTICS_UNKNOWN_CHANNEL error)."""
    with (paper_bag / f"{paper_bag.name}.mcap").open("rb") as stream:
        summary = make_reader(stream).get_summary()
    assert summary is not None and summary.statistics is not None
    counts = summary.statistics.channel_message_counts
    assert set(counts) == set(summary.channels)
    assert all(count > 0 for count in counts.values()), counts
    topics = {channel.topic for channel in summary.channels.values()}
    assert "/cmd_vel" not in topics and "/wheel_speed_cmd/left" in topics  # driven by wheels


def test_clock_is_monotonic_and_matches_the_stamps(paper_bag: Path) -> None:
    messages = rosbags_messages(paper_bag)
    clock = [m.clock.sec * 10**9 + m.clock.nanosec for _t, m in messages["/clock"]]
    assert all(later > earlier for earlier, later in itertools.pairwise(clock))
    assert clock == [timestamp for timestamp, _m in messages["/odom"]]


def test_analysis_matches_the_dynamics_core(
    paper_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    summary = summarize(read_run(paper_bag))
    steady = solve_steady_state(rpm(60), rpm(120))
    assert summary.duration == pytest.approx(20.0)
    assert summary.slip_left == pytest.approx(steady.slip_left, abs=1e-6)
    assert summary.slip_right == pytest.approx(steady.slip_right, abs=1e-6)
    assert summary.skid == pytest.approx(steady.skid, abs=1e-6)
    assert summary.turn_radius == pytest.approx(steady.turn_radius, rel=1e-4)
    assert summary.effective_track_multiplier == pytest.approx(
        steady.effective_track_multiplier, rel=1e-4
    )
    assert summary.distance == pytest.approx(20.0 * steady.vx, rel=0.02)
    assert analyze([str(paper_bag), "--output", str(tmp_path)]) == 0
    assert "track multiplier" in capsys.readouterr().out
    assert (tmp_path / "run.png").stat().st_size > 10_000
    table = np.genfromtxt(tmp_path / "run.csv", delimiter=",", names=True)
    assert len(table) == 2001 and table["slip_left"][-1] == pytest.approx(
        steady.slip_left, abs=1e-6
    )


def test_sqlite3_storage(tmp_path: Path) -> None:
    bag = tmp_path / "sqlite_run"
    result = record(bag, "straight", "-p", "bag_storage:=sqlite3")
    assert result.returncode == 0, result.stderr
    assert (bag / "sqlite_run.db3").exists()
    messages = rosbags_messages(bag)
    assert len(messages["/odom"]) == 1001
    assert messages["/odom"][-1][1].pose.pose.position.y == 0.0


def test_scenario_segment_boundaries_at_the_right_simulated_times(tmp_path: Path) -> None:
    bag = tmp_path / "accelerate_brake"
    assert record(bag, "accelerate_brake").returncode == 0
    series = read_run(bag).series
    time_axis, left = series["time"], series["omega_left"]

    def command_at(seconds: float) -> float:
        return float(left[int(np.argmin(np.abs(time_axis - seconds)))])

    assert command_at(1.0) == pytest.approx(rpm(60))  # halfway up the 2 s ramp
    assert command_at(4.99) == pytest.approx(rpm(120))  # cruise
    assert command_at(5.0) == 0.0  # the brake segment starts at 5.00 s exactly
    assert series["time"][-1] == pytest.approx(8.0)
    assert abs(series["vx"][-1]) < 1e-3  # at rest at the end


def test_existing_bag_path_is_refused(paper_bag: Path) -> None:
    before = (paper_bag / "metadata.yaml").read_text()
    result = record(paper_bag, "straight")
    assert result.returncode == 2
    assert f"bag_path '{paper_bag}' exists already" in result.stderr
    assert (paper_bag / "metadata.yaml").read_text() == before


def test_invalid_scenario_file_is_refused_at_start(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("segments:\n  - {duration: 0, left: 1, right: 1}\n")
    command = [executable_path(), "--ros-args", "-p", f"scenario_file:={bad}"]
    result = subprocess.run(
        command,
        env=ros_environment(next_domain_id()),
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert result.returncode == 2 and f"{bad}:2: duration must be > 0 s" in result.stderr


def _wait_for_sim_time(context: Any, simulator: SimulatorProcess, seconds: float) -> Odometry:
    """Subscribe to odom until a message stamped at least ``seconds`` arrives."""
    with probe(context, "bag_watcher") as watcher:
        try:
            message: Odometry = watcher.first(
                Odometry, "/odom", lambda odom: odom.header.stamp.sec >= seconds, timeout=60.0
            )
        except AssertionError as error:
            raise AssertionError(simulator.output()) from error
    return message


def _recording_long_run(tmp_path: Path, bag: Path, domain_id: int) -> SimulatorProcess:
    """An hour-long fast-mode scenario recording to ``bag``, started (to be interrupted)."""
    long_run = tmp_path / "long.yaml"
    long_run.write_text("units: rpm\nsegments:\n  - {duration: 3600, left: 60, right: 120}\n")
    parameters = {"scenario_file": str(long_run), "fast_mode": True, "bag_path": str(bag)}
    return SimulatorProcess(domain_id=domain_id, parameters=parameters).start()


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_signal_mid_run_closes_a_complete_bag(
    tmp_path: Path, ros_domain_id: int, ros_context: Any, signum: int
) -> None:
    bag = tmp_path / "interrupted"
    simulator = _recording_long_run(tmp_path, bag, ros_domain_id)
    seen = _wait_for_sim_time(ros_context, simulator, 5.0)
    assert simulator.process is not None
    simulator.process.send_signal(signum)
    assert simulator.process.wait(timeout=30) == 0, simulator.output()
    messages = rosbags_messages(bag)
    stamps = [timestamp for timestamp, _m in messages["/odom"]]
    ticks = len(stamps)
    assert stamps == [index * 10_000_000 for index in range(ticks)]  # complete, no gap
    for topic in TICK_TOPICS:
        assert len(messages[topic]) == ticks, topic
    seen_ns = seen.header.stamp.sec * 10**9 + seen.header.stamp.nanosec
    assert seen_ns in stamps  # what was published before the signal is in the bag
    assert 5.0 <= ticks / 100 < 3600.0


def test_fast_mode_receives_commands_between_ticks(ros_domain_id: int, ros_context: Any) -> None:
    simulator = SimulatorProcess(
        domain_id=ros_domain_id, parameters={"fast_mode": True, "cmd_timeout": 0.0}
    ).start()
    try:
        simulator.wait_for_odom(ros_context)
        with probe(ros_context, "fast_commander") as commander:
            publishers = [
                commander.node.create_publisher(Float64, f"/wheel_speed_cmd/{side}", 10)
                for side in ("left", "right")
            ]

            def command() -> None:
                for publisher in publishers:
                    publisher.publish(Float64(data=rpm(120)))

            commander.node.create_timer(0.02, command)
            started = time.monotonic()
            message = commander.first(
                Odometry, "/odom", lambda odom: odom.twist.twist.linear.x > 0.5, timeout=30.0
            )
        simulated = message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec
        assert simulated > time.monotonic() - started  # ran ahead of the wall clock
    finally:
        assert simulator.stop() == 0


def test_analysis_refuses_missing_empty_and_foreign_bags(tmp_path: Path) -> None:
    with pytest.raises(BagReadError, match="does not exist"):
        read_run(tmp_path / "missing")
    (tmp_path / "not_a_bag").mkdir()
    with pytest.raises(BagReadError, match="not a readable rosbag2"):
        read_run(tmp_path / "not_a_bag")
    empty = BagRecorder(bag_spec(tmp_path / "empty", topics={"/odom": "nav_msgs/msg/Odometry"}))
    empty.close()
    with pytest.raises(BagReadError, match="no odom messages"):
        read_run(tmp_path / "empty")
    foreign = BagRecorder(
        bag_spec(tmp_path / "foreign", topics={"/chatter": "std_msgs/msg/String"})
    )
    message = TYPESTORE.types["std_msgs/msg/String"](data="hello")
    foreign.write("/chatter", 1, bytes(TYPESTORE.serialize_cdr(message, "std_msgs/msg/String")))
    foreign.close()
    with pytest.raises(BagReadError, match="not a skidsteer_sim bag"):
        read_run(tmp_path / "foreign")
    assert analyze([str(tmp_path / "foreign")]) == 2  # not a bag of ours: bad input


def test_sigkill_of_the_node_still_leaves_a_closed_bag(
    tmp_path: Path, ros_domain_id: int, ros_context: Any
) -> None:
    """A hard crash of the node: its writer process sees the pipe close and closes the bag.

    Fast mode: what is lost is what the node had not handed over, the open batch of
    ticks and what still waited for the sender thread: a short queue in fast mode, so a
    loaded machine, where the writer falls behind, loses a bounded few hundred ticks.
    """
    bag = tmp_path / "killed"
    simulator = _recording_long_run(tmp_path, bag, ros_domain_id)
    seen = _wait_for_sim_time(ros_context, simulator, 3.0)
    stamps, counts = _killed_run(simulator, bag)
    assert stamps == [index * 10_000_000 for index in range(len(stamps))]
    # Lost at most: the open batch, the one the sender thread holds, and the queued ones.
    lost_at_most = (FAST_MODE_QUEUE_BATCHES + 2) * BATCH_ENTRIES
    assert len(stamps) >= _stamp_ns(seen) // 10_000_000 + 1 - lost_at_most
    assert max(counts) - min(counts) <= 1  # at most the tick in flight is partial


def test_sigkill_in_real_time_loses_only_the_last_ticks(
    tmp_path: Path, ros_domain_id: int, ros_context: Any
) -> None:
    """Real time: batches are handed over every few ticks, so a crash loses a few ticks.

    (Stamps are the ROS time of each tick here, the start's wall time plus ticks.)
    """
    bag = tmp_path / "killed_real_time"
    simulator = SimulatorProcess(
        domain_id=ros_domain_id, parameters={"bag_path": str(bag), "cmd_timeout": 0.0}
    ).start()
    first = _stamp_ns(simulator.wait_for_odom(ros_context))
    with probe(ros_context, "bag_watcher") as watcher:
        seen = watcher.first(
            Odometry, "/odom", lambda odom: _stamp_ns(odom) >= first + 10**9, timeout=60.0
        )
    stamps, _counts = _killed_run(simulator, bag)
    assert stamps == [stamps[0] + index * 10_000_000 for index in range(len(stamps))]
    assert stamps[-1] >= _stamp_ns(seen) - 100_000_000  # under 0.1 s of what was seen is lost


def _stamp_ns(odom: Odometry) -> int:
    return int(odom.header.stamp.sec) * 10**9 + int(odom.header.stamp.nanosec)


def _killed_run(simulator: SimulatorProcess, bag: Path) -> tuple[list[int], list[int]]:
    """SIGKILL the node; the bag its writer closed: odom's log stamps, messages per tick topic."""
    assert simulator.process is not None
    simulator.process.kill()
    simulator.process.wait(timeout=10)
    deadline = time.monotonic() + 30.0
    while not (bag / "metadata.yaml").exists() and time.monotonic() < deadline:
        time.sleep(0.05)  # the writer is another process: poll for its result, bounded
    messages = rosbags_messages(bag)
    stamps = [timestamp for timestamp, _m in messages["/odom"]]
    return stamps, [len(messages[topic]) for topic in TICK_TOPICS if topic in messages]


def _without_recorded_parameters(bag: Path, copy: Path) -> Path:
    """``bag`` copied with custom_data dropped, as after rosbags-convert or another recorder."""
    shutil.copytree(bag, copy)
    metadata = yaml.safe_load((copy / "metadata.yaml").read_text())
    del metadata["rosbag2_bagfile_information"]["custom_data"]
    (copy / "metadata.yaml").write_text(yaml.safe_dump(metadata))
    return copy


def test_analysis_says_where_the_model_parameters_came_from(
    paper_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    options = ["--output", str(tmp_path / "out"), "--no-figures"]
    assert analyze([str(paper_bag), *options]) == 0
    assert "model parameters: recorded in the bag\n" in capsys.readouterr().out + "\n"

    stripped = _without_recorded_parameters(paper_bag, tmp_path / "converted")
    assert analyze([str(stripped), *options]) == 0
    defaults_table = capsys.readouterr().out
    assert "not recorded in the bag: assumed the defaults (give --params-file)" in defaults_table

    husky = Path(__file__).resolve().parent.parent / "config" / "robots" / "husky.yaml"
    assert analyze([str(stripped), *options, "--params-file", str(husky)]) == 0
    husky_table = capsys.readouterr().out
    assert f"model parameters: from {husky}" in husky_table
    model_column = [line for line in husky_table.splitlines() if line.startswith("yaw rate")]
    assert model_column and model_column[0] not in defaults_table  # the Husky's steady state


def test_analysis_refuses_an_unusable_params_file(
    paper_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    params = tmp_path / "bad.yaml"
    params.write_text("/**:\n  ros__parameters:\n    wheel_radius: -1.0\n")
    assert analyze([str(paper_bag), "--no-figures", "--params-file", str(params)]) == 2
    error = capsys.readouterr().err.strip()
    assert error.startswith("skidsteer_sim_analyze: ") and "wheel_radius" in error
    assert len(error.splitlines()) == 1


def test_analysis_says_why_the_track_multiplier_is_nan_when_both_sides_saturate(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The paper's 60/120 rpm on the Husky: both above its 6.06 rad/s top speed, so straight."""
    bag = tmp_path / "husky_left_turn"
    husky = SCENARIOS.parent / "robots" / "husky.yaml"
    assert record(bag, "paper_left_turn", "--params-file", str(husky)).returncode == 0
    assert analyze([str(bag), "--no-figures", "--output", str(tmp_path / "out")]) == 0
    printed = capsys.readouterr().out
    assert "exceed the drive's top speed (motor_max_speed = 6.06 rad/s)" in printed
    assert "track multiplier n/a: the robot does not turn" in printed
    assert "both sides saturate at the same speed" in printed


def test_analysis_of_a_bag_without_metadata_names_the_recovery_tool(
    paper_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    killed = tmp_path / "killed"
    shutil.copytree(paper_bag, killed)
    (killed / "metadata.yaml").unlink()
    assert analyze([str(killed), "--no-figures", "--output", str(tmp_path / "out")]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1
    assert f"skidsteer_sim_recover_bag {killed} {killed}_recovered" in error
