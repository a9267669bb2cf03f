"""Vehicle models (paper eqs. 1, 10-17, 19-21, corrected): stateless right-hand sides.

State ``(X, Y, phi, vx, vy, yaw_rate)``: global pose (REP-103, x forward, y left) and the
body-frame twist.  Inputs ``(omega_left, omega_right)``: wheel angular speeds in rad/s,
+ forward, wheels 1, 2 on the left and 3, 4 on the right (paper numbering).  A
:class:`VehicleModel` holds parameters only, never state: its velocity block
(:meth:`~VehicleModel.velocity_derivative`, :meth:`~VehicleModel.velocity_jacobian`) is what
the integrator and the steady-state solver are given, as python-control is given ``updfcn``.
Models register under the name the parameter ``model`` chooses; :func:`vehicle_model` builds
the configured one with its tyre law.  All equations use the notation of docs/model.md.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from typing import Any, ClassVar, NamedTuple

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.algebra import DriveLinearisation, Matrix3, Vector3, WheelPair
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.powertrain import POWERTRAINS, IdealPowertrain, Powertrain
from skidsteer_sim.model.registry import Registered, Registry
from skidsteer_sim.model.tyre import TYRE_FORCE_LAWS, TyreForceLaw

VEHICLE_MODELS: Registry[VehicleModel] = Registry("vehicle model")
_ZERO = (0.0, 0.0, 0.0)


class WheelForces(NamedTuple):
    """Contact forces of the wheels in the body frame, N.

    ``longitudinal[i]`` is F_i along +x, ``lateral[i]`` is P_i along +y, for wheels 1..2n
    (the left side front to back, then the right; four wheels: the paper's 1-4).
    ``loads[i]`` is the normal load N_i they were found under, where the caller has it (the
    contacts' ``tyre_forces`` do; rolling resistance takes it from there).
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


def _signed(terms: Sequence[tuple[float, str]], scale: str) -> str:
    """``c0 v0 + c1 v1 + ...`` as source: +/-1 as a sign, other factors by name."""
    parts = []
    for index, (factor, name) in enumerate(terms):
        if factor in (1.0, -1.0):
            sign = "+" if factor > 0 else "-"
            parts.append(f"{sign} {name}" if index else ("" if factor > 0 else "-") + name)
        else:
            parts.append(f"{'+ ' if index else ''}{scale}_{index} * {name}")
    return " ".join(parts)


def _moved_loads(contacts: SkidSteerContacts) -> str:
    """Source of ``wheel_loads(vx, yaw_rate)``: each axle's static load moved across the track.

    Each axle moves gain * vx * r from its inner wheel to its outer one (``com_height``),
    at most its static load, so no wheel pulls (floats only).
    """
    axles = range(len(contacts.axle_loads))
    lines = ["", "def wheel_loads(vx, yaw_rate):", "    moved = transfer_gain * vx * yaw_rate"]
    lines += [f"    moved_{k} = min(max(moved, -axle_{k}), axle_{k})" for k in axles]
    left = [f"axle_{k} - moved_{k}" for k in axles]
    right = [f"axle_{k} + moved_{k}" for k in axles]
    lines.append(f"    return {', '.join(left + right)}")
    return "\n".join(lines) + "\n"


def _written_out(contacts: SkidSteerContacts) -> dict[str, Any]:
    """The per-wheel arithmetic of eqs. 14-15 written out for these wheels, compiled once.

    As the paper writes it for four wheels (F1 + F2 + F3 + F4, W/2 (-F1 - F2 + F3 + F4) +
    L/2 (P1 - P2 + P3 - P4)): evaluated as fast as hand-written arithmetic and in the same
    order for any number of wheels (so four wheels keep the paper's floating-point results);
    ``generalized_force`` and ``side_sums`` on floats or arrays alike, ``tyre_forces`` on
    floats (a mass centre above the ground adds ``wheel_loads``, whose lift-off limit is
    written with min and max).  ``source`` is what was compiled.
    """
    sides, count = contacts.sides, len(contacts.sides)
    per_side = count // 2
    f = [f"f{i}" for i in range(count)]
    p = [f"p{i}" for i in range(count)]
    rims, slides = ("rim_left", "rim_right"), ("slide_left", "slide_right")
    calls = "\n".join(
        f"    f{i}, p{i} = force({rims[side]}, {slides[side]}, vy + x_{i} * yaw_rate, load_{i})"
        for i, side in enumerate(sides)
    )
    offset = "\n    moment -= com_offset * lateral" if contacts.com_offset else ""
    signs = [1.0 if side else -1.0 for side in sides]  # of F_i in the moment: written as signs
    turning = _signed(list(zip(signs, f, strict=True)), "sign")
    across = _signed(list(zip(contacts.stations, p, strict=True)), "station")
    rolled = ", ".join(f"f{i} + rolling[{side}] * load_{i}" for i, side in enumerate(sides))
    loads = ", ".join(f"load_{i}" for i in range(count))
    moving = bool(contacts.transfer_gain)
    moved = f"\n    {loads}, = wheel_loads(vx, yaw_rate)" if moving else ""
    found_under = f"({loads},)" if moving else "static_loads"
    given = f"\n    {loads}, = loads" if moving else ""
    source = f"""
def tyre_forces(vx, vy, yaw_rate, omega_left, omega_right):
    rim_left, rim_right = radius_left * omega_left, radius_right * omega_right
    slide_left = vx - half_track * yaw_rate - rim_left
    slide_right = vx + half_track * yaw_rate - rim_right{moved}
{calls}
    return WheelForces(({", ".join(f)},), ({", ".join(p)},), {found_under})

def generalized_force(forces):
    {", ".join(f)}, = forces.longitudinal
    {", ".join(p)}, = forces.lateral
    lateral = {" + ".join(p)}
    moment = half_track * ({turning}) + half_base * ({across}){offset}
    return {" + ".join(f)}, lateral, moment

def side_sums(values):
    {", ".join(f)}, = values
    return {" + ".join(f[:per_side])}, {" + ".join(f[per_side:])}

def with_rolling(longitudinal, rolling, loads):
    {", ".join(f)}, = longitudinal{given}
    return ({rolled},)
"""
    if moving:
        source += _moved_loads(contacts)
    names: dict[str, Any] = {
        "WheelForces": WheelForces, "force": contacts.tyre_law.force,
        "radius_left": contacts.side_radii[0], "radius_right": contacts.side_radii[1],
        "half_track": contacts.half_track,
        "half_base": contacts.half_base, "com_offset": contacts.com_offset,
        "transfer_gain": contacts.transfer_gain, "static_loads": contacts.loads,
        **{f"axle_{k}": load for k, load in enumerate(contacts.axle_loads)},
    }  # fmt: skip
    for i, ((x_wheel, _y), load) in enumerate(zip(contacts.positions, contacts.loads,
                                                  strict=True)):  # fmt: skip
        names |= {f"x_{i}": x_wheel, f"load_{i}": load, f"station_{i}": contacts.stations[i]}
    exec(compile(source, f"<contacts of {count} wheels>", "exec"), names)
    names["source"] = source
    return names


class SkidSteerContacts:
    """The contacts of a skid-steer, n axles of two wheels: forces, resultant, Jacobian.

    Each contact's force is the tyre law's under its axle's normal load (equal loads, the
    paper's assumption 6, when the mass centre is centred), plus rolling resistance.  The
    wheels of a side share its wheel speed.  Written out per wheel (:func:`_written_out`):

    - ``tyre_forces(vx, vy, yaw_rate, omega_left, omega_right)``: the tyre laws' forces, F_i
      (eq. 15) and P_i (eqs. 10-13, corrected labels), each opposing the contact's sliding
      velocity (u_x - r*omega, u_y), for either wheel direction;
    - ``generalized_force(forces)``: (sum F_i, sum P_i, yaw moment) about the mass centre,
      the right-hand sides of eq. 14, M = (W/2)(sum_right F_i - sum_left F_i) +
      (L/2) sum_i t_i P_i - d sum_i P_i with x_i = t_i L/2 - d; floats or arrays (the
      vectorised field uses it as it is);
    - ``side_sums(values)``: (left, right) sums of a per-wheel quantity.
    """

    tyre_forces: Callable[[float, float, float, float, float], WheelForces]
    generalized_force: Callable[[WheelForces], Vector3]
    side_sums: Callable[[Sequence[Any]], tuple[Any, Any]]

    def __init__(self, params: ModelParameters, tyre_law: TyreForceLaw) -> None:
        self.tyre_law = tyre_law
        self.loads = params.wheel_loads
        self.axle_loads = params.axle_loads
        self.sides = params.wheel_sides
        self.stations = (*params.axle_stations, *params.axle_stations)
        self.side_radii = params.side_radii
        self.half_track = 0.5 * params.track_width
        self.positions = wheel_positions(params)
        self.half_base = 0.5 * params.wheelbase
        self.com_offset = params.com_offset_x
        self.transfer_gain = params.load_transfer_gain
        self.rolling_resistance = params.rolling_resistance
        self.rolling_floor = params.slip_speed_floor
        written = _written_out(self)
        self.source: str = written["source"]
        self.tyre_forces = written["tyre_forces"]
        self.generalized_force = written["generalized_force"]
        self.side_sums, self._with_rolling = written["side_sums"], written["with_rolling"]
        self._moved_loads = written.get("wheel_loads")
        self._fixed_loads_slopes = (0.0,) * len(self.loads)

    def wheel_loads(self, vx: float, yaw_rate: float) -> tuple[float, ...]:
        """Normal load of each wheel in this state, N: static, moved outward in a turn."""
        if self._moved_loads is None:
            return self.loads
        loads: tuple[float, ...] = self._moved_loads(vx, yaw_rate)
        return loads

    def _load_slopes(self, vx: float, yaw_rate: float) -> tuple[float, ...]:
        """d(N_i)/d(vx * yaw_rate) of each wheel: -/+ the gain, 0 where an axle lifted off."""
        gain, moved = self.transfer_gain, self.transfer_gain * vx * yaw_rate
        slopes = [gain if abs(moved) < load else 0.0 for load in self.axle_loads]
        return (*(-slope for slope in slopes), *slopes)

    def with_rolling_resistance(self, tyre: WheelForces, vx: float, yaw_rate: float) -> WheelForces:
        """The contact forces: tyre forces plus rolling resistance along each rolling speed.

        ``tyre``: from :attr:`tyre_forces`, whose loads the rolling resistance is under.
        """
        if not self.rolling_resistance:
            return tyre
        half_track = self.half_track
        rolling = (self._rolling(vx - half_track * yaw_rate),
                   self._rolling(vx + half_track * yaw_rate))  # fmt: skip
        longitudinal = self._with_rolling(tyre.longitudinal, rolling, tyre.loads)
        return WheelForces(longitudinal, tyre.lateral, tyre.loads)

    def wheel_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """Contact forces on the robot of the wheels in the body frame: tyre and rolling."""
        tyre = self.tyre_forces(vx, vy, yaw_rate, omega_left, omega_right)
        return self.with_rolling_resistance(tyre, vx, yaw_rate)

    def _rolling(self, rolling_speed: float) -> float:
        """Rolling resistance per newton of load: -c_rr u / max(|u|, floor)."""
        denominator = max(abs(rolling_speed), self.rolling_floor)
        return -self.rolling_resistance * rolling_speed / denominator

    def _rolling_slope(self, rolling_speed: float) -> float:
        """d(rolling resistance per newton)/du: -c_rr / floor below the floor, 0 above."""
        if abs(rolling_speed) >= self.rolling_floor:
            return 0.0
        return -self.rolling_resistance / self.rolling_floor

    def resultant(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """(Fx, Fy, Mz) of the contact forces in this state."""
        forces = self.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)
        return self.generalized_force(forces)

    def resultant_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """d(Fx, Fy, Mz)/d(vx, vy, yaw_rate) = sum_i B_i^T G_i B_i, B_i = d(sliding_i)/d(v)."""
        return self._linearise(vx, vy, yaw_rate, omega_left, omega_right, None)

    def drive_linearisation(
        self, velocity: Vector3, omegas: WheelPair, side_forces: WheelPair
    ) -> tuple[Matrix3, DriveLinearisation]:
        """The resultant's Jacobian, and how the forces depend on the wheel speeds.

        ``side_forces`` is the traction of each side in this state (the caller has it).  The
        tyre law's dependence on the rim speed through its denominator D is left out (a
        W-method needs only an approximate Jacobian; docs/model.md).
        """
        sides = [[0.0] * 8, [0.0] * 8]
        jacobian = self._linearise(*velocity, *omegas, sides)
        left, right = sides
        return jacobian, DriveLinearisation(
            side_forces=side_forces,
            resultant_by_omega=((left[1], left[2], left[3]), (right[1], right[2], right[3])),
            side_by_velocity=((left[4], left[5], left[6]), (right[4], right[5], right[6])),
            side_by_omega=(left[7], right[7]),
        )

    def _linearise(
        self,
        vx: float,
        vy: float,
        yaw_rate: float,
        omega_left: float,
        omega_right: float,
        sides: list[list[float]] | None,
    ) -> Matrix3:
        """The resultant's Jacobian; with ``sides``, also the drive terms, accumulated there.

        Per side (from index 1): d(Fx, Fy, Mz)/d(omega), d(traction)/d(vx, vy, yaw_rate),
        d(traction)/d(omega).
        """
        radii, law = self.side_radii, self.tyre_law
        side_rims = (radii[0] * omega_left, radii[1] * omega_right)
        a11 = a12 = a13 = a21 = a22 = a23 = a31 = a32 = a33 = 0.0
        loads, slopes = self.loads, self._fixed_loads_slopes
        if self.transfer_gain:
            loads, slopes = self.wheel_loads(vx, yaw_rate), self._load_slopes(vx, yaw_rate)
        for side, (x_wheel, y_wheel), load, slope in zip(self.sides, self.positions, loads,
                                                         slopes, strict=True):  # fmt: skip
            rim_speed, radius = side_rims[side], radii[side]
            sliding_x = vx - yaw_rate * y_wheel - rim_speed
            sliding_y = vy + yaw_rate * x_wheel
            g11, g12, g21, g22 = law.gradient(rim_speed, sliding_x, sliding_y, load)
            if slope:  # the load's own derivative: d(N)/d(vx, vy, r) = slope (r, 0, vx)
                along, across = law.force(rim_speed, sliding_x, sliding_y, slope)
                if sides is not None:
                    sides[side][4] += along * yaw_rate
                    sides[side][6] += along * vx
                if self.rolling_resistance:
                    along += slope * self._rolling(sliding_x + rim_speed)
                turning = x_wheel * across - y_wheel * along
                a11, a13 = a11 + along * yaw_rate, a13 + along * vx
                a21, a23 = a21 + across * yaw_rate, a23 + across * vx
                a31, a33 = a31 + turning * yaw_rate, a33 + turning * vx
            if sides is not None:
                terms = sides[side]
                terms[1] -= radius * g11
                terms[2] -= radius * g21
                terms[3] -= radius * (x_wheel * g21 - y_wheel * g11)
                terms[4] += g11
                terms[5] += g12
                terms[6] += x_wheel * g12 - y_wheel * g11
                terms[7] -= radius * g11
            if self.rolling_resistance:
                g11 += load * self._rolling_slope(sliding_x + rim_speed)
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


DrivenJacobian = tuple[
    Matrix3, tuple[Vector3, Vector3], tuple[Vector3, Vector3], tuple[float, float]
]


class VehicleModel(Registered, ABC):
    """d(vx, vy, yaw_rate)/dt of a skid-steer and its Jacobian; chosen by name (``model``).

    A model maps the contacts' resultant to accelerations (:meth:`acceleration`, its
    Jacobian, and its linear part :meth:`force_to_acceleration`); ``free_velocities`` are the
    indices of (vx, vy, yaw_rate) that are states of the model (the others follow from
    :meth:`constrained`).  It carries its powertrain, which adds the wheel speeds as states
    when it has any.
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
        self.derive(params)

    @abstractmethod
    def derive(self, params: ModelParameters) -> None:
        """The model's own constants from ``params`` (called once, at construction)."""

    def wheel_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """The contact forces in this state (see :class:`SkidSteerContacts`)."""
        return self.contacts.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)

    def constrained(self, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """The velocity with the model's constraints imposed (none: unchanged)."""
        return vx, vy, yaw_rate

    @abstractmethod
    def acceleration(self, resultant: Vector3, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """d(vx, vy, yaw_rate)/dt under the contacts' resultant (Fx, Fy, Mz)."""

    @abstractmethod
    def acceleration_jacobian(
        self, resultant_jacobian: Matrix3, vx: float, vy: float, yaw_rate: float
    ) -> Matrix3:
        """d(acceleration)/d(vx, vy, yaw_rate) given d(resultant)/d(vx, vy, yaw_rate)."""

    @abstractmethod
    def force_to_acceleration(self, change: Vector3) -> Vector3:
        """The acceleration change of a resultant change (the map's linear part)."""

    def velocity_derivative(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """d(vx, vy, yaw_rate)/dt at these wheel speeds."""
        vx, vy, yaw_rate = self.constrained(vx, vy, yaw_rate)
        return self.acceleration(
            self.contacts.resultant(vx, vy, yaw_rate, omega_left, omega_right), vx, vy, yaw_rate
        )

    def velocity_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """d(velocity_derivative)/d(vx, vy, yaw_rate), for the integrator (docs/model.md)."""
        constrained = self.constrained(vx, vy, yaw_rate)
        jacobian = self.contacts.resultant_jacobian(*constrained, omega_left, omega_right)
        return self.acceleration_jacobian(jacobian, *constrained)

    def driven_rates(
        self, velocity: Vector3, omegas: WheelPair, commands: WheelPair
    ) -> tuple[Vector3, WheelPair, WheelPair]:
        """d(vx, vy, yaw_rate)/dt, d(omega_left, omega_right)/dt, and each side's traction.

        The wheels feel the traction of their contacts only (rolling resistance is the
        tyre's own loss, not a torque the drive must overcome; docs/model.md).
        """
        vx, vy, yaw_rate = self.constrained(*velocity)
        contacts = self.contacts
        tyre = contacts.tyre_forces(vx, vy, yaw_rate, *omegas)
        forces = contacts.with_rolling_resistance(tyre, vx, yaw_rate)
        accelerations = self.acceleration(contacts.generalized_force(forces), vx, vy, yaw_rate)
        sides = contacts.side_sums(tyre.longitudinal)
        wheels = self.powertrain.wheel_rates(commands, omegas, sides)
        return accelerations, wheels, sides

    def driven_jacobian(
        self,
        velocity: Vector3,
        omegas: WheelPair,
        commands: WheelPair,
        side_forces: WheelPair,
    ) -> DrivenJacobian:
        """Blocks (A, B columns, C rows, D diagonal) of d(velocities, wheels)/d(the same).

        ``side_forces``: each side's traction in this state (from :meth:`driven_rates`).
        While neither drive is at its torque limit the wheels follow their own first-order
        law (C = 0, D = -1/tau): the coupling is one-way, and B is left out of the W-method's
        matrix (docs/model.md, "Integration with a powertrain").
        """
        powertrain = self.powertrain
        free = powertrain.free_rate_slope(commands, omegas, side_forces)
        if free is not None:
            a_block = self.velocity_jacobian(*velocity, *omegas)
            return a_block, (_ZERO, _ZERO), (_ZERO, _ZERO), (free, free)
        vx, vy, yaw_rate = self.constrained(*velocity)
        jacobian, drive = self.contacts.drive_linearisation((vx, vy, yaw_rate), omegas, side_forces)
        a_block = self.acceleration_jacobian(jacobian, vx, vy, yaw_rate)
        left, right = drive.resultant_by_omega
        b_columns = (self.force_to_acceleration(left), self.force_to_acceleration(right))
        c_rows, d_diagonal = powertrain.wheel_rate_jacobian(commands, omegas, drive)
        return a_block, b_columns, c_rows, d_diagonal


class PlanarRigidBody(VehicleModel, name="full"):
    """3-DOF Newton-Euler in the body frame (eq. 14, corrected; eq. 17 in the inertial frame).

    m (dvx/dt - vy r) = Fx, m (dvy/dt + vx r) = Fy, I dr/dt = Mz (r = yaw rate); the bracketed
    rotating-frame terms are dropped if ``rotating_frame_terms`` is false.
    """

    summary = (
        "3-DOF Newton-Euler (eqs. 14-17, corrected)"
    )

    free_velocities = (0, 1, 2)

    def derive(self, params: ModelParameters) -> None:
        """The yaw inertia I."""
        self.inertia = params.yaw_inertia

    def acceleration(self, resultant: Vector3, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """Eq. 14 solved for the accelerations."""
        force_x, force_y, moment = resultant
        mass, rotating = self.mass, self.rotating
        return (
            force_x / mass + rotating * vy * yaw_rate,
            force_y / mass - rotating * vx * yaw_rate,
            moment / self.inertia,
        )

    def acceleration_jacobian(
        self, resultant_jacobian: Matrix3, vx: float, vy: float, yaw_rate: float
    ) -> Matrix3:
        """The resultant's Jacobian over the mass matrix, plus the rotating-frame terms."""
        (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = resultant_jacobian
        mass, rotating, inertia = self.mass, self.rotating, self.inertia
        return (
            (fx_vx / mass, fx_vy / mass + rotating * yaw_rate, fx_r / mass + rotating * vy),
            (fy_vx / mass - rotating * yaw_rate, fy_vy / mass, fy_r / mass - rotating * vx),
            (m_vx / inertia, m_vy / inertia, m_r / inertia),
        )

    def force_to_acceleration(self, change: Vector3) -> Vector3:
        """(dFx/m, dFy/m, dMz/I)."""
        return change[0] / self.mass, change[1] / self.mass, change[2] / self.inertia


class OperativeConstraintModel(VehicleModel, name="reduced"):
    """The paper's reduced model (eqs. 19-21): vy = -S r imposed, constraint force eliminated.

    S is ``reduced_model_skid``; vx and the yaw rate are the states (docs/model.md).
    """

    summary = (
        "the paper's reduced model under the operative constraint vy + S*yaw_rate = 0 "
        "(eqs. 19-21)"
    )

    free_velocities = (0, 2)

    def derive(self, params: ModelParameters) -> None:
        """S and the yaw inertia about the constrained ICR axis, I + m S^2."""
        self.skid = params.reduced_model_skid
        self.inertia = params.yaw_inertia + params.mass * self.skid * self.skid

    def constrained(self, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """(vx, -S r, r): the operative constraint of eq. 18."""
        return vx, -self.skid * yaw_rate, yaw_rate

    def acceleration(self, resultant: Vector3, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """Eq. 21 with the rotating-frame terms (docs/model.md, reduced model)."""
        force_x, force_y, moment = resultant
        skid, mass, rotating = self.skid, self.mass, self.rotating
        yaw_acceleration = (moment - skid * force_y + rotating * mass * skid * vx * yaw_rate) / (
            self.parameters.yaw_inertia + mass * skid * skid
        )
        dvx = force_x / mass - rotating * skid * yaw_rate * yaw_rate
        return dvx, -skid * yaw_acceleration, yaw_acceleration

    def acceleration_jacobian(
        self, resultant_jacobian: Matrix3, vx: float, vy: float, yaw_rate: float
    ) -> Matrix3:
        """Vy = -S r is substituted: d/dr picks up -S d/dvy."""
        (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = resultant_jacobian
        skid, mass, rotating, inertia = self.skid, self.mass, self.rotating, self.inertia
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

    def force_to_acceleration(self, change: Vector3) -> Vector3:
        """(dFx/m, -S dr, dr) with dr = (dMz - S dFy) / (I + m S^2)."""
        yaw = (change[2] - self.skid * change[1]) / self.inertia
        return change[0] / self.mass, -self.skid * yaw, yaw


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
