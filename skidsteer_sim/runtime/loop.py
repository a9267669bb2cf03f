"""The simulation's loop without ROS: ticks on a schedule, commands, diagnostics, the end.

:class:`SimulationLoop` owns the simulator, the tick schedule, the command arbiter, the
diagnostics and the scenario's finish time.  It is given the time (the node's clock, or
nothing in fast mode) and returns what happened: the tick's command for the recorder, the
warnings to log, the health report to publish.  The node only wires it to topics.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

from skidsteer_sim.runtime.arbiter import CommandArbiter, TickCommand
from skidsteer_sim.runtime.diagnostics import DiagnosticsReporter, EventCounts, Health
from skidsteer_sim.runtime.parameters import NodeParameters
from skidsteer_sim.runtime.scenario import Scenario
from skidsteer_sim.runtime.schedule import NS_PER_S, TickSchedule, catch_up_limit, period_ns
from skidsteer_sim.runtime.simulator import Simulator


def jump_ns(node_params: NodeParameters) -> int:
    """max_clock_jump in integer nanoseconds."""
    return round(node_params.max_clock_jump * NS_PER_S)


@dataclass(frozen=True)
class CatchUp:
    """What the clock asks of a real-time timer callback: ticks due, and a jump to report."""

    ticks: int
    warning: str | None = None


@dataclass
class RecorderHealth:
    """What the bag writer reports for the diagnostics: entries dropped, its failure."""

    dropped: int = 0
    failure: str | None = None


@dataclass
class SimulationLoop:
    """Ticks of ``simulator`` on a fixed period, driven by ``arbiter``'s commands.

    ``finish_at_ns``: simulated time since tick 0 after which :attr:`finished` is set (the
    scenario's end with ``shutdown_after_scenario``; infinite otherwise).
    """

    simulator: Simulator
    arbiter: CommandArbiter
    node_params: NodeParameters
    finish_at_ns: float = float("inf")
    schedule: TickSchedule = field(init=False)
    diagnostics: DiagnosticsReporter = field(default_factory=DiagnosticsReporter)
    finished: bool = False
    _wall_start: float | None = None

    def __post_init__(self) -> None:
        rate = self.node_params.update_rate
        self.schedule = TickSchedule(period_ns(rate), catch_up_limit(rate),
                                     max_jump_ns=jump_ns(self.node_params))  # fmt: skip

    @classmethod
    def of(
        cls, simulator: Simulator, node_params: NodeParameters, scenario: Scenario | None
    ) -> SimulationLoop:
        """The loop of a node: its arbiter, and the scenario's end as the finish."""
        finish = float("inf")
        if scenario is not None and node_params.shutdown_after_scenario:
            finish = round(scenario.profile.duration * NS_PER_S)
        return cls(simulator, CommandArbiter(node_params, simulator, scenario), node_params,
                   finish)  # fmt: skip

    @property
    def started(self) -> bool:
        """Whether tick 0 has happened."""
        return self.schedule.started

    def now_ns(self, clock_ns: int) -> int:
        """Simulated time now: the tick's once started, else what tick 0 will be (``clock_ns``)."""
        return self.schedule.tick_time_ns() if self.started else clock_ns

    def start(self, anchor_ns: int, wall_now: float) -> None:
        """Tick 0 at ``anchor_ns`` (the caller publishes the initial state)."""
        self.schedule.start(anchor_ns)
        self._wall_start = wall_now
        self.diagnostics.start(anchor_ns, wall_now)

    def catch_up(self, clock_ns: int) -> CatchUp:
        """The ticks due at ``clock_ns``; a clock jump shifts the commands and diagnostics."""
        due = self.schedule.due(clock_ns)
        jump = self.schedule.take_jump()
        if not jump:
            return CatchUp(due)
        self.arbiter.shift(jump)
        self.diagnostics.shift(jump)
        limit = self.node_params.max_clock_jump
        return CatchUp(due, f"the clock jumped by {jump / NS_PER_S:+.3f} s: ticks follow the "
                            f"new time (no catch-up beyond max_clock_jump = {limit:g} s)")

    def advance(self) -> TickCommand | None:
        """One tick: its command (to record) once it has run, or None once finished."""
        if self.finished:
            return None
        schedule = self.schedule
        command = self.arbiter.tick_command(schedule.tick_time_ns(), schedule.elapsed_ns(),
                                            schedule.period_ns)  # fmt: skip
        self.simulator.tick((command.left, command.right), schedule.period_ns / NS_PER_S)
        schedule.advance()
        if schedule.elapsed_ns() >= self.finish_at_ns:
            self.finished = True
        return command

    def configure(self, node_params: NodeParameters, clock_ns: int | None) -> bool:
        """New node parameters from the next tick; True if the update rate changed.

        ``clock_ns``: the node's clock (None in fast mode) for a new period's next tick.
        """
        rate = node_params.update_rate
        changed = rate != self.node_params.update_rate
        if changed:
            self.schedule.change_period(period_ns(rate), catch_up_limit(rate), clock_ns)
        self.schedule.max_jump_ns = jump_ns(node_params)
        self.node_params = node_params
        self.arbiter.configure(node_params)
        return changed

    def real_time_factor(self, wall_now: float) -> float:
        """Simulated time since tick 0 over the wall time it took (0 before tick 0)."""
        if self._wall_start is None or not self.started or wall_now <= self._wall_start:
            return 0.0
        return self.schedule.elapsed_ns() / NS_PER_S / (wall_now - self._wall_start)

    def summary(self, wall_now: float) -> str | None:
        """The line a run ends with (None if it never ticked)."""
        if not self.started:
            return None
        return (f"simulated {self.schedule.elapsed_ns() / NS_PER_S:.2f} s, real-time factor "
                f"{self.real_time_factor(wall_now):.1f}")  # fmt: skip

    def health(
        self, stamp_ns: int, wall_now: float, recorder: Callable[[], RecorderHealth] | None
    ) -> Health | None:
        """The diagnostics report due at the tick of ``stamp_ns`` (the current one), if one is.

        ``recorder`` reports the bag writer's state; it is asked only when a report is due.
        """
        if not self.diagnostics.due(stamp_ns):
            return None
        held, schedule = self.arbiter.held, self.schedule
        recorder_health = recorder() if recorder is not None else RecorderHealth()
        totals = EventCounts(
            refused_commands=held.refused,
            clamped_commands=held.clamped,
            late_ticks=schedule.late_callbacks,
            over_budget_ticks=self.simulator.over_budget_ticks,
            clock_jumps=schedule.clock_jumps,
            dropped_bag_entries=recorder_health.dropped,
        )
        return self.diagnostics.report(
            stamp_ns,
            wall_now,
            simulator=self.simulator,
            observables=self.simulator.observe(),
            watchdog_sides=self.arbiter.expired_sides(stamp_ns),
            totals=totals,
            recording_failure=recorder_health.failure,
        )
