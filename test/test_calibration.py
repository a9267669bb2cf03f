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
    FitOutcome,
    Recording,
    Request,
    Streams,
    calibrate,
    recording_of,
    segments_of,
    windows_of,
)
from skidsteer_sim.calibration.recording import HORIZON, held_out, interval_speeds
from skidsteer_sim.calibration.workflow import drive_support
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


def test_the_clock_is_the_wheels_own_with_the_reference_interpolated_and_commands_held() -> None:
    time = np.array([0.0, 0.01, 0.01, 0.03, 0.06, 0.5, 0.52])  # one stamp twice
    wheels = np.column_stack([time * 10.0, -time])
    twist = np.column_stack([time, 2 * time, 3 * time])
    recording = recording_of(_streams(time, wheels, twist, command_time=np.array([0.02, 0.07]),
                                      commands=np.array([[1.0, 2.0], [3.0, 4.0]])))  # fmt: skip
    assert recording.time.tolist() == [0.0, 0.01, 0.03, 0.06, 0.5, 0.52]  # not resampled
    assert recording.begin.tolist() == recording.end.tolist()  # no angles: held
    assert recording.begin[:-1].tolist() == recording.wheel_speeds[:-1].tolist()
    assert recording.commands is not None
    assert recording.commands[:3].tolist() == [[0.0, 0.0], [0.0, 0.0], [1.0, 2.0]]
    # 0.06 -> 0.5 s is a gap (> MAX_GAP): a new span starts after it.
    assert recording.spans() == [(0, 4), (4, 6)]
    assert recording.valid.all() and not recording.held_reference  # every message new


def test_the_wheel_angles_give_each_intervals_speed_where_they_agree_with_the_velocities() -> None:
    time = np.array([0.0, 0.01, 0.02, 0.03, 0.04])
    # Left: the node's ideal drive (a sample's velocity is the tick's before it); right: a
    # motor's continuous speed, its angle the trapezoid's.
    speeds = np.array([[0.0, 0.0], [10.0, 2.0], [10.0, 3.0], [10.0, 3.5], [10.0, 3.5]])
    angles = np.array([[0.0, 0.0], [0.1, 0.01], [0.2, 0.035], [7.0, 0.0675], [7.1, 0.1025]])
    begin, end, curve = interval_speeds(time, speeds, angles)
    assert begin[0, 0] == end[0, 0] == pytest.approx(10.0)  # held at the first tick's speed
    assert (begin[0, 1], end[0, 1], curve[0, 1]) == pytest.approx((0.0, 2.0, 0.0))  # a line
    assert (begin[1, 1], end[1, 1], curve[1, 1]) == pytest.approx((2.0, 3.0, 0.0))
    assert begin[2, 0] == end[2, 0] == 10.0  # a reset angle does not agree: the velocity
    assert interval_speeds(time, speeds, None)[1][0].tolist() == [0.0, 0.0]  # no angles
    # A first-order approach from 0 towards 4 rad/s (time constant 0.02 s) sampled at its
    # ends, with its exact mean: the exponential, not the line between the samples.
    tau, step = 0.02, 0.01
    late = 4.0 * (1.0 - math.exp(-step / tau))
    mean = 4.0 - 4.0 * tau / step * (1.0 - math.exp(-step / tau))
    approach = interval_speeds(np.array([0.0, step]), np.array([[0.0, 0.0], [late, 0.0]]),
                               np.array([[0.0, 0.0], [mean * step, 0.0]]))  # fmt: skip
    assert approach[2][0, 0] == pytest.approx(step / tau, rel=1e-9)


