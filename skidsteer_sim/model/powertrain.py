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
from typing import ClassVar, NamedTuple

import numpy as np
import numpy.typing as npt

from skidsteer_sim.model.algebra import Vector3, WheelPair
from skidsteer_sim.model.compiled import compiled, variant_method
from skidsteer_sim.model.parameters import ModelParameters
from skidsteer_sim.model.registry import Registered, Registry
from skidsteer_sim.model.state import State

FloatArray = npt.NDArray[np.float64]
POWERTRAINS: Registry[Powertrain] = Registry("powertrain")


# The powertrain kernels' compiled equations, called by the kernel's type (see compiled.py):
# (rate_left, rate_right) = wheel_rates(drive, command_l, command_r, omega_l, omega_r,
#     force_l, force_r); (free, slope_l, slope_r) = free_rate_slope(drive, same arguments);
# ((row_l, row_r), (d_l, d_r)) = wheel_rate_jacobian(drive, commands, omegas, drive terms).
wheel_rates = variant_method("wheel_rates")
free_rate_slope = variant_method("free_rate_slope")
wheel_rate_jacobian = variant_method("wheel_rate_jacobian")


class IdealKernel(NamedTuple):
    """Perfect speed sources: no numbers, no wheel states."""

    unused: float = 0.0  # numba takes no NamedTuple without a field

    @staticmethod
    def wheel_states() -> int:
        """How many states the drive adds to the velocities: none."""
        return 0

    @staticmethod
    @compiled
    def wheel_rates(
        drive: IdealKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, force_left: float, force_right: float,
    ) -> tuple[float, float]:  # fmt: skip
        """No wheel states: no rates."""
        return 0.0, 0.0

    @staticmethod
    @compiled
    def free_rate_slope(
        drive: IdealKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, force_left: float, force_right: float,
    ) -> tuple[bool, float, float]:  # fmt: skip
        """Free of the ground, with no rate: (True, 0, 0)."""
        return True, 0.0, 0.0

    @staticmethod
    @compiled
    def wheel_rate_jacobian(
        drive: IdealKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, terms: FloatArray,
    ) -> tuple[tuple[Vector3, Vector3], WheelPair]:  # fmt: skip
        """Zeros."""
        return ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), (0.0, 0.0)


class MeasuredKernel(NamedTuple):
    """Measured wheels: states that follow a given course, whatever the load.

    d(omega)/dt = rate + gain (target - omega) on each side: a line (gain 0) or an
    exponential approach (a replay's recorded wheels between two samples).
    """

    target_left: float
    target_right: float
    gain_left: float
    gain_right: float
    rate_left: float
    rate_right: float

    @staticmethod
    def wheel_states() -> int:
        """The two wheel speeds."""
        return 2

    @staticmethod
    @compiled
    def wheel_rates(
        drive: MeasuredKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, force_left: float, force_right: float,
    ) -> tuple[float, float]:  # fmt: skip
        """The course's rates."""
        left = drive.rate_left + drive.gain_left * (drive.target_left - omega_left)
        return left, drive.rate_right + drive.gain_right * (drive.target_right - omega_right)

    @staticmethod
    @compiled
    def free_rate_slope(
        drive: MeasuredKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, force_left: float, force_right: float,
    ) -> tuple[bool, float, float]:  # fmt: skip
        """Free of the ground: (True, -gain_left, -gain_right)."""
        return True, -drive.gain_left, -drive.gain_right

    @staticmethod
    @compiled
    def wheel_rate_jacobian(
        drive: MeasuredKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, terms: FloatArray,
    ) -> tuple[tuple[Vector3, Vector3], WheelPair]:  # fmt: skip
        """No coupling; each side's own slope."""
        return ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)), (-drive.gain_left, -drive.gain_right)


