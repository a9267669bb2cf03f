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
from typing import ClassVar, NamedTuple

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.registry import Registered, Registry
from skidsteer_sim.model.tyre import TYRE_FORCE_LAWS, TyreForceLaw

Vector3 = tuple[float, float, float]
Matrix3 = tuple[Vector3, Vector3, Vector3]
VEHICLE_MODELS: Registry[VehicleModel] = Registry("vehicle model")


class WheelForces(NamedTuple):
    """Contact forces of the four wheels in the body frame, N.

    ``longitudinal[i]`` is F_i along +x, ``lateral[i]`` is P_i along +y, for wheels 1-4.
    """

    longitudinal: tuple[float, float, float, float]
    lateral: tuple[float, float, float, float]


def wheel_positions(params: ModelParameters) -> tuple[tuple[float, float], ...]:
    """Contact points (x_i, y_i) of wheels 1-4 in the body frame (docs/model.md, frames)."""
    half_base, half_track = 0.5 * params.wheelbase, 0.5 * params.track_width
    return (
        (half_base, half_track),
        (-half_base, half_track),
        (half_base, -half_track),
        (-half_base, -half_track),
    )


def contact_speeds_x(vx: float, yaw_rate: float, params: ModelParameters) -> tuple[float, float]:
    """Longitudinal contact-point speeds (u_left, u_right) of eq. 1, m/s."""
    half_track = 0.5 * params.track_width
    return vx - half_track * yaw_rate, vx + half_track * yaw_rate


class SkidSteerContacts:
    """The four contacts of a skid-steer: their forces, resultant and its Jacobian.

    Equal loads N = m g / 4 (paper assumption 6); each contact's force is the tyre law's.
    """

    def __init__(self, params: ModelParameters, tyre_law: TyreForceLaw) -> None:
        self.tyre_law = tyre_law
        self.load = params.normal_load
        self.wheel_radius = params.wheel_radius
        self.half_track = 0.5 * params.track_width
        self.half_base = 0.5 * params.wheelbase
        self.positions = wheel_positions(params)

    def wheel_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """Longitudinal F_i (eq. 15) and lateral P_i (eqs. 10-13, corrected labels), wheels 1-4.

        Each contact force is anti-parallel to the contact's sliding velocity
        (u_x - r*omega, u_y), for either wheel direction.
        """
        rim_left, rim_right = self.wheel_radius * omega_left, self.wheel_radius * omega_right
        half_track = self.half_track
        slide_left = vx - half_track * yaw_rate - rim_left
        slide_right = vx + half_track * yaw_rate - rim_right
        slide_front, slide_rear = vy + self.half_base * yaw_rate, vy - self.half_base * yaw_rate
        law, load = self.tyre_law, self.load
        c1 = law.coefficient(rim_left, slide_left, slide_front, load)
        c2 = law.coefficient(rim_left, slide_left, slide_rear, load)
        c3 = law.coefficient(rim_right, slide_right, slide_front, load)
        c4 = law.coefficient(rim_right, slide_right, slide_rear, load)
        return WheelForces(
            (-c1 * slide_left, -c2 * slide_left, -c3 * slide_right, -c4 * slide_right),
            (-c1 * slide_front, -c2 * slide_rear, -c3 * slide_front, -c4 * slide_rear),
        )

    def generalized_force(self, forces: WheelForces) -> Vector3:
        """(sum F_i, sum P_i, yaw moment) about the mass centre: right-hand sides of eq. 14."""
        f1, f2, f3, f4 = forces.longitudinal
        p1, p2, p3, p4 = forces.lateral
        moment = self.half_track * (-f1 - f2 + f3 + f4) + self.half_base * (p1 - p2 + p3 - p4)
        return f1 + f2 + f3 + f4, p1 + p2 + p3 + p4, moment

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
        radius, law, load = self.wheel_radius, self.tyre_law, self.load
        rims = (radius * omega_left, radius * omega_left, radius * omega_right,
                radius * omega_right)  # fmt: skip
        a11 = a12 = a13 = a21 = a22 = a23 = a31 = a32 = a33 = 0.0
        for rim_speed, (x_wheel, y_wheel) in zip(rims, self.positions, strict=True):
            sliding_x = vx - yaw_rate * y_wheel - rim_speed
            sliding_y = vy + yaw_rate * x_wheel
            g11, g12, g21, g22 = law.gradient(rim_speed, sliding_x, sliding_y, load)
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


