"""Model variants are objects: registries, the parameter choices, and laws passed in."""

from __future__ import annotations

import dataclasses
import math
import os
import random
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from skidsteer_sim.model import (
    TYRE_FORCE_LAWS,
    VEHICLE_MODELS,
    CommandProfile,
    FrictionCircleTyreLaw,
    ModelParameters,
    OperativeConstraintModel,
    PaperTyreLaw,
    PlanarRigidBody,
    model_parameters,
    simulate,
    solve_steady_states,
    vehicle_model,
)
from skidsteer_sim.parameter_spec import declared_parameters

CHOICES = {item.name: item.spec.choice_names() for item in declared_parameters(ModelParameters)}
PARAMS = ModelParameters()
HERE = Path(__file__).parent
SHIPPED_LAWS = list(TYRE_FORCE_LAWS.names())  # tests register theirs only for a block


def test_every_shipped_tyre_law_is_a_choice_of_tyre_force_law() -> None:
    assert set(SHIPPED_LAWS) == set(CHOICES["tyre_force_law"])
    assert TYRE_FORCE_LAWS.named("paper") is PaperTyreLaw
    assert TYRE_FORCE_LAWS.named("friction_circle") is FrictionCircleTyreLaw


def test_every_vehicle_model_is_a_choice_of_model() -> None:
    assert set(VEHICLE_MODELS.names()) == set(CHOICES["model"])
    assert isinstance(vehicle_model(ModelParameters(model="full")), PlanarRigidBody)
    assert isinstance(vehicle_model(ModelParameters(model="reduced")), OperativeConstraintModel)


def test_an_unknown_name_lists_the_registered_ones() -> None:
    with pytest.raises(
        KeyError, match="no tyre force law 'brush'; registered are: friction_circle, paper"
    ):
        TYRE_FORCE_LAWS.named("brush")


def test_a_name_is_registered_once() -> None:
    with pytest.raises(ValueError, match="tyre force law 'paper' is registered already"):

        class AnotherPaperLaw(PaperTyreLaw, name="paper"):
            pass


def contacts(count: int, seed: int) -> list[tuple[float, float, float]]:
    rng = random.Random(seed)
    return [(rng.uniform(-1.5, 1.5), rng.uniform(-1.0, 1.0), rng.uniform(-0.5, 0.5))
            for _ in range(count)]  # fmt: skip


@pytest.mark.parametrize("name", SHIPPED_LAWS)
def test_each_law_opposes_sliding_and_mirrors(name: str) -> None:
    law = TYRE_FORCE_LAWS.named(name).from_parameters(PARAMS)
    load = PARAMS.normal_load
    for rim, slide_x, slide_y in contacts(200, seed=3):
        fx, fy = law.force(rim, slide_x, slide_y, load)
        assert fx * slide_x + fy * slide_y <= 0.0  # dissipative: never pushes along the slide
        assert fx * slide_y - fy * slide_x == pytest.approx(0.0, abs=1e-9)  # anti-parallel
        mirrored = law.force(rim, slide_x, -slide_y, load)  # y -> -y
        assert mirrored == pytest.approx((fx, -fy), abs=1e-12)
        reversed_ = law.force(-rim, -slide_x, -slide_y, load)  # driving backwards
        assert reversed_ == pytest.approx((-fx, -fy), abs=1e-12)


@pytest.mark.parametrize("name", SHIPPED_LAWS)
def test_each_law_gradient_matches_finite_differences(name: str) -> None:
    # alpha = 1: no falling branch, so the floored slope is the exact one.
    law = TYRE_FORCE_LAWS.named(name).from_parameters(ModelParameters(sliding_ratio=1.0))
    load, step = PARAMS.normal_load, 1e-7
    for rim, slide_x, slide_y in contacts(50, seed=5):
        base = np.array(law.force(rim, slide_x, slide_y, load))
        d_x = (np.array(law.force(rim, slide_x + step, slide_y, load)) - base) / step
        d_y = (np.array(law.force(rim, slide_x, slide_y + step, load)) - base) / step
        g11, g12, g21, g22 = law.gradient(rim, slide_x, slide_y, load)
        numeric = (d_x[0], d_y[0], d_x[1], d_y[1])
        assert (g11, g12, g21, g22) == pytest.approx(numeric, rel=1e-4, abs=1e-3)


def test_friction_circle_law_never_exceeds_the_peak_friction() -> None:
    law = FrictionCircleTyreLaw.from_parameters(PARAMS)
    load = PARAMS.normal_load
    for rim, slide_x, slide_y in contacts(2000, seed=7):
        resultant = math.hypot(*law.force(rim, slide_x, slide_y, load))
        assert resultant <= PARAMS.peak_friction * load * (1 + 1e-12)


