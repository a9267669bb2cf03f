"""Calibration: the clock, segments and windows by hand; the tool on bags with a known truth.

The bags are written with rosbags from simulated runs (test/calibration_helpers.py), as a real
robot's are recorded; test_calibration_node.py records them with the node itself.
"""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
from calibration_helpers import JOINTS, write_robot_bag

from skidsteer_sim.bag.streams import Topics, read_streams
from skidsteer_sim.calibration import (
    CalibrationError,
    Recording,
    Request,
    Streams,
    calibrate,
    resample,
    segments_of,
    steady_windows,
)
from skidsteer_sim.calibration.recording import SAMPLE_PERIOD, at_rest, held_out
from skidsteer_sim.cli.calibrate import main as calibrate_main
from skidsteer_sim.model import CommandProfile, ModelParameters, Segment
from skidsteer_sim.runtime import load_scenario

ROOT = Path(__file__).resolve().parent.parent
GRID = ROOT / "config" / "scenarios" / "calibration_grid.yaml"
TRUE = ModelParameters(friction_stiffness=4.0, peak_slip=0.2, sliding_ratio=0.6)
TOPICS = Topics("joint_states", "odom", JOINTS, "wheel_speed_cmd")


def _params_file(path: Path, **values: object) -> Path:
    lines = ["/**:", "  ros__parameters:"]
    lines += [f"    {name}: {value!r}" for name, value in values.items()]
    lines.append(f"    wheel_joint_names: {list(JOINTS)!r}")
    path.write_text("\n".join(lines) + "\n")
    return path


def _profile(segments: list[Segment]) -> CommandProfile:
    return CommandProfile(tuple(segments))


def _grid(top_speed: float = 10.0) -> CommandProfile:
    return load_scenario(GRID, top_speed=top_speed).profile


def _streams(time: np.ndarray, wheels: np.ndarray, twist: np.ndarray, **extra: object) -> Streams:
    return Streams("synthetic", time, wheels, time, twist, **extra)  # type: ignore[arg-type]


def test_resampling_interpolates_the_measurements_and_holds_the_commands() -> None:
    time = np.array([0.0, 0.01, 0.03, 0.06, 0.5, 0.52])
    wheels = np.column_stack([time * 10.0, -time])
    twist = np.column_stack([time, 2 * time, 3 * time])
    recording = resample(_streams(time, wheels, twist, command_time=np.array([0.02, 0.07]),
                                  commands=np.array([[1.0, 2.0], [3.0, 4.0]])))  # fmt: skip
    assert recording.time[:3] == pytest.approx([0.0, SAMPLE_PERIOD, 2 * SAMPLE_PERIOD])
    assert recording.wheel_speeds[1] == pytest.approx([0.5, -0.05])  # linear in time
    assert recording.commands is not None
    assert recording.commands[:3].tolist() == [[0.0, 0.0], [1.0, 2.0], [3.0, 4.0]]
    # 0.06 -> 0.5 s is a gap (> MAX_GAP): the samples inside are not valid.
    assert recording.valid[:2].all() and not recording.valid[3:9].any() and recording.valid[-1]


def _recording(profile: CommandProfile, params: ModelParameters = TRUE) -> list[Recording]:
    from skidsteer_sim.model import simulate, vehicle_model  # noqa: PLC0415

    run = simulate(profile, vehicle_model(params), tick=0.01)
    streams = _streams(run.time, np.column_stack([run.omega_left, run.omega_right]),
                       np.column_stack([run.vx, run.vy, run.yaw_rate]),
                       command_time=run.time,
                       commands=np.column_stack([run.command_left, run.command_right]))  # fmt: skip
    return [resample(streams)]


def test_segments_start_at_command_changes_and_windows_are_the_settled_tails() -> None:
    profile = _profile([Segment(4.0, 5.0, 5.0), Segment(1.5, 0.0, 0.0),
                              Segment(4.0, 3.0, 8.0), Segment(0.6, 1.0, 1.0)])  # fmt: skip
    recordings = _recording(profile)
    segments = segments_of(recordings)
    assert [segment.start for segment in segments] == [0, 80, 110, 190]
    windows, rejected = steady_windows(recordings, segments)
    assert [window.segment for window in windows] == [0, 2]
    assert rejected == {"at rest (no information)": 1, "shorter than 2 s (no settled tail)": 1}
    recording = recordings[0]
    assert windows[1].wheel_speeds == pytest.approx([3.0, 8.0])
    assert windows[1].twist == pytest.approx(recording.twist[189], rel=1e-3, abs=1e-4)


