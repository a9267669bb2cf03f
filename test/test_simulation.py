"""Integrator and batch simulation: convergence, stability, symmetry, singular cases, energy."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from skidsteer_sim.model import (
    CommandProfile,
    Integrator,
    ModelParameters,
    Segment,
    State,
    Trajectory,
    rpm,
    simulate,
    solve_steady_state,
    vehicle_model,
)

LEFT_TURN = (rpm(60), rpm(120))
PAPER = vehicle_model(ModelParameters(tyre_force_law="paper"))  # where the paper is the subject


def all_finite(run: Trajectory) -> bool:
    series = [value for value in vars(run).values() if isinstance(value, np.ndarray)]
    return all(np.isfinite(values).all() for values in series)


def test_equal_wheel_speeds_drive_straight_without_slip() -> None:
    run = simulate(CommandProfile.constant(10.0, rpm(90), rpm(90)))
    assert np.all(run.yaw == 0.0) and np.all(run.y == 0.0)
    assert np.all(run.yaw_rate == 0.0)
    assert abs(run.slip_left[-1]) < 1e-9 and abs(run.slip_right[-1]) < 1e-9
    assert run.vx[-1] == pytest.approx(0.08 * rpm(90), rel=1e-9)


def test_swapping_sides_mirrors_the_run() -> None:
    left = simulate(CommandProfile.constant(8.0, *LEFT_TURN))
    right = simulate(CommandProfile.constant(8.0, *reversed(LEFT_TURN)))
    assert right.x == pytest.approx(left.x, abs=1e-12)
    assert right.y == pytest.approx(-left.y, abs=1e-12)
    assert right.yaw == pytest.approx(-left.yaw, abs=1e-12)
    assert right.slip_left == pytest.approx(left.slip_right, abs=1e-12)
    assert right.slip_right == pytest.approx(left.slip_left, abs=1e-12)
    assert right.skid == pytest.approx(left.skid, abs=1e-12)


def test_paper_steady_slips_for_60_120_rpm() -> None:
    run = simulate(CommandProfile.constant(20.0, *LEFT_TURN), PAPER)
    assert run.slip_left[-1] == pytest.approx(-0.107, abs=0.003)
    assert run.slip_right[-1] == pytest.approx(0.107, abs=0.003)
    assert run.yaw[-1] > 0.0  # a left turn


@pytest.mark.parametrize("stiffness", [1.0, 6.0, 50.0])
@pytest.mark.parametrize("model", ["full", "reduced"])
def test_simulation_from_rest_converges_to_steady_state(stiffness: float, model: str) -> None:
    params = ModelParameters(friction_stiffness=stiffness, model=model)
    run = simulate(CommandProfile.constant(20.0, *LEFT_TURN), vehicle_model(params))
    steady = solve_steady_state(*LEFT_TURN, vehicle_model(params))
    assert run.vx[-1] == pytest.approx(steady.vx, abs=1e-6)
    assert run.yaw_rate[-1] == pytest.approx(steady.yaw_rate, abs=1e-6)
    assert run.slip_left[-1] == pytest.approx(steady.slip_left, abs=1e-6)
    assert run.slip_right[-1] == pytest.approx(steady.slip_right, abs=1e-6)
    assert run.skid[-1] == pytest.approx(steady.skid, abs=1e-5)


def _error_with_substeps(substeps: int) -> float:
    """Largest state error after 1 s of a smooth run (linear friction throughout)."""
    params = ModelParameters(peak_slip=0.9)  # no kink of mu(lambda) on the way
    start = State(vx=0.6, vy=0.0, yaw_rate=0.3)
    profile = CommandProfile.constant(1.0, rpm(70), rpm(110))

    def final(count: int) -> State:
        run = simulate(
            profile,
            vehicle_model(params),
            tick=1.0,
            initial_state=start,
            integrator=Integrator(fixed_substeps=count),
        )
        return run.final_state()

    reference, run = final(12800), final(substeps)
    return max(abs(a - b) for a, b in zip(run, reference, strict=True))


def test_integrator_is_second_order() -> None:
    # Asymptotic regime: substeps of 2.5 ms down to 0.6 ms against tau = D/(g K) of 10-16 ms.
    errors = [_error_with_substeps(substeps) for substeps in (400, 800, 1600)]
    orders = [math.log2(coarse / fine) for coarse, fine in itertools.pairwise(errors)]
    assert all(1.8 < order < 2.2 for order in orders), orders


def test_l_stable_far_beyond_the_tyre_time_constant() -> None:
    # K = 50: tau = r omega / (g K) is 1-2 ms; one substep per 10 ms tick (h/tau up to 10),
    # where an explicit method diverges.  Linear friction: the test of L-stability proper.
    params = ModelParameters(friction_stiffness=50.0, peak_slip=0.9)
    steady = solve_steady_state(*LEFT_TURN, vehicle_model(params))
    start = State(vx=0.8 * steady.vx, yaw_rate=1.2 * steady.yaw_rate)
    run = simulate(
        CommandProfile.constant(2.0, *LEFT_TURN),
        vehicle_model(params),
        initial_state=start,
        integrator=Integrator(fixed_substeps=1),
    )
    assert all_finite(run)
    assert np.abs(run.vx).max() <= 0.08 * rpm(120)
    assert run.yaw_rate[-1] == pytest.approx(steady.yaw_rate, abs=1e-9)


def test_stable_at_largest_friction_stiffness_at_a_slow_tick() -> None:
    params = ModelParameters(friction_stiffness=50.0)
    run = simulate(CommandProfile.constant(5.0, *LEFT_TURN), vehicle_model(params), tick=0.05)
    steady = solve_steady_state(*LEFT_TURN, vehicle_model(params))
    assert all_finite(run)
    assert np.abs(run.vx).max() <= 1.01 * steady.vx
    assert run.yaw_rate[-1] == pytest.approx(steady.yaw_rate, abs=1e-6)


def test_adaptive_rule_keeps_accuracy_at_largest_stiffness() -> None:
    profile = CommandProfile.constant(3.0, *LEFT_TURN)
    params = ModelParameters(friction_stiffness=50.0)
    run = simulate(profile, vehicle_model(params)).final_state()
    tight = ModelParameters(friction_stiffness=50.0, substep_tolerance=1e-8, max_substeps=100000)
    reference = simulate(profile, vehicle_model(tight)).final_state()
    assert math.hypot(run.x - reference.x, run.y - reference.y) < 1e-4


def test_finite_through_start_stop_and_reversal() -> None:
    profile = CommandProfile(
        (
            Segment(2.0, rpm(120), rpm(120), ramp=True),
            Segment(2.0, 0.0, 0.0, ramp=True),
            Segment(1.0, 0.0, 0.0),
            Segment(0.5, rpm(-60), rpm(-60), ramp=True),
            Segment(2.0, rpm(-60), rpm(-60)),
            Segment(0.01, 0.0, 0.0),  # step to zero while reversing
            Segment(2.0, 0.0, 0.0),
        )
    )
    run = simulate(profile)
    assert all_finite(run)
    assert run.vx.max() == pytest.approx(0.08 * rpm(120), rel=0.01)
    assert run.vx.min() == pytest.approx(-0.08 * rpm(60), rel=0.01)
    assert abs(run.vx[-1]) < 1e-3
    assert set(np.unique(np.sign(run.slip_left))) <= {-1.0, 0.0, 1.0}


def test_finite_in_a_pivot_about_a_stopped_side() -> None:
    # The paper's lateral law (P = F tan theta, unbounded) lets the stopped side pin the
    # robot: it barely turns (docs/model.md).  Finite and a slow left turn all the same.
    run = simulate(CommandProfile.constant(10.0, 0.0, rpm(120)), PAPER)
    assert all_finite(run)
    assert 0.0 < run.yaw[-1] < 1.0
    assert run.slip_left[-1] < 0.0  # the stopped side is dragged: braking


def test_friction_circle_pivots_about_a_stopped_side() -> None:
    params = ModelParameters(tyre_force_law="friction_circle")
    run = simulate(CommandProfile.constant(10.0, 0.0, rpm(120)), vehicle_model(params))
    steady = solve_steady_state(0.0, rpm(120), vehicle_model(params))
    assert all_finite(run)
    assert run.yaw_rate[-1] == pytest.approx(steady.yaw_rate, abs=1e-6)
    assert run.slip_left[-1] == -1.0  # the stopped side slides


def test_friction_circle_bounds_the_resultant_force() -> None:
    params = ModelParameters(tyre_force_law="friction_circle")
    run = simulate(CommandProfile.constant(3.0, 0.0, rpm(120)), vehicle_model(params))
    resultant = np.hypot(run.longitudinal_force, run.lateral_force)
    assert resultant.max() <= params.peak_friction * params.normal_load * (1 + 1e-12)


def test_spin_in_place_has_no_forward_speed() -> None:
    run = simulate(CommandProfile.constant(5.0, rpm(-60), rpm(60)))
    assert all_finite(run)
    assert abs(run.vx[-1]) < 1e-9 and abs(run.x[-1]) < 1e-6
    assert run.yaw_rate[-1] > 0.0


def test_stopped_wheels_bring_robot_to_rest_without_gaining_energy() -> None:
    params = ModelParameters()
    moving = State(vx=0.8, vy=-0.05, yaw_rate=1.2)
    run = simulate(
        CommandProfile.constant(5.0, 0.0, 0.0), vehicle_model(params), initial_state=moving
    )
    energy = (
        0.5 * params.mass * (run.vx**2 + run.vy**2) + 0.5 * params.yaw_inertia * run.yaw_rate**2
    )
    assert np.all(np.diff(energy) <= 1e-12 * energy[0])
    assert energy[-1] < 1e-10 * energy[0]


def test_reduced_model_satisfies_operative_constraint_along_a_run() -> None:
    params = ModelParameters(model="reduced", reduced_model_skid=0.05)
    run = simulate(CommandProfile.constant(5.0, *LEFT_TURN), vehicle_model(params))
    assert np.abs(run.vy + 0.05 * run.yaw_rate).max() < 1e-12
    assert run.skid[-1] == pytest.approx(0.05, rel=1e-9)


def test_ramp_segments_interpolate() -> None:
    profile = CommandProfile((Segment(1.0, 2.0, 4.0), Segment(2.0, 4.0, 0.0, ramp=True)))
    assert profile.wheel_speeds_at(0.5) == (2.0, 4.0)
    assert profile.wheel_speeds_at(2.0) == pytest.approx((3.0, 2.0))
    assert profile.wheel_speeds_at(10.0) == (4.0, 0.0)
    assert profile.duration == 3.0


@pytest.mark.parametrize("duration", [0.0, -1.0, math.nan])
def test_invalid_segment_is_refused(duration: float) -> None:
    with pytest.raises(ValueError, match="duration"):
        Segment(duration, 1.0, 1.0)
