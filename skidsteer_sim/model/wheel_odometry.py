"""No-slip diff-drive kinematics: cmd_vel -> wheel speeds, and encoder dead reckoning.

What a robot's own wheel-encoder odometry computes (as diff_drive_controller does), with an
effective track ``track_width * wheel_separation_multiplier``.  Beside the simulated ground
truth it shows the slip-induced drift.  No ROS here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
import numpy.typing as npt

Speeds = TypeVar("Speeds", float, npt.NDArray[np.float64])  # one robot, or many samples


def wheel_speeds_for_twist(
    linear: float, angular: float, *, wheel_radius: float, track: float
) -> tuple[float, float]:
    """(omega_left, omega_right), rad/s, for ``linear`` m/s and ``angular`` rad/s, no slip.

    ``track`` is the effective axle width (track_width * wheel_separation_multiplier).
    """
    half = 0.5 * track * angular
    return (linear - half) / wheel_radius, (linear + half) / wheel_radius


def twist_for_wheel_speeds(
    omega_left: Speeds, omega_right: Speeds, *, wheel_radius: float, track: float
) -> tuple[Speeds, Speeds]:
    """(linear, angular) that no-slip kinematics infers from the wheel speeds (or arrays)."""
    left, right = wheel_radius * omega_left, wheel_radius * omega_right
    return 0.5 * (left + right), (right - left) / track


@dataclass
class WheelOdometry:
    """Dead-reckoned pose from the wheel speeds, integrated exactly along each arc."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    linear: float = 0.0
    angular: float = 0.0

    def update(
        self,
        omega_left: float,
        omega_right: float,
        duration: float,
        *,
        wheel_radius: float,
        track: float,
    ) -> None:
        """Advance by ``duration`` s at the given wheel speeds (constant over it)."""
        self.linear, self.angular = twist_for_wheel_speeds(
            omega_left, omega_right, wheel_radius=wheel_radius, track=track
        )
        turn = self.angular * duration
        if abs(turn) > 1e-9:
            radius = self.linear / self.angular
            self.x += radius * (math.sin(self.yaw + turn) - math.sin(self.yaw))
            self.y -= radius * (math.cos(self.yaw + turn) - math.cos(self.yaw))
        else:
            self.x += self.linear * duration * math.cos(self.yaw + 0.5 * turn)
            self.y += self.linear * duration * math.sin(self.yaw + 0.5 * turn)
        self.yaw += turn

    def reset(self, x: float, y: float, yaw: float) -> None:
        """Start again at (x, y, yaw), at rest."""
        self.x, self.y, self.yaw, self.linear, self.angular = x, y, yaw, 0.0, 0.0
