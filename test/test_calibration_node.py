"""The calibration round trip with the node itself.

The node records the grid on a preset with a hidden ground and drive (noise on the reference
and the encoders); the tool recovers them, its multiplier is track_table's, and the node
loads the fitted params file as it is.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from skidsteer_sim.bag import read_run
from skidsteer_sim.bag.streams import Topics, read_streams
from skidsteer_sim.calibration import recording_of, segments_of, windows_of
from skidsteer_sim.calibration.recording import held_out
from skidsteer_sim.calibration.workflow import window_table
from skidsteer_sim.cli.calibrate import main as calibrate_main
from skidsteer_sim.cli.params_file import tables_from_params_file
from skidsteer_sim.cli.track_table import main as track_table_main
from skidsteer_sim.testing.process import SimulatorProcess

pytestmark = pytest.mark.ros
ROOT = Path(__file__).resolve().parent.parent
HUSKY = ROOT / "config" / "robots" / "husky.yaml"
GRID = ROOT / "config" / "scenarios" / "calibration_grid.yaml"
HIDDEN = {"friction_stiffness": 4.0, "peak_slip": 0.2, "sliding_ratio": 0.6,
          "motor_time_constant": 0.08}  # fmt: skip
NOISE = {"encoder_speed_noise": 0.05, "odom_twist_noise": [0.01, 0.01, 0.02], "noise_seed": 3}


def _run_node(domain: int, params_file: Path, scenario: Path, bag: Path, **values: object) -> None:
    node = SimulatorProcess(domain_id=domain, params_file=params_file, parameters={
        "fast_mode": True, "scenario_file": str(scenario), "shutdown_after_scenario": True,
        "bag_path": str(bag), **values})  # fmt: skip
    node.start()
    assert node.process is not None
    assert node.process.wait(timeout=120) == 0, node.output()


def _value(output: str, name: str) -> float:
    line = next(line for line in output.splitlines() if line.startswith(name + " "))
    return float(line.split()[2])


def _row(output: str, label: str) -> list[float]:
    line = next(line for line in output.splitlines() if label in line)
    return [float(value) for value in re.findall(r"-?\d+\.\d+", line.split(label)[1])]


def test_the_node_records_and_the_tool_recovers_the_hidden_robot(
    ros_domain_id: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "grid"
    _run_node(ros_domain_id, HUSKY, GRID, bag, max_wheel_speed=6.0, **HIDDEN, **NOISE)
    fitted_file = tmp_path / "fitted.yaml"
    code = calibrate_main([str(bag), "--params-file", str(HUSKY), "--commands",
                           "wheel_speed_cmd", "--output", str(fitted_file)])  # fmt: skip
    output = capsys.readouterr().out
    assert code == 0, output
    for name, truth in HIDDEN.items():  # the replay is the node's: only the noise is left
        assert _value(output, name) == pytest.approx(truth, rel=0.03), output
    # No fitted row is printed with an unbounded uncertainty.
    assert not re.search(r"^\S+ +\S+ +\S+ +inf +", output, re.MULTILINE), output
    fitted, multiplier = _row(output, "(d) model, fitted"), _row(output, "(b) diff-drive")
    assert fitted[-1] < multiplier[-1], output  # yaw rate RMSE, all held-out windows

    # The multiplier is the one track_table gives for the training windows' wheel speeds.
    _model_params, node_params = tables_from_params_file(HUSKY)
    topics = Topics("joint_states", "odom", node_params.wheel_joint_names, "wheel_speed_cmd")
    recordings = [recording_of(read_streams(bag, topics))]
    segments = segments_of(recordings)
    windows = windows_of(recordings, segments)
    split = held_out(windows, 0.5, recordings, segments)
    training = [window for window, held in zip(windows, split, strict=True) if not held]
    means = window_table(recordings, training)
    pairs = [",".join(repr(float(speed)) for speed in wheels)
             for wheels in means.wheels[means.steady]]  # fmt: skip
    document = yaml.safe_load(HUSKY.read_text())
    document["/**"]["ros__parameters"].update(HIDDEN)
    truth_file = tmp_path / "truth.yaml"
    truth_file.write_text(yaml.safe_dump(document))
    points = "--wheel-speeds=" + " ".join(pairs)
    assert track_table_main(["--params-file", str(truth_file), points]) == 0
    table = capsys.readouterr().out
    ours = float(output.split("training steady windows: ")[1].split()[0])
    theirs = float(table.split("least squares on the yaw rate): ")[1].split()[0])
    assert ours == pytest.approx(theirs, rel=0.01), (output, table)
    assert np.isfinite(ours) and ours > 1.0

    # The node loads the fitted file as it is, and runs with its values.
    short = tmp_path / "short.yaml"
    short.write_text("name: short\nsegments:\n  - {duration: 0.5, left: 2.0, right: 2.0}\n")
    check = tmp_path / "check"
    _run_node(ros_domain_id, fitted_file, short, check)
    recorded = read_run(check).parameters
    assert recorded["friction_stiffness"] == pytest.approx(_value(output, "friction_stiffness"),
                                                           rel=1e-3)  # fmt: skip
    assert recorded["wheel_joint_names"] == list(node_params.wheel_joint_names)
