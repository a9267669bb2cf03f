"""Steady motion under constant wheel speeds: the root of the velocity right-hand side."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
from scipy.optimize import root

from skidsteer_sim.dynamics import velocity_derivative
from skidsteer_sim.observables import observe
from skidsteer_sim.parameters import ModelParameters
from skidsteer_sim.simulation import CommandProfile, simulate

_RESIDUAL_TOLERANCE = 1e-9
SETTLE_TIME = 5.0  # s from rest before the root search (tyre time constants are < 0.1 s)


class SteadyStateError(RuntimeError):
    """The solver found no steady motion for these wheel speeds."""


class SteadyState(NamedTuple):
    """Steady motion for constant wheel speeds (body frame, SI units).

    ``turn_radius`` is the signed radius of the mass centre's circle (+ = left turn),
    infinite for straight motion.  ``effective_track_multiplier`` is the factor on the track
    width that no-slip diff-drive odometry needs: r (omega_r - omega_l) / W over the actual
    yaw rate; NaN where the yaw rate is zero.
    """

    vx: float
    vy: float
    yaw_rate: float
    slip_left: float
    slip_right: float
    skid: float
    icr_left_y: float
    icr_right_y: float
    icr_body_y: float
    turn_radius: float
    effective_track_multiplier: float


def kinematic_guess(
    omega_left: float, omega_right: float, params: ModelParameters
) -> tuple[float, float]:
    """(vx, yaw_rate) of the linear-friction quasi-static solution with track (W^2+L^2)/W."""
    rim_left, rim_right = params.wheel_radius * omega_left, params.wheel_radius * omega_right
    effective_track = (params.track_width**2 + params.wheelbase**2) / params.track_width
    return 0.5 * (rim_left + rim_right), (rim_right - rim_left) / effective_track


def solve_steady_state(
    omega_left: float, omega_right: float, params: ModelParameters | None = None
) -> SteadyState:
    """Solve d(vx, vy, yaw_rate)/dt = 0 (scipy.optimize.root) and derive the diagnostics.

    Beyond the peak slip the friction law can have several equilibria for the same wheel
    speeds (e.g. 1.8/8.2 rad/s: the inner side sliding, or the outer side spinning); the one
    returned is the one the robot reaches from rest: the root search starts from the state
    after :data:`SETTLE_TIME` s from rest, and from the kinematic guess only if that fails.
    """
    model = params if params is not None else ModelParameters()
    profile = CommandProfile.constant(SETTLE_TIME, omega_left, omega_right)
    settled = simulate(profile, model).final_state()
    try:
        return _solve_from(settled.vx, settled.vy, settled.yaw_rate, omega_left, omega_right, model)
    except SteadyStateError:
        vx_guess, yaw_rate_guess = kinematic_guess(omega_left, omega_right, model)
        return _solve_from(vx_guess, 0.0, yaw_rate_guess, omega_left, omega_right, model)


def _solve_from(
    vx_guess: float,
    vy_guess: float,
    yaw_rate_guess: float,
    omega_left: float,
    omega_right: float,
    model: ModelParameters,
) -> SteadyState:
    reduced = model.model == "reduced"

    def residual(unknowns: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        vx, vy, yaw_rate = _velocity(unknowns, model)
        rates = velocity_derivative(vx, vy, yaw_rate, omega_left, omega_right, model)
        return np.array((rates[0], rates[2]) if reduced else rates)

    guess = [vx_guess, yaw_rate_guess] if reduced else [vx_guess, vy_guess, yaw_rate_guess]
    solution = root(residual, np.array(guess), method="hybr", options={"xtol": 1e-13})
    final = np.abs(residual(solution.x)).max()
    if not final < _RESIDUAL_TOLERANCE * max(1.0, model.gravity * model.friction_stiffness):
        message = (
            f"no steady state found for omega_left = {omega_left!r} rad/s, omega_right = "
            f"{omega_right!r} rad/s (residual {final:.3g}): {solution.message}"
        )
        raise SteadyStateError(message)
    vx, vy, yaw_rate = _velocity(solution.x, model)
    return _describe(vx, vy, yaw_rate, omega_left, omega_right, model)


def _velocity(
    unknowns: npt.NDArray[np.float64], params: ModelParameters
) -> tuple[float, float, float]:
    if params.model == "reduced":
        vx, yaw_rate = float(unknowns[0]), float(unknowns[1])
        return vx, -params.reduced_model_skid * yaw_rate, yaw_rate
    return float(unknowns[0]), float(unknowns[1]), float(unknowns[2])


def _describe(
    vx: float,
    vy: float,
    yaw_rate: float,
    omega_left: float,
    omega_right: float,
    params: ModelParameters,
) -> SteadyState:
    seen = observe(vx, vy, yaw_rate, omega_left, omega_right, params)
    speed = math.hypot(vx, vy)
    if abs(yaw_rate) <= 1e-12:
        turn_radius, multiplier = math.inf, math.nan
    else:
        turn_radius = speed / yaw_rate
        kinematic = params.wheel_radius * (omega_right - omega_left) / params.track_width
        multiplier = kinematic / yaw_rate
    return SteadyState(vx, vy, yaw_rate, *seen, turn_radius, multiplier)
