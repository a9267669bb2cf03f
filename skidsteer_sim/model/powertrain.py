"""Powertrains: how the wheels of each side follow their speed commands.

A powertrain is a :class:`Powertrain` subclass registered under the name the parameter
``powertrain`` chooses.  ``ideal`` makes the wheels perfect speed sources (the paper);
``motor`` gives each side a speed loop with a time constant, a torque limit and a top speed,
driving the side's inertia against the ground's reaction torque, so the wheel speeds become
states (``state_size``: the integrator steps them with the velocities).  Equations in
docs/model.md, "Powertrain".
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections import deque
from typing import ClassVar

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.algebra import DriveLinearisation, Vector3, WheelPair
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.registry import Registered, Registry
from skidsteer_sim.model.state import State

FloatArray = npt.NDArray[np.float64]
_NO_COUPLING = (0.0, 0.0, 0.0)
POWERTRAINS: Registry[Powertrain] = Registry("powertrain")


class Powertrain(Registered, ABC):
    """From wheel speed commands to wheel speeds; chosen by name (``powertrain``).

    ``state_size`` is the number of wheel states it adds to the velocity state (0 or 2).
    """

    registry = POWERTRAINS
    state_size: ClassVar[int]

    @classmethod
    @abstractmethod
    def from_parameters(cls, params: ModelParameters) -> Powertrain:
        """The powertrain that ``params`` describe."""

    @abstractmethod
    def wheel_speeds(self, state: State, commands: WheelPair) -> WheelPair:
        """The wheel speeds in force in ``state`` while ``commands`` are held, rad/s."""

    def wheel_rates(
        self, commands: WheelPair, omegas: WheelPair, side_forces: WheelPair
    ) -> WheelPair:
        """d(omega_left, omega_right)/dt (none for a powertrain without state)."""
        del commands, omegas, side_forces
        return 0.0, 0.0

    def free_rate_slope(
        self, commands: WheelPair, omegas: WheelPair, side_forces: WheelPair
    ) -> float | None:
        """d(own rate)/d(own omega) while the rates do not depend on the ground; None if they do.

        A powertrain without state has no rates: 0.
        """
        del commands, omegas, side_forces
        return 0.0

    def wheel_rate_jacobian(
        self, commands: WheelPair, omegas: WheelPair, drive: DriveLinearisation
    ) -> tuple[tuple[Vector3, Vector3], WheelPair]:
        """d(wheel rates)/d(vx, vy, yaw_rate) per side, and d(own rate)/d(own omega).

        A powertrain without state has no rates: zeros.
        """
        del commands, omegas, drive
        return (_NO_COUPLING, _NO_COUPLING), (0.0, 0.0)

    def top_speed(self) -> tuple[float, str]:
        """The fastest wheel speed it follows, rad/s, and the parameter that sets it ('' none)."""
        return math.inf, ""


class IdealPowertrain(Powertrain, name="ideal"):
    """Perfect speed sources: the wheel speed is the command, whatever the load."""

    summary = (
        "perfect speed sources (the paper: the wheel speed is the command)"
    )

    state_size = 0

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> Powertrain:
        """No parameters."""
        del params
        return cls()

    def wheel_speeds(self, state: State, commands: WheelPair) -> WheelPair:
        """The commands."""
        return commands


class MotorPowertrain(Powertrain, name="motor"):
    """A speed loop per side: first-order response with time constant tau, within limits.

    The drive asks for T = J (omega_ref - omega)/tau + r F (the loop with its load
    compensation, as a well-tuned PI loop behaves), limited to |T| <= T_max, and
    J d(omega)/dt = T - r F, where F is the traction of the side's two contacts and
    omega_ref the command limited to the top speed.  So the step response has time constant
    tau while the torque suffices, and accelerates at (T_max - r F)/J when it does not.
    """

    summary = (
        "a speed loop per side with time constant, torque and speed limits, driving the side's "
        "inertia against the ground's reaction, so the wheel speed is a state (joint_states "
        "report it)"
    )

    state_size = 2

    def __init__(
        self,
        *,
        time_constant: float,
        max_torque: float,
        max_speed: float,
        inertia: float,
        side_radii: tuple[float, float],
    ) -> None:
        self.time_constant = time_constant
        self.max_torque = max_torque
        self.max_speed = max_speed
        self.inertia = inertia
        self.side_radii = side_radii  # (left, right): a side's ground load acts at its radius

    @classmethod
    def from_parameters(cls, params: ModelParameters) -> Powertrain:
        """The motor parameters and the sides' rolling radii of ``params``."""
        return cls(
            time_constant=params.motor_time_constant,
            max_torque=params.motor_max_torque,
            max_speed=params.motor_max_speed,
            inertia=params.drive_inertia,
            side_radii=params.side_radii,
        )

    def wheel_speeds(self, state: State, commands: WheelPair) -> WheelPair:
        """The wheel speeds of the state."""
        return state.omega_left, state.omega_right

    def top_speed(self) -> tuple[float, str]:
        """``motor_max_speed``: commands beyond it are followed at it."""
        return self.max_speed, "motor_max_speed"

    def reference(self, command: float) -> float:
        """The speed the loop tracks: the command within the top speed."""
        return max(-self.max_speed, min(self.max_speed, command))

    def torque(
        self, side: int, command: float, omega: float, side_force: float
    ) -> tuple[float, bool]:
        """The torque side 0 (left) or 1 (right) delivers, and whether it is at its limit."""
        wanted = self.inertia * (self.reference(command) - omega) / self.time_constant
        wanted += self.side_radii[side] * side_force
        limited = max(-self.max_torque, min(self.max_torque, wanted))
        return limited, limited != wanted

    def wheel_rates(
        self, commands: WheelPair, omegas: WheelPair, side_forces: WheelPair
    ) -> WheelPair:
        """(T - r F)/J for each side (:meth:`torque`, written out: it runs twice a substep)."""
        (radius_left, radius_right), gain = self.side_radii, self.inertia / self.time_constant
        top, limit = self.max_speed, self.max_torque
        load_left, load_right = radius_left * side_forces[0], radius_right * side_forces[1]
        left = gain * (max(-top, min(top, commands[0])) - omegas[0]) + load_left
        right = gain * (max(-top, min(top, commands[1])) - omegas[1]) + load_right
        return (
            (max(-limit, min(limit, left)) - load_left) / self.inertia,
            (max(-limit, min(limit, right)) - load_right) / self.inertia,
        )

    def advance_wheels_of(
        self, commands: FloatArray, omegas: FloatArray, side_forces: FloatArray, duration: float
    ) -> FloatArray:
        """Wheel speeds ``duration`` s later over arrays, commands and load held (calibration).

        While the torque suffices, the exact solution of the first-order law,
        omega_ref + (omega - omega_ref) exp(-duration/tau); at the limit, one explicit step of
        (T_max - r F)/J, not beyond that solution.  Meant for durations well below tau.
        """
        reference = np.clip(commands, -self.max_speed, self.max_speed)
        load = np.asarray(self.side_radii) * side_forces
        wanted = self.inertia * (reference - omegas) / self.time_constant + load
        limited = np.clip(wanted, -self.max_torque, self.max_torque)
        free = reference + (omegas - reference) * math.exp(-duration / self.time_constant)
        driven = omegas + duration * (limited - load) / self.inertia
        overshoot = (driven - free) * (reference - omegas) > 0.0
        return np.where((limited != wanted) & ~overshoot, driven, free)

    def free_rate_slope(
        self, commands: WheelPair, omegas: WheelPair, side_forces: WheelPair
    ) -> float | None:
        """-1/tau while neither drive is at its torque limit; None at the limit.

        Below the limit the wheels follow their own first-order law; at it the ground's load
        sets the rates.
        """
        if self.any_saturated(commands, omegas, side_forces):
            return None
        return -1.0 / self.time_constant

    def any_saturated(self, commands: WheelPair, omegas: WheelPair, side_forces: WheelPair) -> bool:
        """Whether either drive is at its torque limit."""
        return (self.torque(0, commands[0], omegas[0], side_forces[0])[1]
                or self.torque(1, commands[1], omegas[1], side_forces[1])[1])  # fmt: skip

    def wheel_rate_jacobian(
        self, commands: WheelPair, omegas: WheelPair, drive: DriveLinearisation
    ) -> tuple[tuple[Vector3, Vector3], WheelPair]:
        """d(wheel rates)/d(vx, vy, yaw_rate) per side, and d(own rate)/d(own omega).

        Within the torque limit the rate is (omega_ref - omega)/tau: -1/tau, no coupling.  At
        the limit it is (+/-T_max - r F)/J: the ground's dependence on the state, times -r/J.
        """
        left = self._side_jacobian(commands[0], omegas[0], drive, 0)
        right = self._side_jacobian(commands[1], omegas[1], drive, 1)
        return (left[0], right[0]), (left[1], right[1])

    def _side_jacobian(
        self, command: float, omega: float, drive: DriveLinearisation, side: int
    ) -> tuple[Vector3, float]:
        if not self.torque(side, command, omega, drive.side_forces[side])[1]:
            return _NO_COUPLING, -1.0 / self.time_constant
        gain = -self.side_radii[side] / self.inertia
        by_velocity = drive.side_by_velocity[side]
        row = (gain * by_velocity[0], gain * by_velocity[1], gain * by_velocity[2])
        return row, gain * drive.side_by_omega[side]


class CommandDelay:
    """Commands delayed by a dead time, sampled at the ticks: the command of ``n`` ticks ago.

    ``n`` = round(dead time / tick); before the first ``n`` ticks the wheels are at rest.
    """

    def __init__(self, dead_time: float) -> None:
        self.dead_time = dead_time
        self._queue: deque[WheelPair] = deque()
        self._ticks = -1

    def reset(self) -> None:
        """Forget every command."""
        self._queue.clear()

    def __call__(self, commands: WheelPair, tick: float) -> WheelPair:
        """The command in force now, for a new ``commands`` of a tick of ``tick`` s."""
        if not self.dead_time:
            return commands
        ticks = round(self.dead_time / tick) if math.isfinite(tick) and tick > 0 else 0
        if ticks != self._ticks:
            self._ticks = ticks
            self._queue = deque(self._queue, maxlen=ticks + 1)
        self._queue.append(commands)
        return self._queue[0] if len(self._queue) > ticks else (0.0, 0.0)
