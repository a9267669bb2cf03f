"""The tick schedule of real-time mode, on a clock of integer nanoseconds (no ROS).

Tick k is simulated at ``anchor + k * period``.  A timer callback asks :meth:`TickSchedule.due`
how many ticks to run now: the ticks whose time has come, rounded to the nearest tick so that
jitter of up to half a period neither skips nor doubles one, capped at the catch-up limit
(the rest follow in later callbacks).  A clock that jumps — back (a restarted /clock, a
looping bag player) or forward by more than ``max_jump_ns`` (a /clock jump, use_sim_time
switched off, a suspended machine) — re-anchors instead: the next tick follows the new
clock reading, the elapsed simulated time goes on where it was, and :meth:`take_jump` hands
the caller the jump so that the watchdog and the diagnostics follow the new time base.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

NS_PER_S = 1_000_000_000
SCENARIO_POLL_PERIOD = 0.01  # s of wall time between executor polls of a fast-mode scenario
MAX_CATCH_UP = 1.0  # s of simulated time one timer callback may run to catch up


def period_ns(update_rate: float) -> int:
    """The tick period in integer nanoseconds."""
    return round(1.0 / update_rate * NS_PER_S)


def catch_up_limit(update_rate: float) -> int:
    """Most ticks one callback runs: :data:`MAX_CATCH_UP` seconds' worth, at least one."""
    return max(1, int(MAX_CATCH_UP * update_rate))


def first_tick_time(now_ns: int, until_next_ns: int | None, period: int) -> int:
    """When tick 0 is: the *scheduled* time of the timer call that runs at ``now_ns``.

    Anchoring on the schedule rather than on the (late) callback gives the ticks the timer's
    phase, so the half-period rounding of :meth:`TickSchedule.due` absorbs jitter both ways.
    """
    if until_next_ns is None:
        return now_ns
    return min(now_ns, now_ns + until_next_ns - period)


@dataclass
class TickSchedule:
    """Which ticks are due on a clock; counts late callbacks.  Fast mode just advances it."""

    period_ns: int
    catch_up_limit: int = 1
    anchor_ns: int | None = None
    run_start_ns: int = 0
    tick_index: int = 0
    late_callbacks: int = 0
    max_jump_ns: int = NS_PER_S  # lateness beyond this is a clock jump, not load
    clock_jumps: int = 0
    pending_jump_ns: int = 0  # clock jumps since the last take_jump(), ns (+ forward)
    owed_ticks: int = 0  # ticks already due when the rate changed: lateness, not a jump

    @property
    def started(self) -> bool:
        """Whether tick 0 has happened."""
        return self.anchor_ns is not None

    def start(self, anchor_ns: int) -> None:
        """Tick 0 is at ``anchor_ns``; the run starts there."""
        self.anchor_ns = self.run_start_ns = anchor_ns
        self.tick_index = 0

    def tick_time_ns(self) -> int:
        """Simulated time of the current tick (the last one run), ns."""
        if self.anchor_ns is None:
            raise RuntimeError("the tick schedule has not started")
        return self.anchor_ns + self.tick_index * self.period_ns

    def elapsed_ns(self) -> int:
        """Simulated time since tick 0 of the run (rate changes included), ns."""
        return self.tick_time_ns() - self.run_start_ns

    def due(self, now_ns: int) -> int:
        """How many ticks to run at clock reading ``now_ns`` (call :meth:`advance` for each)."""
        if self.anchor_ns is None:
            raise RuntimeError("the tick schedule has not started")
        period = self.period_ns
        due = (now_ns - self.anchor_ns + period // 2) // period
        behind = due - self.tick_index
        owed = max(self.owed_ticks - self.tick_index, 0)
        if behind < 0 or (behind - owed) * period > self.max_jump_ns:
            self._jump(now_ns)
            return 0
        if behind > 1:
            self.late_callbacks += 1
        return min(behind, self.catch_up_limit)

    def _jump(self, now_ns: int) -> None:
        """Re-anchor on ``now_ns``: the last tick run counts as being at the new time."""
        jump = now_ns - self.tick_time_ns()
        self.run_start_ns += jump  # the elapsed simulated time goes on where it was
        self.anchor_ns, self.tick_index = now_ns, 0
        self.clock_jumps += 1
        self.pending_jump_ns += jump

    def take_jump(self) -> int:
        """The clock jumps (ns) since the last call, 0 if none; the caller shifts by it."""
        jump, self.pending_jump_ns = self.pending_jump_ns, 0
        return jump

    def advance(self) -> None:
        """One tick has been run."""
        self.tick_index += 1

    def change_period(self, period: int, catch_up: int, now_ns: int | None = None) -> None:
        """A new rate from the current tick on: it becomes tick 0 of the new schedule.

        The time from the last tick to ``now_ns`` (the clock at the change) is owed at the
        new rate and made up, not read as a clock jump: a run at 0.1 Hz set to 100 Hz three
        seconds after its last tick simulates those three seconds.
        """
        if self.anchor_ns is not None:
            self.anchor_ns += self.tick_index * self.period_ns
        self.tick_index = 0
        self.period_ns, self.catch_up_limit = period, catch_up
        owed = 0 if now_ns is None or self.anchor_ns is None else now_ns - self.anchor_ns
        self.owed_ticks = max(owed, 0) // period


@dataclass
class FastPolls:
    """When fast mode polls the executor between its ticks.

    Every tick while the node listens to command topics (a command must take effect on the
    next tick).  A scenario has no inputs but parameter and reset requests, which can wait
    ``wall_period`` seconds of *wall* time: a poll costs about as much as a tick, and polling
    by simulated time would poll hundreds of times a wall second at fast mode's speed.
    """

    every_tick: bool
    wall_period: float = SCENARIO_POLL_PERIOD
    _last: float = field(default=-math.inf, repr=False)

    def due(self, now: float) -> bool:
        """Whether to poll before the next tick, at wall time ``now`` (s, monotonic)."""
        if self.every_tick:
            return True
        if now - self._last >= self.wall_period:
            self._last = now
            return True
        return False