def _recording(
    profile: CommandProfile, params: ModelParameters = TRUE, noise: float = 0.0
) -> list[Recording]:
    from skidsteer_sim.model import simulate, vehicle_model  # noqa: PLC0415

    run = simulate(profile, vehicle_model(params), tick=0.01)
    twist = np.column_stack([run.vx, run.vy, run.yaw_rate])
    twist += noise * np.random.default_rng(0).standard_normal(twist.shape)
    streams = _streams(run.time, np.column_stack([run.omega_left, run.omega_right]), twist,
                       command_time=run.time,
                       commands=np.column_stack([run.command_left, run.command_right]))  # fmt: skip
    return [recording_of(streams)]


def test_segments_start_at_command_changes_and_a_reference_per_sample_gives_horizons() -> None:
    profile = _profile([Segment(4.0, 5.0, 5.0), Segment(1.5, 0.0, 0.0),
                              Segment(4.0, 3.0, 8.0), Segment(0.6, 1.0, 1.0)])  # fmt: skip
    recordings = _recording(profile, noise=0.001)
    segments = segments_of(recordings)
    assert [segment.start for segment in segments] == [0, 400, 550, 950]
    windows = windows_of(recordings, segments)
    assert not recordings[0].held_reference
    size = round(HORIZON * recordings[0].sample_rate)
    # 4 s -> four 1 s windows, 1.5 s -> two of 0.75 s (at rest), the short tail one: every
    # sample of the run is in a window, transients too.
    assert [(w.start, w.stop) for w in windows[:4]] == [(k * size, (k + 1) * size)
                                                        for k in range(4)]  # fmt: skip
    assert sum(window.samples for window in windows) == len(recordings[0].time)
    assert [window.at_rest for window in windows if window.segment == 1] == [True, True]
    assert windows[3].steady  # the wheels hold still (the ideal powertrain: the commands)
    # Noise-free, the reference repeats itself where the motion is steady: those stretches
    # are windows of their own, the transients between them horizons.
    exact = _recording(profile)[0]
    pieces = windows_of([exact], segments_of([exact]))
    assert exact.held_reference and sum(window.samples for window in pieces) == len(exact.time)
    assert any(window.samples > size for window in pieces)


def test_a_held_reference_gives_one_window_per_held_value_whatever_the_commands() -> None:
    time = np.arange(0.0, 6.0, 0.05)
    wheels = np.column_stack([np.full(len(time), 2.0), np.full(len(time), 3.0)])
    means = np.repeat([[0.5, 0.0, 0.1], [0.6, 0.0, 0.2], [0.7, 0.0, 0.3]], 40, axis=0)
    keep = np.r_[40:120]  # no reference over the first 2 s (a transitory window)
    commands = np.column_stack([np.where(time < 4.5, 2.0, 2.5), np.full(len(time), 3.0)])
    recording = recording_of(Streams("held", time, wheels, time[keep], means[keep], time, commands))
    assert recording.held_reference
    windows = windows_of([recording], segments_of([recording]))
    # The command change at 4.5 s does not cut the last held value: its mean is all we know.
    assert [(window.start, window.stop) for window in windows] == [(40, 80), (80, 120)]
    assert recording.twist[windows[1].start : windows[1].stop].mean(axis=0) == pytest.approx(
        [0.7, 0.0, 0.3])  # fmt: skip


def test_without_commands_segments_follow_the_wheel_speed_levels() -> None:
    profile = _profile([Segment(3.0, 5.0, 5.0), Segment(3.0, 2.0, 7.0)])
    recordings = _recording(profile)
    bare = [dataclasses.replace(recordings[0], commands=None)]
    assert [segment.start for segment in segments_of(bare)] == [0, 300]


def test_held_out_windows_alternate_by_segment_and_rests_follow_theirs() -> None:
    profile = _profile([Segment(3.0, 5.0, 5.0), Segment(1.0, 0.0, 0.0),
                              Segment(3.0, 2.0, 7.0), Segment(1.0, 0.0, 0.0),
                              Segment(3.0, -4.0, 4.0), Segment(3.0, 4.0, -4.0)])  # fmt: skip
    # A drive with a time constant: each rest starts with the robot slowing down.
    slow = dataclasses.replace(TRUE, powertrain="motor", motor_time_constant=0.3)
    for recordings in (_recording(profile), _recording(profile, slow)):
        segments = segments_of(recordings)
        windows = windows_of(recordings, segments)
        held = held_out(windows, 0.5, recordings, segments)
        by_segment = {window.segment: bool(flag)
                      for window, flag in zip(windows, held, strict=True)}  # fmt: skip
        assert by_segment == {0: False, 1: False, 2: True, 3: True, 4: False, 5: True}
        assert not held_out(windows, 0.0, recordings, segments).any()


