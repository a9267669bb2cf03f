"""Fixed-rate stepping of the dynamics: an L-stable Rosenbrock method with adaptive substeps.

The tyre forces are stiff (time constant D/(g K), down to slip_speed_floor/(g K) at
standstill), so an explicit method would need substeps shorter than that for stability.  The
velocity block is integrated by ROS2, the two-stage Rosenbrock/W-method of Verwer et al.
(SIAM J. Sci. Comput. 20, 1999) with gamma = 1 + 1/sqrt(2): second order for any Jacobian
approximation, L-stable with the exact one.  Its embedded first-order solution gives the error
that the substep rule keeps below ``substep_tolerance``.  The pose follows on SE(2) with the
mean twist of each substep (second order; exact for constant twist).  See docs/model.md,
"Integration".

The method, the substep rule and a whole tick are compiled functions of the vehicle's kernel
(:class:`~skidsteer_sim.model.vehicle.VehicleKernel`); :class:`Integrator` is what the node,
:func:`~skidsteer_sim.model.simulate` and the calibration's replay call.  The one memory is
the substep length proposed at the end of the last tick.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from numba.extending import overload

from skidsteer_sim.model.algebra import Matrix3, Vector3, WheelPair
from skidsteer_sim.model.compiled import JIT_OPTIONS, compiled
from skidsteer_sim.model.state import State, TickStats
from skidsteer_sim.model.vehicle import (
    VehicleKernel,
    driven_jacobian,
    driven_rates,
    velocity_derivative,
    velocity_jacobian,
)

if TYPE_CHECKING:
    from skidsteer_sim.model.vehicle import VehicleModel

FloatArray = npt.NDArray[np.float64]
StateTuple = tuple[float, float, float, float, float, float, float, float]
GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
SAFETY = 0.9
MIN_FACTOR = 0.2
MAX_FACTOR = 4.0
SHORTEST = 1e-9  # of a tick: a substep this short is accepted whatever its error estimate
_NONE = np.empty(0)  # no substep lengths kept


@compiled
def inverse3(matrix: Matrix3) -> Matrix3:
    """Inverse of a 3x3 matrix by its adjugate (the integrator's only linear algebra)."""
    (a, b, c), (d, e, f), (g, h, i) = matrix
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g
    scale = 1.0 / (a * co_a + b * co_b + c * co_c)
    return (
        (co_a * scale, (c * h - b * i) * scale, (b * f - c * e) * scale),
        (co_b * scale, (a * i - c * g) * scale, (c * d - a * f) * scale),
        (co_c * scale, (b * g - a * h) * scale, (a * e - b * d) * scale),
    )


@compiled
def apply3(matrix: Matrix3, vector: Vector3) -> Vector3:
    """Matrix @ vector."""
    (a, b, c), (d, e, f), (g, h, i) = matrix
    x, y, z = vector
    return a * x + b * y + c * z, d * x + e * y + f * z, g * x + h * y + i * z


@compiled
def advance_pose(pose: Vector3, mean_twist: Vector3, duration: float) -> Vector3:
    """Pose (x, y, yaw) after ``duration`` s at the constant body twist (SE(2) exponential)."""
    vx, vy, yaw_rate = mean_twist
    x, y, yaw = pose
    turn = yaw_rate * duration
    if abs(turn) > 1e-4:
        along = math.sin(turn) / yaw_rate
        across = (1.0 - math.cos(turn)) / yaw_rate
    else:  # series of the two expressions above, accurate to O(turn^4)
        along = duration * (1.0 - turn * turn / 6.0)
        across = duration * turn * (0.5 - turn * turn / 24.0)
    body_dx = along * vx - across * vy
    body_dy = across * vx + along * vy
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    return (
        x + cos_yaw * body_dx - sin_yaw * body_dy,
        y + sin_yaw * body_dx + cos_yaw * body_dy,
        yaw + turn,
    )


@compiled
def w_matrix(jacobian: Matrix3, scale: float) -> Matrix3:
    """I - scale J: the matrix of the method's linear stages."""
    (j11, j12, j13), (j21, j22, j23), (j31, j32, j33) = jacobian
    return (
        (1.0 - scale * j11, -scale * j12, -scale * j13),
        (-scale * j21, 1.0 - scale * j22, -scale * j23),
        (-scale * j31, -scale * j32, 1.0 - scale * j33),
    )


@compiled
def velocity_substep(
    vehicle: VehicleKernel, state: StateTuple, wheels: WheelPair, duration: float
) -> tuple[StateTuple, float, WheelPair]:
    """One ROS2 substep of the velocities at held wheel speeds: state, error, wheel turns.

    The error is the gap to the embedded first-order solution, as the largest contact-point
    speed error (m/s): yaw-rate errors count times the half-diagonal of the wheel rectangle.
    The wheels turn at their held speeds.
    """
    x, y, yaw, vx, vy, yaw_rate = state[0], state[1], state[2], state[3], state[4], state[5]
    jacobian = velocity_jacobian(vehicle, (vx, vy, yaw_rate), wheels)
    solver = inverse3(w_matrix(jacobian, GAMMA * duration))
    k1 = apply3(solver, velocity_derivative(vehicle, (vx, vy, yaw_rate), wheels))
    f1 = velocity_derivative(vehicle, (vx + duration * k1[0], vy + duration * k1[1],
                                       yaw_rate + duration * k1[2]), wheels)  # fmt: skip
    k2 = apply3(solver, (f1[0] - 2.0 * k1[0], f1[1] - 2.0 * k1[1], f1[2] - 2.0 * k1[2]))
    new_vx = vx + duration * (1.5 * k1[0] + 0.5 * k2[0])
    new_vy = vy + duration * (1.5 * k1[1] + 0.5 * k2[1])
    new_rate = yaw_rate + duration * (1.5 * k1[2] + 0.5 * k2[2])
    half = 0.5 * duration
    error = max(abs(half * (k1[0] + k2[0])), abs(half * (k1[1] + k2[1])),
                vehicle.lever * abs(half * (k1[2] + k2[2])))  # fmt: skip
    mean = (0.5 * (vx + new_vx), 0.5 * (vy + new_vy), 0.5 * (yaw_rate + new_rate))
    pose = advance_pose((x, y, yaw), mean, duration)
    turns = (duration * wheels[0], duration * wheels[1])
    return (pose[0], pose[1], pose[2], new_vx, new_vy, new_rate, wheels[0], wheels[1]), error, turns


@compiled
def driven_substep(
    vehicle: VehicleKernel, state: StateTuple, commands: WheelPair, duration: float
) -> tuple[StateTuple, float, WheelPair]:
    """One ROS2 substep of the velocities and the two wheel speeds (a powertrain with state).

    The Jacobian has blocks [[A, B], [C, D]] (velocities, wheels) with D diagonal, so
    (I - gamma h J) k = b is solved by eliminating the wheels: a 3x3 Schur complement
    (docs/model.md, "Integration with a powertrain").  The error counts a wheel-speed error
    as its rim-speed error; the wheels' turns are the trapezoid of their speeds.
    """
    x, y, yaw, vx, vy, yaw_rate, left, right = state
    velocity, omegas = (vx, vy, yaw_rate), (left, right)
    rates_v, rates_w, sides = driven_rates(vehicle, velocity, omegas, commands)
    a_rows, (b_left, b_right), (c_left, c_right), (d_left, d_right) = driven_jacobian(
        vehicle, velocity, omegas, commands, sides)  # fmt: skip
    scale = GAMMA * duration
    w_left, w_right = 1.0 / (1.0 - scale * d_left), 1.0 / (1.0 - scale * d_right)
    squared = scale * scale
    bl0, bl1, bl2 = b_left[0] * w_left, b_left[1] * w_left, b_left[2] * w_left
    br0, br1, br2 = b_right[0] * w_right, b_right[1] * w_right, b_right[2] * w_right
    cl0, cl1, cl2 = c_left
    cr0, cr1, cr2 = c_right
    (a00, a01, a02), (a10, a11, a12), (a20, a21, a22) = a_rows
    solver = inverse3(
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

    # The stage solve (written out: a nested function costs more than the algebra).
    wl, wr = scale * rates_w[0], scale * rates_w[1]
    k1_v = apply3(solver, (rates_v[0] + bl0 * wl + br0 * wr, rates_v[1] + bl1 * wl + br1 * wr,
                           rates_v[2] + bl2 * wl + br2 * wr))  # fmt: skip
    k1_l = w_left * (rates_w[0] + scale * (cl0 * k1_v[0] + cl1 * k1_v[1] + cl2 * k1_v[2]))
    k1_r = w_right * (rates_w[1] + scale * (cr0 * k1_v[0] + cr1 * k1_v[1] + cr2 * k1_v[2]))
    f1_v, f1_w, _sides = driven_rates(
        vehicle, (vx + duration * k1_v[0], vy + duration * k1_v[1], yaw_rate + duration * k1_v[2]),
        (left + duration * k1_l, right + duration * k1_r), commands,
    )  # fmt: skip
    rhs_v = (f1_v[0] - 2.0 * k1_v[0], f1_v[1] - 2.0 * k1_v[1], f1_v[2] - 2.0 * k1_v[2])
    rhs_l, rhs_r = f1_w[0] - 2.0 * k1_l, f1_w[1] - 2.0 * k1_r
    wl, wr = scale * rhs_l, scale * rhs_r
    k2_v = apply3(solver, (rhs_v[0] + bl0 * wl + br0 * wr, rhs_v[1] + bl1 * wl + br1 * wr,
                           rhs_v[2] + bl2 * wl + br2 * wr))  # fmt: skip
    k2_l = w_left * (rhs_l + scale * (cl0 * k2_v[0] + cl1 * k2_v[1] + cl2 * k2_v[2]))
    k2_r = w_right * (rhs_r + scale * (cr0 * k2_v[0] + cr1 * k2_v[1] + cr2 * k2_v[2]))
    new_vx = vx + duration * (1.5 * k1_v[0] + 0.5 * k2_v[0])
    new_vy = vy + duration * (1.5 * k1_v[1] + 0.5 * k2_v[1])
    new_rate = yaw_rate + duration * (1.5 * k1_v[2] + 0.5 * k2_v[2])
    new_left = left + duration * (1.5 * k1_l + 0.5 * k2_l)
    new_right = right + duration * (1.5 * k1_r + 0.5 * k2_r)
    radius, half = vehicle.wheel_radius, 0.5 * duration
    error = max(
        abs(half * (k1_v[0] + k2_v[0])),
        abs(half * (k1_v[1] + k2_v[1])),
        vehicle.lever * abs(half * (k1_v[2] + k2_v[2])),
        radius * abs(half * (k1_l + k2_l)),
        radius * abs(half * (k1_r + k2_r)),
    )
    mean = (0.5 * (vx + new_vx), 0.5 * (vy + new_vy), 0.5 * (yaw_rate + new_rate))
    pose = advance_pose((x, y, yaw), mean, duration)
    turns = (duration * 0.5 * (left + new_left), duration * 0.5 * (right + new_right))
    return (pose[0], pose[1], pose[2], new_vx, new_vy, new_rate, new_left, new_right), error, turns


def substep(
    vehicle: VehicleKernel, state: StateTuple, commands: WheelPair, duration: float
) -> tuple[StateTuple, float, WheelPair]:
    """The method's substep for the vehicle's parts.

    The velocities alone at the commanded wheel speeds, or with the wheel speeds when the
    powertrain has them as states (its kernel's ``wheel_states()``): chosen by the kernel's
    type, so that compiled code compiles only the one it takes.
    """
    chosen = driven_substep if type(vehicle.drive).wheel_states() else velocity_substep
    return chosen(vehicle, state, commands, duration)


@overload(substep, jit_options=JIT_OPTIONS)
def _typed_substep(
    vehicle: Any, state: Any, commands: Any, duration: Any
) -> Callable[..., tuple[StateTuple, float, WheelPair]]:
    drive = vehicle.types[vehicle.fields.index("drive")].instance_class
    chosen = driven_substep if drive.wheel_states() else velocity_substep

    def call(vehicle: Any, state: Any, commands: Any, duration: Any) -> Any:
        return chosen(vehicle, state, commands, duration)

    return call


@compiled
def next_length(length: float, proposal: float, ratio: float, finite: bool) -> float:
    """Substep length for the next attempt: error ~ length^2 (embedded order 1), bounded growth."""
    if not finite:
        return MIN_FACTOR * length
    optimum = SAFETY * length / math.sqrt(ratio) if ratio > 0.0 else math.inf
    ceiling = MAX_FACTOR * (max(length, proposal) if ratio <= 1.0 else length)
    return min(ceiling, max(MIN_FACTOR * length, optimum))


@compiled
def is_finite(state: StateTuple) -> bool:
    """No component is NaN or infinite."""
    return (math.isfinite(state[0]) and math.isfinite(state[1]) and math.isfinite(state[2])
            and math.isfinite(state[3]) and math.isfinite(state[4]) and math.isfinite(state[5])
            and math.isfinite(state[6]) and math.isfinite(state[7]))  # fmt: skip


@compiled
def tick(
    vehicle: VehicleKernel, state: StateTuple, commands: WheelPair, duration: float,
    proposal: float, taken: FloatArray,
) -> tuple[StateTuple, int, int, float, WheelPair]:  # fmt: skip
    """``duration`` s under held commands, every substep within the vehicle's tolerance.

    A tick is never truncated: a substep is shortened until its error is within the
    tolerance, or accepted once it is SHORTEST of the tick (the guard then judges a
    non-finite state).  ``proposal``: the substep length the last tick proposed (NaN: the
    whole tick).  The accepted substeps' lengths are written to ``taken`` as far as it has
    room (an empty array: none).  Returns the state, the accepted and rejected substeps, the
    length proposed for the next tick, and the angle each side's wheels turned.
    """
    shortest = SHORTEST * duration
    remaining = duration
    proposed = duration if math.isnan(proposal) else proposal
    accepted = rejected = 0
    turned_left = turned_right = 0.0
    while remaining > 0.0:
        length = min(proposed, remaining)
        if remaining - length <= 1e-9 * duration:
            length = remaining
        candidate, error, turns = substep(vehicle, state, commands, length)
        ratio = error / vehicle.tolerance
        finite = is_finite(candidate)
        if (ratio <= 1.0 and finite) or length <= shortest:
            if accepted < len(taken):
                taken[accepted] = length
            state, remaining, accepted = candidate, remaining - length, accepted + 1
            turned_left, turned_right = turned_left + turns[0], turned_right + turns[1]
            if not finite:  # beyond repair by shorter substeps: the guard decides
                break
        else:
            rejected += 1
        proposed = max(shortest, next_length(length, proposed, ratio, finite))
    return state, accepted, rejected, min(proposed, duration), (turned_left, turned_right)


@compiled
def fixed_tick(
    vehicle: VehicleKernel, state: StateTuple, commands: WheelPair, duration: float, count: int
) -> tuple[StateTuple, WheelPair]:
    """``count`` equal substeps of the tick, whatever their errors (convergence studies)."""
    length = duration / count
    turned_left = turned_right = 0.0
    for _ in range(count):
        state, _error, turns = substep(vehicle, state, commands, length)
        turned_left, turned_right = turned_left + turns[0], turned_right + turns[1]
    return state, (turned_left, turned_right)


def _tuple(state: State) -> StateTuple:
    """The state as the compiled functions take it: floats (one compiled signature)."""
    x, y, yaw, vx, vy, yaw_rate, left, right = (float(value) for value in state)
    return x, y, yaw, vx, vy, yaw_rate, left, right


def _pair(values: tuple[float, float]) -> tuple[float, float]:
    return float(values[0]), float(values[1])


def rosenbrock_substep(
    state: State, wheel_speeds: tuple[float, float], duration: float, model: VehicleModel
) -> tuple[State, float]:
    """One substep of the velocities at held wheel speeds (:func:`velocity_substep`)."""
    new, error, _turns = velocity_substep(model.kernel, _tuple(state), _pair(wheel_speeds),
                                          float(duration))  # fmt: skip
    return State(*(float(value) for value in new)), float(error)


class Integrator:
    """Advances a :class:`State` of a given vehicle model by one tick at constant commands.

    Every substep is accepted only within ``substep_tolerance``: a tick is never truncated.
    A tick that needs more than ``max_substeps`` is reported (``TickStats.over_budget``), not
    cut short.  The only memory is the substep length proposed at the end of the last tick,
    so consecutive ticks in steady motion take one substep each.  Deterministic: the same
    inputs give bit-identical results.  ``fixed_substeps`` replaces the adaptive rule by that
    many equal substeps (for convergence studies).
    """

    def __init__(self, *, fixed_substeps: int | None = None) -> None:
        if fixed_substeps is not None and fixed_substeps < 1:
            message = f"fixed_substeps = {fixed_substeps} is invalid: allowed is an integer >= 1"
            raise ValueError(message)
        self._fixed_substeps = fixed_substeps
        self._proposed = math.nan

    @property
    def proposed(self) -> float:
        """The substep length the last tick proposed (NaN before the first)."""
        return self._proposed

    def reset(self) -> None:
        """Forget the remembered substep length (after a jump of the state)."""
        self._proposed = math.nan

    @staticmethod
    def prepare(model: VehicleModel) -> None:
        """Load (or compile) the tick for ``model``'s variants now, not at the first tick.

        The first call of a compiled function loads its machine code from the cache, which
        takes a few tenths of a second: a node that starts its clock first would begin late.
        """
        tick(model.kernel, _tuple(State()), (0.0, 0.0), 1e-3, math.nan, _NONE)

    def step(
        self,
        state: State,
        commands: tuple[float, float],
        duration: float,
        model: VehicleModel,
    ) -> tuple[State, TickStats]:
        """The state ``duration`` seconds later under the wheel commands, and the work it took."""
        if self._fixed_substeps is not None:
            new, turns = fixed_tick(model.kernel, _tuple(state), _pair(commands),
                                    float(duration), self._fixed_substeps)  # fmt: skip
            return State(*(float(value) for value in new)), TickStats(
                self._fixed_substeps, 0, False, (float(turns[0]), float(turns[1])))
        new, accepted, rejected, self._proposed, turns = tick(
            model.kernel, _tuple(state), _pair(commands), float(duration), self._proposed, _NONE)
        over_budget = accepted + rejected > model.parameters.max_substeps
        return State(*(float(value) for value in new)), TickStats(
            int(accepted), int(rejected), over_budget, (float(turns[0]), float(turns[1])))