def test_paper_law_lateral_force_is_unbounded() -> None:
    law = PaperTyreLaw.from_parameters(PARAMS)
    load = PARAMS.normal_load
    fx, fy = law.force(1.0, -0.05, 0.5, load)  # little longitudinal, much lateral sliding
    assert fy / fx == pytest.approx(0.5 / -0.05)  # P = F tan(theta): ten times F
    assert math.hypot(fx, fy) > PARAMS.peak_friction * load


@pytest.mark.process
def test_a_new_law_is_one_class_compiled_with_the_rest(tmp_path: Path) -> None:
    """test/viscous_law.py writes a law of its own and drives every part of the model with it.

    In a process of its own, with a cache of its own: the package's compiled functions'
    cache then never names a type other processes cannot import.
    """
    environment = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))
    done = subprocess.run([sys.executable, str(HERE / "viscous_law.py")], capture_output=True,
                          text=True, env=environment, timeout=600, check=False)  # fmt: skip
    assert done.returncode == 0, done.stdout + done.stderr
    assert done.stdout.strip().endswith("every check passed")


def test_reduced_model_spin_drift_is_of_order_s_and_the_full_model_has_none() -> None:
    """docs/model.md §6: the fixed S demands m S r^2 along x, which only a drift vx supplies."""
    spin = CommandProfile.constant(3.0, 50.0, -50.0)
    drifts = []
    for skid in (0.01, 0.001, 0.0001):
        params = model_parameters(model="reduced", reduced_model_skid=skid)
        drifts.append(float(simulate(spin, vehicle_model(params)).vx[-1]))
    assert drifts[0] < 0 and drifts[1] < 0 and drifts[2] < 0
    assert drifts[0] / drifts[1] == pytest.approx(10.0, rel=0.05)
    assert drifts[1] / drifts[2] == pytest.approx(10.0, rel=0.05)
    full = simulate(spin, vehicle_model(model_parameters(model="full")))
    assert float(full.vx[-1]) == 0.0


def test_sliding_speed_law_reads_the_slip_as_a_sliding_speed_whatever_the_rim_speed() -> None:
    # Below the peak: F = -N K s / V, by hand (N = 1, K = 6, V = 0.5: 12 N per m/s).
    params = ModelParameters(tyre_force_law="sliding_speed", sliding_reference_speed=0.5)
    law = TYRE_FORCE_LAWS.named("sliding_speed").from_parameters(params)
    for rim in (0.0, 0.3, 2.0, -4.0):
        fx, fy = law.force(rim, -0.05, 0.02, 1.0)
        assert (fx, fy) == pytest.approx((0.6, -0.24))
    # The friction circle on the same sliding divides by the rim speed instead.
    circle = FrictionCircleTyreLaw.from_parameters(params)
    assert circle.force(2.0, -0.05, 0.0, 1.0)[0] == pytest.approx(6.0 * 0.05 / 2.0)
    # Beyond the peak (0.15 * 0.5 m/s) the resultant is the curve's, at most mu_p N.
    fx, fy = law.force(1.0, -3.0, 4.0, 1.0)
    assert math.hypot(fx, fy) == pytest.approx(params.sliding_ratio * params.peak_friction)


def test_sliding_speed_law_keeps_the_mean_rim_speed_in_a_turn_where_slip_ratios_do_not() -> None:
    # Below its peak the sliding-speed law turns as diff-drive with the constant multiplier
    # 1 + k L^2 / W^2 (derived and checked for any axle count in test_axles.py).  The friction
    # circle's slip is a ratio to each rim speed: the two sides' contacts differ in a turn,
    # and the robot's speed departs from the mean rim speed.
    sliding = ModelParameters(tyre_force_law="sliding_speed", sliding_reference_speed=20.0,
                              lateral_stiffness_ratio=1.4, rotating_frame_terms=False)  # fmt: skip
    circle = dataclasses.replace(sliding, tyre_force_law="friction_circle")
    left, right = np.array([1.0]), np.array([3.0])
    mean = sliding.wheel_radius * (left[0] + right[0]) / 2
    kept = solve_steady_states(left, right, vehicle_model(sliding)).vx[0]
    lost = solve_steady_states(left, right, vehicle_model(circle)).vx[0]
    assert kept == pytest.approx(mean, rel=1e-6)
    assert abs(lost - mean) > 0.01 * mean
