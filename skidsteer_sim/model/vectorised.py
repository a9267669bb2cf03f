"""The velocity block of a vehicle model over many states at once (numpy arrays).

The integrator and the node step one robot with Python floats; the steady-state solver and the
calibration need the same dynamics at hundreds of operating points or segments at once.
:class:`VelocityField` evaluates d(vx, vy, yaw_rate)/dt and its Jacobian for N states with the
tyre law's array forms (``force_of``, ``gradient_of``, or ``force_and_secant_of`` for the
calibration's secant steps) and the vehicle model's own
``constrained``/``acceleration``/``acceleration_jacobian`` (plain arithmetic, so they take
arrays as they are): eqs. 14 and 21 live once, in vehicle.py.  :func:`advance` integrates N
states over an interval with the integrator's ROS2 method and substep rule, each state with its
own substep length.  Wheel speeds are inputs here (the ideal powertrain, or measured wheels).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.integrator import GAMMA, MAX_FACTOR, MIN_FACTOR, SAFETY, SHORTEST
from skidsteer_sim.model.vehicle import VehicleModel, WheelForces

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]


def _matrices(rows: Any, count: int) -> FloatArray:
    """(N, 3, 3) from three rows of three entries, each an (N,) array or a float."""
    out = np.empty((count, 3, 3))
    for i, row in enumerate(rows):
        for j, entry in enumerate(row):
            out[:, i, j] = entry
    return out


class VelocityField:
    """d(vx, vy, yaw_rate)/dt of ``model`` and its Jacobian, for (N, 3) velocities.

    ``omegas`` are (N, 2) wheel speeds (left, right), held as inputs.
    """

    def __init__(self, model: VehicleModel) -> None:
        self.model = model
        # constrained, acceleration, acceleration_jacobian and generalized_force are plain
        # arithmetic: they take (N,) arrays where their signatures say float.
        self.arithmetic: Any = model
        contacts = model.contacts
        self.contacts = contacts
        self.law = contacts.tyre_law
        self.free = list(model.free_velocities)
        self.lever = model.parameters.contact_lever
        positions = np.array(contacts.positions)
        self.x_wheel, self.y_wheel = positions[:, 0], positions[:, 1]
        self.loads = np.array(contacts.loads)
        self.axle_loads = np.array(contacts.axle_loads)
        self.sides = np.array(contacts.sides)  # each wheel's side: 0 left, 1 right
        self.radii = np.array(contacts.side_radii)[self.sides]  # each wheel's rolling radius

    def evaluate(
        self,
        velocity: FloatArray,
        omegas: FloatArray,
        *,
        jacobian: bool = False,
        floor_falling: bool = True,
        secant_jacobian: bool = False,
    ) -> tuple[FloatArray, FloatArray | None]:
        """(N, 3) accelerations and, if asked, the (N, 3, 3) Jacobian.

        ``floor_falling``: the integrator's Jacobian (falling friction slope floored at 0);
        false gives the exact one, for Newton's method.  ``secant_jacobian``: the tyre law's
        secant coefficients instead (:meth:`TyreForceLaw.secant_of`: continuous in the state
        and the parameters, so a W-method's result is too; the calibration's finite
        differences need that).  The contacts are the columns of (N, 2n) arrays.
        """
        model, contacts, law = self.arithmetic, self.contacts, self.law
        (vx, vy, yaw_rate), rims, sliding_x, sliding_y = self._sliding(velocity, omegas)
        loads, slopes = self._loads(vx, yaw_rate)
        secant = jacobian and secant_jacobian
        if secant:
            longitudinal, lateral, along, across = law.force_and_secant_of(
                rims, sliding_x, sliding_y, loads
            )
        else:
            longitudinal, lateral = law.force_of(rims, sliding_x, sliding_y, loads)
        rolling_speed = sliding_x + rims
        if contacts.rolling_resistance:
            longitudinal = longitudinal + loads * self._rolling(rolling_speed)
        forces: Any = WheelForces(tuple(longitudinal.T), tuple(lateral.T))
        resultant = contacts.generalized_force(forces)
        rates = model.acceleration(resultant, vx, vy, yaw_rate)
        count = len(vx)
        derivative = _columns(rates, count)
        if not jacobian:
            return derivative, None
        if secant:
            g11, g22 = -along, -across
            if contacts.rolling_resistance:  # its secant, continuous too
                rolling = np.maximum(np.abs(rolling_speed), contacts.rolling_floor)
                g11 = g11 - loads * contacts.rolling_resistance / rolling
            rows = self._diagonal_sums(g11, g22)
        else:
            g11, g12, g21, g22 = law.gradient_of(
                rims, sliding_x, sliding_y, loads, floor_falling=floor_falling
            )
            if contacts.rolling_resistance:
                g11 = g11 + loads * self._rolling_slope(rolling_speed)
            rows = self._sums(g11, g12, g21, g22)
        if slopes is not None:
            rows = self._with_moving_loads(rows, (longitudinal, lateral), loads, slopes,
                                           (vx, yaw_rate))  # fmt: skip
        matrix = model.acceleration_jacobian(rows, vx, vy, yaw_rate)
        return derivative, _matrices(matrix, count)

    def _loads(self, vx: FloatArray, yaw_rate: FloatArray) -> tuple[Any, FloatArray | None]:
        """(N, 2n) wheel loads and their slopes d(N_i)/d(vx r); static (and None) at h = 0.

        As SkidSteerContacts.wheel_loads: each axle moves gain * vx * r outward, at most its
        static load.
        """
        gain = self.contacts.transfer_gain
        if not gain:
            return self.loads, None
        moved = (gain * vx * yaw_rate)[:, None]
        caps = self.axle_loads
        shift = np.clip(moved, -caps, caps)
        slope = np.where(np.abs(moved) < caps, gain, 0.0)
        loads = self.loads + np.concatenate((-shift, shift), axis=1)
        return loads, np.concatenate((-slope, slope), axis=1)

    def _with_moving_loads(
        self,
        rows: Any,
        forces: tuple[FloatArray, FloatArray],
        loads: FloatArray,
        slopes: FloatArray,
        turn: tuple[FloatArray, FloatArray],
    ) -> Any:
        """The Jacobian's rows plus the loads' own part: forces are linear in the load.

        d(force_i)/d(vx, vy, r) gains (force_i / N_i) slope_i (r, 0, vx).
        """
        vx, yaw_rate = turn
        per_newton = np.divide(slopes, loads, out=np.zeros_like(loads), where=loads > 0.0)
        along, across = forces[0] * per_newton, forces[1] * per_newton
        turning = self.x_wheel * across - self.y_wheel * along
        sums = (along.sum(axis=1), across.sum(axis=1), turning.sum(axis=1))
        return tuple((row[0] + total * yaw_rate, row[1], row[2] + total * vx)
                     for row, total in zip(rows, sums, strict=True))  # fmt: skip

    def _sums(self, g11: FloatArray, g12: FloatArray, g21: FloatArray, g22: FloatArray) -> Any:
        """The sum over the contacts of B^T G B: three rows of three (N,) arrays.

        B = d(sliding)/d(vx, vy, r) = [[1, 0, -y], [0, 1, x]]; G = [[g11, g12], [g21, g22]]
        per contact, as (N, 2n) arrays.
        """
        x_wheel, y_wheel = self.x_wheel, self.y_wheel
        g13, g23 = x_wheel * g12 - y_wheel * g11, x_wheel * g22 - y_wheel * g21
        top, bottom = (g11, g12, g13), (g21, g22, g23)
        return (
            tuple(column.sum(axis=1) for column in top),
            tuple(column.sum(axis=1) for column in bottom),
            tuple((x_wheel * low - y_wheel * high).sum(axis=1)
                  for high, low in zip(top, bottom, strict=True)),
        )  # fmt: skip

    def _diagonal_sums(self, g11: FloatArray, g22: FloatArray) -> Any:
        """:meth:`_sums` for a diagonal G (the secant gradient): the same numbers, fewer terms.

        With g12 = g21 = 0 the sums keep what is not a product with zero, in the same order.
        """
        g13, g23 = -(self.y_wheel * g11), self.x_wheel * g22
        sum13, sum23 = g13.sum(axis=1), g23.sum(axis=1)  # symmetric: the same sums below
        moment = (self.x_wheel * g23 - self.y_wheel * g13).sum(axis=1)
        return (
            (g11.sum(axis=1), 0.0, sum13),
            (0.0, g22.sum(axis=1), sum23),
            (sum13, sum23, moment),
        )

    def side_traction(self, velocity: FloatArray, omegas: FloatArray) -> FloatArray:
        """(N, 2) traction of each side's contacts (tyre forces only: the drive's load).

        As :meth:`VehicleModel.driven_rates`: rolling resistance is the tyre's own loss, not
        a torque the drive must overcome.
        """
        (vx, _vy, yaw_rate), rims, sliding_x, sliding_y = self._sliding(velocity, omegas)
        loads, _slopes = self._loads(vx, yaw_rate)
        longitudinal, _ = self.law.force_of(rims, sliding_x, sliding_y, loads)
        return np.column_stack(self.contacts.side_sums(list(longitudinal.T)))

    def _sliding(
        self, velocity: FloatArray, omegas: FloatArray
    ) -> tuple[tuple[FloatArray, FloatArray, FloatArray], FloatArray, FloatArray, FloatArray]:
        """The constrained velocity, and per contact (N, 2n) the rim speed and sliding velocity.

        Sliding (u_x - r omega, u_y) with u = v + r x (x_i, y_i) at contact i, as
        SkidSteerContacts.tyre_forces has it.
        """
        vx, vy, yaw_rate = self.arithmetic.constrained(velocity[:, 0], velocity[:, 1],
                                                       velocity[:, 2])  # fmt: skip
        rims = self.radii * omegas[:, self.sides]
        sliding_x = vx[:, None] - yaw_rate[:, None] * self.y_wheel - rims
        sliding_y = vy[:, None] + yaw_rate[:, None] * self.x_wheel
        return (vx, vy, yaw_rate), rims, sliding_x, sliding_y

    def constrain(self, velocity: FloatArray) -> FloatArray:
        """(N, 3) velocities with the model's constraint imposed."""
        constrained = self.arithmetic.constrained(velocity[:, 0], velocity[:, 1], velocity[:, 2])
        return _columns(constrained, len(velocity))

    def _rolling(self, rolling_speed: FloatArray) -> FloatArray:
        """Rolling resistance per newton of load, as SkidSteerContacts._rolling."""
        contacts = self.contacts
        denominator = np.maximum(np.abs(rolling_speed), contacts.rolling_floor)
        return -contacts.rolling_resistance * rolling_speed / denominator

    def _rolling_slope(self, rolling_speed: FloatArray) -> FloatArray:
        """Its slope, as SkidSteerContacts._rolling_slope."""
        contacts = self.contacts
        slope = -contacts.rolling_resistance / contacts.rolling_floor
        return np.where(np.abs(rolling_speed) >= contacts.rolling_floor, 0.0, slope)

    def free_residual(
        self, velocity: FloatArray, omegas: FloatArray, *, jacobian: bool
    ) -> tuple[FloatArray, FloatArray | None]:
        """The free accelerations (N, n) and their exact Jacobian over the free velocities."""
        derivative, matrix = self.evaluate(velocity, omegas, jacobian=jacobian, floor_falling=False)
        free = self.free
        residual = derivative[:, free]
        if matrix is None:
            return residual, None
        return residual, matrix[:, free][:, :, free]