class MotorKernel(NamedTuple):
    """A speed loop per side (see :class:`MotorPowertrain`): its numbers and equations."""

    time_constant: float
    max_torque: float
    max_speed: float
    inertia: float
    radius_left: float
    radius_right: float

    @staticmethod
    def wheel_states() -> int:
        """The two wheel speeds."""
        return 2

    @staticmethod
    @compiled
    def wheel_rates(
        drive: MotorKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, force_left: float, force_right: float,
    ) -> tuple[float, float]:  # fmt: skip
        """(T - r F)/J for each side, T the loop's torque within the limit."""
        gain = drive.inertia / drive.time_constant
        top, limit = drive.max_speed, drive.max_torque
        load_left, load_right = drive.radius_left * force_left, drive.radius_right * force_right
        left = gain * (max(-top, min(top, command_left)) - omega_left) + load_left
        right = gain * (max(-top, min(top, command_right)) - omega_right) + load_right
        return (
            (max(-limit, min(limit, left)) - load_left) / drive.inertia,
            (max(-limit, min(limit, right)) - load_right) / drive.inertia,
        )

    @staticmethod
    @compiled
    def free_rate_slope(
        drive: MotorKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, force_left: float, force_right: float,
    ) -> tuple[bool, float, float]:  # fmt: skip
        """(True, -1/tau, -1/tau) while neither drive is at its torque limit; (False, 0, 0) at it.

        Below the limit the wheels follow their own first-order law; at it the ground's load
        sets the rates.
        """
        if (motor_torque(drive, drive.radius_left, command_left, omega_left, force_left)[1]
                or motor_torque(drive, drive.radius_right, command_right, omega_right,
                                force_right)[1]):  # fmt: skip
            return False, 0.0, 0.0
        slope = -1.0 / drive.time_constant
        return True, slope, slope

    @staticmethod
    @compiled
    def wheel_rate_jacobian(
        drive: MotorKernel, command_left: float, command_right: float, omega_left: float,
        omega_right: float, terms: FloatArray,
    ) -> tuple[tuple[Vector3, Vector3], WheelPair]:  # fmt: skip
        """d(wheel rates)/d(vx, vy, yaw_rate) per side, and d(own rate)/d(own omega).

        Within the torque limit the rate is (omega_ref - omega)/tau: -1/tau, no coupling.  At
        the limit it is (+/-T_max - r F)/J: the ground's dependence on the state, times -r/J.
        ``terms``: the contacts' drive terms per side (vehicle.DRIVE_TERMS), with each side's
        traction in column 0.
        """
        left = _side_jacobian(drive, drive.radius_left, command_left, omega_left, terms[0])
        right = _side_jacobian(drive, drive.radius_right, command_right, omega_right, terms[1])
        return (left[0], right[0]), (left[1], right[1])


@compiled
def motor_torque(
    drive: MotorKernel, radius: float, command: float, omega: float, side_force: float
) -> tuple[float, bool]:
    """The torque a side delivers, and whether it is at its limit."""
    reference = max(-drive.max_speed, min(drive.max_speed, command))
    wanted = drive.inertia * (reference - omega) / drive.time_constant
    wanted += radius * side_force
    limited = max(-drive.max_torque, min(drive.max_torque, wanted))
    return limited, limited != wanted


@compiled
def _side_jacobian(
    drive: MotorKernel, radius: float, command: float, omega: float, terms: FloatArray
) -> tuple[Vector3, float]:
    if not motor_torque(drive, radius, command, omega, terms[0])[1]:
        return (0.0, 0.0, 0.0), -1.0 / drive.time_constant
    gain = -radius / drive.inertia
    return (gain * terms[4], gain * terms[5], gain * terms[6]), gain * terms[7]


class Powertrain(Registered, ABC):
    """From wheel speed commands to wheel speeds; chosen by name (``powertrain``).

    ``state_size`` is the number of wheel states it adds to the velocity state (0 or 2);
    ``kernel`` its numbers with their compiled equations.
    """

    registry = POWERTRAINS
    state_size: ClassVar[int]
    kernel: IdealKernel | MotorKernel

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
        values = (*commands, *omegas, *side_forces)
        left, right = wheel_rates(self.kernel, *(float(value) for value in values))
        return float(left), float(right)

    def top_speed(self) -> tuple[float, str]:
        """The fastest wheel speed it follows, rad/s, and the parameter that sets it ('' none)."""
        return math.inf, ""


class IdealPowertrain(Powertrain, name="ideal"):
    """Perfect speed sources: the wheel speed is the command, whatever the load."""

    summary = (
        "perfect speed sources (the paper: the wheel speed is the command)"
    )

    state_size = 0

    def __init__(self) -> None:
        self.kernel = IdealKernel()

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
    kernel: MotorKernel

    def __init__(
        self,
        *,
        time_constant: float,
        max_torque: float,
        max_speed: float,
        inertia: float,
        side_radii: tuple[float, float],
    ) -> None:
        self.kernel = MotorKernel(time_constant, max_torque, max_speed, inertia, *side_radii)

    @property
    def time_constant(self) -> float:
        """tau, s."""
        return self.kernel.time_constant

    @property
    def max_torque(self) -> float:
        """T_max, N m."""
        return self.kernel.max_torque

    @property
    def max_speed(self) -> float:
        """The top speed, rad/s."""
        return self.kernel.max_speed

    @property
    def inertia(self) -> float:
        """J of a side, kg m^2."""
        return self.kernel.inertia

    @property
    def side_radii(self) -> tuple[float, float]:
        """(left, right) rolling radii: a side's ground load acts at its radius."""
        return self.kernel.radius_left, self.kernel.radius_right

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
        limited, saturated = motor_torque(self.kernel, self.side_radii[side], float(command),
                                          float(omega), float(side_force))  # fmt: skip
        return float(limited), bool(saturated)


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
