"""Skid-steer dynamics (paper eqs. 1, 10-17, 19-21, corrected): a pure function of state.

State ``(X, Y, phi, vx, vy, yaw_rate)``: global pose (REP-103, x forward, y left) and the
body-frame twist.  Inputs ``(omega_left, omega_right)``: wheel angular speeds in rad/s,
+ forward, wheels 1, 2 on the left and 3, 4 on the right (paper numbering).  The system holds
no state; :func:`state_derivative` is the solve_ivp-style right-hand side, and
:func:`velocity_derivative` / :func:`velocity_jacobian` are its velocity block, which the
integrator and the steady-state solver use.  All equations use the notation of docs/model.md.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from skidsteer_sim.friction import (
    friction_secant,
    friction_secant_slope,
    friction_slope,
    slip_denominator,
)
from skidsteer_sim.parameters import ModelParameters

Vector3 = tuple[float, float, float]
Matrix3 = tuple[Vector3, Vector3, Vector3]


class WheelForces(NamedTuple):
    """Contact forces of the four wheels in the body frame, N.

    ``longitudinal[i]`` is F_i along +x, ``lateral[i]`` is P_i along +y, for wheels 1-4.
    """

    longitudinal: tuple[float, float, float, float]
    lateral: tuple[float, float, float, float]


def contact_speeds_x(vx: float, yaw_rate: float, params: ModelParameters) -> tuple[float, float]:
    """Longitudinal contact-point speeds (u_left, u_right) of eq. 1, m/s."""
    half_track = 0.5 * params.track_width
    return vx - half_track * yaw_rate, vx + half_track * yaw_rate


def wheel_positions(params: ModelParameters) -> tuple[tuple[float, float], ...]:
    """Contact points (x_i, y_i) of wheels 1-4 in the body frame (DESIGN section 3)."""
    half_base, half_track = 0.5 * params.wheelbase, 0.5 * params.track_width
    return (
        (half_base, half_track),
        (-half_base, half_track),
        (half_base, -half_track),
        (-half_base, -half_track),
    )


def contact_coefficient(
    rim_speed: float, sliding_x: float, sliding_y: float, params: ModelParameters
) -> float:
    """C = N * (mu(kappa)/kappa) / D: force per unit sliding speed of one contact, N/(m/s).

    The force is -c times the sliding velocity (u_x - r*omega, u_y): the secant form of
    eqs. 10-13 and 15, which equals the paper's F = N mu(lambda), P = F tan(theta) wherever
    those are defined and stays finite where they are 0/0 (y_icr -> +/-W/2, yaw rate -> 0).
    For 'paper' kappa is the longitudinal sliding slip; for 'friction_circle' it is
    |sliding velocity| / D.
    """
    denominator = slip_denominator(rim_speed, params)
    if params.tyre_force_law == "paper":
        kappa = sliding_x / denominator
    else:
        kappa = math.hypot(sliding_x, sliding_y) / denominator
    return params.normal_load * friction_secant(kappa, params) / denominator


def wheel_forces(
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
    params: ModelParameters,
) -> WheelForces:
    """Longitudinal F_i (eq. 15) and lateral P_i (eqs. 10-13, corrected labels) of wheels 1-4.

    Each contact force is anti-parallel to the contact's sliding velocity
    (u_x - r*omega, u_y), for either wheel direction.
    """
    rim_left, rim_right = params.wheel_radius * omega_left, params.wheel_radius * omega_right
    u_left, u_right = contact_speeds_x(vx, yaw_rate, params)
    slide_left, slide_right = u_left - rim_left, u_right - rim_right
    half_base = 0.5 * params.wheelbase
    slide_front, slide_rear = vy + half_base * yaw_rate, vy - half_base * yaw_rate
    if params.tyre_force_law == "paper":  # c depends on the longitudinal slip only
        c1 = c2 = contact_coefficient(rim_left, slide_left, 0.0, params)
        c3 = c4 = contact_coefficient(rim_right, slide_right, 0.0, params)
    else:
        c1 = contact_coefficient(rim_left, slide_left, slide_front, params)
        c2 = contact_coefficient(rim_left, slide_left, slide_rear, params)
        c3 = contact_coefficient(rim_right, slide_right, slide_front, params)
        c4 = contact_coefficient(rim_right, slide_right, slide_rear, params)
    return WheelForces(
        (-c1 * slide_left, -c2 * slide_left, -c3 * slide_right, -c4 * slide_right),
        (-c1 * slide_front, -c2 * slide_rear, -c3 * slide_front, -c4 * slide_rear),
    )


def generalized_force(forces: WheelForces, params: ModelParameters) -> Vector3:
    """(sum F_i, sum P_i, yaw moment) about the mass centre: right-hand sides of eq. 14."""
    f1, f2, f3, f4 = forces.longitudinal
    p1, p2, p3, p4 = forces.lateral
    moment = 0.5 * params.track_width * (-f1 - f2 + f3 + f4) + 0.5 * params.wheelbase * (
        p1 - p2 + p3 - p4
    )
    return f1 + f2 + f3 + f4, p1 + p2 + p3 + p4, moment


def velocity_derivative(
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
    params: ModelParameters,
) -> Vector3:
    """d(vx, vy, yaw_rate)/dt for the configured model ('full' eq. 14 or 'reduced' eq. 21).

    Full: m (dvx/dt - vy r) = Fx, m (dvy/dt + vx r) = Fy, I dr/dt = Mz (r = yaw rate);
    the bracketed rotating-frame terms are dropped if ``rotating_frame_terms`` is false.
    Reduced: vy = -S r is imposed and the constraint force eliminated (docs/model.md).
    """
    if params.model == "reduced":
        vy = -params.reduced_model_skid * yaw_rate
    forces = wheel_forces(vx, vy, yaw_rate, omega_left, omega_right, params)
    force_x, force_y, moment = generalized_force(forces, params)
    mass = params.mass
    rotating = 1.0 if params.rotating_frame_terms else 0.0
    if params.model == "reduced":
        skid = params.reduced_model_skid
        yaw_acceleration = (moment - skid * force_y + rotating * mass * skid * vx * yaw_rate) / (
            params.yaw_inertia + mass * skid * skid
        )
        dvx = force_x / mass - rotating * skid * yaw_rate * yaw_rate
        return dvx, -skid * yaw_acceleration, yaw_acceleration
    return (
        force_x / mass + rotating * vy * yaw_rate,
        force_y / mass - rotating * vx * yaw_rate,
        moment / params.yaw_inertia,
    )


def contact_force_gradient(
    rim_speed: float, sliding_x: float, sliding_y: float, params: ModelParameters
) -> tuple[float, float, float, float]:
    """d(F, P)/d(sliding_x, sliding_y) of one contact as (g11, g12, g21, g22), N/(m/s).

    Exact but for the falling slope of mu beyond the peak, which is floored at 0
    (:func:`friction_slope`).
    """
    load = params.normal_load
    denominator = slip_denominator(rim_speed, params)
    if params.tyre_force_law == "paper":
        kappa = sliding_x / denominator
        coefficient = load * friction_secant(kappa, params) / denominator
        tangent = load * friction_slope(kappa, params) / denominator
        # c depends on sliding_x only: dc/dsx = N s'(kappa) / D^2.
        slope = load * friction_secant_slope(kappa, params) / (denominator * denominator)
        return -tangent, 0.0, -sliding_y * slope, -coefficient
    speed = math.hypot(sliding_x, sliding_y)
    kappa = speed / denominator
    coefficient = load * friction_secant(kappa, params) / denominator
    if kappa <= params.peak_slip:
        return -coefficient, 0.0, 0.0, -coefficient
    tangent = load * friction_slope(kappa, params) / denominator
    unit_x, unit_y = sliding_x / speed, sliding_y / speed
    excess = tangent - coefficient  # along the sliding direction
    return (
        -coefficient - excess * unit_x * unit_x,
        -excess * unit_x * unit_y,
        -excess * unit_x * unit_y,
        -coefficient - excess * unit_y * unit_y,
    )


def generalized_force_jacobian(
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
    params: ModelParameters,
) -> Matrix3:
    """d(Fx, Fy, Mz)/d(vx, vy, yaw_rate) = sum_i B_i^T G_i B_i, B_i = d(sliding_i)/d(v)."""
    radius = params.wheel_radius
    rims = (radius * omega_left, radius * omega_left, radius * omega_right, radius * omega_right)
    a11 = a12 = a13 = a21 = a22 = a23 = a31 = a32 = a33 = 0.0
    for rim_speed, (x_wheel, y_wheel) in zip(rims, wheel_positions(params), strict=True):
        sliding_x = vx - yaw_rate * y_wheel - rim_speed
        sliding_y = vy + yaw_rate * x_wheel
        g11, g12, g21, g22 = contact_force_gradient(rim_speed, sliding_x, sliding_y, params)
        g13, g23 = x_wheel * g12 - y_wheel * g11, x_wheel * g22 - y_wheel * g21
        a11 += g11
        a12 += g12
        a13 += g13
        a21 += g21
        a22 += g22
        a23 += g23
        a31 += x_wheel * g21 - y_wheel * g11
        a32 += x_wheel * g22 - y_wheel * g12
        a33 += x_wheel * g23 - y_wheel * g13
    return (a11, a12, a13), (a21, a22, a23), (a31, a32, a33)


def velocity_jacobian(
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
    params: ModelParameters,
) -> Matrix3:
    """d(velocity_derivative)/d(vx, vy, yaw_rate), for the integrator (docs/model.md)."""
    if params.model == "reduced":
        vy = -params.reduced_model_skid * yaw_rate
    (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = generalized_force_jacobian(
        vx, vy, yaw_rate, omega_left, omega_right, params
    )
    mass = params.mass
    rotating = 1.0 if params.rotating_frame_terms else 0.0
    if params.model == "reduced":
        skid = params.reduced_model_skid
        inertia = params.yaw_inertia + mass * skid * skid
        # vy = -S r is substituted: d/dr picks up -S d/dvy.
        row_r = (
            (m_vx - skid * fy_vx + rotating * mass * skid * yaw_rate) / inertia,
            0.0,
            (m_r - skid * m_vy - skid * (fy_r - skid * fy_vy) + rotating * mass * skid * vx)
            / inertia,
        )
        row_vx = (
            fx_vx / mass,
            0.0,
            (fx_r - skid * fx_vy) / mass - rotating * 2.0 * skid * yaw_rate,
        )
        return row_vx, (-skid * row_r[0], 0.0, -skid * row_r[2]), row_r
    inertia = params.yaw_inertia
    return (
        (fx_vx / mass, fx_vy / mass + rotating * yaw_rate, fx_r / mass + rotating * vy),
        (fy_vx / mass - rotating * yaw_rate, fy_vy / mass, fy_r / mass - rotating * vx),
        (m_vx / inertia, m_vy / inertia, m_r / inertia),
    )


def pose_derivative(yaw: float, vx: float, vy: float, yaw_rate: float) -> Vector3:
    """(dX/dt, dY/dt, dphi/dt) = (R(phi) (vx, vy), yaw_rate): the kinematics of section 2."""
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    return cos_yaw * vx - sin_yaw * vy, sin_yaw * vx + cos_yaw * vy, yaw_rate


def state_derivative(
    time: float,
    state: npt.ArrayLike,
    wheel_speeds: tuple[float, float],
    params: ModelParameters,
) -> npt.NDArray[np.float64]:
    """solve_ivp-style right-hand side f(t, x, u, params) of the whole state (time unused)."""
    del time  # autonomous
    x = np.asarray(state, dtype=float)
    vx, vy, yaw_rate = float(x[3]), float(x[4]), float(x[5])
    pose_rate = pose_derivative(float(x[2]), vx, vy, yaw_rate)
    acceleration = velocity_derivative(vx, vy, yaw_rate, wheel_speeds[0], wheel_speeds[1], params)
    return np.array(pose_rate + acceleration)


def global_acceleration(
    state: npt.ArrayLike,
    wheel_speeds: tuple[float, float],
    params: ModelParameters,
    *,
    paper_coriolis_term: bool = False,
) -> npt.NDArray[np.float64]:
    """Q'' = (X'', Y'', phi'') from eq. 17 in the inertial frame: M Q'' + c = E.

    Correct Newton-Euler has no velocity term there: c holds only the friction forces, and
    M Q'' = (R(phi) (Fx, Fy), Mz).  ``paper_coriolis_term`` adds the paper's
    c = m phi' [[0, 1, 0], [-1, 0, 0], [0, 0, 0]] Q', which makes eq. 17 the global image of
    eq. 16 *without* the rotating-frame terms (docs/model.md, correction 5).
    """
    x = np.asarray(state, dtype=float)
    yaw, vx, vy, yaw_rate = float(x[2]), float(x[3]), float(x[4]), float(x[5])
    forces = wheel_forces(vx, vy, yaw_rate, wheel_speeds[0], wheel_speeds[1], params)
    force_x, force_y, moment = generalized_force(forces, params)
    global_x, global_y, _ = pose_derivative(yaw, force_x, force_y, 0.0)
    acceleration = np.array(
        [global_x / params.mass, global_y / params.mass, moment / params.yaw_inertia]
    )
    if paper_coriolis_term:
        x_dot, y_dot, _ = pose_derivative(yaw, vx, vy, yaw_rate)
        acceleration[0] -= yaw_rate * y_dot
        acceleration[1] += yaw_rate * x_dot
    return acceleration
