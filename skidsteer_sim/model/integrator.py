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
from typing import TYPE_CHECKING

from skidsteer_sim.model.algebra import Matrix3, Vector3
from skidsteer_sim.model.state import State, TickStats

if TYPE_CHECKING:
    from skidsteer_sim.model.vehicle import VehicleModel

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 4.0
SHORTEST = 1e-9  # of a tick: a substep this short is accepted whatever its error estimate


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
    lever = model.parameters.contact_lever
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
    return State(*pose, *new_velocity, omega_left, omega_right), error


def driven_substep(
    state: State,
    commands: tuple[float, float],
    duration: float,
    model: VehicleModel,
) -> tuple[State, float]:
    """One ROS2 substep of the velocities and the two wheel speeds (a powertrain with state).

    The Jacobian has blocks [[A, B], [C, D]] (velocities, wheels) with D diagonal, so
    (I - gamma h J) k = b is solved by eliminating the wheels: a 3x3 Schur complement
    (docs/model.md, "Integration with a powertrain").  The error counts a wheel-speed error
    as its rim-speed error.
    """
    vx, vy, yaw_rate, left, right = (state.vx, state.vy, state.yaw_rate, state.omega_left,
                                     state.omega_right)  # fmt: skip
    velocity, omegas = (vx, vy, yaw_rate), (left, right)
    rates_v, rates_w, sides = model.driven_rates(velocity, omegas, commands)
    blocks = model.driven_jacobian(velocity, omegas, commands, sides)
    (a_rows, (b_left, b_right), (c_left, c_right), (d_left, d_right)) = blocks
    scale = GAMMA * duration
    w_left, w_right = 1.0 / (1.0 - scale * d_left), 1.0 / (1.0 - scale * d_right)
    # Written out: this runs once per substep, and loops cost more than the algebra.
    squared = scale * scale
    bl0, bl1, bl2 = b_left[0] * w_left, b_left[1] * w_left, b_left[2] * w_left
    br0, br1, br2 = b_right[0] * w_right, b_right[1] * w_right, b_right[2] * w_right
    cl0, cl1, cl2 = c_left
    cr0, cr1, cr2 = c_right
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a_rows
    solver = _inverse3(
        (
            (1.0 - scale * a00 - squared * (bl0 * cl0 + br0 * cr0),
             -scale * a01 - squared * (bl0 * cl1 + br0 * cr1),
             -scale * a02 - squared * (bl0 * cl2 + br0 * cr2)),
            (-scale * a10 - squared * (bl1 * cl0 + br1 * cr0),
             1.0 - scale * a11 - squared * (bl1 * cl1 + br1 * cr1),
             -scale * a12 - squared * (bl1 * cl2 + br1 * cr2)),
            (-scale * a20 - squared * (bl2 * cl0 + br2 * cr0),
             -scale * a21 - squared * (bl2 * cl1 + br2 * cr1),
             1.0 - scale * a22 - squared * (bl2 * cl2 + br2 * cr2)),
        )
    )  # fmt: skip

    def solve(rhs_v: Vector3, rhs_w: tuple[float, float]) -> tuple[Vector3, tuple[float, float]]:
        wl, wr = scale * rhs_w[0], scale * rhs_w[1]
        k_v = _apply(solver, (rhs_v[0] + bl0 * wl + br0 * wr, rhs_v[1] + bl1 * wl + br1 * wr,
                              rhs_v[2] + bl2 * wl + br2 * wr))  # fmt: skip
        k0, k1, k2 = k_v
        k_left = w_left * (rhs_w[0] + scale * (cl0 * k0 + cl1 * k1 + cl2 * k2))
        k_right = w_right * (rhs_w[1] + scale * (cr0 * k0 + cr1 * k1 + cr2 * k2))
        return k_v, (k_left, k_right)

    k1_v, k1_w = solve(rates_v, rates_w)
    f1_v, f1_w, _sides = model.driven_rates(
        (vx + duration * k1_v[0], vy + duration * k1_v[1], yaw_rate + duration * k1_v[2]),
        (left + duration * k1_w[0], right + duration * k1_w[1]), commands,
    )  # fmt: skip
    k2_v, k2_w = solve(
        (f1_v[0] - 2.0 * k1_v[0], f1_v[1] - 2.0 * k1_v[1], f1_v[2] - 2.0 * k1_v[2]),
        (f1_w[0] - 2.0 * k1_w[0], f1_w[1] - 2.0 * k1_w[1]),
    )
    new_vx = vx + duration * (1.5 * k1_v[0] + 0.5 * k2_v[0])
    new_vy = vy + duration * (1.5 * k1_v[1] + 0.5 * k2_v[1])
    new_rate = yaw_rate + duration * (1.5 * k1_v[2] + 0.5 * k2_v[2])
    new_left = left + duration * (1.5 * k1_w[0] + 0.5 * k2_w[0])
    new_right = right + duration * (1.5 * k1_w[1] + 0.5 * k2_w[1])
    params = model.parameters
    lever = params.contact_lever
    radius, half = params.wheel_radius, 0.5 * duration
    error = max(
        abs(half * (k1_v[0] + k2_v[0])),
        abs(half * (k1_v[1] + k2_v[1])),
        lever * abs(half * (k1_v[2] + k2_v[2])),
        radius * abs(half * (k1_w[0] + k2_w[0])),
        radius * abs(half * (k1_w[1] + k2_w[1])),
    )
    mean_twist = (0.5 * (vx + new_vx), 0.5 * (vy + new_vy), 0.5 * (yaw_rate + new_rate))
    pose = advance_pose(state, mean_twist, duration)
    return State(*pose, new_vx, new_vy, new_rate, new_left, new_right), error


