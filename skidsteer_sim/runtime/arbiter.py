"""Which command drives the wheels: the scenario, cmd_vel or the per-side wheel commands.

The one place that picks the source, applies ``max_wheel_speed`` and the ``cmd_timeout``
watchdog, and turns a twist into wheel speeds (no-slip inverse kinematics on the odometry's
effective track, through the velocity limits when they are set).  ROS-free: the node hands in
the received values and the simulated time, and logs the warnings it is given back.
"""

from __future__ import annotations

from typing import NamedTuple

from skidsteer_sim.model import wheel_speeds_for_twist
from skidsteer_sim.runtime.commands import (
    CommandHold,
    CommandOutcome,
    clamp,
    finite_wheel_speeds_for_twist,
)
from skidsteer_sim.runtime.parameters import NodeParameters
from skidsteer_sim.runtime.scenario import Scenario
from skidsteer_sim.runtime.schedule import NS_PER_S
from skidsteer_sim.runtime.simulator import Simulator
from skidsteer_sim.runtime.velocity_limits import LimitedTwistCommand, TwistLimiter


class TickCommand(NamedTuple):
    """The wheel speeds of the tick that starts at ``start_ns``.

    ``new_segment``: a scenario segment begins with these commands (to record); ``warning``:
    what to log about it.
    """

    start_ns: int
    left: float
    right: float
    new_segment: tuple[float, float] | None = None
    warning: str | None = None


class CommandArbiter:
    """The wheel speeds of each tick, from whichever source commanded last.

    With a scenario the scenario alone drives the robot (the node subscribes to nothing);
    otherwise the latest of cmd_vel and the wheel commands wins.  ``simulator`` gives the
    wheel radius and the odometry's track at the time of each command.
    """

    def __init__(
        self, node_params: NodeParameters, simulator: Simulator, scenario: Scenario | None
    ) -> None:
        self._node_params = node_params
        self._simulator = simulator
        self.scenario = scenario
        self.held = CommandHold()
        self._twist = LimitedTwistCommand(TwistLimiter.from_parameters(node_params))
        self._segment: tuple[float, float] | None = None

    def configure(self, node_params: NodeParameters) -> None:
        """New node parameters: the limits and the watchdog from the next command or tick."""
        self._node_params = node_params
        self._twist.limiter.configure(node_params)

    def receive_wheel(self, side: str, omega: float, now_ns: int) -> str | None:
        """A wheel_speed_cmd/<side> value; the warning to log, if any."""
        limit = self._node_params.max_wheel_speed
        outcome = self.held.receive(side, omega, now_ns / NS_PER_S, limit)
        self._twist.clear()  # the latest command source wins
        if outcome is CommandOutcome.REFUSED:
            return (f"wheel_speed_cmd/{side}: refused {omega!r} rad/s (must be finite); the "
                    "last valid command stays")  # fmt: skip
        if outcome is CommandOutcome.CLAMPED:
            return (f"wheel_speed_cmd/{side}: {omega!r} rad/s clamped to max_wheel_speed = "
                    f"{limit:g} rad/s")  # fmt: skip
        return None

    def receive_twist(self, linear: float, angular: float, now_ns: int) -> str | None:
        """A cmd_vel (no-slip inverse kinematics to both sides); the warning to log, if any."""
        limit = self._node_params.max_wheel_speed
        speeds = finite_wheel_speeds_for_twist(
            linear, angular, wheel_radius=self._simulator.parameters.wheel_radius,
            track=self._simulator.odometry_track, beyond=2.0 * limit,
        )  # fmt: skip
        outcome = self.held.receive_pair(speeds, now_ns / NS_PER_S, limit)
        if outcome is not CommandOutcome.REFUSED and not self._twist.limiter.unlimited:
            self._twist.receive(linear, angular, now_ns / NS_PER_S)
        if outcome is CommandOutcome.ACCEPTED:
            return None
        what = ("refused as a whole (the last command stays)" if outcome is CommandOutcome.REFUSED
                else f"both sides scaled to max_wheel_speed = {limit:g} rad/s")  # fmt: skip
        return (f"cmd_vel: ({linear!r} m/s, {angular!r} rad/s) gives ({speeds[0]!r}, "
                f"{speeds[1]!r}) rad/s: {what}")  # fmt: skip

    def tick_command(self, tick_start_ns: int, elapsed_ns: int, period_ns: int) -> TickCommand:
        """The wheel speeds over the tick at ``tick_start_ns``, ``elapsed_ns`` after tick 0.

        The scenario's, the limited cmd_vel, or the held commands (with the watchdog).
        """
        if self.scenario is not None:
            return self._scenario_command(tick_start_ns, elapsed_ns)
        if self._twist.active:
            return self._limited_twist(tick_start_ns, period_ns)
        left, right = self.held.wheel_speeds(tick_start_ns / NS_PER_S,
                                             self._node_params.cmd_timeout)  # fmt: skip
        return TickCommand(tick_start_ns, left, right)

    def _scenario_command(self, tick_start_ns: int, elapsed_ns: int) -> TickCommand:
        assert self.scenario is not None
        elapsed = elapsed_ns / NS_PER_S
        speeds = self.scenario.profile.wheel_speeds_at(elapsed)
        limit = self._node_params.max_wheel_speed
        left, right = (clamp(omega, limit) for omega in speeds)
        if speeds == self._segment:
            return TickCommand(tick_start_ns, left, right)
        self._segment = speeds  # a new segment: recorded, and checked once
        warning = None
        if (left, right) != speeds:
            self.held.clamped += 1
            warning = (f"scenario_file: segment at {elapsed:.3f} s commands {speeds} rad/s, "
                       f"clamped to max_wheel_speed = {limit:g} rad/s")  # fmt: skip
        return TickCommand(tick_start_ns, left, right, speeds, warning)

    def _limited_twist(self, tick_start_ns: int, period_ns: int) -> TickCommand:
        linear, angular = self._twist.step(tick_start_ns / NS_PER_S, period_ns / NS_PER_S,
                                           self._node_params.cmd_timeout)  # fmt: skip
        left, right = wheel_speeds_for_twist(
            linear, angular, wheel_radius=self._simulator.parameters.wheel_radius,
            track=self._simulator.odometry_track,
        )  # fmt: skip
        limit = self._node_params.max_wheel_speed
        return TickCommand(tick_start_ns, clamp(left, limit), clamp(right, limit))

    def expired_sides(self, now_ns: int) -> tuple[str, ...]:
        """The sides the watchdog holds at 0."""
        return self.held.expired_sides(now_ns / NS_PER_S, self._node_params.cmd_timeout)

    def shift(self, jump_ns: int) -> None:
        """The clock jumped: each command keeps its age."""
        self.held.shift(jump_ns / NS_PER_S)
        self._twist.shift(jump_ns / NS_PER_S)

    def clear(self) -> None:
        """Forget every command (reset, a new pose)."""
        self.held.clear()
        self._twist.clear()

