"""What the simulator reports besides the pose: slips (eq. 2), skid S (eq. 3), ICRs (eqs. 4-5)."""

from __future__ import annotations

import math
from typing import NamedTuple

from skidsteer_sim.dynamics import contact_speeds_x
from skidsteer_sim.friction import longitudinal_slip
from skidsteer_sim.parameters import ModelParameters


class Observables(NamedTuple):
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
    rim_left = params.wheel_radius * omega_left
    rim_right = params.wheel_radius * omega_right
    divisor = regularised_yaw_rate(yaw_rate, params)
    return Observables(
        slip_left=longitudinal_slip(rim_left, u_left, params),
        slip_right=longitudinal_slip(rim_right, u_right, params),
        skid=-vy / divisor,
        icr_left_y=(vx - rim_left) / divisor,
        icr_right_y=(vx - rim_right) / divisor,
        icr_body_y=vx / divisor,
    )