def test_without_commands_segments_follow_the_wheel_speed_levels() -> None:
    profile = _profile([Segment(3.0, 5.0, 5.0), Segment(3.0, 2.0, 7.0)])
    recordings = _recording(profile)
    bare = [dataclasses.replace(recordings[0], commands=None)]
    assert [segment.start for segment in segments_of(bare)] == [0, 60]


def test_held_out_segments_alternate_over_moving_ones_and_rests_follow_theirs() -> None:
    profile = _profile([Segment(3.0, 5.0, 5.0), Segment(1.0, 0.0, 0.0),
                              Segment(3.0, 2.0, 7.0), Segment(1.0, 0.0, 0.0),
                              Segment(3.0, -4.0, 4.0), Segment(3.0, 4.0, -4.0)])  # fmt: skip
    recordings = _recording(profile)
    segments = segments_of(recordings)
    assert [at_rest(recordings, segment) for segment in segments] == [
        False, True, False, True, False, False]  # fmt: skip
    assert held_out(recordings, segments, 0.5).tolist() == [False, False, True, True, False, True]
    assert not held_out(recordings, segments, 0.0).any()


def _table_value(output: str, label: str) -> list[float]:
    line = next(line for line in output.splitlines() if label in line)
    return [float(value) for value in re.findall(r"-?\d+\.\d+|nan", line.split(label)[1])]


def _fitted(output: str, name: str) -> float:
    line = next(line for line in output.splitlines() if line.startswith(name + " "))
    return float(line.split()[2])