class VehicleModel(Registered, ABC):
    """d(vx, vy, yaw_rate)/dt of a skid-steer and its Jacobian; chosen by name (``model``).

    ``free_velocities`` are the indices of (vx, vy, yaw_rate) that are states of the model
    (the others follow from :meth:`constrained`); the steady-state solver solves for them.
    """

    registry = VEHICLE_MODELS
    free_velocities: ClassVar[tuple[int, ...]]

    def __init__(self, params: ModelParameters, tyre_law: TyreForceLaw) -> None:
        self.parameters = params
        self.contacts = SkidSteerContacts(params, tyre_law)
        self.mass = params.mass
        self.rotating = 1.0 if params.rotating_frame_terms else 0.0

    def wheel_forces(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> WheelForces:
        """The four contact forces in this state (see :class:`SkidSteerContacts`)."""
        return self.contacts.wheel_forces(vx, vy, yaw_rate, omega_left, omega_right)

    def constrained(self, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """The velocity with the model's constraints imposed (none: unchanged)."""
        return vx, vy, yaw_rate

    @abstractmethod
    def velocity_derivative(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """d(vx, vy, yaw_rate)/dt."""

    @abstractmethod
    def velocity_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """d(velocity_derivative)/d(vx, vy, yaw_rate), for the integrator (docs/model.md)."""


class PlanarRigidBody(VehicleModel, name="full"):
    """3-DOF Newton-Euler in the body frame (eq. 14, corrected; eq. 17 in the inertial frame).

    m (dvx/dt - vy r) = Fx, m (dvy/dt + vx r) = Fy, I dr/dt = Mz (r = yaw rate); the bracketed
    rotating-frame terms are dropped if ``rotating_frame_terms`` is false.
    """

    free_velocities = (0, 1, 2)

    def __init__(self, params: ModelParameters, tyre_law: TyreForceLaw) -> None:
        super().__init__(params, tyre_law)
        self.inertia = params.yaw_inertia

    def velocity_derivative(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """Eq. 14 solved for the accelerations."""
        force_x, force_y, moment = self.contacts.resultant(
            vx, vy, yaw_rate, omega_left, omega_right
        )
        mass, rotating = self.mass, self.rotating
        return (
            force_x / mass + rotating * vy * yaw_rate,
            force_y / mass - rotating * vx * yaw_rate,
            moment / self.inertia,
        )

    def velocity_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """The resultant's Jacobian over the mass matrix, plus the rotating-frame terms."""
        (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = (
            self.contacts.resultant_jacobian(vx, vy, yaw_rate, omega_left, omega_right)
        )
        mass, rotating, inertia = self.mass, self.rotating, self.inertia
        return (
            (fx_vx / mass, fx_vy / mass + rotating * yaw_rate, fx_r / mass + rotating * vy),
            (fy_vx / mass - rotating * yaw_rate, fy_vy / mass, fy_r / mass - rotating * vx),
            (m_vx / inertia, m_vy / inertia, m_r / inertia),
        )


class OperativeConstraintModel(VehicleModel, name="reduced"):
    """The paper's reduced model (eqs. 19-21): vy = -S r imposed, constraint force eliminated.

    S is ``reduced_model_skid``; vx and the yaw rate are the states (docs/model.md).
    """

    free_velocities = (0, 2)

    def __init__(self, params: ModelParameters, tyre_law: TyreForceLaw) -> None:
        super().__init__(params, tyre_law)
        self.skid = params.reduced_model_skid
        self.inertia = params.yaw_inertia + params.mass * self.skid * self.skid

    def constrained(self, vx: float, vy: float, yaw_rate: float) -> Vector3:
        """(vx, -S r, r): the operative constraint of eq. 18."""
        return vx, -self.skid * yaw_rate, yaw_rate

    def velocity_derivative(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Vector3:
        """Eq. 21 with the rotating-frame terms (docs/model.md, reduced model)."""
        skid = self.skid
        vy = -skid * yaw_rate
        force_x, force_y, moment = self.contacts.resultant(
            vx, vy, yaw_rate, omega_left, omega_right
        )
        mass, rotating = self.mass, self.rotating
        yaw_acceleration = (moment - skid * force_y + rotating * mass * skid * vx * yaw_rate) / (
            self.parameters.yaw_inertia + mass * skid * skid
        )
        dvx = force_x / mass - rotating * skid * yaw_rate * yaw_rate
        return dvx, -skid * yaw_acceleration, yaw_acceleration

    def velocity_jacobian(
        self, vx: float, vy: float, yaw_rate: float, omega_left: float, omega_right: float
    ) -> Matrix3:
        """Vy = -S r is substituted: d/dr picks up -S d/dvy."""
        skid = self.skid
        vy = -skid * yaw_rate
        (fx_vx, fx_vy, fx_r), (fy_vx, fy_vy, fy_r), (m_vx, m_vy, m_r) = (
            self.contacts.resultant_jacobian(vx, vy, yaw_rate, omega_left, omega_right)
        )
        mass, rotating, inertia = self.mass, self.rotating, self.inertia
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


def vehicle_model(params: ModelParameters | None = None) -> VehicleModel:
    """The vehicle model and tyre law that ``params`` choose (defaults: the paper's robot)."""
    chosen = params if params is not None else ModelParameters()
    tyre_law = TYRE_FORCE_LAWS.named(chosen.tyre_force_law).from_parameters(chosen)
    return VEHICLE_MODELS.named(chosen.model)(chosen, tyre_law)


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
