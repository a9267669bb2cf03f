"""tools/real_run_floor.py: the predictors from the wheel speeds, and the windows that decide."""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest
import yaml
from tool_module import load_tool

from skidsteer_sim.cli.params_file import model_from_params_file, ros_parameters_of
from skidsteer_sim.model import ModelParameters, solve_steady_state, vehicle_model

GRASS = Path(__file__).parent / "resources" / "drive_warthog" / "grass.csv.gz"
PRESETS = Path(__file__).resolve().parent.parent / "config" / "robots"
TERRAINS = PRESETS.parent / "terrains"


def _steady_twist(params: ModelParameters, left: float, right: float) -> np.ndarray:
    """The scalar solver's steady (vx, vy, yaw rate) at held wheel speeds (ideal powertrain)."""
    steady = solve_steady_state(left, right, vehicle_model(
        dataclasses.replace(params, powertrain="ideal")))  # fmt: skip
    return np.array([steady.vx, steady.vy, steady.yaw_rate])


@pytest.fixture(scope="module")
def floor() -> ModuleType:
    return load_tool("real_run_floor")


def _windows(floor: ModuleType, wheels: list[tuple[float, float]],
             reference: list[tuple[float, float, float]]) -> object:  # fmt: skip
    count = len(wheels)
    return floor.Windows(np.arange(count), np.ones(count, dtype=bool), np.ones(count, dtype=bool),
                         np.array(wheels, dtype=float),
                         np.array(reference, dtype=float))  # fmt: skip


def test_the_multiplier_of_diff_drive_data_predicts_it_exactly(floor: ModuleType) -> None:
    radius, track, multiplier = 0.3, 1.08, 1.6
    wheels = [(1.0, 2.0), (-1.0, 1.5), (2.0, -0.5), (0.5, 0.5)]
    reference = [(radius * (left + right) / 2, 0.0,
                  radius * (right - left) / (multiplier * track)) for left, right in wheels]
    windows = _windows(floor, wheels, reference)
    assert np.abs(floor.multiplier_gaps(windows, windows, radius, track)).max() < 1e-12


def test_windows_faster_than_their_rims_and_against_their_wheels_are_found(
    floor: ModuleType,
) -> None:
    wheels = [(2.0, 2.0), (2.0, 2.0), (2.0, 4.0), (2.0, 4.0), (2.0, 2.5)]
    reference = [(0.6, 0.0, 0.0),  # the rims' speed
                 (0.8, 0.0, 0.0),  # a third faster than the rims
                 (0.9, 0.0, 0.3),  # turning as the wheels ask
                 (0.9, 0.0, -0.3),  # against a 2 rad/s difference
                 (0.7, 0.0, -0.1)]  # against 0.5 rad/s only: not clear  # fmt: skip
    windows = _windows(floor, wheels, reference)
    assert floor.faster_than_rims(windows, 0.3).tolist() == [False, True, False, False, False]
    assert floor.carried_rotation(windows).tolist() == [False, False, False, True, False]


def test_a_carried_turn_is_against_the_wheels_the_way_the_window_before_turned(
    floor: ModuleType,
) -> None:
    wheels = [(2.0, 4.0), (4.0, 2.0), (4.0, 2.0), (2.0, 4.0), (4.0, 2.0)]
    reference = [(0.9, 0.0, 0.5),  # the wheels' way
                 (0.9, 0.0, 0.3),  # against them, as the window before turned: carried
                 (0.9, 0.0, 0.1),  # still carried
                 (0.9, 0.0, -0.2),  # against them, but the window before turned the other way
                 (0.9, 0.0, -0.4)]  # the wheels' way  # fmt: skip
    windows = _windows(floor, wheels, reference)
    assert floor.carried_turns(windows).tolist() == [False, True, True, False, False]
    unusable = floor.Windows(np.arange(5), np.ones(5, dtype=bool),
                             np.array([True, False, True, True, True]),
                             np.array(wheels), np.array(reference))  # fmt: skip
    assert floor.carried_turns(unusable).tolist() == [False, False, True, False, False]