def test_the_drive_is_judged_by_whether_the_wheels_follow_their_commands() -> None:
    time = np.arange(0.0, 12.0, 0.05)
    commands = np.column_stack([np.where(time < 6.0, 4.0, 2.0), np.full(len(time), 3.0)])
    wheels = commands.copy()
    wheels[time >= 6.0, 0] = 2.9  # faster than its command of 2.0
    twist = np.zeros((len(time), 3))
    recording = recording_of(Streams("drive", time, wheels, time, twist, time, commands))
    support = drive_support([recording], segments_of([recording]))
    assert (support.moving, support.faster, support.reversing) == (2, 1, 0)
    assert "faster than commanded (1)" in support.reason()
    wheels[time >= 6.0, 0] = -1.0  # against its command
    recording = recording_of(Streams("drive", time, wheels, time, twist, time, commands))
    assert drive_support([recording], segments_of([recording])).reversing == 1


def _table_value(output: str, label: str) -> list[float]:
    line = next(line for line in output.splitlines() if label in line)
    return [float(value) for value in re.findall(r"-?\d+\.\d+|nan", line.split(label)[1])]


def _fitted(output: str, name: str) -> float:
    line = next(line for line in output.splitlines() if line.startswith(name + " "))
    return float(line.split()[2])


@pytest.mark.heavy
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
    # The default fit now includes the effective radius and track, which trade off with the
    # tyre law: K comes back within 15 % (the geometry within 3 %).
    for name in ("friction_stiffness", "peak_slip", "sliding_ratio"):
        assert _fitted(output, name) == pytest.approx(getattr(TRUE, name), rel=0.15), output
    fitted = _table_value(output, "(d) model, fitted parameters")
    multiplier = _table_value(output, "(b) diff-drive, fitted multiplier")
    start_model = _table_value(output, "(c) model, start parameters")
    assert fitted[2] < multiplier[2] and fitted[5] < multiplier[5], output  # yaw rate RMSE
    assert fitted[5] < start_model[5], output
    assert re.search(r"friction_circle +geometry and tyre law +[0-9.e+]+ +kept", output), output
    # On a clean bag of the model, the held-out windows leave no doubt about the law and set.
    assert re.search(r"the kept one costs less than the next \(.+\) in \d+% of 2000 "
                     r"resamplings of the held-out windows: a clear choice", output), output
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


