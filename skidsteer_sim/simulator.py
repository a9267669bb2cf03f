"""The simulator the node drives, without ROS: state, held commands, watchdog, health.

The node feeds it commands and clock readings and publishes what it reports; everything
here is testable without DDS.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from skidsteer_sim.integrator import Integrator, State, TickStats
from skidsteer_sim.observables import Observables, observe
from skidsteer_sim.parameters import ModelParameters, NodeParameters

SIDES = ("left", "right")


@dataclass
class HeldCommand:
    """The last valid command of one side and when it arrived (node clock, s)."""

    omega: float = 0.0
    received_at: float | None = None


@dataclass
class CommandHold:
    """Per-side wheel speed commands with the ``cmd_timeout`` watchdog.

    Before the first command a side is at rest (0 rad/s); a side that has been commanded
    keeps its value until it is older than the timeout, then reads 0 until the next one.
    Non-finite commands are refused and counted; the last valid one stays.
    """

    sides: dict[str, HeldCommand] = field(
        default_factory=lambda: {side: HeldCommand() for side in SIDES}
    )
    refused: int = 0

    def receive(self, side: str, omega: float, now: float) -> bool:
        """Store a command for ``side``; False (and counted) if it is NaN or infinite."""
        if not math.isfinite(omega):
            self.refused += 1
            return False
        self.sides[side] = HeldCommand(omega, now)
        return True

    def expired(self, side: str, now: float, timeout: float) -> bool:
        """Whether the watchdog has set ``side`` to 0 (never before its first command)."""
        held = self.sides[side]
        return timeout > 0.0 and held.received_at is not None and now - held.received_at > timeout

    def wheel_speeds(self, now: float, timeout: float) -> tuple[float, float]:
        """(omega_left, omega_right) in force at ``now``, rad/s."""
        left, right = (
            0.0 if self.expired(side, now, timeout) else self.sides[side].omega for side in SIDES
        )
        return left, right


def initial_state(node: NodeParameters) -> State:
    """At rest at the configured initial pose."""
    return State(x=node.initial_x, y=node.initial_y, yaw=node.initial_yaw)


@dataclass
class Simulator:
    """Integrates the model tick by tick; remembers what the last tick did."""

    model: ModelParameters
    state: State
    integrator: Integrator = field(default_factory=Integrator)
    ticks: int = 0
    truncated_ticks: int = 0
    last_stats: TickStats = field(default_factory=lambda: TickStats(0, 0, False))

    def tick(self, wheel_speeds: tuple[float, float], duration: float) -> TickStats:
        """Advance by ``duration`` seconds under constant ``wheel_speeds``."""
        self.state, self.last_stats = self.integrator.step(
            self.state, wheel_speeds, duration, self.model
        )
        self.ticks += 1
        self.truncated_ticks += int(self.last_stats.truncated)
        return self.last_stats

    def observe(self, wheel_speeds: tuple[float, float]) -> Observables:
        """Slips, S and ICRs of the current state under ``wheel_speeds``."""
        state = self.state
        return observe(state.vx, state.vy, state.yaw_rate, *wheel_speeds, self.model)


@dataclass(frozen=True)
class Health:
    """What /diagnostics reports: a level, the reasons, and values as text."""

    level: str  # "OK", "WARN" or "ERROR"
    message: str
    values: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class EventCounts:
    """Counters of events the operator should hear about."""

    refused_commands: int = 0
    late_ticks: int = 0
    truncated_ticks: int = 0

    def __sub__(self, other: EventCounts) -> EventCounts:
        return EventCounts(
            self.refused_commands - other.refused_commands,
            self.late_ticks - other.late_ticks,
            self.truncated_ticks - other.truncated_ticks,
        )


def assess(
    simulator: Simulator,
    observables: Observables,
    *,
    watchdog_sides: tuple[str, ...],
    totals: EventCounts,
    since_last_report: EventCounts,
) -> Health:
    """OK, or WARN with every reason; events WARN in the report period they happened in."""
    model = simulator.model
    reasons = []
    if abs(observables.skid) >= 0.5 * model.wheelbase:
        reasons.append(
            f"|S| = {abs(observables.skid):.3f} m >= wheelbase/2: operative constraint violated, "
            "the robot skids sideways"
        )
    for side, slip in (("left", observables.slip_left), ("right", observables.slip_right)):
        if abs(slip) > model.peak_slip:
            reasons.append(f"{side} wheels slide (|slip| {abs(slip):.3f} > peak_slip)")
    if watchdog_sides:
        reasons.append(f"cmd_timeout: no recent command on {', '.join(watchdog_sides)}")
    if since_last_report.refused_commands:
        reasons.append(f"{since_last_report.refused_commands} non-finite command(s) refused")
    if since_last_report.truncated_ticks:
        reasons.append(f"{since_last_report.truncated_ticks} tick(s) hit max_substeps")
    if since_last_report.late_ticks:
        reasons.append(f"{since_last_report.late_ticks} tick(s) ran late")
    values = (
        ("slip_left", f"{observables.slip_left:.6f}"),
        ("slip_right", f"{observables.slip_right:.6f}"),
        ("skid", f"{observables.skid:.6f}"),
        ("yaw_rate", f"{simulator.state.yaw_rate:.6f}"),
        ("ticks", str(simulator.ticks)),
        ("substeps_last_tick", str(simulator.last_stats.substeps)),
        ("truncated_ticks", str(totals.truncated_ticks)),
        ("late_ticks", str(totals.late_ticks)),
        ("refused_commands", str(totals.refused_commands)),
        ("watchdog", ",".join(watchdog_sides) or "none"),
    )
    if reasons:
        return Health("WARN", "; ".join(reasons), values)
    return Health("OK", "simulating", values)