def test_the_model_stops_a_carried_turn_later_the_more_yaw_inertia_it_has(
    floor: ModuleType,
) -> None:
    # the Warthog turning left at 1 rad/s, then its wheels turning it right
    windows = _windows(floor, [(1.0, 5.0), (5.0, 1.0)], [(0.9, 0.0, 1.0), (0.9, 0.0, 0.6)])
    preset = model_from_params_file(PRESETS / "warthog.yaml")
    first = floor.stopping_times(windows, preset)
    heavier = floor.stopping_times(windows, dataclasses.replace(
        preset, yaw_inertia=2.0 * preset.yaw_inertia))  # fmt: skip
    assert first.shape == (1,) and 0.0 < first[0] < heavier[0] < 2.0
    stuck = _windows(floor, [(1.0, 5.0), (1.0, 5.0)], [(0.9, 0.0, 1.0), (0.9, 0.0, 0.6)])
    assert floor.stopping_times(stuck, preset).shape == (0,)  # turning the wheels' way
    line = floor.stopping_line(windows, PRESETS / "warthog.yaml")
    assert f"stops 1 of them within the window (in a median {first[0]:.2f} s" in line
    assert "at the window's end in 0;" in line
    assert floor.stopping_line(stuck, PRESETS / "warthog.yaml").endswith(
        ": 0 usable windows in the run")  # fmt: skip


def test_the_windows_played_are_the_run_of_their_wheel_speeds_back_to_back(
    floor: ModuleType,
) -> None:
    samples = [np.full((40, 2), speeds) for speeds in ((2.0, 2.0), (-1.0, 1.0), (2.0, 2.0))]
    windows = floor.Windows(np.arange(3), np.ones(3, dtype=bool), np.ones(3, dtype=bool),
                            np.array([s[0] for s in samples]), np.zeros((3, 3)),
                            samples)  # fmt: skip
    preset = model_from_params_file(PRESETS / "warthog.yaml")
    skipping = floor.played(windows, preset, np.array([True, False, True]))
    together = floor.played(windows.part(np.array([True, False, True])), preset,
                            np.ones(2, dtype=bool))  # fmt: skip
    assert np.array_equal(skipping, together) and skipping.shape == (2, 3)
    # the second window at the first one's wheel speeds: settled, the steady state's twist
    steady = _steady_twist(preset, 2.0, 2.0)
    assert skipping[1] == pytest.approx(steady, abs=1e-3)
    assert 0.0 < skipping[0][0] < steady[0]  # from rest, the first window's mean lags


def test_with_no_memory_a_window_is_the_mean_of_its_samples_steady_states(
    floor: ModuleType,
) -> None:
    # one window at one pair of wheel speeds, one that changes them half way
    first = np.full((40, 2), (-1.0, 1.0))
    second = np.vstack([np.full((20, 2), (2.0, 2.0)), np.full((20, 2), (1.0, 3.0))])
    windows = floor.Windows(np.arange(2), np.zeros(2, dtype=bool), np.zeros(2, dtype=bool),
                            np.array([(-1.0, 1.0), (1.5, 2.5)]), np.zeros((2, 3)),
                            [first, second])  # fmt: skip
    preset = model_from_params_file(PRESETS / "warthog.yaml")
    still = floor.memoryless(windows, preset)
    assert still[0] == pytest.approx(_steady_twist(preset, -1.0, 1.0), abs=1e-6)
    assert still[1] == pytest.approx(
        (_steady_twist(preset, 2.0, 2.0) + _steady_twist(preset, 1.0, 3.0)) / 2, abs=1e-6)
    # played, the body lags where the memoryless ground jumps: from rest, and at the change
    played = floor.played(windows, preset, np.ones(2, dtype=bool))
    assert 0.0 < played[0][2] < still[0][2]
    assert played[1][0] < still[1][0] - 0.01  # from the point turn's 0 m/s to driving on
    steady = dataclasses.replace(windows, steady=np.ones(2, dtype=bool))
    line = floor.transitory_line(steady, Path("ground.yaml"), played, still, np.zeros((0, 3)))
    assert line == "ground.yaml: the run has no transitory windows"


