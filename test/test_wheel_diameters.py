"""Unequal wheel diameters (UMBmark's type A error): wheel_diameter_ratio against invariants."""

from __future__ import annotations

import dataclasses

import pytest

from skidsteer_sim.model import (
    CommandProfile,
    ModelParameters,
    MotorPowertrain,
    Segment,
    simulate,
    solve_steady_state,
    vehicle_model,
)
from skidsteer_sim.model.steady_state import kinematic_guess

UNEQUAL = ModelParameters(wheel_diameter_ratio=1.04)


def _profile(segments: list[tuple[float, float, float]]) -> CommandProfile:
    return CommandProfile(tuple(Segment(*segment) for segment in segments))


def test_the_sides_radii_keep_their_mean_and_have_the_ratio() -> None:
    left, right = UNEQUAL.side_radii
    assert (left + right) / 2 == pytest.approx(UNEQUAL.wheel_radius, rel=1e-15)
    assert right / left == pytest.approx(1.04, rel=1e-15)
    assert ModelParameters().side_radii == (0.08, 0.08)  # exactly the radius: old runs stay


def test_unequal_diameters_are_equal_ones_fed_the_same_rim_speeds() -> None:
    # With the ideal powertrain only the rim speeds r_side * omega reach the ground, so a robot
    # whose right wheels are 4 % larger moves as an even robot whose right wheels turn faster.
    left, right = UNEQUAL.side_radii
    radius = UNEQUAL.wheel_radius
    commands = [(1.0, 4.0, 6.0), (1.0, -5.0, 5.0), (1.0, 7.0, 7.0)]
    unequal = simulate(_profile(commands), vehicle_model(UNEQUAL))
    scaled = [(time, a * left / radius, b * right / radius) for time, a, b in commands]
    even = simulate(_profile(scaled), vehicle_model(ModelParameters()))
    for name in ("x", "y", "yaw", "vx", "vy", "yaw_rate", "slip_left", "slip_right"):
        got, want = getattr(unequal, name), getattr(even, name)
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12), name


def test_unequal_diameters_mirror_with_the_sides() -> None:
    mirrored = dataclasses.replace(UNEQUAL, wheel_diameter_ratio=1 / 1.04)
    turn = solve_steady_state(3.0, 9.0, vehicle_model(UNEQUAL))
    image = solve_steady_state(9.0, 3.0, vehicle_model(mirrored))
    assert (image.vx, image.vy, image.yaw_rate) == pytest.approx(
        (turn.vx, -turn.vy, -turn.yaw_rate), rel=1e-8, abs=1e-10
    )


def test_equal_wheel_speeds_drift_towards_the_smaller_wheels() -> None:
    # A gentle turn of the linear-friction law: yaw rate (r_R - r_L) omega / ((W^2 + L^2) / W)
    # (docs/model.md, "Steady state"), here 2 r (E - 1) / (1 + E) * omega * W / (W^2 + L^2).
    params = dataclasses.replace(UNEQUAL, tyre_force_law="paper", friction_stiffness=50.0)
    steady = solve_steady_state(5.0, 5.0, vehicle_model(params))
    width, base, radius = params.track_width, params.wheelbase, params.wheel_radius
    expected = 2 * radius * 0.04 / 2.04 * 5.0 * width / (width**2 + base**2)
    assert kinematic_guess(5.0, 5.0, params)[1] == pytest.approx(expected, rel=1e-12)
    assert steady.yaw_rate > 0.0  # the larger right wheels push the robot to the left
    assert steady.yaw_rate == pytest.approx(expected, rel=0.03)
    assert steady.vx == pytest.approx(radius * 5.0, rel=0.01)


def test_a_sides_ground_load_acts_on_its_motor_at_its_own_radius() -> None:
    motor = MotorPowertrain(time_constant=0.1, max_torque=5.0, max_speed=8.0, inertia=0.2,
                            side_radii=(0.1, 0.2))  # fmt: skip
    # At the commanded speed the drive feeds the load r_side F forward: 30 N is 3 N m on the
    # left, held; on the right 6 N m, past the 5 N m limit, so that wheel slows at (5 - 6) / J.
    rates = motor.wheel_rates((3.0, 3.0), (3.0, 3.0), (30.0, 30.0))
    assert rates == pytest.approx((0.0, (5.0 - 0.2 * 30.0) / 0.2))
    assert motor.torque(1, 3.0, 3.0, 30.0) == (5.0, True)  # 0.2 * 30 N is past 5 N m
    assert motor.torque(0, 3.0, 3.0, 30.0) == pytest.approx((3.0, False))
