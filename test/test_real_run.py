"""The calibration on a real robot run: the DRIVE Warthog on grass (test/resources).

The bag is written as a robot's would be (test/real_run.py): the reference is the lidar's
window means, present in the steady windows only, the commands are DRIVE's.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml
from calibration_helpers import JOINTS
from real_run import drive_windows, write_drive_bag

from skidsteer_sim.bag.streams import Topics, read_streams
from skidsteer_sim.calibration import Request, calibrate, recording_of
from skidsteer_sim.calibration.recording import AT_REST
from skidsteer_sim.calibration.workflow import drive_support, fit_drive, select
from skidsteer_sim.cli.calibrate import main as calibrate_main
from skidsteer_sim.cli.params_file import model_from_params_file, tables_from_params_file

ROOT = Path(__file__).resolve().parent.parent
WARTHOG = ROOT / "config" / "robots" / "warthog.yaml"

pytestmark = pytest.mark.heavy


@pytest.fixture(scope="module")
def grass(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, int]:
    """The even steps as a bag, the preset with the bag's joint names, the moving windows.

    The last is how many steady windows of motion the bag holds.
    """
    folder = tmp_path_factory.mktemp("grass")
    windows = [window for window in drive_windows() if window.step % 2 == 0]
    bag = write_drive_bag(folder / "bag", windows)
    document = yaml.safe_load(WARTHOG.read_text())
    document["/**"]["ros__parameters"]["wheel_joint_names"] = list(JOINTS)
    preset = folder / "warthog.yaml"
    preset.write_text(yaml.safe_dump(document))
    moving = sum(1 for window in windows if window.steady
                 and abs(window.wheels.mean(axis=0)).max() >= AT_REST)  # fmt: skip
    return bag, preset, moving


def _recording(bag: Path, preset: Path, commands: str | None = None) -> list:  # type: ignore[type-arg]
    _model, node = tables_from_params_file(preset)
    topics = Topics("joint_states", "odom", node.wheel_joint_names, commands)
    return [recording_of(read_streams(bag, topics))]


def test_the_real_run_is_used_whole_and_the_fit_is_checked_held_out(
    grass: tuple[Path, Path, int], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag, preset, moving = grass
    fitted_file = tmp_path / "fitted.yaml"
    assert calibrate_main([str(bag), "--params-file", str(preset), "--output",
                           str(fitted_file)]) == 0  # fmt: skip
    output = capsys.readouterr().out
    # Item 1: every steady window of the lidar reference is a window of the fit.
    used = int(output.split("windows of reference motion: ")[1].split()[0])
    assert used >= 0.8 * moving and used == moving, output
    assert "a held reference (window means)" in output
    # Item 3: the fit is written only if it predicts the held-out windows better, as here.
    assert "the start values are kept" not in output, output
    assert re.search(r"\(cost ([\d.e+]+) against ([\d.e+]+)\)", output) is None, output
    # ... and how clearly its held-out windows prefer the kept candidate to the next is said.
    assert re.search(r"the kept one costs less than the next \((friction_circle|sliding_speed), "
                     r".+\) in \d+% of 2000 resamplings of the held-out windows: (a|not a) "
                     r"clear choice\n", output), output
    # Item 2: the effective radius is fitted (the preset's 0.3 m is a few per cent off).
    start, _node = tables_from_params_file(preset)
    written = model_from_params_file(fitted_file)
    assert written != start
    assert abs(written.wheel_radius / start.wheel_radius - 1.0) > 0.01, output


def test_a_fit_that_is_not_better_held_out_keeps_the_start_values(
    grass: tuple[Path, Path, int],
) -> None:
    bag, preset, _moving = grass
    start, _node = tables_from_params_file(preset)
    # Two windows of training: the effective radius and track they give do not carry over
    # (held-out cost 1.97e5 against the preset's 1.38e5).  The preset is kept, the user is
    # told so, and every fitted name is said to be kept for that reason.  (The default
    # candidates take the same path: 1.48e5 against 1.38e5, in a minute instead of seconds.)
    recordings = _recording(bag, preset)
    outcome = calibrate(recordings, Request(start, ("wheel_radius", "track_width"), holdout=0.9))
    assert outcome.check.names  # something was fitted and checked
    assert not outcome.check.better
    assert outcome.check.fitted_cost > outcome.check.start_cost
    assert outcome.fitted == start and outcome.ground is None
    assert outcome.notes[0].startswith("the fit does not predict the held-out windows better")
    assert "the start values are kept" in outcome.notes[0]
    for name in outcome.check.names:
        assert outcome.kept[name] == "the fit is not better held out"


def test_the_real_drive_is_judged_before_it_is_fitted(grass: tuple[Path, Path, int]) -> None:
    bag, preset, _moving = grass
    start, _node = tables_from_params_file(preset)
    recordings = _recording(bag, preset, "wheel_speed_cmd")
    selection = select(recordings, 0.5)
    support = drive_support(recordings, selection.segments)
    # DRIVE's commands pass the robot's own controller: on grass, in 11 of 24 moving
    # segments a wheel turns faster than commanded or against its command.
    assert support.moving > 0 and support.inconsistent > 0.2 * support.moving
    assert support.faster > 0 and support.reversing > 0
    # The tool says why it does not fit the drive instead of fitting nonsense.
    kept: dict[str, str] = {}
    drive = fit_drive(Request(start), selection, start, kept)
    assert drive.fitted.outcome is None and drive.fitted.params == start
    assert "do not follow the commands" in drive.fitted.notes[0], drive.fitted.notes
    assert {"motor_time_constant", "motor_max_torque", "motor_max_speed"} <= set(kept)


@pytest.mark.parametrize("terrain", ["asphalt", "gravel", "grass"])
def test_each_shipped_terrain_layers_on_the_warthog_preset(terrain: str) -> None:
    from skidsteer_sim.cli.params_file import ros_parameters_of  # noqa: PLC0415
    from skidsteer_sim.model import model_parameters  # noqa: PLC0415

    path = ROOT / "config" / "terrains" / f"warthog_{terrain}.yaml"
    text = path.read_text()
    assert text.count("/**:") == 1 and "DRIVE" in text and "the fit did not see" in text
    values = ros_parameters_of(path)
    start, _node = tables_from_params_file(WARTHOG)
    layered = model_parameters(**{**{name: getattr(start, name) for name in values}, **values})
    for name, value in values.items():
        assert getattr(layered, name) == pytest.approx(value)
    assert set(values) >= {"wheel_radius", "track_width"}