def test_on_grass_the_shipped_grounds_dynamics_predict_its_transitory_windows(
    floor: ModuleType, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    """Against the same ground with no memory, on the windows no calibration here had."""
    merged = {**ros_parameters_of(PRESETS / "warthog.yaml"),
              **ros_parameters_of(TERRAINS / "warthog_grass.yaml")}  # the terrain layered on
    params = tmp_path / "grass.yaml"
    params.write_text(yaml.safe_dump({"/**": {"ros__parameters": merged}}))
    assert floor.main([str(GRASS), "--play", str(params)]) == 0
    line, change = capsys.readouterr().out.splitlines()[-2:]
    assert line.startswith(f"{params}, the run's 30 transitory windows played through, ")
    figures = [float(value) for value in re.findall(r"\b\d+\.\d{4}\b", line)]
    assert len(figures) == 9
    dynamic, still, multiplier = figures[0:3], figures[3:6], figures[6:9]
    # vx and yaw 3 % below at least (the shipped file: 6 % and 5 %; equal with no memory)
    assert dynamic[0] < 0.97 * still[0] and dynamic[2] < 0.97 * still[2]
    assert dynamic[0] < multiplier[0] and dynamic[2] < multiplier[2]
    # From a transitory window to the next, the reference changes more than either predicts
    # (docs/calibration.md, "Not a late reference"): the model 0.75 and 0.74, no memory 0.73
    # and 0.72; the model's memory adds to the change.
    assert change.startswith(f"{params}, from each transitory window to the steady one after "
                             "it (30 in the run)")  # fmt: skip
    slopes = [float(value) for value in re.findall(r"\b\d\.\d{2}\b", change)]
    assert len(slopes) == 4 and all(0.5 < slope < 0.9 for slope in slopes), slopes
    assert slopes[0] >= slopes[2] and slopes[1] >= slopes[3]


def test_a_change_is_scored_against_the_references_from_each_transitory_window_on(
    floor: ModuleType,
) -> None:
    # transitory windows 0 and 3 lead into steady ones; 5, the last, into none
    steady = np.array([False, True, True, False, True, False])
    windows = floor.Windows(np.arange(6), steady, steady, np.zeros((6, 2)), np.zeros((6, 3)))
    assert floor.into_the_steady(windows).tolist() == [0, 3]
    reference = np.array([[1.0, 0.2, -2.0], [-0.5, 0.0, 1.0], [0.3, 0.1, 0.4]])
    assert floor.change_slopes(reference, 0.5 * reference) == pytest.approx([0.5] * 3)
    with_a_gap = np.vstack([0.5 * reference[:2], [np.nan, 0.0, 0.0]])
    assert floor.change_slopes(reference, with_a_gap) == pytest.approx([0.5] * 3)
    line = floor.change_line(dataclasses.replace(windows, steady=np.ones(6, dtype=bool)),
                             Path("ground.yaml"), np.zeros((6, 3)), np.zeros((6, 3)))  # fmt: skip
    assert line == "ground.yaml: the run has no transitory window followed by a steady one"


def test_steps_whose_first_window_is_steady_are_found(floor: ModuleType) -> None:
    # steps 0 (0, 1, 1), 1 (1, 1, 0), 2 (1, 1): step 1's transitory window is in step 0
    step = np.array([0, 0, 0, 1, 1, 1, 2, 2])
    steady = np.array([False, True, True, True, True, False, True, True])
    windows = floor.Windows(step, steady, steady, np.zeros((8, 2)), np.zeros((8, 3)))
    assert floor.steady_from_the_start(windows).tolist() == [
        False, False, False, True, False, False, True, False]


def test_the_scatter_of_one_window_comes_from_pairs_at_the_same_wheel_speeds(
    floor: ModuleType,
) -> None:
    # step 0: two windows at the same wheels; step 1: its wheels change between its windows;
    # step 2: one usable window only; step 3: two windows at the same wheels again
    step = np.array([0, 0, 1, 1, 2, 2, 3, 3])
    usable = np.array([True, True, True, True, True, False, True, True])
    wheels = np.array([[2.0, 2.0], [2.02, 2.0], [1.0, 1.0], [1.5, 1.0], [3.0, 3.0],
                       [3.0, 3.0], [-1.0, 1.0], [-1.0, 1.0]])  # fmt: skip
    reference = np.array([[0.6, 0.0, 0.0], [0.7, 0.0, 0.0], [0.3, 0.0, 0.0], [0.9, 0.0, 0.5],
                          [0.9, 0.0, 0.0], [5.0, 5.0, 5.0], [0.0, 0.1, 0.6],
                          [0.0, -0.1, 0.4]])  # fmt: skip
    windows = floor.Windows(step, np.ones(8, dtype=bool), usable, wheels, reference)
    assert floor.same_step_pairs(windows).tolist() == [
        False, True, False, False, False, False, False, True]
    pairs, scatter = floor.within_step_scatter(windows)
    differences = np.array([[0.1, 0.0, 0.0], [0.0, -0.2, -0.2]])
    assert pairs == 2
    assert np.allclose(scatter, np.sqrt(np.mean(differences**2, axis=0) / 2.0))


def test_without_scores_each_predictor_outside_the_mask(floor: ModuleType) -> None:
    multiplier = np.array([[3.0, 0.0, 4.0], [1.0, 2.0, 1.0], [-1.0, -2.0, 1.0]])
    simulator = np.array([[9.0, 9.0, 9.0], [0.5, 0.0, 2.0], [0.5, 0.0, -2.0]])
    mask = np.array([True, False, False])
    assert floor.without(mask, multiplier, None) == "multiplier 1.0000 2.0000 1.0000"
    assert floor.without(mask, multiplier, simulator) == (
        "multiplier 1.0000 2.0000 1.0000, simulator 0.5000 0.0000 2.0000")


def test_the_tool_reports_a_real_run_and_refuses_what_is_not_one(
    floor: ModuleType, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    assert floor.main([str(GRASS)]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith("grass.csv.gz: ") and "held-out steady windows" in lines[0]
    rows = {line[:30].strip(): line[30:].split() for line in lines[1:6]}
    assert set(rows) == {"multiplier (nominal radius)", *floor.FAMILIES}
    assert all(np.isfinite([float(value) for value in row]).all() for row in rows.values())
    assert lines[-4].startswith("steady from their step's first window: ")
    assert lines[-3].startswith("two steady windows of one step at the same wheel speeds: ")
    assert lines[-1].startswith("faster than their rims by 25% or more: ")
    not_a_run = tmp_path / "other.csv"
    not_a_run.write_text("a,b\n1,2\n")
    assert floor.main([str(not_a_run)]) == 2
    assert floor.main([str(tmp_path / "missing.csv")]) == 2
    assert floor.main([str(GRASS), "--kept", str(tmp_path)]) == 2  # no run_measured bag in it
    bad = tmp_path / "bad.yaml"
    bad.write_text("/**:\n  ros__parameters:\n    mass: -1.0\n")
    assert floor.main([str(GRASS), "--play", str(bad)]) == 2
    error = capsys.readouterr().err.splitlines()
    assert len(error) == 4 and all(line.startswith("real_run_floor: ") for line in error)
    assert "is not a DRIVE-format run" in error[0] and "does not exist" in error[1]
    assert "run_measured' does not exist" in error[2]
    assert error[3].startswith(f"real_run_floor: {bad}: parameter 'mass' = -1.0")
