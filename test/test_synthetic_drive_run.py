"""tools/synthetic_drive_run.py: a DRIVE-format run of the model, and the calibration on it."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import yaml
from calibration_helpers import JOINTS
from real_run import drive_windows, write_drive_bag
from tool_module import load_tool

from skidsteer_sim.cli.calibrate import main as calibrate_main
from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.model import CommandProfile, Segment, simulate, vehicle_model

REPOSITORY = Path(__file__).resolve().parent.parent
HUSKY = REPOSITORY / "config" / "robots" / "husky.yaml"
# The truth of the worked case: the Husky with other geometry and a stiffer lateral contact.
TRUTH = ("wheel_radius=0.172", "track_width=0.62", "friction_stiffness=4.0",
         "lateral_stiffness_ratio=1.4", "wheel_diameter_ratio=1.02")  # fmt: skip


@pytest.fixture(scope="module")
def synthetic() -> ModuleType:
    return load_tool("synthetic_drive_run")


def test_labels_move_the_transitory_window_to_the_step_before_as_asked(
    synthetic: ModuleType,
) -> None:
    rng = np.random.default_rng(0)
    assert synthetic.labels(rng, 3, 0.0) == [(0, False), (0, True), (0, True), (1, False),
                                             (1, True), (1, True), (2, False), (2, True),
                                             (2, True)]  # fmt: skip
    moved = synthetic.labels(rng, 3, 1.0)
    assert [label for label, _steady in moved] == [0, 0, 0, 0, 1, 1, 1, 2, 2]
    assert [steady for _label, steady in moved] == [False, True, True] * 3


def test_the_file_is_the_model_replayed_from_its_measured_wheels(
    synthetic: ModuleType, tmp_path: Path
) -> None:
    """Without noise, the wheel speeds of the file drive the model to the file's references."""
    rng = np.random.default_rng(3)
    truth = synthetic.parameters(HUSKY, list(TRUTH))
    steps = 4
    run = synthetic.drive(truth, synthetic.random_commands(rng, steps, truth.motor_max_speed))
    quiet = synthetic.Noise(wheel=0.0, vx=0.0, vy=0.0, yaw_rate=0.0)
    path = tmp_path / "run.csv.gz"
    synthetic.write_run(path, run, synthetic.windows_of(run, steps, rng, quiet, 0.5), rng,
                        quiet)  # fmt: skip
    windows = drive_windows(path)
    assert len(windows) == steps * 3 and all(len(window.wheels) == 40 for window in windows)
    replay = simulate(CommandProfile(tuple(Segment(0.05, float(left), float(right))
                                           for window in windows
                                           for left, right in window.wheels)),
                      vehicle_model(dataclasses.replace(truth, powertrain="ideal")),
                      tick=0.01)  # fmt: skip
    twist = np.column_stack([replay.vx, replay.vy, replay.yaw_rate])[:-1]
    means = twist.reshape(len(windows), 200, 3).mean(axis=1)
    references = np.array([window.twist for window in windows])
    steady = np.array([window.steady for window in windows])
    # The wheels' 20 Hz samples held over 50 ms instead of their 100 Hz course.
    assert np.abs(means - references)[steady].max() < 0.01
    assert np.abs(references).max() > 0.3  # the robot did move


def test_bad_settings_are_refused_in_one_line(
    synthetic: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    output = str(tmp_path / "run.csv")
    assert synthetic.main([str(HUSKY), output, "--set", "bogus=1"]) == 2
    assert synthetic.main([str(HUSKY), output, "--set", "track_width=-1"]) == 2
    assert synthetic.main([str(HUSKY), output, "--steps", "1"]) == 2
    assert synthetic.main([str(HUSKY), output, "--top-speed", "0"]) == 2
    assert synthetic.main([str(tmp_path / "missing.yaml"), output]) == 2
    assert synthetic.main([str(HUSKY), str(tmp_path / "no" / "run.csv"), "--steps", "2"]) == 2
    error = capsys.readouterr().err.splitlines()
    assert len(error) == 6 and all(line.startswith("synthetic_drive_run: ") for line in error)
    assert "'bogus=1'" in error[0] and "track_width" in error[1] and "-1" in error[1]
    assert "--top-speed 0.0" in error[3] and "missing.yaml" in error[4]
    assert "cannot write" in error[5] and "no/run.csv" in error[5]
    assert not Path(output).exists()


@pytest.mark.heavy
def test_on_a_run_of_the_model_the_calibration_keeps_the_true_tyre_law(
    synthetic: ModuleType, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """The Husky with a stiffer lateral contact, DRIVE's protocol, the checker's even steps.

    Its tyre law's set lowers the held-out cost by 10.0 %: the margin a larger set had to win
    by until this round kept it out, with the geometry distorted to make up (track 0.90 m).
    """
    path = tmp_path / "run.csv.gz"
    settings = [argument for setting in TRUTH for argument in ("--set", setting)]
    assert synthetic.main([str(HUSKY), str(path), "--seed", "7", "--shifted", "0",
                           *settings]) == 0  # fmt: skip
    bag = write_drive_bag(tmp_path / "bag",
                          [window for window in drive_windows(path) if window.step % 2 == 0])
    document = yaml.safe_load(HUSKY.read_text())
    document["/**"]["ros__parameters"]["wheel_joint_names"] = list(JOINTS)
    preset = tmp_path / "husky.yaml"
    preset.write_text(yaml.safe_dump(document))
    fitted = tmp_path / "fitted.yaml"
    assert calibrate_main([str(bag), "--params-file", str(preset), "--output", str(fitted)]) == 0
    output = capsys.readouterr().out
    assert re.search(r"friction_circle +geometry and tyre law +[0-9.e+]+ +kept", output), output
    truth = synthetic.parameters(HUSKY, list(TRUTH))
    written = model_from_params_file(fitted)
    assert written.lateral_stiffness_ratio == pytest.approx(truth.lateral_stiffness_ratio,
                                                            rel=0.05)  # fmt: skip
    assert written.wheel_radius == pytest.approx(truth.wheel_radius, rel=0.01)
    assert written.wheel_diameter_ratio == pytest.approx(truth.wheel_diameter_ratio, abs=0.01)
    assert written.track_width == pytest.approx(truth.track_width, rel=0.1)