def _columns(entries: Any, count: int) -> FloatArray:
    """(N, 3) from three entries, each an (N,) array or a float."""
    out = np.empty((count, 3))
    for j, entry in enumerate(entries):
        out[:, j] = entry
    return out


def inverse3_of(matrix: FloatArray) -> FloatArray:
    """Inverses of (N, 3, 3) matrices by their adjugates (faster than LAPACK at this size)."""
    a, b, c = matrix[:, 0, 0], matrix[:, 0, 1], matrix[:, 0, 2]
    d, e, f = matrix[:, 1, 0], matrix[:, 1, 1], matrix[:, 1, 2]
    g, h, i = matrix[:, 2, 0], matrix[:, 2, 1], matrix[:, 2, 2]
    co_a, co_b, co_c = e * i - f * h, f * g - d * i, d * h - e * g
    scale = 1.0 / (a * co_a + b * co_b + c * co_c)
    rows = (
        (co_a, c * h - b * i, b * f - c * e),
        (co_b, a * i - c * g, c * d - a * f),
        (co_c, b * g - a * h, a * e - b * d),
    )
    return _matrices(rows, len(matrix)) * scale[:, None, None]


def rosenbrock_substeps(
    field: VelocityField,
    velocity: FloatArray,
    omegas: FloatArray,
    duration: FloatArray,
    *,
    secant_jacobian: bool = False,
) -> tuple[FloatArray, FloatArray]:
    """One ROS2 substep of each state, each of its own ``duration``.

    The integrator's :func:`~skidsteer_sim.model.integrator.rosenbrock_substep` over arrays,
    velocities only (``secant_jacobian``: see :meth:`VelocityField.evaluate`).
    """
    rates, matrix = field.evaluate(velocity, omegas, jacobian=True,
                                   secant_jacobian=secant_jacobian)  # fmt: skip
    assert matrix is not None  # asked for
    scale = (GAMMA * duration)[:, None, None]
    solver = inverse3_of(np.eye(3) - scale * matrix)
    h = duration[:, None]
    k1 = np.einsum("nij,nj->ni", solver, rates)
    f1, _ = field.evaluate(velocity + h * k1, omegas)
    k2 = np.einsum("nij,nj->ni", solver, f1 - 2.0 * k1)
    new_velocity = velocity + h * (1.5 * k1 + 0.5 * k2)
    gap = np.abs(0.5 * h * (k1 + k2))
    error = np.maximum(np.maximum(gap[:, 0], gap[:, 1]), field.lever * gap[:, 2])
    return new_velocity, error


