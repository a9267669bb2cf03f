"""Vehicle models (paper eqs. 1, 10-17, 19-21, corrected): stateless right-hand sides.

State ``(X, Y, phi, vx, vy, yaw_rate)``: global pose (REP-103, x forward, y left) and the
body-frame twist.  Inputs ``(omega_left, omega_right)``: wheel angular speeds in rad/s,
+ forward, wheels 1, 2 on the left and 3, 4 on the right (paper numbering).  A
:class:`VehicleModel` holds parameters only, never state: its velocity block
(:meth:`~VehicleModel.velocity_derivative`, :meth:`~VehicleModel.velocity_jacobian`) is what
the integrator and the steady-state solver are given, as python-control is given ``updfcn``.
Models register under the name the parameter ``model`` chooses; :func:`vehicle_model` builds
the configured one with its tyre law.  All equations use the notation of docs/model.md.

The equations are compiled functions of the model's *kernel* (:class:`VehicleKernel`: the
contacts' numbers, the tyre law's, the body's and the powertrain's, each a NamedTuple; see
compiled.py); the classes here build the kernel once and call those same functions.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.algebra import DriveLinearisation, Matrix3, Vector3, WheelPair
from skidsteer_sim.model.compiled import compiled, variant_method
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.powertrain import (
    POWERTRAINS,
    IdealPowertrain,
    Powertrain,
    free_rate_slope,
    wheel_rate_jacobian,
    wheel_rates,
)
from skidsteer_sim.model.registry import Registered, Registry
from skidsteer_sim.model.tyre import TYRE_FORCE_LAWS, TyreForceLaw, tyre_force, tyre_gradient

FloatArray = npt.NDArray[np.float64]
VEHICLE_MODELS: Registry[VehicleModel] = Registry("vehicle model")
# Per side, the drive terms the contacts' Jacobian also gives (columns of a (2, 8) array):
# 0 the side's traction, 1-3 d(Fx, Fy, Mz)/d(omega), 4-6 d(traction)/d(vx, vy, yaw_rate),
# 7 d(traction)/d(own omega).
DRIVE_TERMS = 8
# A body kernel's compiled equations, called by its type (see compiled.py).
constrained = variant_method("constrained")
acceleration = variant_method("acceleration")
acceleration_jacobian = variant_method("acceleration_jacobian")
force_to_acceleration = variant_method("force_to_acceleration")


class WheelForces(NamedTuple):
    """Contact forces of the wheels in the body frame, N.

    ``longitudinal[i]`` is F_i along +x, ``lateral[i]`` is P_i along +y, for wheels 1..2n
    (the left side front to back, then the right; four wheels: the paper's 1-4).
    ``loads[i]`` is the normal load N_i they were found under.
    """

    longitudinal: tuple[float, ...]
    lateral: tuple[float, ...]
    loads: tuple[float, ...] = ()


def wheel_positions(params: ModelParameters) -> tuple[tuple[float, float], ...]:
    """Contact points (x_i, y_i) of the wheels about the mass centre (ModelParameters')."""
    return params.wheel_positions


def contact_speeds_x(vx: float, yaw_rate: float, params: ModelParameters) -> tuple[float, float]:
    """Longitudinal contact-point speeds (u_left, u_right) of eq. 1, m/s."""
    half_track = 0.5 * params.track_width
    return vx - half_track * yaw_rate, vx + half_track * yaw_rate


def rim_speeds(omega_left: Any, omega_right: Any, params: ModelParameters) -> tuple[Any, Any]:
    """Rim speeds (r_wl omega_l, r_wr omega_r) of each side's radius, m/s; floats or arrays."""
    radius_left, radius_right = params.side_radii
    return radius_left * omega_left, radius_right * omega_right


class ContactKernel(NamedTuple):
    """The contacts' numbers: per wheel (in the wheels' order) and for the whole robot.

    ``signs``: each wheel's F in the yaw moment (-1 left, +1 right); ``stations``: each
    wheel's axle place t along the wheelbase (x = t L/2 - d).
    """

    x: FloatArray
    y: FloatArray
    sides: npt.NDArray[np.int64]
    signs: FloatArray
    stations: FloatArray
    static_loads: FloatArray
    axle_loads: FloatArray
    radius_left: float
    radius_right: float
    half_track: float
    half_base: float
    com_offset: float
    transfer_gain: float
    rolling_resistance: float
    rolling_floor: float


def contact_kernel(params: ModelParameters) -> ContactKernel:
    """The contacts of ``params``."""
    positions = np.array(wheel_positions(params), dtype=float)
    sides = np.array(params.wheel_sides, dtype=np.int64)
    return ContactKernel(
        positions[:, 0].copy(), positions[:, 1].copy(), sides,
        np.where(sides == 1, 1.0, -1.0),
        np.array((*params.axle_stations, *params.axle_stations), dtype=float),
        np.array(params.wheel_loads, dtype=float), np.array(params.axle_loads, dtype=float),
        *params.side_radii, 0.5 * params.track_width, 0.5 * params.wheelbase,
        params.com_offset_x, params.load_transfer_gain, params.rolling_resistance,
        params.slip_speed_floor,
    )  # fmt: skip


@compiled
def wheel_load(
    contacts: ContactKernel, wheel: int, vx: float, yaw_rate: float
) -> tuple[float, float]:
    """N_i in this state and d(N_i)/d(vx * yaw_rate): static, moved outward in a turn.

    Each axle moves transfer_gain * vx * r from its inner wheel to its outer one
    (``com_height``), at most its static load, so no wheel pulls.
    """
    gain = contacts.transfer_gain
    if not gain:
        return contacts.static_loads[wheel], 0.0
    axles = len(contacts.axle_loads)
    axle = wheel % axles
    cap = contacts.axle_loads[axle]
    moved = gain * vx * yaw_rate
    shift = min(max(moved, -cap), cap)
    slope = gain if abs(moved) < cap else 0.0
    if wheel < axles:  # left: loses load in a left turn (r > 0)
        return cap - shift, -slope
    return cap + shift, slope


@compiled
def rolling_per_newton(contacts: ContactKernel, rolling_speed: float) -> float:
    """Rolling resistance per newton of load: -c_rr u / max(|u|, floor)."""
    denominator = max(abs(rolling_speed), contacts.rolling_floor)
    return -contacts.rolling_resistance * rolling_speed / denominator


@compiled
def rolling_slope(contacts: ContactKernel, rolling_speed: float) -> float:
    """d(rolling resistance per newton)/du: -c_rr / floor below the floor, 0 above."""
    if abs(rolling_speed) >= contacts.rolling_floor:
        return 0.0
    return -contacts.rolling_resistance / contacts.rolling_floor


@compiled
def tyre_forces_into(
    contacts: ContactKernel, law: Any, velocity: Vector3, omegas: WheelPair,
    longitudinal: FloatArray, lateral: FloatArray, loads: FloatArray,
) -> None:  # fmt: skip
    """Each wheel's tyre force (eqs. 10-15: F_i, P_i) and load, into the three arrays.

    Each opposes the contact's sliding velocity (u_x - r*omega, u_y), for either wheel
    direction.
    """
    for wheel in range(len(contacts.x)):
        along, across, load = contact_force(contacts, law, wheel, velocity, omegas)
        longitudinal[wheel], lateral[wheel], loads[wheel] = along, across, load


@compiled
def contact_force(
    contacts: ContactKernel, law: Any, wheel: int, velocity: Vector3, omegas: WheelPair
) -> tuple[float, float, float]:
    """(F_i, P_i, N_i) of one wheel: the tyre law's force under the wheel's load.

    The sliding velocity is (u_x - r*omega, u_y) at the contact: u_x = vx -/+ (W/2) r on the
    left / right, u_y = vy + x_i r.
    """
    vx, vy, yaw_rate = velocity
    if contacts.sides[wheel] == 0:
        rim = contacts.radius_left * omegas[0]
        slide = vx - contacts.half_track * yaw_rate - rim
    else:
        rim = contacts.radius_right * omegas[1]
        slide = vx + contacts.half_track * yaw_rate - rim
    load = wheel_load(contacts, wheel, vx, yaw_rate)[0]
    along, across = tyre_force(law, rim, slide, vy + contacts.x[wheel] * yaw_rate, load)
    return along, across, load


@compiled
def resultant(
    contacts: ContactKernel, law: Any, velocity: Vector3, omegas: WheelPair
) -> tuple[float, float, float, float, float]:
    """(Fx, Fy, Mz, traction_left, traction_right) of the contact forces in this state.

    The right-hand sides of eq. 14: Fx = sum F_i, Fy = sum P_i, and the yaw moment about the
    mass centre M = (W/2)(sum_right F_i - sum_left F_i) + (L/2) sum_i t_i P_i - d sum_i P_i
    (x_i = t_i L/2 - d), the F_i with rolling resistance along each side's contact speed; the
    tractions are each side's tyre forces alone (what the drive works against).  Summed in
    the wheels' order, as the paper writes it for four wheels.
    """
    vx, _vy, yaw_rate = velocity
    half_track = contacts.half_track
    rolling = contacts.rolling_resistance != 0.0
    roll_left = rolling_per_newton(contacts, vx - half_track * yaw_rate) if rolling else 0.0
    roll_right = rolling_per_newton(contacts, vx + half_track * yaw_rate) if rolling else 0.0
    force_x = force_y = turning = across_sum = traction_left = traction_right = 0.0
    for wheel in range(len(contacts.x)):
        left = contacts.sides[wheel] == 0
        along, across, load = contact_force(contacts, law, wheel, velocity, omegas)
        axles = len(contacts.axle_loads)
        if left:
            traction_left = along if wheel == 0 else traction_left + along
        else:
            traction_right = along if wheel == axles else traction_right + along
        if rolling:
            along = along + (roll_left if left else roll_right) * load
        if wheel == 0:
            force_x, force_y = along, across
            turning, across_sum = contacts.signs[0] * along, contacts.stations[0] * across
        else:
            force_x, force_y = force_x + along, force_y + across
            turning += contacts.signs[wheel] * along
            across_sum += contacts.stations[wheel] * across
    moment = half_track * turning + contacts.half_base * across_sum
    if contacts.com_offset:
        moment -= contacts.com_offset * force_y
    return force_x, force_y, moment, traction_left, traction_right


@compiled
def resultant_jacobian(
    contacts: ContactKernel, law: Any, velocity: Vector3, omegas: WheelPair,
    terms: FloatArray, with_terms: bool, floor_falling: bool,
) -> Matrix3:  # fmt: skip
    """d(Fx, Fy, Mz)/d(vx, vy, yaw_rate) = sum_i B_i^T G_i B_i (+ the loads' own part).

    B_i = d(sliding_i)/d(v) = [[1, 0, -y_i], [0, 1, x_i]], G_i the tyre law's gradient
    (its falling slope floored at 0 with ``floor_falling``, the integrator's; exact for
    Newton's method).  ``with_terms``: the drive terms (:data:`DRIVE_TERMS`) are
    accumulated into ``terms`` (2, 8) too.  The tyre law's dependence on the rim speed
    through its denominator D is left out of them (a W-method needs only an approximate
    Jacobian; docs/model.md).
    """
    vx, vy, yaw_rate = velocity
    side_rims = (contacts.radius_left * omegas[0], contacts.radius_right * omegas[1])
    radii = (contacts.radius_left, contacts.radius_right)
    rolling = contacts.rolling_resistance != 0.0
    a11 = a12 = a13 = a21 = a22 = a23 = a31 = a32 = a33 = 0.0
    for wheel in range(len(contacts.x)):
        side = contacts.sides[wheel]
        x_wheel, y_wheel = contacts.x[wheel], contacts.y[wheel]
        load, slope = wheel_load(contacts, wheel, vx, yaw_rate)
        rim_speed, radius = side_rims[side], radii[side]
        sliding_x = vx - yaw_rate * y_wheel - rim_speed
        sliding_y = vy + yaw_rate * x_wheel
        g11, g12, g21, g22 = tyre_gradient(law, rim_speed, sliding_x, sliding_y, load,
                                            floor_falling)  # fmt: skip
        if slope:  # the load's own derivative: d(N)/d(vx, vy, r) = slope (r, 0, vx)
            along, across = tyre_force(law, rim_speed, sliding_x, sliding_y, slope)
            if with_terms:
                terms[side, 4] += along * yaw_rate
                terms[side, 6] += along * vx
            if rolling:
                along += slope * rolling_per_newton(contacts, sliding_x + rim_speed)
            turning = x_wheel * across - y_wheel * along
            a11, a13 = a11 + along * yaw_rate, a13 + along * vx
            a21, a23 = a21 + across * yaw_rate, a23 + across * vx
            a31, a33 = a31 + turning * yaw_rate, a33 + turning * vx
        if with_terms:
            terms[side, 1] -= radius * g11
            terms[side, 2] -= radius * g21
            terms[side, 3] -= radius * (x_wheel * g21 - y_wheel * g11)
            terms[side, 4] += g11
            terms[side, 5] += g12
            terms[side, 6] += x_wheel * g12 - y_wheel * g11
            terms[side, 7] -= radius * g11
        if rolling:
            g11 += load * rolling_slope(contacts, sliding_x + rim_speed)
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


class VehicleKernel(NamedTuple):
    """Everything the compiled dynamics need: contacts, tyre law, body, powertrain, and more.

    The integrator's tolerance (m/s of contact speed), contact lever (m) and mean wheel
    radius (m: a wheel speed's error counts as its rim speed's).
    """

    contacts: ContactKernel
    law: Any
    body: Any
    drive: Any
    tolerance: float
    lever: float
    wheel_radius: float


@compiled
def velocity_derivative(vehicle: VehicleKernel, velocity: Vector3, omegas: WheelPair) -> Vector3:
    """d(vx, vy, yaw_rate)/dt at these wheel speeds (eq. 14 or 21 of the contacts' resultant)."""
    held = constrained(vehicle.body, velocity[0], velocity[1], velocity[2])
    force_x, force_y, moment, _left, _right = resultant(vehicle.contacts, vehicle.law, held,
                                                        omegas)  # fmt: skip
    rates: Vector3 = acceleration(vehicle.body, force_x, force_y, moment, held)
    return rates


@compiled
def velocity_jacobian(vehicle: VehicleKernel, velocity: Vector3, omegas: WheelPair) -> Matrix3:
    """d(velocity_derivative)/d(vx, vy, yaw_rate), for the integrator (docs/model.md)."""
    return exact_velocity_jacobian(vehicle, velocity, omegas, True)


@compiled
def exact_velocity_jacobian(
    vehicle: VehicleKernel, velocity: Vector3, omegas: WheelPair, floor_falling: bool
) -> Matrix3:
    """d(velocity_derivative)/d(vx, vy, yaw_rate); exact unless ``floor_falling``."""
    held = constrained(vehicle.body, velocity[0], velocity[1], velocity[2])
    unused = np.zeros((2, DRIVE_TERMS))
    jacobian = resultant_jacobian(vehicle.contacts, vehicle.law, held, omegas, unused, False,
                                  floor_falling)  # fmt: skip
    matrix: Matrix3 = acceleration_jacobian(vehicle.body, jacobian, held)
    return matrix


@compiled
def driven_rates(
    vehicle: VehicleKernel, velocity: Vector3, omegas: WheelPair, commands: WheelPair
) -> tuple[Vector3, WheelPair, WheelPair]:
    """d(vx, vy, yaw_rate)/dt, d(omega_left, omega_right)/dt, and each side's traction.

    The wheels feel the traction of their contacts only (rolling resistance is the tyre's
    own loss, not a torque the drive must overcome; docs/model.md).
    """
    held = constrained(vehicle.body, velocity[0], velocity[1], velocity[2])
    force_x, force_y, moment, left, right = resultant(vehicle.contacts, vehicle.law, held,
                                                      omegas)  # fmt: skip
    rates = acceleration(vehicle.body, force_x, force_y, moment, held)
    wheels = wheel_rates(vehicle.drive, commands[0], commands[1], omegas[0], omegas[1], left,
                         right)  # fmt: skip
    return rates, wheels, (left, right)


@compiled
def driven_jacobian(
    vehicle: VehicleKernel, velocity: Vector3, omegas: WheelPair, commands: WheelPair,
    sides: WheelPair,
) -> tuple[Matrix3, tuple[Vector3, Vector3], tuple[Vector3, Vector3], WheelPair]:  # fmt: skip
    """Blocks (A, B columns, C rows, D diagonal) of d(velocities, wheels)/d(the same).

    ``sides``: each side's traction in this state (from :func:`driven_rates`).  While
    neither drive is at its torque limit the wheels follow their own first-order law (C = 0,
    D = -1/tau): the coupling is one-way, and B is left out of the W-method's matrix
    (docs/model.md, "Integration with a powertrain").
    """
    zero = (0.0, 0.0, 0.0)
    free, slope_left, slope_right = free_rate_slope(
        vehicle.drive, commands[0], commands[1], omegas[0], omegas[1], sides[0], sides[1])
    if free:
        return velocity_jacobian(vehicle, velocity, omegas), (zero, zero), (zero, zero), (
            slope_left, slope_right)  # fmt: skip
    held = constrained(vehicle.body, velocity[0], velocity[1], velocity[2])
    terms = np.zeros((2, DRIVE_TERMS))
    jacobian = resultant_jacobian(vehicle.contacts, vehicle.law, held, omegas, terms, True,
                                  True)  # fmt: skip
    terms[0, 0], terms[1, 0] = sides
    a_block = acceleration_jacobian(vehicle.body, jacobian, held)
    b_left = force_to_acceleration(vehicle.body, terms[0, 1], terms[0, 2], terms[0, 3])
    b_right = force_to_acceleration(vehicle.body, terms[1, 1], terms[1, 2], terms[1, 3])
    c_rows, d_diagonal = wheel_rate_jacobian(vehicle.drive, commands[0], commands[1],
                                             omegas[0], omegas[1], terms)  # fmt: skip
    return a_block, (b_left, b_right), c_rows, d_diagonal


class SkidSteerContacts:
    """The contacts of a skid-steer, n axles of two wheels: forces, resultant, Jacobian.

    Each contact's force is the tyre law's under its axle's normal load (equal loads, the
    paper's assumption 6, when the mass centre is centred, moved outward in a turn when it is
    raised), plus rolling resistance.  The wheels of a side share its wheel speed.  The
    equations are the compiled functions above, of ``kernel``.
    """

    def __init__(self, params: ModelParameters, tyre_law: TyreForceLaw) -> None:
        self.tyre_law = tyre_law
        self.kernel = contact_kernel(params)
        self.loads = params.wheel_loads
        self.axle_loads = params.axle_loads
        self.sides = params.wheel_sides
        self.side_radii = params.side_radii
        self.positions = wheel_positions(params)
        self.transfer_gain = params.load_transfer_gain
        self.rolling_resistance = params.rolling_resistance

    def wheel_loads(self, vx: float, yaw_rate: float) -> tuple[float, ...]:
        """Normal load of each wheel in this state, N: static, moved outward in a turn."""
        return tuple(float(wheel_load(self.kernel, wheel, float(vx), float(yaw_rate))[0])
                     for wheel in range(len(self.sides)))  # fmt: skip

    def tyre_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """The tyre laws' forces F_i (eq. 15), P_i (eqs. 10-13) and the loads they act under."""
        count = len(self.sides)
        longitudinal, lateral, loads = np.zeros(count), np.zeros(count), np.zeros(count)
        tyre_forces_into(self.kernel, self.tyre_law.kernel, _three(vx, vy, yaw_rate),
                         _two(omega_left, omega_right), longitudinal, lateral, loads)  # fmt: skip
        return WheelForces(tuple(longitudinal.tolist()), tuple(lateral.tolist()),
                           tuple(loads.tolist()))  # fmt: skip

    def wheel_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """Contact forces on the robot of the wheels in the body frame: tyre and rolling."""
        tyre = self.tyre_forces(vx, vy, yaw_rate, omega_left, omega_right)
        if not self.rolling_resistance:
            return tyre
        half_track = float(self.kernel.half_track)
        speeds = (vx - half_track * yaw_rate, vx + half_track * yaw_rate)
        rolling = [float(rolling_per_newton(self.kernel, speed)) for speed in speeds]
        pairs = zip(tyre.longitudinal, self.sides, tyre.loads, strict=True)
        longitudinal = tuple(force + rolling[side] * load for force, side, load in pairs)
        return WheelForces(longitudinal, tyre.lateral, tyre.loads)

    def generalized_force(self, forces: WheelForces) -> Vector3:
        """(sum F_i, sum P_i, yaw moment about the mass centre) of given wheel forces (eq. 14)."""
        kernel = self.kernel
        turning = sum(float(sign) * force for sign, force
                      in zip(kernel.signs, forces.longitudinal, strict=True))  # fmt: skip
        across = sum(float(station) * force for station, force
                     in zip(kernel.stations, forces.lateral, strict=True))  # fmt: skip
        lateral = float(sum(forces.lateral))
        moment = kernel.half_track * turning + kernel.half_base * across
        return float(sum(forces.longitudinal)), lateral, moment - kernel.com_offset * lateral

    def side_sums(self, values: Sequence[float]) -> tuple[float, float]:
        """(left, right) sums of a per-wheel quantity."""
        half = len(values) // 2
        return float(sum(values[:half])), float(sum(values[half:]))

    def resultant(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """(Fx, Fy, Mz) of the contact forces in this state."""
        force_x, force_y, moment, _left, _right = resultant(
            self.kernel, self.tyre_law.kernel, _three(vx, vy, yaw_rate),
            _two(omega_left, omega_right))  # fmt: skip
        return float(force_x), float(force_y), float(moment)

    def resultant_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """d(Fx, Fy, Mz)/d(vx, vy, yaw_rate) (:func:`resultant_jacobian`)."""
        matrix = resultant_jacobian(self.kernel, self.tyre_law.kernel, _three(vx, vy, yaw_rate),
                                    _two(omega_left, omega_right), np.zeros((2, DRIVE_TERMS)),
                                    False, True)  # fmt: skip
        return _floats3(matrix)

    def drive_linearisation(
        self, velocity: Vector3, omegas: WheelPair, side_forces: WheelPair
    ) -> tuple[Matrix3, DriveLinearisation]:
        """The resultant's Jacobian, and how the forces depend on the wheel speeds."""
        terms = np.zeros((2, DRIVE_TERMS))
        matrix = resultant_jacobian(self.kernel, self.tyre_law.kernel, _three(*velocity),
                                    _two(*omegas), terms, True, True)  # fmt: skip
        left, right = terms.tolist()
        return _floats3(matrix), DriveLinearisation(
            side_forces=side_forces,
            resultant_by_omega=((left[1], left[2], left[3]), (right[1], right[2], right[3])),
            side_by_velocity=((left[4], left[5], left[6]), (right[4], right[5], right[6])),
            side_by_omega=(left[7], right[7]),
        )


def _three(first: float, second: float, third: float) -> Vector3:
    """Three floats, as the compiled functions take them (an int would compile anew)."""
    return float(first), float(second), float(third)


def _two(first: float, second: float) -> WheelPair:
    """Two floats (see :func:`_three`)."""
    return float(first), float(second)


def _floats3(matrix: Any) -> Matrix3:
    """A 3x3 nested tuple of Python floats."""
    (a, b, c), (d, e, f), (g, h, i) = matrix
    return ((float(a), float(b), float(c)), (float(d), float(e), float(f)),
            (float(g), float(h), float(i)))  # fmt: skip


DrivenJacobian = tuple[
    Matrix3, tuple[Vector3, Vector3], tuple[Vector3, Vector3], tuple[float, float]
]


class VehicleModel(Registered, ABC):
    """d(vx, vy, yaw_rate)/dt of a skid-steer and its Jacobian; chosen by name (``model``).

    A model maps the contacts' resultant to accelerations (its body kernel's
    ``acceleration``, its Jacobian, and its linear part ``force_to_acceleration``);
    ``free_velocities`` are the indices of (vx, vy, yaw_rate) that are states of the model
    (the others follow from ``constrained``).  It carries its powertrain, which adds the
    wheel speeds as states when it has any, and the :class:`VehicleKernel` of them all.
    """

    registry = VEHICLE_MODELS
    free_velocities: ClassVar[tuple[int, ...]]

    def __init__(
        self,
        params: ModelParameters,
        tyre_law: TyreForceLaw,
        powertrain: Powertrain | None = None,
    ) -> None:
        self.parameters = params
        self.contacts = SkidSteerContacts(params, tyre_law)
        self.powertrain = powertrain if powertrain is not None else IdealPowertrain()
        self.mass = params.mass
        self.rotating = 1.0 if params.rotating_frame_terms else 0.0
        self.body = self.body_kernel(params)
        self.kernel = VehicleKernel(self.contacts.kernel, tyre_law.kernel, self.body,
                                    self.powertrain.kernel, params.substep_tolerance,
                                    params.contact_lever, params.wheel_radius)  # fmt: skip

    @abstractmethod
    def body_kernel(self, params: ModelParameters) -> Any:
        """The body's numbers with its compiled equations (called once, at construction)."""

    def wheel_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """The contact forces in this state (see :class:`SkidSteerContacts`)."""
        return self.contacts.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)

    def constrained(self, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """The velocity with the model's constraints imposed."""
        held = constrained(self.body, *_three(vx, vy, yaw_rate))
        return float(held[0]), float(held[1]), float(held[2])

    def acceleration(self, resultant: Vector3, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """d(vx, vy, yaw_rate)/dt under the contacts' resultant (Fx, Fy, Mz)."""
        rates = acceleration(self.body, *_three(*resultant), _three(vx, vy, yaw_rate))
        return float(rates[0]), float(rates[1]), float(rates[2])

    def acceleration_jacobian(
        self, resultant_jacobian: Matrix3, vx: float, vy: float, yaw_rate: float
    ) -> Matrix3:
        """d(acceleration)/d(vx, vy, yaw_rate) given d(resultant)/d(vx, vy, yaw_rate)."""
        rows = tuple(_three(*row) for row in resultant_jacobian)
        return _floats3(acceleration_jacobian(self.body, rows, _three(vx, vy, yaw_rate)))

    def force_to_acceleration(self, change: Vector3) -> Vector3:
        """The acceleration change of a resultant change (the map's linear part)."""
        rates = force_to_acceleration(self.body, *_three(*change))
        return float(rates[0]), float(rates[1]), float(rates[2])

    def velocity_derivative(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """d(vx, vy, yaw_rate)/dt at these wheel speeds."""
        rates = velocity_derivative(self.kernel, _three(vx, vy, yaw_rate),
                                    _two(omega_left, omega_right))  # fmt: skip
        return float(rates[0]), float(rates[1]), float(rates[2])

    def velocity_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """d(velocity_derivative)/d(vx, vy, yaw_rate), for the integrator (docs/model.md)."""
        return _floats3(velocity_jacobian(self.kernel, _three(vx, vy, yaw_rate),
                                          _two(omega_left, omega_right)))  # fmt: skip

    def driven_rates(
        self, velocity: Vector3, omegas: WheelPair, commands: WheelPair
    ) -> tuple[Vector3, WheelPair, WheelPair]:
        """d(vx, vy, yaw_rate)/dt, d(omega_left, omega_right)/dt, and each side's traction."""
        rates, wheels, sides = driven_rates(self.kernel, _three(*velocity), _two(*omegas),
                                            _two(*commands))  # fmt: skip
        return (tuple(float(value) for value in rates), (float(wheels[0]), float(wheels[1])),
                (float(sides[0]), float(sides[1])))  # type: ignore[return-value]  # fmt: skip


class PlanarRigidBody(VehicleModel, name="full"):
    """3-DOF Newton-Euler in the body frame (eq. 14, corrected; eq. 17 in the inertial frame).

    m (dvx/dt - vy r) = Fx, m (dvy/dt + vx r) = Fy, I dr/dt = Mz (r = yaw rate); the bracketed
    rotating-frame terms are dropped if ``rotating_frame_terms`` is false.
    """

    summary = (
        "3-DOF Newton-Euler (eqs. 14-17, corrected)"
    )

    free_velocities = (0, 1, 2)

    def body_kernel(self, params: ModelParameters) -> RigidBodyKernel:
        """The mass, the yaw inertia I and the rotating-frame switch."""
        self.inertia = params.yaw_inertia
        return RigidBodyKernel(params.mass, params.yaw_inertia, self.rotating)


class RigidBodyKernel(NamedTuple):
    """The full model's numbers: m, I and 1 (0) with (without) the rotating-frame terms."""

    mass: float
    inertia: float
    rotating: float

    @staticmethod
    @compiled
    def constrained(body: RigidBodyKernel, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """No constraint: unchanged."""
        return vx, vy, yaw_rate

    @staticmethod
    @compiled
    def acceleration(
        body: RigidBodyKernel, force_x: float, force_y: float, moment: float, velocity: Vector3
    ) -> Vector3:
        """Eq. 14 solved for the accelerations."""
        vx, vy, yaw_rate = velocity
        mass, rotating = body.mass, body.rotating
        return (
            force_x / mass + rotating * vy * yaw_rate,
            force_y / mass - rotating * vx * yaw_rate,
            moment / body.inertia,
        )

    @staticmethod
    @compiled
    def acceleration_jacobian(
        body: RigidBodyKernel, resultant_jacobian: Matrix3, velocity: Vector3
    ) -> Matrix3:
        """The resultant's Jacobian over the mass matrix, plus the rotating-frame terms."""
        vx, vy, yaw_rate = velocity
        (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = resultant_jacobian
        mass, rotating, inertia = body.mass, body.rotating, body.inertia
        return (
            (fx_vx / mass, fx_vy / mass + rotating * yaw_rate, fx_r / mass + rotating * vy),
            (fy_vx / mass - rotating * yaw_rate, fy_vy / mass, fy_r / mass - rotating * vx),
            (m_vx / inertia, m_vy / inertia, m_r / inertia),
        )

    @staticmethod
    @compiled
    def force_to_acceleration(
        body: RigidBodyKernel, force_x: float, force_y: float, moment: float
    ) -> Vector3:
        """(dFx/m, dFy/m, dMz/I)."""
        return force_x / body.mass, force_y / body.mass, moment / body.inertia


class OperativeConstraintModel(VehicleModel, name="reduced"):
    """The paper's reduced model (eqs. 19-21): vy = -S r imposed, constraint force eliminated.

    S is ``reduced_model_skid``; vx and the yaw rate are the states (docs/model.md).
    """

    summary = (
        "the paper's reduced model under the operative constraint vy + S*yaw_rate = 0 "
        "(eqs. 19-21)"
    )

    free_velocities = (0, 2)

    def body_kernel(self, params: ModelParameters) -> OperativeConstraintKernel:
        """S and the yaw inertia about the constrained ICR axis, I + m S^2."""
        self.skid = params.reduced_model_skid
        self.inertia = params.yaw_inertia + params.mass * self.skid * self.skid
        return OperativeConstraintKernel(params.mass, params.yaw_inertia, self.inertia,
                                         self.skid, self.rotating)  # fmt: skip


class OperativeConstraintKernel(NamedTuple):
    """The reduced model's numbers: m, I, I + m S^2, S and the rotating-frame switch."""

    mass: float
    yaw_inertia: float
    inertia: float
    skid: float
    rotating: float

    @staticmethod
    @compiled
    def constrained(
        body: OperativeConstraintKernel, vx: float, vy: float, yaw_rate: float
    ) -> Vector3:
        """(vx, -S r, r): the operative constraint of eq. 18."""
        return vx, -body.skid * yaw_rate, yaw_rate

    @staticmethod
    @compiled
    def acceleration(
        body: OperativeConstraintKernel, force_x: float, force_y: float, moment: float,
        velocity: Vector3,
    ) -> Vector3:  # fmt: skip
        """Eq. 21 with the rotating-frame terms (docs/model.md, reduced model)."""
        vx, _vy, yaw_rate = velocity
        skid, mass, rotating = body.skid, body.mass, body.rotating
        yaw_acceleration = (moment - skid * force_y + rotating * mass * skid * vx * yaw_rate) / (
            body.yaw_inertia + mass * skid * skid
        )
        dvx = force_x / mass - rotating * skid * yaw_rate * yaw_rate
        return dvx, -skid * yaw_acceleration, yaw_acceleration

    @staticmethod
    @compiled
    def acceleration_jacobian(
        body: OperativeConstraintKernel, resultant_jacobian: Matrix3, velocity: Vector3
    ) -> Matrix3:
        """Vy = -S r is substituted: d/dr picks up -S d/dvy."""
        vx, _vy, yaw_rate = velocity
        (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = resultant_jacobian
        skid, mass, rotating, inertia = body.skid, body.mass, body.rotating, body.inertia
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

    @staticmethod
    @compiled
    def force_to_acceleration(
        body: OperativeConstraintKernel, force_x: float, force_y: float, moment: float
    ) -> Vector3:
        """(dFx/m, -S dr, dr) with dr = (dMz - S dFy) / (I + m S^2)."""
        yaw = (moment - body.skid * force_y) / body.inertia
        return force_x / body.mass, -body.skid * yaw, yaw


def vehicle_model(params: ModelParameters | None = None) -> VehicleModel:
    """The vehicle model, tyre law and powertrain ``params`` choose (default robot: paper's)."""
    chosen = params if params is not None else ModelParameters()
    tyre_law = TYRE_FORCE_LAWS.named(chosen.tyre_force_law).from_parameters(chosen)
    powertrain = POWERTRAINS.named(chosen.powertrain).from_parameters(chosen)
    return VEHICLE_MODELS.named(chosen.model)(chosen, tyre_law, powertrain)


def pose_derivative(yaw: float, vx: float, vy: float, yaw_rate: float) -> Vector3:
    """(dX/dt, dY/dt, dphi/dt) = (R(phi) (vx, vy), yaw_rate): the kinematics of section 2."""
    cos_yaw, sin_yaw = math.cos(yaw), math.sin(yaw)
    return cos_yaw * vx - sin_yaw * vy, sin_yaw * vx + cos_yaw * vy, yaw_rate


def state_derivative(
    time: float,
    state: npt.ArrayLike,
    wheel_speeds: tuple[float, float],
    model: VehicleModel,
) -> npt.NDArray[np.float64]:
    """solve_ivp-style right-hand side f(t, x, u) of the whole state (time unused)."""
    del time  # autonomous
    x = np.asarray(state, dtype=float)
    vx, vy, yaw_rate = float(x[3]), float(x[4]), float(x[5])
    pose_rate = pose_derivative(float(x[2]), vx, vy, yaw_rate)
    acceleration = model.velocity_derivative(vx, vy, yaw_rate, *wheel_speeds)
    return np.array(pose_rate + acceleration)


def global_acceleration(
    state: npt.ArrayLike,
    wheel_speeds: tuple[float, float],
    model: VehicleModel,
    *,
    paper_coriolis_term: bool = False,
) -> npt.NDArray[np.float64]:
    """Q'' = (X'', Y'', phi'') from eq. 17 in the inertial frame: M Q'' + c = E.

    Correct Newton-Euler has no velocity term there: c holds only the friction forces, and
    M Q'' = (R(phi) (Fx, Fy), Mz).  ``paper_coriolis_term`` adds the paper's
    c = m phi' [[0, 1, 0], [-1, 0, 0], [0, 0, 0]] Q', which makes eq. 17 the global image of
    eq. 16 *without* the rotating-frame terms (docs/model.md, correction 5b).
    """
    x = np.asarray(state, dtype=float)
    yaw, vx, vy, yaw_rate = float(x[2]), float(x[3]), float(x[4]), float(x[5])
    force_x, force_y, moment = model.contacts.resultant(vx, vy, yaw_rate, *wheel_speeds)
    global_x, global_y, _ = pose_derivative(yaw, force_x, force_y, 0.0)
    params = model.parameters
    acceleration = np.array(
        [global_x / params.mass, global_y / params.mass, moment / params.yaw_inertia]
    )
    if paper_coriolis_term:
        x_dot, y_dot, _ = pose_derivative(yaw, vx, vy, yaw_rate)
        acceleration[0] -= yaw_rate * y_dot
        acceleration[1] += yaw_rate * x_dot
    return acceleration
