"""Held per-side wheel speed commands with the ``cmd_timeout`` watchdog and the speed clamp."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

from skidsteer_sim.model import wheel_speeds_for_twist

SIDES = ("left", "right")


class CommandOutcome(Enum):
    """What became of a received command."""

    ACCEPTED = "accepted"
    CLAMPED = "clamped"
    REFUSED = "refused"


def clamp(omega: float, limit: float) -> float:
    """``omega`` within [-limit, limit]."""
    return max(-limit, min(limit, omega))


def stale(received_at: float | None, now: float, timeout: float) -> bool:
    """Whether a command received at ``received_at`` is older than ``timeout`` at ``now``.

    Never before the first command (``received_at`` None), never with ``timeout`` 0.
    """
    return timeout > 0.0 and received_at is not None and now - received_at > timeout


@dataclass
class HeldCommand:
    """The last valid command of one side and when it arrived (simulated time, s)."""

    omega: float = 0.0
    received_at: float | None = None


@dataclass
class CommandHold:
    """Per-side wheel speed commands with the ``cmd_timeout`` watchdog.

    Before the first command a side is at rest (0 rad/s); a side that has been commanded
    keeps its value until it is older than the timeout, then reads 0 until the next one.
    Non-finite commands are refused and counted (the last valid one stays); magnitudes above
    ``max_wheel_speed`` are clamped and counted.
    """

    sides: dict[str, HeldCommand] = field(
        default_factory=lambda: {side: HeldCommand() for side in SIDES}
    )
    refused: int = 0
    clamped: int = 0

    def receive(
        self, side: str, omega: float, now: float, max_wheel_speed: float
    ) -> CommandOutcome:
        """Store a command for ``side`` received at ``now``; say what became of it."""
        if not math.isfinite(omega):
            self.refused += 1
            return CommandOutcome.REFUSED
        limited = clamp(omega, max_wheel_speed)
        self.sides[side] = HeldCommand(limited, now)
        if limited != omega:
            self.clamped += 1
            return CommandOutcome.CLAMPED
        return CommandOutcome.ACCEPTED

    def receive_pair(
        self, speeds: tuple[float, float], now: float, max_wheel_speed: float
    ) -> CommandOutcome:
        """Both sides of one command (cmd_vel) at once: accepted or refused as a whole.

        Non-finite on either side refuses it (both sides keep their last command); beyond
        ``max_wheel_speed`` both sides are scaled by the same factor, so the turn keeps its
        direction and curvature.
        """
        left, right = speeds
        if not (math.isfinite(left) and math.isfinite(right)):
            self.refused += 1
            return CommandOutcome.REFUSED
        largest = max(abs(left), abs(right))
        outcome = CommandOutcome.ACCEPTED
        if largest > max_wheel_speed:
            scale = max_wheel_speed / largest
            left, right = left * scale, right * scale
            self.clamped += 1
            outcome = CommandOutcome.CLAMPED
        for side, omega in zip(SIDES, (left, right), strict=True):
            self.sides[side] = HeldCommand(clamp(omega, max_wheel_speed), now)
        return outcome

    def shift(self, seconds: float) -> None:
        """The clock jumped by ``seconds``: each command keeps its age (the watchdog holds)."""
        for held in self.sides.values():
            if held.received_at is not None:
                held.received_at += seconds

    def clear(self) -> None:
        """Forget every command: both sides at rest, as before the first command."""
        self.sides = {side: HeldCommand() for side in SIDES}

    def expired(self, side: str, now: float, timeout: float) -> bool:
        """Whether the watchdog has set ``side`` to 0 (never before its first command)."""
        return stale(self.sides[side].received_at, now, timeout)

    def expired_sides(self, now: float, timeout: float) -> tuple[str, ...]:
        """The sides the watchdog holds at 0 at ``now``."""
        return tuple(side for side in SIDES if self.expired(side, now, timeout))

    def wheel_speeds(self, now: float, timeout: float) -> tuple[float, float]:
        """(omega_left, omega_right) in force at ``now``, rad/s."""
        left, right = (
            0.0 if self.expired(side, now, timeout) else self.sides[side].omega for side in SIDES
        )
        return left, right


def finite_wheel_speeds_for_twist(
    linear: float, angular: float, *, wheel_radius: float, track: float, beyond: float
) -> tuple[float, float]:
    """The no-slip wheel speeds of a twist, finite for a finite twist.

    A finite twist whose speeds overflow keeps its direction at ``beyond`` rad/s, so it is
    clamped as a 1e308 wheel command is: one rule, finite commands clamped, others refused.
    """
    speeds = wheel_speeds_for_twist(linear, angular, wheel_radius=wheel_radius, track=track)
    if all(math.isfinite(value) for value in (*speeds, linear, angular)) or not (
        math.isfinite(linear) and math.isfinite(angular)
    ):
        return speeds
    scale = max(abs(linear), abs(angular))
    left, right = wheel_speeds_for_twist(linear / scale, angular / scale,
                                         wheel_radius=wheel_radius, track=track)  # fmt: skip
    largest = max(abs(left), abs(right))
    return left / largest * beyond, right / largest * beyond