def next_lengths(
    length: FloatArray, proposal: FloatArray, ratio: FloatArray, finite: BoolArray
) -> FloatArray:
    """The integrator's substep rule (integrator._next_length) over arrays."""
    with np.errstate(divide="ignore"):
        optimum = np.where(ratio > 0.0, SAFETY * length / np.sqrt(ratio), np.inf)
    ceiling = MAX_FACTOR * np.where(ratio <= 1.0, np.maximum(length, proposal), length)
    chosen = np.minimum(ceiling, np.maximum(MIN_FACTOR * length, optimum))
    return np.where(finite, chosen, MIN_FACTOR * length)


@dataclass
class Advance:
    """N states after an interval, and the substep length each proposes for the next one."""

    velocity: FloatArray
    proposal: FloatArray


def advance(
    field: VelocityField,
    velocity: FloatArray,
    omegas: FloatArray,
    duration: float,
    proposal: FloatArray | None = None,
    *,
    tolerance: float | None = None,
) -> Advance:
    """Each of N states ``duration`` s later at its constant wheel speeds.

    Every substep is kept within ``tolerance`` (default ``substep_tolerance``: the
    integrator's rule), each state with its own substep lengths; a state that turns
    non-finite stays so (the caller sees it).
    """
    count = len(velocity)
    if tolerance is None:
        tolerance = field.model.parameters.substep_tolerance
    shortest = SHORTEST * duration
    state = velocity.copy()
    remaining = np.full(count, duration)
    lengths = np.full(count, duration) if proposal is None else proposal.copy()
    while True:
        active = np.flatnonzero(remaining > 0.0)
        if not len(active):
            return Advance(state, np.minimum(lengths, duration))
        left, proposed = remaining[active], lengths[active]
        length = np.minimum(proposed, left)
        length = np.where(left - length <= 1e-9 * duration, left, length)
        candidate, error = rosenbrock_substeps(field, state[active], omegas[active], length)
        ratio = error / tolerance
        finite = np.asarray(np.isfinite(candidate).all(axis=1), dtype=bool)
        accept = ((ratio <= 1.0) & finite) | (length <= shortest)
        taken = active[accept]
        state[taken] = candidate[accept]
        remaining[taken] -= length[accept]
        remaining[active[accept & ~finite]] = 0.0  # beyond repair: the caller decides
        lengths[active] = np.maximum(shortest, next_lengths(length, proposed, ratio, finite))