def test_round_trip_recovers_the_ground_and_beats_the_multiplier_on_pivots(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    first = write_robot_bag(tmp_path / "first", _grid(), TRUE, noise=0.01, seed=1)
    second = write_robot_bag(tmp_path / "second", _grid(8.0), TRUE, noise=0.01, seed=2,
                             storage="sqlite3")  # fmt: skip
    start = _params_file(tmp_path / "robot.yaml", tyre_force_law="friction_circle")
    output_file = tmp_path / "fitted.yaml"
    figure = tmp_path / "fit.png"
    code = calibrate_main([str(first), str(second), "--params-file", str(start),
                           "--wheels", "/joint_states", "--reference", "odom",
                           "--output", str(output_file), "--plot", str(figure)])  # fmt: skip
    output = capsys.readouterr().out
    assert code == 0, output
    for name in ("friction_stiffness", "peak_slip", "sliding_ratio"):
        assert _fitted(output, name) == pytest.approx(getattr(TRUE, name), rel=0.1), output
    fitted = _table_value(output, "(d) model, fitted parameters")
    multiplier = _table_value(output, "(b) diff-drive, fitted multiplier")
    start_model = _table_value(output, "(c) model, start parameters")
    assert fitted[2] < multiplier[2] and fitted[5] < multiplier[5], output  # yaw rate RMSE
    assert fitted[5] < start_model[5], output
    assert figure.stat().st_size > 10_000
    text = output_file.read_text()
    assert text.startswith("# Fitted by skidsteer_sim_calibrate") and "/**:" in text
    from skidsteer_sim.cli.params_file import model_from_params_file  # noqa: PLC0415

    loaded = model_from_params_file(output_file)
    assert loaded.friction_stiffness == pytest.approx(_fitted(output, "friction_stiffness"),
                                                      rel=1e-3)  # fmt: skip


def test_cmd_vel_commands_become_wheel_speeds(tmp_path: Path) -> None:
    profile = _profile([Segment(2.0, 2.0, 6.0), Segment(2.0, -3.0, 3.0)])
    bag = write_robot_bag(tmp_path / "twist", profile, TRUE, commands="cmd_vel",
                          twist_commands=True, track=TRUE.track_width * 1.5)  # fmt: skip
    topics = dataclasses.replace(TOPICS, commands="/cmd_vel", wheel_radius=TRUE.wheel_radius,
                                 track=TRUE.track_width * 1.5)  # fmt: skip
    streams = read_streams(bag, topics)
    assert streams.commands is not None
    assert streams.commands.ravel().tolist() == pytest.approx([2.0, 6.0, -3.0, 3.0])


def test_non_finite_samples_are_skipped_and_counted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_robot_bag(tmp_path / "nan", _grid(), TRUE, noise=0.005, non_finite=7)
    start = _params_file(tmp_path / "robot.yaml")
    assert calibrate_main([str(bag), "--params-file", str(start)]) == 0
    assert "7 non-finite samples skipped" in capsys.readouterr().out


def _refusal(arguments: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    assert calibrate_main(arguments) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1, captured.err
    assert lines[0].startswith("skidsteer_sim_calibrate: ")
    return lines[0]


@pytest.fixture(scope="module")
def grid_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_robot_bag(tmp_path_factory.mktemp("grid") / "bag", _grid(), TRUE, noise=0.005)


def test_every_bad_input_is_one_line_and_exit_code_2(
    grid_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    robot = str(_params_file(tmp_path / "robot.yaml", powertrain="motor"))
    bag = str(grid_bag)
    message = _refusal([bag, "--params-file", robot, "--wheels", "wheels"], capsys)
    assert "no topic /wheels (--wheels); its topics: /joint_states, /odom" in message
    message = _refusal([bag, "--params-file", robot, "--commands", "cmd_vel"], capsys)
    assert "no topic /cmd_vel/left (--commands)" in message
    wrong = tmp_path / "wrong.yaml"
    wrong.write_text(robot_text := Path(robot).read_text().replace("rear_left_wheel", "rl"))
    assert "rl" in robot_text
    message = _refusal([bag, "--params-file", str(wrong)], capsys)
    assert "/joint_states has no joint rl" in message and "rear_left_wheel" in message
    message = _refusal([bag, "--params-file", robot, "--fit", "mass"], capsys)
    assert "'mass' cannot be fitted; allowed: friction_stiffness" in message
    message = _refusal([bag, "--params-file", robot, "--fit", "motor_time_constant"], capsys)
    assert "needs the commands: add --commands" in message
    message = _refusal([bag, "--params-file", robot, "--commands", "wheel_speed_cmd",
                        "--fit", "motor_max_speed"], capsys)  # fmt: skip
    assert "too little excitation to identify motor_max_speed" in message
    message = _refusal([bag, "--params-file", robot, "--holdout", "1.0"], capsys)
    assert "--holdout 1.0 is invalid: allowed is 0 <= value < 1" in message
    message = _refusal([str(tmp_path / "none"), "--params-file", robot], capsys)
    assert "does not exist" in message
    message = _refusal([bag, "--params-file", robot, "--output", str(tmp_path / "no" / "f.yaml")],
                       capsys)  # fmt: skip
    assert "--output" in message and "does not exist" in message
    steps = _profile([Segment(0.8, 5.0 * (-1) ** i, 5.0) for i in range(6)])
    short = write_robot_bag(tmp_path / "short", steps, TRUE)
    message = _refusal([str(short), "--params-file", robot], capsys)
    assert "no steady window found in 6 segments (6 shorter than 2 s" in message


def test_a_requested_parameter_the_data_cannot_see_is_refused() -> None:
    # Wheels that spin up slowly never slide beyond the peak: nothing depends on peak_slip.
    soft = dataclasses.replace(TRUE, powertrain="motor", motor_time_constant=1.0)
    profile = _profile([Segment(4.0, 5.0, 5.0), Segment(4.0, 5.2, 5.0)])
    recordings = _recording(profile, soft)
    with pytest.raises(CalibrationError, match="too little excitation to identify peak_slip"):
        calibrate(recordings, Request(TRUE, ("peak_slip",), 0.0))
    default = calibrate(recordings, Request(TRUE, None, 0.0))  # not asked: kept and said
    assert "peak_slip" in default.kept
    assert math.isfinite(default.multiplier)


def test_header_stamps_place_the_samples_and_all_zero_stamps_fall_back_to_log_time(
    tmp_path: Path,
) -> None:
    profile = _profile([Segment(1.0, 2.0, 6.0)])
    stamped = write_robot_bag(tmp_path / "stamped", profile, TRUE, commands=None,
                              log_offset=0.3)  # fmt: skip
    streams = read_streams(stamped, dataclasses.replace(TOPICS, commands=None))
    assert streams.wheel_time[:3] == pytest.approx([0.0, 0.02, 0.04])  # the header stamps
    bare = write_robot_bag(tmp_path / "bare", profile, TRUE, commands=None, log_offset=0.3,
                           zero_stamps=True)  # fmt: skip
    streams = read_streams(bare, dataclasses.replace(TOPICS, commands=None))
    assert streams.wheel_time[:3] == pytest.approx([0.3, 0.32, 0.34])  # the log times
    assert streams.reference_time[:3] == pytest.approx([0.3, 0.32, 0.34])


def test_wheel_angles_without_velocities_give_the_wheel_speeds(tmp_path: Path) -> None:
    profile = _profile([Segment(2.0, 2.0, 6.0), Segment(2.0, -3.0, 3.0)])
    bag = write_robot_bag(tmp_path / "angles", profile, TRUE, commands=None, angles_only=True)
    streams = read_streams(bag, dataclasses.replace(TOPICS, commands=None))
    # The angle advances by the speed times 0.02 s each sample: its derivative is the speed
    # (a step's two neighbours see half of it, central differences).
    assert streams.wheel_speeds[10:90].ravel().tolist() == pytest.approx([2.0, 6.0] * 80)
    assert streams.wheel_speeds[120:190].ravel().tolist() == pytest.approx([-3.0, 3.0] * 70)
