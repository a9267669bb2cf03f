"""What the simulator reports besides the pose: slips (eq. 2), skid S (eq. 3), ICRs (eqs. 4-5)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

from skidsteer_sim.model.friction import longitudinal_slip
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.vehicle import VehicleModel, contact_speeds_x, rim_speeds


@dataclass(frozen=True, slots=True)
class Observables:
    """Slip and ICR diagnostics of one instant (body frame, SI units).

    The three ICRs share the x-coordinate ``skid`` (S, eq. 3); their y-coordinates are
    ``icr_left_y``, ``icr_right_y``, ``icr_body_y`` (y_l, y_r, y_g of eq. 5).
    """

    slip_left: float
    slip_right: float
    skid: float
    icr_left_y: float
    icr_right_y: float
    icr_body_y: float

    def values(self) -> tuple[float, float, float, float, float, float]:
        """(slip_left, slip_right, skid, icr_left_y, icr_right_y, icr_body_y)."""
        return (self.slip_left, self.slip_right, self.skid, self.icr_left_y, self.icr_right_y,
                self.icr_body_y)  # fmt: skip


def regularised_yaw_rate(yaw_rate: float, params: ModelParameters) -> float:
    """sign(r) * max(|r|, icr_yaw_rate_floor), sign(0) = +1: the divisor of eqs. 3 and 5."""
    return math.copysign(max(abs(yaw_rate), params.icr_yaw_rate_floor), yaw_rate)


def observe(
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
    params: ModelParameters,
) -> Observables:
    """Slips per side (eq. 2, clamped), S (eq. 3) and the ICR y-coordinates (eq. 5)."""
    u_left, u_right = contact_speeds_x(vx, yaw_rate, params)
    rim_left, rim_right = rim_speeds(omega_left, omega_right, params)
    divisor = regularised_yaw_rate(yaw_rate, params)
    floor = params.slip_speed_floor
    return Observables(
        slip_left=longitudinal_slip(rim_left, u_left, floor),
        slip_right=longitudinal_slip(rim_right, u_right, floor),
        skid=-vy / divisor,
        icr_left_y=(vx - rim_left) / divisor,
        icr_right_y=(vx - rim_right) / divisor,
        icr_body_y=vx / divisor,
    )


class MotionOutputs(NamedTuple):
    """The reports of one motion: slips, S, the ICRs' y (left, right, body), torques F_i r."""

    slips: tuple[float, float]
    skid: float
    icr_y: tuple[float, float, float]
    efforts: tuple[float, ...]  # per wheel, N m: what joint_states reports


def motion_outputs(
    model: VehicleModel,
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
) -> MotionOutputs:
    """:func:`observe` and each wheel's longitudinal contact force times its radius.

    A function of the motion and the model alone, so the node (for a subscriber) and the
    bag writer (for the record) derive the same numbers from the same motion.
    """
    params = model.parameters
    seen = observe(vx, vy, yaw_rate, omega_left, omega_right, params)
    forces = model.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right).longitudinal
    radii = params.side_radii
    return MotionOutputs(
        (seen.slip_left, seen.slip_right),
        seen.skid,
        (seen.icr_left_y, seen.icr_right_y, seen.icr_body_y),
        tuple(force * radii[side] for force, side in zip(forces, params.wheel_sides,
                                                         strict=True)),  # F_i r, its side's r
    )
