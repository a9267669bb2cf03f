"""The calibration gives back the truth on the node's own runs, for every preset and variant.

The runs are the node's (``simulate`` is the node's tick, bit for bit) recorded as the node
records them (:func:`calibration_helpers.node_streams`), noise-free: the replay at the true
values must reproduce the reference to the integration tolerance, and fits started 30 % off
must come back to it.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
from calibration_helpers import node_streams

from skidsteer_sim.calibration import recording_of
from skidsteer_sim.calibration.fitting import (
    DEFAULT_GROUND,
    ODOMETRY,
    POWERTRAIN_PARAMETERS,
    GroundProblem,
    PowertrainProblem,
    bound_of,
    fit,
    window_means,
    with_values,
)
from skidsteer_sim.calibration.workflow import (
    Evidence,
    drive_support,
    evidence,
    segment_playback,
    select,
)
from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.model import CommandProfile, ModelParameters, Segment, simulate, vehicle_model
from skidsteer_sim.runtime import load_scenario

ROBOTS = Path(__file__).resolve().parent.parent / "config" / "robots"
PRESETS = sorted(path.stem for path in ROBOTS.glob("*.yaml"))
LAWS = ("friction_circle", "sliding_speed")
TICK = 0.01  # s: the node at its default 100 Hz
OFF = 1.3  # the ground's start: 30 % above the truth
GRID = ROBOTS.parent / "scenarios" / "calibration_grid.yaml"


def _profile(top: float) -> CommandProfile:
    """The calibration grid's steps, each held 1.5 s with 0.5 s at rest between.

    Straight runs, turns of several radii, pivots and spins: every ground parameter moves
    the windows.
    """
    steps = load_scenario(GRID, top_speed=top).profile.segments
    return CommandProfile(tuple(Segment(1.5 if segment.omega_left or segment.omega_right
                                        else 0.5, segment.omega_left, segment.omega_right)
                                for segment in steps))  # fmt: skip


def _truth(preset: str, law: str, powertrain: str, axles: int = 2) -> ModelParameters:
    """The preset under ``law`` and ``powertrain``.

    With more axles, its wheels' mass automatic (the preset's wheels would outweigh its yaw
    inertia at the new positions).
    """
    start = model_from_params_file(ROBOTS / f"{preset}.yaml")
    chosen = dataclasses.replace(start, tyre_force_law=law, powertrain=powertrain)
    if axles == 2:
        return chosen
    return dataclasses.replace(chosen, axle_count=axles, wheel_mass=0.0)


def _tolerance(params: ModelParameters) -> np.ndarray:
    """The node's substep tolerance on (vx, vy, yaw rate): a yaw rate counts at the lever."""
    tolerance = params.substep_tolerance
    return np.array([tolerance, tolerance, tolerance / params.contact_lever])


def _top_speed(params: ModelParameters) -> float:
    """Wheel speeds that make the wheels slide: 1.5 m/s of rim, within the drive's top speed."""
    return min(1.5 / params.wheel_radius, 0.9 * params.motor_max_speed)


def _off(params: ModelParameters, names: tuple[str, ...], factor: float) -> ModelParameters:
    """``params`` with each of ``names`` moved by ``factor``.

    The other way where the table's range ends before (a ratio bounded at 1); the sides'
    diameter ratio, which is near 1, by a fifteenth of that.
    """
    moved = {}
    for name in names:
        value, bound = getattr(params, name), bound_of(name)
        change = factor if name != "wheel_diameter_ratio" else 1 + (factor - 1) / 15
        if not bound.lower <= value * change <= bound.upper:
            change = 2.0 - change
        moved[name] = value * change
    return dataclasses.replace(params, **moved)


def _selection(truth: ModelParameters) -> Evidence:
    """The evidence of a noise-free run of ``truth``, recorded as the node records it."""
    run = simulate(_profile(_top_speed(truth)), vehicle_model(truth), tick=TICK)
    recordings = [recording_of(node_streams(run, ideal=truth.powertrain == "ideal"))]
    return evidence(select(recordings, 0.5), truth)


def _fitted_ground(truth: ModelParameters, data: Evidence) -> np.ndarray:
    """The default ground set fitted from 30 % off, the geometry first (as the tool stages it)."""
    start = _off(truth, DEFAULT_GROUND, OFF)
    geometry = GroundProblem(start, ODOMETRY, None, data.training, data.scale)
    moved = with_values(start, ODOMETRY, fit(geometry, _values(start, ODOMETRY)).values)
    problem = GroundProblem(moved, DEFAULT_GROUND, None, data.training, data.scale)
    return fit(problem, _values(moved, DEFAULT_GROUND), evaluations=200).values


def _values(params: ModelParameters, names: tuple[str, ...]) -> np.ndarray:
    return np.array([getattr(params, name) for name in names])


@pytest.mark.parametrize("powertrain", ["ideal", "motor"])
@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("preset", PRESETS)
def test_the_ground_comes_back_from_30_percent_off(preset: str, law: str, powertrain: str) -> None:
    truth = _truth(preset, law, powertrain)
    data = _selection(truth)
    gap = window_means(truth, data.everything) - data.everything.reference
    assert (np.abs(gap).max(axis=0) <= _tolerance(truth)).all()  # the replay is the node's
    assert _fitted_ground(truth, data) == pytest.approx(_values(truth, DEFAULT_GROUND), rel=5e-3)


@pytest.mark.parametrize("law", LAWS)
@pytest.mark.parametrize("preset", [name for name in PRESETS if name != "paper"])
def test_the_drive_comes_back_from_30_percent_off(preset: str, law: str) -> None:
    truth = _truth(preset, law, "motor")
    # Commands beyond the top speed, and starts the torque limit holds back.
    run = simulate(_profile(1.2 * truth.motor_max_speed), vehicle_model(truth), tick=TICK)
    recordings = [recording_of(node_streams(run, ideal=False))]
    selection = select(recordings, 0.5)
    support = drive_support(selection.recordings, selection.segments)
    playback = segment_playback(selection.recordings, support.consistent)
    problem = PowertrainProblem(truth, POWERTRAIN_PARAMETERS, playback)
    at_truth, _ = problem.residuals(_values(truth, POWERTRAIN_PARAMETERS))
    # The node's coupled tick, replayed: each segment starts afresh (the substep length the
    # node carried over from the tick before is not in the bag), so its substeps differ and
    # their errors, each within the tolerance, add up over a transient's few.
    assert np.abs(at_truth).max() <= 3 * truth.substep_tolerance
    start = _off(truth, POWERTRAIN_PARAMETERS, 0.7)  # below: limits the wheels reach
    problem = PowertrainProblem(start, POWERTRAIN_PARAMETERS, playback)
    outcome = fit(problem, _values(start, POWERTRAIN_PARAMETERS), evaluations=200)
    assert outcome.values == pytest.approx(_values(truth, POWERTRAIN_PARAMETERS), rel=1e-2)


@pytest.mark.parametrize("powertrain", ["ideal", "motor"])
def test_six_wheels_come_back_too(powertrain: str) -> None:
    truth = _truth("husky", "friction_circle", powertrain, axles=3)
    data = _selection(truth)
    gap = window_means(truth, data.everything) - data.everything.reference
    assert (np.abs(gap).max(axis=0) <= _tolerance(truth)).all()
    assert _fitted_ground(truth, data) == pytest.approx(_values(truth, DEFAULT_GROUND), rel=5e-3)
