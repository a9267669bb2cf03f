"""Steady motion under constant wheel speeds: the root of the velocity right-hand side.

The solver is given the :class:`~skidsteer_sim.model.vehicle.VehicleModel`; it solves for
the model's free velocities and imposes the rest through the model's constraint.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.commands import CommandProfile
from skidsteer_sim.model.observables import Observables, observe
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.trajectory import simulate
from skidsteer_sim.model.vehicle import Vector3, VehicleModel, vehicle_model

_RESIDUAL_TOLERANCE = 1e-9
SETTLE_FROM_REST = 5.0  # s simulated from rest before the root search (tyre time constants < 0.1 s)


class SteadyStateError(RuntimeError):
    """The solver found no steady motion for these wheel speeds."""


@dataclass(frozen=True, slots=True)
class SteadyState(Observables):
    """Steady motion for constant wheel speeds: its slips and ICRs, twist, radius, multiplier.

    Body frame, SI units.  ``turn_radius`` is the signed radius of the mass centre's circle
    (+ = left turn), infinite for straight motion.  ``effective_track_multiplier`` is the
    factor on the track width that no-slip diff-drive odometry needs: r (omega_r - omega_l)
    / W over the actual yaw rate; NaN where the yaw rate is zero.
    """

    vx: float
    vy: float
    yaw_rate: float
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
    omega_left: float, omega_right: float, model: VehicleModel | None = None
) -> SteadyState:
    """Solve d(vx, vy, yaw_rate)/dt = 0 (scipy.optimize.root) and derive the diagnostics.

    Beyond the peak slip the friction law can have several equilibria for the same wheel
    speeds (e.g. 1.8/8.2 rad/s: the inner side sliding, or the outer side spinning); the one
    returned is the one the robot reaches from rest: the root search starts from the state
    after :data:`SETTLE_FROM_REST` s from rest, and from the kinematic guess only if that fails.
    """
    vehicle = model if model is not None else vehicle_model()
    profile = CommandProfile.constant(SETTLE_FROM_REST, omega_left, omega_right)
    settled = simulate(profile, vehicle).final_state()
    try:
        return _solve_from(
            (settled.vx, settled.vy, settled.yaw_rate), omega_left, omega_right, vehicle
        )
    except SteadyStateError:
        vx_guess, yaw_rate_guess = kinematic_guess(omega_left, omega_right, vehicle.parameters)
        return _solve_from((vx_guess, 0.0, yaw_rate_guess), omega_left, omega_right, vehicle)


def _solve_from(
    guess: Vector3, omega_left: float, omega_right: float, model: VehicleModel
) -> SteadyState:
    # scipy.optimize takes longer to import than the node takes to start: only when solving.
    from scipy.optimize import root  # noqa: PLC0415

    free = list(model.free_velocities)

    def velocity(unknowns: npt.NDArray[np.float64]) -> Vector3:
        full = list(guess)
        for index, value in zip(free, unknowns, strict=True):
            full[index] = float(value)
        return model.constrained(full[0], full[1], full[2])

    def residual(unknowns: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        rates = model.velocity_derivative(*velocity(unknowns), omega_left, omega_right)
        return np.array([rates[index] for index in free])

    start = np.array([guess[index] for index in free])
    solution = root(residual, start, method="hybr", options={"xtol": 1e-13})
    final = np.abs(residual(solution.x)).max()
    params = model.parameters
    if not final < _RESIDUAL_TOLERANCE * max(1.0, params.gravity * params.friction_stiffness):
        message = (
            f"no steady state found for omega_left = {omega_left!r} rad/s, omega_right = "
            f"{omega_right!r} rad/s (residual {final:.3g}): {solution.message}"
        )
        raise SteadyStateError(message)
    return _describe(velocity(solution.x), (omega_left, omega_right), params)


def _describe(
    velocity: Vector3, wheel_speeds: tuple[float, float], params: ModelParameters
) -> SteadyState:
    """The steady state's slips, ICRs, radius and track multiplier."""
    vx, vy, yaw_rate = velocity
    omega_left, omega_right = wheel_speeds
    seen = observe(vx, vy, yaw_rate, omega_left, omega_right, params)
    speed = math.hypot(vx, vy)
    if abs(yaw_rate) <= 1e-12:
        turn_radius, multiplier = math.inf, math.nan
    else:
        turn_radius = speed / yaw_rate
        kinematic = params.wheel_radius * (omega_right - omega_left) / params.track_width
        multiplier = kinematic / yaw_rate
    return SteadyState(
        *seen.values(), vx=vx, vy=vy, yaw_rate=yaw_rate, turn_radius=turn_radius,
        effective_track_multiplier=multiplier,
    )  # fmt: skip