@pytest.mark.heavy
def test_non_finite_samples_are_skipped_and_counted(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = write_robot_bag(tmp_path / "nan", _grid(), TRUE, noise=0.005, non_finite=7)
    start = _params_file(tmp_path / "robot.yaml", wheel_radius=0.9 * TRUE.wheel_radius)
    # One fit, not the candidates: what is under test is that the skipped samples are counted
    # and leave the rest usable (the radius comes back), not the choice between candidates.
    assert calibrate_main([str(bag), "--params-file", str(start), "--fit", "wheel_radius"]) == 0
    output = capsys.readouterr().out
    assert "7 non-finite samples skipped" in output
    assert _fitted(output, "wheel_radius") == pytest.approx(TRUE.wheel_radius, rel=0.01), output


@pytest.mark.heavy
def test_unequal_wheel_diameters_are_recovered_with_the_radius_and_track(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # UMBmark's two errors at once: right wheels 3 % larger, a radius and a track that are off.
    truth = dataclasses.replace(TRUE, wheel_diameter_ratio=1.03)
    bag = write_robot_bag(tmp_path / "unequal", _grid(), truth, noise=0.005, seed=3)
    start = _params_file(tmp_path / "robot.yaml", friction_stiffness=4.0, peak_slip=0.2,
                         sliding_ratio=0.6, wheel_radius=0.95 * TRUE.wheel_radius,
                         track_width=1.05 * TRUE.track_width)  # fmt: skip
    assert calibrate_main([str(bag), "--params-file", str(start),
                           "--fit", "wheel_radius,wheel_diameter_ratio,track_width"]) == 0
    output = capsys.readouterr().out
    # The ratio comes back within a tenth of its 3 %; the mean radius and the track within 3 %,
    # as in the round trip above (they trade off with the tyre law's turning resistance).
    assert _fitted(output, "wheel_diameter_ratio") == pytest.approx(1.03, abs=0.003), output
    assert _fitted(output, "wheel_radius") == pytest.approx(TRUE.wheel_radius, rel=0.03), output
    assert _fitted(output, "track_width") == pytest.approx(TRUE.track_width, rel=0.03), output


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
    still = write_robot_bag(tmp_path / "still", _profile([Segment(3.0, 0.0, 0.0)]), TRUE)
    message = _refusal([str(still), "--params-file", robot], capsys)
    assert "no window of reference motion found in 1 segments" in message
    message = _refusal([bag, "--params-file", robot, "--fit", "peak_slip,peak_slip"], capsys)
    assert "--fit names peak_slip twice" in message
    message = _refusal([bag, "--params-file", robot, "--jobs", "-1"], capsys)
    assert "--jobs -1 is invalid: allowed is a whole number >= 0" in message


@pytest.mark.process
def test_the_candidates_fitted_side_by_side_give_what_one_after_the_other_gives() -> None:
    from skidsteer_sim.calibration.fitting import Candidate  # noqa: PLC0415
    from skidsteer_sim.calibration.workflow import evidence, fit_all, select  # noqa: PLC0415

    recordings = _recording(_grid(), TRUE, noise=0.005)
    start = dataclasses.replace(TRUE, wheel_radius=0.9 * TRUE.wheel_radius)
    data = evidence(select(recordings, 0.5), start)
    candidates = [Candidate(("wheel_radius", "track_width")),
                  Candidate(("wheel_radius",), "sliding_speed")]  # fmt: skip
    apart = fit_all(candidates, Request(start, jobs=2), data)  # two spawned processes
    here = fit_all(candidates, Request(start, jobs=1), data)
    for (fitted, cost), (again, cost_again) in zip(apart, here, strict=True):
        assert fitted.outcome is not None and again.outcome is not None
        assert np.array_equal(fitted.outcome.values, again.outcome.values)
        assert cost == cost_again and fitted.params == again.params
    assert apart[1][0].params.tyre_force_law == "sliding_speed"


@pytest.mark.process
def test_a_candidate_of_more_names_starts_where_the_fewer_ended() -> None:
    from skidsteer_sim.calibration.fitting import Candidate  # noqa: PLC0415
    from skidsteer_sim.calibration.workflow import (  # noqa: PLC0415
        evidence,
        fit_all,
        fit_candidate,
        nested_in,
        select,
    )

    turns = [Segment(2.0, left, right) for left, right in
             ((5, 5), (3, 7), (7, 3), (-4, 4), (6, 6), (2, 8), (8, 2), (4, -4))]  # fmt: skip
    recordings = _recording(_profile(turns), TRUE, noise=0.005)
    start = dataclasses.replace(TRUE, wheel_radius=0.9 * TRUE.wheel_radius,
                                track_width=1.2 * TRUE.track_width)  # fmt: skip
    data = evidence(select(recordings, 0.5), start)
    few, more = Candidate(("wheel_radius",)), Candidate(("wheel_radius", "track_width"))
    most = Candidate(("wheel_radius", "track_width", "wheel_diameter_ratio"))
    other_law = Candidate(("wheel_radius", "track_width"), "sliding_speed")
    candidates = [most, more, few, other_law]  # a chain of three, and another law
    assert [nested_in(candidate, candidates) for candidate in candidates] == [1, 2, None, None]
    here = [fitted for fitted, _ in fit_all(candidates, Request(start, jobs=1), data)]
    apart = [fitted for fitted, _ in fit_all(candidates, Request(start, jobs=2), data)]
    assert [fitted.params for fitted in here] == [fitted.params for fitted in apart]
    for k, base in ((0, 1), (1, 2)):  # each starts where the one inside it ended
        big, small = here[k], here[base]
        warm, _ = fit_candidate(candidates[k], Request(start), data, small.params)
        assert big.outcome is not None and small.outcome is not None and warm.outcome is not None
        assert np.array_equal(big.outcome.values, warm.outcome.values)
        assert big.outcome.rms <= small.outcome.rms
    cold, _ = fit_candidate(other_law, Request(start), data)
    assert here[3].params == cold.params  # another law: from the start values


def test_the_mass_centre_height_is_fitted_on_request() -> None:
    truth = dataclasses.replace(TRUE, com_height=0.08)
    recordings = _recording(_grid(), truth, noise=0.005)
    start = dataclasses.replace(truth, com_height=0.02)
    outcome = calibrate(recordings, Request(start, ("com_height",), jobs=1))
    assert outcome.ground is not None and outcome.ground.names == ("com_height",)
    sigma = float(outcome.ground.uncertainties[0])
    assert sigma < 0.02 and abs(outcome.fitted.com_height - 0.08) < 2 * sigma


@pytest.mark.heavy
def test_a_requested_parameter_the_data_cannot_see_is_refused() -> None:
    # Wheels that spin up slowly never slide beyond the peak: nothing depends on peak_slip.
    soft = dataclasses.replace(TRUE, powertrain="motor", motor_time_constant=1.0)
    profile = _profile([Segment(2.0, 5.0, 5.0), Segment(2.0, 5.2, 5.0)])  # a gentle turn
    recordings = _recording(profile, soft)
    with pytest.raises(CalibrationError, match="too little excitation to identify peak_slip"):
        calibrate(recordings, Request(TRUE, ("peak_slip",), 0.0))
    default = calibrate(recordings, Request(TRUE, None, 0.0))  # not asked: kept and said
    assert default.kept["peak_slip"].startswith("not excited, kept at the start value")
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


def test_a_value_at_a_bound_and_an_inseparable_pair_are_named() -> None:
    from skidsteer_sim.calibration.workflow import _remarks  # noqa: PLC0415

    names = ("peak_slip", "sliding_ratio", "wheel_radius")
    covariance = np.array([[1.0, -0.99, 0.0], [-0.99, 1.0, 0.0], [0.0, 0.0, 1.0]]) * 1e-4
    outcome = FitOutcome(names, np.array([0.9996, 0.5, 0.3]), np.full(3, 0.01), 0.1, 10,
                         covariance)  # fmt: skip
    notes = _remarks(outcome)
    assert any(note.startswith("peak_slip ended at its maximum 1") for note in notes), notes
    assert any("peak_slip and sliding_ratio are correlated (-0.99)" in note for note in notes)
    assert len(notes) == 2  # wheel_radius: neither at a bound nor correlated


def test_a_value_the_search_stopped_short_of_a_rule_between_parameters_is_named() -> None:
    from skidsteer_sim.calibration.workflow import _at_a_rule  # noqa: PLC0415

    # 60 kg of wheels put a floor under yaw_inertia: their own share about the mass centre
    robot = ModelParameters(mass=260.0, wheel_mass=15.0, yaw_inertia=100.0)
    floor = robot.wheels_yaw_inertia
    names = ("yaw_inertia", "wheel_radius")

    def notes_at(inertia: float) -> list[str]:
        outcome = FitOutcome(names, np.array([inertia, robot.wheel_radius]), np.full(2, 0.01),
                             0.1, 10)  # fmt: skip
        return _at_a_rule(outcome, dataclasses.replace(robot, yaw_inertia=inertia))

    assert notes_at(2.0 * floor) == []
    (note,) = notes_at(1.003 * floor)  # 0.3 % above it, where a fit stopped on the DRIVE gravel
    assert note.startswith("yaw_inertia ended next to values the table refuses with the others ")
    assert "parameter 'wheel_mass'" in note and "the fitted values are refused" not in note


@pytest.mark.heavy
def test_a_ground_of_the_other_tyre_law_is_recognised_held_out(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    truth = dataclasses.replace(TRUE, tyre_force_law="sliding_speed", lateral_stiffness_ratio=1.5)
    bag = write_robot_bag(tmp_path / "bag", _grid(), truth, noise=0.01, seed=3)
    start = _params_file(tmp_path / "robot.yaml", tyre_force_law="friction_circle")
    output_file = tmp_path / "fitted.yaml"
    code = calibrate_main([str(bag), "--params-file", str(start), "--output",
                           str(output_file)])  # fmt: skip
    output = capsys.readouterr().out
    assert code == 0, output
    assert re.search(r"tyre_force_law +friction_circle +sliding_speed +chosen", output), output
    assert re.search(r"sliding_speed +geometry and tyre law +[0-9.e+]+ +kept", output), output
    from skidsteer_sim.cli.params_file import model_from_params_file  # noqa: PLC0415

    assert model_from_params_file(output_file).tyre_force_law == "sliding_speed"
    assert "tyre_force_law: sliding_speed (the start's was friction_circle" in (
        output_file.read_text())  # fmt: skip


def test_an_axis_the_multiplier_predicts_better_is_named_and_its_lead_weighed() -> None:
    from skidsteer_sim.calibration.workflow import (  # noqa: PLC0415
        PREDICTORS,
        RESAMPLES,
        Scores,
        share_of_draws_won,
        worse_than_the_multiplier,
    )

    count = 12
    multiplier = np.tile([0.08, 0.03, 0.025], (count, 1))
    model = np.tile([0.10, 0.02, 0.025], (count, 1))  # vx worse on every window, yaw level
    scores = Scores(count, {PREDICTORS[1]: multiplier, PREDICTORS[3]: model})
    assert scores.rmse[PREDICTORS[3]] == pytest.approx((0.10, 0.02, 0.025))
    assert worse_than_the_multiplier(scores) == [
        "on the held-out steady windows the fitted model predicts vx worse than diff-drive with "
        f"the fitted multiplier (0.1 against 0.08 m/s; the multiplier is better in 100% of "
        f"{RESAMPLES} resamplings of the 12 windows: a clear lead)"]  # fmt: skip
    # Level on all windows but one: the multiplier wins exactly the draws that pick that
    # window, a share of 1 - (1 - 1/n)^n of them.
    one_window = multiplier.copy()
    one_window[0, 2] += 0.1
    share = share_of_draws_won(one_window, multiplier)
    assert share[2] == pytest.approx(1.0 - (1.0 - 1.0 / count) ** count, abs=0.03)
    assert share[0] == share[1] == 0.0  # equal gaps: never lower
    lead = worse_than_the_multiplier(Scores(count, {PREDICTORS[1]: multiplier,
                                                    PREDICTORS[3]: one_window}))  # fmt: skip
    assert len(lead) == 1 and "yaw rate" in lead[0] and lead[0].endswith("not a clear lead)")
    assert (share_of_draws_won(one_window, multiplier) == share).all()  # a fixed seed
    # Any number of columns: one column (a window's whole cost) weighs the same way.
    assert share_of_draws_won(one_window[:, 2:], multiplier[:, 2:]).tolist() == [share[2]]
    empty = np.zeros((0, 3))
    assert worse_than_the_multiplier(Scores(0, {PREDICTORS[1]: empty, PREDICTORS[3]: empty})) == []


def test_the_candidates_table_marks_what_is_written() -> None:
    from skidsteer_sim.calibration.workflow import Check, Tried  # noqa: PLC0415
    from skidsteer_sim.cli.calibrate import candidate_lines  # noqa: PLC0415

    geometry = ("wheel_radius", "track_width")
    tried = (Tried(geometry, "friction_circle", 120.0), Tried(geometry, "sliding_speed", 90.0))
    better = candidate_lines(Check(100.0, 90.0, geometry, tried), "friction_circle",
                             "sliding_speed")  # fmt: skip
    assert better[1].split() == ["friction_circle", "the", "start", "values", "100"]
    assert better[3].split()[-1] == "kept" and better[3].split()[0] == "sliding_speed"
    assert sum(line.endswith("kept") for line in better) == 1
    # No candidate beats the start values held out: the start values are what is written.
    worse = (Tried(geometry, "friction_circle", 120.0), Tried(geometry, "sliding_speed", 110.0))
    lost = candidate_lines(Check(100.0, 110.0, geometry, worse), "friction_circle",
                           "friction_circle")  # fmt: skip
    assert lost[1].endswith("kept") and sum(line.endswith("kept") for line in lost) == 1
    assert candidate_lines(Check(100.0, 90.0, geometry, tried[:1]), "friction_circle",
                           "friction_circle") == []  # fmt: skip
    # How clearly the held-out windows prefer the kept candidate to the next one.
    weighed = candidate_lines(Check(100.0, 90.0, geometry, tried, tried[0], 0.62),
                              "friction_circle", "sliding_speed")  # fmt: skip
    assert weighed[:-1] == better
    assert weighed[-1] == (
        "  the kept one costs less than the next (friction_circle, wheel_radius, track_width) "
        "in 62% of 2000 resamplings of the held-out windows: not a clear choice")
    clear = candidate_lines(Check(100.0, 90.0, geometry, tried, tried[0], 0.97),
                            "friction_circle", "sliding_speed")  # fmt: skip
    assert clear[-1].endswith("in 97% of 2000 resamplings of the held-out windows: a clear choice")
    # The start values written: no candidate was kept, so there is no choice to weigh.
    assert candidate_lines(Check(100.0, 110.0, geometry, worse, worse[0], 0.62),
                           "friction_circle", "friction_circle") == lost  # fmt: skip


def test_values_the_table_refuses_together_are_penalised_not_fatal() -> None:
    from skidsteer_sim.calibration.fitting import (  # noqa: PLC0415
        PENALTY,
        GroundProblem,
        SteadyData,
        sensitivities,
    )

    # Each track is inside its bounds, but on a 2 m track four 0.2 kg wheels are heavier in
    # yaw than the robot's 0.45 kg m^2: the table refuses the pair, the fit must step back.
    start = ModelParameters(wheel_mass=0.2)
    steady = SteadyData(np.array([[1.0, 2.0], [2.0, 1.0]]), np.zeros((2, 3)), np.ones(2))
    problem = GroundProblem(start, ("track_width",), steady, None)
    assert problem.accepts(np.array([start.track_width]))
    assert not problem.accepts(np.array([2.0]))
    residuals, _steady = problem.residuals(np.array([2.0]))
    assert residuals.tolist() == [PENALTY] * 6
    # At the edge of what the table takes, the finite difference steps inwards.
    inside, outside = start.track_width, 2.0
    for _ in range(60):
        middle = 0.5 * (inside + outside)
        inside, outside = (middle, outside) if problem.accepts(np.array([middle])) else (
            inside, middle)  # fmt: skip
    _base, jacobian = sensitivities(problem, np.array([inside]))
    assert np.isfinite(jacobian).all() and np.abs(jacobian).max() < PENALTY
