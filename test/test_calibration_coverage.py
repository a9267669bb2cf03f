"""The fit's uncertainties are honest: the truth lies within 2 sigma as often as they say.

The worked example's robot and noise (docs/calibration.md: a Husky on a softer ground, white
noise on the encoders' speeds and on the reference), recorded as the node records it, over
ten seeds: the hidden ground values within two of the fit's standard deviations in at least
90 % of the (parameter, seed) pairs.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest
from calibration_helpers import node_streams
from test_calibration_recovery import GRID, ROBOTS, _values

from skidsteer_sim.calibration import recording_of
from skidsteer_sim.calibration.fitting import (
    DEFAULT_GROUND,
    ODOMETRY,
    GroundProblem,
    fit,
    with_values,
)
from skidsteer_sim.calibration.workflow import evidence, select
from skidsteer_sim.cli.params_file import model_from_params_file
from skidsteer_sim.model import simulate, vehicle_model
from skidsteer_sim.runtime import load_scenario

HIDDEN: dict[str, Any] = {"friction_stiffness": 4.0, "peak_slip": 0.2, "sliding_ratio": 0.6,
                          "motor_time_constant": 0.08}  # fmt: skip
ENCODER_NOISE = 0.05  # rad/s on each side's speed
REFERENCE_NOISE = (0.01, 0.01, 0.02)  # m/s, m/s, rad/s
SEEDS = range(10)


@pytest.mark.heavy
def test_the_truth_lies_within_two_sigma_in_nine_of_ten_pairs() -> None:
    preset = model_from_params_file(ROBOTS / "husky.yaml")
    truth = dataclasses.replace(preset, **HIDDEN)
    run = simulate(load_scenario(GRID, top_speed=6.0).profile, vehicle_model(truth), tick=0.01)
    exact = node_streams(run, ideal=False)
    inside = 0
    for seed in SEEDS:
        rng = np.random.default_rng(seed)
        speeds = exact.wheel_speeds + rng.normal(0.0, ENCODER_NOISE, exact.wheel_speeds.shape)
        twist = exact.twist + rng.normal(0.0, REFERENCE_NOISE, exact.twist.shape)
        streams = dataclasses.replace(exact, wheel_speeds=speeds, twist=twist)
        data = evidence(select([recording_of(streams)], 0.5), preset)
        geometry = GroundProblem(preset, ODOMETRY, None, data.everything, data.scale)
        moved = with_values(preset, ODOMETRY, fit(geometry, _values(preset, ODOMETRY)).values)
        problem = GroundProblem(moved, DEFAULT_GROUND, None, data.everything, data.scale)
        outcome = fit(problem, _values(moved, DEFAULT_GROUND), evaluations=200)
        gaps = np.abs(outcome.values - _values(truth, DEFAULT_GROUND))
        inside += int(np.sum(gaps <= 2.0 * outcome.uncertainties))
    assert inside >= 0.9 * len(SEEDS) * len(DEFAULT_GROUND)