def _next_length(length: float, proposal: float, ratio: float, finite: bool) -> float:
    """Substep length for the next attempt: error ~ length^2 (embedded order 1), bounded growth."""
    if not finite:
        return MIN_FACTOR * length
    optimum = SAFETY * length / math.sqrt(ratio) if ratio > 0.0 else math.inf
    ceiling = MAX_FACTOR * (max(length, proposal) if ratio <= 1.0 else length)
    return min(ceiling, max(MIN_FACTOR * length, optimum))


class Integrator:
    """Advances a :class:`State` of a given vehicle model by one tick at constant commands.

    Every substep is accepted only within ``substep_tolerance``: a tick is never truncated.
    A tick that needs more than ``max_substeps`` is reported (``TickStats.over_budget``), not
    cut short.  The only memory is the substep length proposed at the end of the last tick,
    so consecutive ticks in steady motion take one substep each.  Deterministic: the same
    inputs give bit-identical results.  ``fixed_substeps`` replaces the adaptive rule by that
    many equal substeps (for convergence studies).  The substep is the method's:
    :func:`rosenbrock_substep`, or :func:`driven_substep` for a powertrain with state.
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
        commands: tuple[float, float],
        duration: float,
        model: VehicleModel,
    ) -> tuple[State, TickStats]:
        """The state ``duration`` seconds later under the wheel commands, and the work it took."""
        # The method's substep for the model's parts: the velocities alone at the commanded
        # wheel speeds, or with the wheel speeds when the powertrain has them as states.
        substep = driven_substep if model.powertrain.state_size else rosenbrock_substep
        if self._fixed_substeps is not None:
            length = duration / self._fixed_substeps
            for _ in range(self._fixed_substeps):
                state, _error = substep(state, commands, length, model)
            return state, TickStats(self._fixed_substeps, 0, False)
        params = model.parameters
        tolerance = params.substep_tolerance
        shortest = SHORTEST * duration
        remaining = duration
        proposal = duration if self._proposed is None else self._proposed
        accepted = rejected = 0
        while remaining > 0.0:
            length = min(proposal, remaining)
            if remaining - length <= 1e-9 * duration:
                length = remaining
            candidate, error = substep(state, commands, length, model)
            ratio = error / tolerance
            finite = candidate.is_finite()
            if (ratio <= 1.0 and finite) or length <= shortest:
                state, remaining, accepted = candidate, remaining - length, accepted + 1
                if not finite:  # beyond repair by shorter substeps: the guard decides
                    break
            else:
                rejected += 1
            proposal = max(shortest, _next_length(length, proposal, ratio, finite))
        self._proposed = min(proposal, duration)
        over_budget = accepted + rejected > params.max_substeps
        return state, TickStats(accepted, rejected, over_budget)
