"""Fixed-rate stepping of the dynamics: an L-stable Rosenbrock method with adaptive substeps.

The tyre forces are stiff (time constant D/(g K), down to slip_speed_floor/(g K) at
standstill), so an explicit method would need substeps shorter than that for stability.  The
velocity block is integrated by ROS2, the two-stage Rosenbrock/W-method of Verwer et al.
(SIAM J. Sci. Comput. 20, 1999) with gamma = 1 + 1/sqrt(2): second order for any Jacobian
approximation, L-stable with the exact one.  Its embedded first-order solution gives the error
that the substep rule keeps below ``substep_tolerance``.  The pose follows on SE(2) with the
mean twist of each substep (second order; exact for constant twist).  The integrator is
given the :class:`~skidsteer_sim.model.vehicle.VehicleModel` (right-hand side and Jacobian)
and imports none.  See docs/model.md, "Integration".
"""

from __future__ import annotations

import math
from typing import NamedTuple

from skidsteer_sim.model.vehicle import Matrix3, Vector3, VehicleModel

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
_SAFETY = 0.9
_MIN_FACTOR = 0.2
_MAX_FACTOR = 4.0


class State(NamedTuple):
    """Global pose (x, y, yaw) and body-frame twist (vx, vy, yaw_rate), SI units."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    yaw_rate: float = 0.0

    def is_finite(self) -> bool:
        """True when no component is NaN or infinite."""
        return all(math.isfinite(value) for value in self)


class TickStats(NamedTuple):
    """Work done for one tick: accepted and rejected substeps; truncated = max_substeps hit."""

    substeps: int
    rejected: int
    truncated: bool


def _inverse3(matrix: Matrix3) -> Matrix3:
    """Inverse of a 3x3 matrix by its adjugate (the integrator's only linear algebra)."""
    (a, b, c), (d, e, f), (g, h, i) = matrix
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g
    scale = 1.0 / (a * co_a + b * co_b + c * co_c)
    return (
        (co_a * scale, (c * h - b * i) * scale, (b * f - c * e) * scale),
        (co_b * scale, (a * i - c * g) * scale, (c * d - a * f) * scale),
        (co_c * scale, (b * g - a * h) * scale, (a * e - b * d) * scale),
    )


def _apply(matrix: Matrix3, vector: Vector3) -> Vector3:
    (a, b, c), (d, e, f), (g, h, i) = matrix
    x, y, z = vector
    return a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z


def advance_pose(state: State, mean_twist: Vector3, duration: float) -> tuple[float, float, float]:
    """Pose after ``duration`` s at the constant body twist ``mean_twist`` (SE(2) exponential)."""
    vx, vy, yaw_rate = mean_twist
    turn = yaw_rate * duration
    if abs(turn) > 1e-4:
        along = math.sin(turn) / yaw_rate
        across = (1.0 - math.cos(turn)) / yaw_rate
    else:  # series of the two expressions above, accurate to O(turn^4)
        along = duration * (1.0 - turn * turn / 6.0)
        across = duration * turn * (0.5 - turn * turn / 24.0)
    body_dx = along * vx - across * vy
    body_dy = across * vx + along * vy
    cos_yaw, sin_yaw = math.cos(state.yaw), math.sin(state.yaw)
    return (
        state.x + cos_yaw * body_dx - sin_yaw * body_dy,
        state.y + sin_yaw * body_dx + cos_yaw * body_dy,
        state.yaw + turn,
    )


def rosenbrock_substep(
    state: State, wheel_speeds: tuple[float, float], duration: float, model: VehicleModel
) -> tuple[State, float]:
    """One ROS2 substep of length ``duration``; returns the new state and its error estimate.

    The error is the gap to the embedded first-order solution, as the largest contact-point
    speed error (m/s): yaw-rate errors count times the half-diagonal of the wheel rectangle.
    """
    omega_left, omega_right = wheel_speeds
    vx, vy, yaw_rate = state.vx, state.vy, state.yaw_rate
    (j11, j12, j13), (j21, j22, j23), (j31, j32, j33) = model.velocity_jacobian(
        vx, vy, yaw_rate, omega_left, omega_right
    )
    scale = GAMMA * duration
    solver = _inverse3(
        (
            (1.0 - scale * j11, -scale * j12, -scale * j13),
            (-scale * j21, 1.0 - scale * j22, -scale * j23),
            (-scale * j31, -scale * j32, 1.0 - scale * j33),
        )
    )
    k1 = _apply(solver, model.velocity_derivative(vx, vy, yaw_rate, omega_left, omega_right))
    f1 = model.velocity_derivative(
        vx + duration * k1[0],
        vy + duration * k1[1],
        yaw_rate + duration * k1[2],
        omega_left,
        omega_right,
    )
    k2 = _apply(solver, (f1[0] - 2.0 * k1[0], f1[1] - 2.0 * k1[1], f1[2] - 2.0 * k1[2]))
    new_velocity = (
        vx + duration * (1.5 * k1[0] + 0.5 * k2[0]),
        vy + duration * (1.5 * k1[1] + 0.5 * k2[1]),
        yaw_rate + duration * (1.5 * k1[2] + 0.5 * k2[2]),
    )
    params = model.parameters
    lever = 0.5 * math.hypot(params.track_width, params.wheelbase)
    half = 0.5 * duration
    error = max(
        abs(half * (k1[0] + k2[0])),
        abs(half * (k1[1] + k2[1])),
        lever * abs(half * (k1[2] + k2[2])),
    )
    mean_twist = (
        0.5 * (vx + new_velocity[0]),
        0.5 * (vy + new_velocity[1]),
        0.5 * (yaw_rate + new_velocity[2]),
    )
    pose = advance_pose(state, mean_twist, duration)
    return State(*pose, *new_velocity), error


def _next_length(length: float, proposal: float, ratio: float, finite: bool) -> float:
    """Substep length for the next attempt: error ~ length^2 (embedded order 1), bounded growth."""
    if not finite:
        return _MIN_FACTOR * length
    optimum = _SAFETY * length / math.sqrt(ratio) if ratio > 0.0 else math.inf
    ceiling = _MAX_FACTOR * (max(length, proposal) if ratio <= 1.0 else length)
    return min(ceiling, max(_MIN_FACTOR * length, optimum))


class Integrator:
    """Advances a :class:`State` of a given vehicle model by one tick at constant wheel speeds.

    Its only memory is the substep length proposed at the end of the last tick, so
    consecutive ticks in steady motion take one substep each.  Deterministic: the same
    inputs give bit-identical results.  ``fixed_substeps`` replaces the adaptive rule by
    that many equal substeps (for convergence studies).
    """

    def __init__(self, *, fixed_substeps: int | None = None) -> None:
        if fixed_substeps is not None and fixed_substeps < 1:
            message = f"fixed_substeps = {fixed_substeps} is invalid: allowed is an integer >= 1"
            raise ValueError(message)
        self._fixed_substeps = fixed_substeps
        self._proposed: float | None = None

    def reset(self) -> None:
        """Forget the remembered substep length (after a jump of the state)."""
        self._proposed = None

    def step(
        self,
        state: State,
        wheel_speeds: tuple[float, float],
        duration: float,
        model: VehicleModel,
    ) -> tuple[State, TickStats]:
        """The state ``duration`` seconds later, and the work it took."""
        if self._fixed_substeps is not None:
            length = duration / self._fixed_substeps
            for _ in range(self._fixed_substeps):
                state, _error = rosenbrock_substep(state, wheel_speeds, length, model)
            return state, TickStats(self._fixed_substeps, 0, False)
        params = model.parameters
        tolerance = params.substep_tolerance
        remaining = duration
        proposal = duration if self._proposed is None else self._proposed
        accepted = rejected = 0
        truncated = False
        while remaining > 0.0:
            length = min(proposal, remaining)
            if remaining - length <= 1e-9 * duration:
                length = remaining
            last_attempt = accepted + rejected + 1 >= params.max_substeps
            if last_attempt:
                length, truncated = remaining, True
            candidate, error = rosenbrock_substep(state, wheel_speeds, length, model)
            ratio = error / tolerance
            finite = candidate.is_finite()
            if (ratio <= 1.0 and finite) or last_attempt:
                state, remaining, accepted = candidate, remaining - length, accepted + 1
            else:
                rejected += 1
            if not last_attempt:
                proposal = _next_length(length, proposal, ratio, finite)
        self._proposed = min(proposal, duration)
        return state, TickStats(accepted, rejected, truncated)
