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
from skidsteer_sim.wheel_odometry import WheelOdometry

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
    Non-finite commands are refused and counted (the last valid one stays); magnitudes above
    ``max_wheel_speed`` are clamped and counted.
    """

    sides: dict[str, HeldCommand] = field(
        default_factory=lambda: {side: HeldCommand() for side in SIDES}
    )
    refused: int = 0
    clamped: int = 0

    def receive(self, side: str, omega: float, now: float, max_wheel_speed: float) -> str:
        """Store a command for ``side``: "accepted", "clamped" or "refused" (non-finite)."""
        if not math.isfinite(omega):
            self.refused += 1
            return "refused"
        limited = max(-max_wheel_speed, min(max_wheel_speed, omega))
        self.sides[side] = HeldCommand(limited, now)
        if limited != omega:
            self.clamped += 1
            return "clamped"
        return "accepted"

    def clear(self) -> None:
        """Forget every command: both sides at rest, as before the first command."""
        self.sides = {side: HeldCommand() for side in SIDES}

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


POSITION_LIMIT = 1e9  # m: beyond this a pose is no longer meaningful in a double


def speed_limit(model: ModelParameters, max_wheel_speed: float) -> float:
    """Physical bound on any contact-point speed, m/s: twice the fastest rim speed + 1 m/s.

    Friction only pulls the contacts towards their rim speeds, so a state beyond this can
    only come from a numerical failure.
    """
    return 2.0 * model.wheel_radius * max_wheel_speed + 1.0


def violation(state: State, model: ModelParameters, limit: float) -> str | None:
    """Why ``state`` is not physical (non-finite, too fast, too far), or None."""
    if not state.is_finite():
        return f"non-finite state {tuple(state)}"
    lever = 0.5 * math.hypot(model.track_width, model.wheelbase)
    speed = max(abs(state.vx), abs(state.vy), abs(state.yaw_rate) * lever)
    if speed > limit:
        return f"contact speed {speed:.3g} m/s beyond the physical bound {limit:.3g} m/s"
    if max(abs(state.x), abs(state.y)) > POSITION_LIMIT:
        return f"position beyond {POSITION_LIMIT:g} m"
    return None


@dataclass
class Simulator:
    """Integrates the model tick by tick, with a numerical guard, and the wheel encoders.

    A tick whose result is non-finite or beyond :func:`speed_limit` is discarded: the last
    good state is kept (and published), ``fault`` says why, and the simulation stays halted
    until :meth:`reset`.  The encoders (wheel angles and the dead-reckoned ``wheel_odometry``
    on the track ``odometry_track``) advance with every accepted tick.
    """

    model: ModelParameters
    state: State
    speed_limit: float = math.inf
    odometry_track: float = 1.0
    integrator: Integrator = field(default_factory=Integrator)
    ticks: int = 0
    truncated_ticks: int = 0
    fault: str | None = None
    last_stats: TickStats = field(default_factory=lambda: TickStats(0, 0, False))
    wheel_angles: tuple[float, float] = (0.0, 0.0)  # left, right, rad
    wheel_odometry: WheelOdometry = field(default_factory=WheelOdometry)

    def __post_init__(self) -> None:
        self.wheel_odometry.reset(self.state.x, self.state.y, self.state.yaw)

    def tick(self, wheel_speeds: tuple[float, float], duration: float) -> TickStats:
        """Advance by ``duration`` seconds under constant ``wheel_speeds`` (unless halted)."""
        self.ticks += 1
        if self.fault is not None:
            self.last_stats = TickStats(0, 0, False)
            return self.last_stats
        candidate, self.last_stats = self.integrator.step(
            self.state, wheel_speeds, duration, self.model
        )
        self.truncated_ticks += int(self.last_stats.truncated)
        problem = violation(candidate, self.model, self.speed_limit)
        if problem is not None:
            self.fault = f"numerical guard at tick {self.ticks}: {problem}; halted until reset"
            return self.last_stats
        self.state = candidate
        left, right = wheel_speeds
        self.wheel_angles = (
            self.wheel_angles[0] + left * duration,
            self.wheel_angles[1] + right * duration,
        )
        self.wheel_odometry.update(
            left, right, duration, wheel_radius=self.model.wheel_radius, track=self.odometry_track
        )
        return self.last_stats

    def reset(self, state: State) -> None:
        """Back to ``state`` (the initial pose at rest), integrator memory and fault cleared."""
        self.state = state
        self.integrator.reset()
        self.fault = None
        self.wheel_angles = (0.0, 0.0)
        self.wheel_odometry.reset(state.x, state.y, state.yaw)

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
    clamped_commands: int = 0
    late_ticks: int = 0
    truncated_ticks: int = 0

    def __sub__(self, other: EventCounts) -> EventCounts:
        return EventCounts(
            self.refused_commands - other.refused_commands,
            self.clamped_commands - other.clamped_commands,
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
    real_time_factor: float,
) -> Health:
    """OK, WARN with every reason (events WARN in the period they happened in), or ERROR."""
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
    if since_last_report.clamped_commands:
        reasons.append(
            f"{since_last_report.clamped_commands} command(s) clamped to max_wheel_speed"
        )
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
        ("clamped_commands", str(totals.clamped_commands)),
        ("watchdog", ",".join(watchdog_sides) or "none"),
        ("real_time_factor", f"{real_time_factor:.2f}"),
        ("fault", simulator.fault or "none"),
    )
    if simulator.fault is not None:
        return Health("ERROR", "; ".join([simulator.fault, *reasons]), values)
    if reasons:
        return Health("WARN", "; ".join(reasons), values)
    return Health("OK", "simulating", values)
