"""cmd_vel velocity, acceleration and jerk limits, as diff_drive_controller applies them.

Each tick the commanded twist is limited against the two previous limited commands: jerk
first, then acceleration, then velocity (control_toolbox's order, so the velocity bound
always holds).  Acceleration limits act on the magnitude: growing at most
``max_acceleration``, shrinking at most ``|max_deceleration|``, forward and reverse alike.
Infinite limits change nothing, bit for bit.  No ROS here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skidsteer_sim.runtime.commands import stale
from skidsteer_sim.runtime.parameters import NodeParameters


@dataclass(frozen=True)
class AxisLimits:
    """The limits of one axis (linear.x in m/s..., angular.z in rad/s...)."""

    max_velocity: float = math.inf
    min_velocity: float = -math.inf
    max_acceleration: float = math.inf
    max_deceleration: float = -math.inf  # <= 0, as diff_drive_controller's
    max_jerk: float = math.inf

    @property
    def unlimited(self) -> bool:
        """No finite limit at all."""
        return not any(
            math.isfinite(value)
            for value in (
                self.max_velocity, self.min_velocity, self.max_acceleration,
                self.max_deceleration, self.max_jerk,
            )
        )  # fmt: skip

    def limit(self, target: float, previous: float, before: float, duration: float) -> float:
        """The command of this tick, given the last two limited ones (``duration`` apart)."""
        value = target
        if math.isfinite(self.max_jerk):
            step = self.max_jerk * duration * duration
            last_change = previous - before
            change = min(max(value - previous - last_change, -step), step)
            value = previous + last_change + change
        if math.isfinite(self.max_acceleration) or math.isfinite(self.max_deceleration):
            grow, shrink = self.max_acceleration * duration, -self.max_deceleration * duration
            if previous > 0.0:
                low, high = -shrink, grow
            elif previous < 0.0:
                low, high = -grow, shrink
            else:
                low, high = -grow, grow
            value = previous + min(max(value - previous, low), high)
        return min(max(value, self.min_velocity), self.max_velocity)


def axis_limits(node_params: NodeParameters) -> tuple[AxisLimits, AxisLimits]:
    """(linear.x, angular.z) limits from the node's parameters."""
    p = node_params
    return (
        AxisLimits(p.linear_x_max_velocity, p.linear_x_min_velocity,
                   p.linear_x_max_acceleration, p.linear_x_max_deceleration, p.linear_x_max_jerk),
        AxisLimits(p.angular_z_max_velocity, p.angular_z_min_velocity,
                   p.angular_z_max_acceleration, p.angular_z_max_deceleration,
                   p.angular_z_max_jerk),
    )  # fmt: skip


@dataclass
class TwistLimiter:
    """Limits successive (linear, angular) commands; remembers the last two it gave."""

    linear: AxisLimits
    angular: AxisLimits
    previous: tuple[float, float] = (0.0, 0.0)
    before: tuple[float, float] = (0.0, 0.0)

    @classmethod
    def from_parameters(cls, node_params: NodeParameters) -> TwistLimiter:
        """The limiter of the node's parameters, at rest."""
        return cls(*axis_limits(node_params))

    @property
    def unlimited(self) -> bool:
        """No finite limit on either axis: cmd_vel goes straight to the wheels."""
        return self.linear.unlimited and self.angular.unlimited

    def configure(self, node_params: NodeParameters) -> None:
        """New limits at run time; the memory of the last commands stays."""
        self.linear, self.angular = axis_limits(node_params)

    def step(self, linear: float, angular: float, duration: float) -> tuple[float, float]:
        """The limited command of a tick of ``duration`` s towards (``linear``, ``angular``)."""
        result = (
            self.linear.limit(linear, self.previous[0], self.before[0], duration),
            self.angular.limit(angular, self.previous[1], self.before[1], duration),
        )
        self.before, self.previous = self.previous, result
        return result

    def reset(self) -> None:
        """At rest, as after a reset."""
        self.previous = self.before = (0.0, 0.0)


@dataclass
class LimitedTwistCommand:
    """The cmd_vel target behind the limits, with the ``cmd_timeout`` watchdog.

    Used only while some limit is finite: then a cmd_vel is a target the limiter approaches
    tick by tick (after the timeout, the target is rest, approached within the deceleration
    limits, as diff_drive_controller does).  ``active`` is False until a cmd_vel arrives and
    again after a wheel_speed_cmd (the latest command source wins).
    """

    limiter: TwistLimiter
    target: tuple[float, float] = (0.0, 0.0)
    received_at: float | None = None
    active: bool = False

    def receive(self, linear: float, angular: float, now: float) -> bool:
        """A cmd_vel at ``now``; False (and nothing changes) when it is not finite."""
        if not (math.isfinite(linear) and math.isfinite(angular)):
            return False
        self.target, self.received_at, self.active = (linear, angular), now, True
        return True

    def expired(self, now: float, timeout: float) -> bool:
        """Whether the watchdog has replaced the target by rest."""
        return stale(self.received_at, now, timeout)

    def step(self, now: float, duration: float, timeout: float) -> tuple[float, float]:
        """The limited (linear, angular) command of the tick that starts at ``now``."""
        linear, angular = (0.0, 0.0) if self.expired(now, timeout) else self.target
        return self.limiter.step(linear, angular, duration)

    def shift(self, seconds: float) -> None:
        """The clock jumped by ``seconds``: the target keeps its age."""
        if self.received_at is not None:
            self.received_at += seconds

    def clear(self) -> None:
        """Forget the target and the limiter's memory (reset, or a wheel_speed_cmd)."""
        self.target, self.received_at, self.active = (0.0, 0.0), None, False
        self.limiter.reset()
