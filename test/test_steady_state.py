"""Steady-state solver against closed forms of the linear-friction model and the simulation."""

from __future__ import annotations

import math

import pytest

from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    rpm,
    simulate,
    solve_steady_state,
    vehicle_model,
)


def quasi_static_slip(rim_left: float, rim_right: float, params: ModelParameters) -> float:
    """lambda_r = -lambda_l of the linear law without inertia (docs/model.md, "Steady state")."""
    a, b = rim_left, rim_right
    width, base = params.track_width, params.wheelbase
    return (b - a) / ((a + b) + 4 * a * b * width**2 / (base**2 * (a + b)))


def test_steady_state_is_a_root_of_the_dynamics() -> None:
    params = ModelParameters()
    steady = solve_steady_state(rpm(60), rpm(120), vehicle_model(params))
    rates = vehicle_model(params).velocity_derivative(
        steady.vx, steady.vy, steady.yaw_rate, rpm(60), rpm(120)
    )
    assert max(abs(rate) for rate in rates) < 1e-9


def test_paper_turn_matches_quasi_static_closed_form() -> None:
    params = ModelParameters(friction_stiffness=50.0, tyre_force_law="paper")  # stiff
    steady = solve_steady_state(rpm(60), rpm(120), vehicle_model(params))
    expected = quasi_static_slip(0.08 * rpm(60), 0.08 * rpm(120), params)
    assert expected == pytest.approx(0.10765, abs=1e-5)
    assert steady.slip_right == pytest.approx(expected, abs=1e-4)
    assert steady.slip_left == pytest.approx(-expected, abs=1e-4)


def test_skid_follows_the_centripetal_balance() -> None:
    # Fy = m vx r is carried by -2 (c_l + c_r) vy with c = N K / (r omega):
    # S = 2 vx a b / (g K (a + b)).
    for stiffness in (2.0, 6.0, 20.0):
        params = ModelParameters(friction_stiffness=stiffness, tyre_force_law="paper")
        steady = solve_steady_state(rpm(60), rpm(120), vehicle_model(params))
        a, b = 0.08 * rpm(60), 0.08 * rpm(120)
        expected = 2 * steady.vx * a * b / (params.gravity * stiffness * (a + b))
        assert steady.skid == pytest.approx(expected, rel=1e-9)
        assert 0.0 < steady.skid < params.wheelbase / 2


def test_without_rotating_frame_terms_there_is_no_skid() -> None:
    dropped = vehicle_model(ModelParameters(rotating_frame_terms=False))
    steady = solve_steady_state(rpm(60), rpm(120), dropped)
    assert steady.skid == pytest.approx(0.0, abs=1e-12)


def test_gentle_turns_need_track_multiplier_one_plus_l2_over_w2() -> None:
    params = ModelParameters(friction_stiffness=50.0)
    steady = solve_steady_state(rpm(100), rpm(101), vehicle_model(params))
    expected = 1 + params.wheelbase**2 / params.track_width**2
    assert steady.effective_track_multiplier == pytest.approx(expected, rel=1e-3)


def test_straight_motion_has_infinite_radius_and_no_multiplier() -> None:
    steady = solve_steady_state(rpm(90), rpm(90))
    assert steady.yaw_rate == 0.0 and steady.vy == 0.0
    assert math.isinf(steady.turn_radius) and math.isnan(steady.effective_track_multiplier)
    assert steady.slip_left == pytest.approx(0.0, abs=1e-12)


def test_turn_radius_is_speed_over_yaw_rate_and_signed() -> None:
    left = solve_steady_state(rpm(60), rpm(120))
    right = solve_steady_state(rpm(120), rpm(60))
    assert left.turn_radius == pytest.approx(math.hypot(left.vx, left.vy) / left.yaw_rate)
    assert right.turn_radius == pytest.approx(-left.turn_radius)
    assert (right.slip_left, right.slip_right) == pytest.approx((left.slip_right, left.slip_left))


def test_reduced_model_steady_state_keeps_its_skid() -> None:
    params = ModelParameters(model="reduced", reduced_model_skid=0.03)
    steady = solve_steady_state(rpm(60), rpm(120), vehicle_model(params))
    assert steady.skid == pytest.approx(0.03)
    assert steady.vy == pytest.approx(-0.03 * steady.yaw_rate)


def test_the_equilibrium_reached_from_rest_is_returned() -> None:
    # Two equilibria for these wheel speeds under the paper's law: inner side sliding, or
    # outer side spinning.
    left, right = 1.775, 8.225
    paper = vehicle_model(ModelParameters(tyre_force_law="paper"))
    run = simulate(CommandProfile.constant(15.0, left, right), paper)
    steady = solve_steady_state(left, right, paper)
    assert steady.yaw_rate == pytest.approx(run.yaw_rate[-1], abs=1e-6)
    assert steady.slip_right > ModelParameters().peak_slip  # the outer side spins
