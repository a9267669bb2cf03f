"""No-slip diff-drive kinematics and encoder dead reckoning (no ROS)."""

from __future__ import annotations

import math

import pytest

from skidsteer_sim.model import WheelOdometry, twist_for_wheel_speeds, wheel_speeds_for_twist


def test_inverse_kinematics_round_trip() -> None:
    left, right = wheel_speeds_for_twist(0.5, 1.2, wheel_radius=0.08, track=0.43 * 1.4)
    assert (left, right) == pytest.approx(
        ((0.5 - 0.6 * 0.43 * 1.4) / 0.08, (0.5 + 0.6 * 0.43 * 1.4) / 0.08)
    )
    assert twist_for_wheel_speeds(
        left, right, wheel_radius=0.08, track=0.43 * 1.4
    ) == pytest.approx((0.5, 1.2))


def test_wheel_odometry_integrates_arcs_exactly() -> None:
    odometry = WheelOdometry()
    omega = 2 * math.pi / 10.0  # a full circle in 10 s
    left, right = wheel_speeds_for_twist(1.0, omega, wheel_radius=0.1, track=0.5)
    for _ in range(1000):
        odometry.update(left, right, 0.01, wheel_radius=0.1, track=0.5)
    assert (odometry.x, odometry.y) == pytest.approx((0.0, 0.0), abs=1e-9)
    assert odometry.yaw == pytest.approx(2 * math.pi)
