"""What /diagnostics reports, assembled without ROS from the simulator and the counters."""

from __future__ import annotations

from dataclasses import astuple, dataclass, fields
from enum import Enum

from skidsteer_sim.model import Observables
from skidsteer_sim.runtime.schedule import NS_PER_S
from skidsteer_sim.runtime.simulator import Simulator

DIAGNOSTICS_PERIOD = 1.0  # s of simulated time between reports


class Level(Enum):
    """diagnostic_msgs/DiagnosticStatus levels (the byte values of the message)."""

    OK = 0
    WARN = 1
    ERROR = 2


@dataclass(frozen=True)
class Health:
    """What /diagnostics reports: a level, the reasons, and values as text."""

    level: Level
    message: str
    values: tuple[tuple[str, str], ...]


@dataclass(frozen=True)
class EventCounts:
    """Counters of events the operator should hear about, since the run started.

    Every counter is given where they are counted together (the simulation loop);
    :meth:`none` is the count before anything happened.
    """

    refused_commands: int
    clamped_commands: int
    late_ticks: int
    over_budget_ticks: int
    clock_jumps: int
    dropped_bag_entries: int

    @classmethod
    def none(cls) -> EventCounts:
        """No event of any kind yet."""
        return cls(*(0 for _ in fields(cls)))

    def __sub__(self, other: EventCounts) -> EventCounts:
        """The events since ``other`` was counted, counter by counter."""
        return EventCounts(*(mine - theirs for mine, theirs in
                             zip(astuple(self), astuple(other), strict=True)))  # fmt: skip


def _reasons(
    simulator: Simulator,
    observables: Observables,
    watchdog_sides: tuple[str, ...],
    since_last_report: EventCounts,
) -> list[str]:
    """Why the simulation is not plainly OK; events count in the period they happened in."""
    params = simulator.parameters
    reasons = []
    if abs(observables.skid) >= 0.5 * params.wheelbase:
        reasons.append(
            f"|S| = {abs(observables.skid):.3f} m >= wheelbase/2: operative constraint violated, "
            "the robot skids sideways"
        )
    for side, slip in (("left", observables.slip_left), ("right", observables.slip_right)):
        if abs(slip) > params.peak_slip:
            reasons.append(f"{side} wheels slide (|slip| {abs(slip):.3f} > peak_slip)")
    if watchdog_sides:
        reasons.append(f"cmd_timeout: no recent command on {', '.join(watchdog_sides)}")
    if since_last_report.refused_commands:
        reasons.append(f"{since_last_report.refused_commands} non-finite command(s) refused")
    if since_last_report.clamped_commands:
        reasons.append(
            f"{since_last_report.clamped_commands} command(s) clamped to max_wheel_speed"
        )
    if since_last_report.over_budget_ticks:
        reasons.append(
            f"{since_last_report.over_budget_ticks} tick(s) needed more than max_substeps substeps"
        )
    if since_last_report.late_ticks:
        reasons.append(f"{since_last_report.late_ticks} tick(s) ran late")
    if since_last_report.clock_jumps:
        reasons.append(
            f"the clock jumped {since_last_report.clock_jumps} time(s): re-anchored on it, "
            "no catch-up (max_clock_jump)"
        )
    if since_last_report.dropped_bag_entries:
        reasons.append(
            f"{since_last_report.dropped_bag_entries} bag entries dropped: the bag writer "
            "falls behind (a slow or stopped writer process); the simulation goes on"
        )
    return reasons


def assess(
    simulator: Simulator,
    observables: Observables,
    *,
    watchdog_sides: tuple[str, ...],
    totals: EventCounts,
    since_last_report: EventCounts,
    real_time_factor: float,
    recording_failure: str | None = None,
) -> Health:
    """OK, WARN with every reason, or ERROR (a numerical fault, a failed recording) first."""
    reasons = _reasons(simulator, observables, watchdog_sides, since_last_report)
    errors = [simulator.fault] if simulator.fault is not None else []
    if recording_failure is not None:
        errors.append(f"recording stopped (the simulation goes on): {recording_failure}")
    values = (
        ("slip_left", f"{observables.slip_left:.6f}"),
        ("slip_right", f"{observables.slip_right:.6f}"),
        ("skid", f"{observables.skid:.6f}"),
        ("yaw_rate", f"{simulator.state.yaw_rate:.6f}"),
        ("ticks", str(simulator.ticks)),
        ("substeps_last_tick", str(simulator.last_stats.substeps)),
        ("over_budget_ticks", str(totals.over_budget_ticks)),
        ("late_ticks", str(totals.late_ticks)),
        ("clock_jumps", str(totals.clock_jumps)),
        ("refused_commands", str(totals.refused_commands)),
        ("clamped_commands", str(totals.clamped_commands)),
        ("watchdog", ",".join(watchdog_sides) or "none"),
        ("real_time_factor", f"{real_time_factor:.2f}"),
        ("fault", simulator.fault or "none"),
        ("dropped_bag_entries", str(totals.dropped_bag_entries)),
        ("recording", recording_failure or "ok"),
    )
    if errors:
        return Health(Level.ERROR, "; ".join([*errors, *reasons]), values)
    if reasons:
        return Health(Level.WARN, "; ".join(reasons), values)
    return Health(Level.OK, "simulating", values)


class DiagnosticsReporter:
    """When to report (every :data:`DIAGNOSTICS_PERIOD` of simulated time) and what.

    Keeps what the last report counted, so events are reported in the period they happened
    in, and the wall time of the last report for the real-time factor over the period.
    """

    def __init__(self, period_s: float = DIAGNOSTICS_PERIOD) -> None:
        self._period_ns = round(period_s * NS_PER_S)
        self._next_ns = 0
        self._reported = EventCounts.none()
        self._last_level = Level.OK
        self._wall_s = 0.0
        self._sim_ns = 0
        self.escalated = False  # the last report is the first ERROR since a non-ERROR one

    def start(self, stamp_ns: int, wall_s: float) -> None:
        """The run starts at ``stamp_ns`` (simulated) and ``wall_s`` (monotonic wall clock)."""
        self._next_ns = self._sim_ns = stamp_ns
        self._wall_s = wall_s

    def shift(self, jump_ns: int) -> None:
        """The clock jumped by ``jump_ns``: the next report is a period after the last tick."""
        self._next_ns += jump_ns
        self._sim_ns += jump_ns

    def due(self, stamp_ns: int) -> bool:
        """Whether a report is due at simulated time ``stamp_ns``."""
        return stamp_ns >= self._next_ns

    def report(
        self,
        stamp_ns: int,
        wall_s: float,
        *,
        simulator: Simulator,
        observables: Observables,
        watchdog_sides: tuple[str, ...],
        totals: EventCounts,
        recording_failure: str | None = None,
    ) -> Health:
        """The report at ``stamp_ns``; the next one is due a period later."""
        self._next_ns = stamp_ns + self._period_ns
        elapsed_wall = wall_s - self._wall_s
        factor = (stamp_ns - self._sim_ns) / NS_PER_S / elapsed_wall if elapsed_wall > 0 else 0.0
        self._wall_s, self._sim_ns = wall_s, stamp_ns
        health = assess(
            simulator,
            observables,
            watchdog_sides=watchdog_sides,
            totals=totals,
            since_last_report=totals - self._reported,
            real_time_factor=factor,
            recording_failure=recording_failure,
        )
        self._reported = totals
        self.escalated = health.level is Level.ERROR and self._last_level is not Level.ERROR
        self._last_level = health.level
        return health
