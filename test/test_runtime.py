"""The node's behaviour without DDS: simulator, watchdog, clamp, guard, schedule, diagnostics.

Everything runs on simulated time and a fake clock of integer nanoseconds.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import pytest

from skidsteer_sim.model import CommandProfile, ModelParameters, State, rpm, simulate
from skidsteer_sim.runtime import (
    CommandHold,
    CommandOutcome,
    DiagnosticsReporter,
    EventCounts,
    FastPolls,
    Health,
    Level,
    NodeParameters,
    Simulator,
    TickSchedule,
    catch_up_limit,
    first_tick_time,
    period_ns,
    speed_limit,
)
from skidsteer_sim.runtime.parameters import pose_refusal

TICK = 0.01
MS = 1_000_000


def simulator(**node_values: Any) -> Simulator:
    return Simulator.from_parameters(ModelParameters(), NodeParameters(**node_values))


def fault_of(sim: Simulator) -> str | None:
    """The fault now (a call, so that the type checker does not carry an earlier narrowing)."""
    return sim.fault


def escalated(reporter: DiagnosticsReporter) -> bool:
    return reporter.escalated


# -- simulator ------------------------------------------------------------------------------


def test_simulator_ticks_are_the_batch_simulation() -> None:
    sim = simulator()
    for _ in range(300):
        sim.tick((rpm(60), rpm(120)), TICK)
    batch = simulate(CommandProfile.constant(3.0, rpm(60), rpm(120)))
    assert sim.state == batch.final_state()
    assert sim.ticks == 300 and sim.fault is None


def test_simulator_starts_at_the_initial_pose_and_its_encoders_follow_the_wheels() -> None:
    sim = simulator(initial_x=1.0, initial_y=2.0, initial_yaw=0.5)
    assert sim.state == State(1.0, 2.0, 0.5)
    assert (sim.wheel_odometry.x, sim.wheel_odometry.y, sim.wheel_odometry.yaw) == (1.0, 2.0, 0.5)
    for _ in range(100):
        sim.tick((2.0, 4.0), TICK)
    assert sim.wheel_angles == pytest.approx((2.0, 4.0))  # omega * 1 s
    # No-slip odometry on the track W * multiplier: yaw rate r (w_r - w_l) / W.
    assert sim.wheel_odometry.yaw - 0.5 == pytest.approx(0.08 * 2.0 / 0.43)


def test_guard_halts_on_a_state_beyond_the_physical_bound_and_reset_clears_it() -> None:
    sim = simulator()
    sim.speed_limit = 0.5  # m/s: a run at 1 m/s must trip it
    good = sim.state
    for _ in range(200):
        sim.tick((12.5, 12.5), TICK)
        if sim.fault:
            break
        good = sim.state
    assert sim.fault is not None and "beyond the physical bound 0.5 m/s" in sim.fault
    assert sim.state == good and abs(sim.state.vx) <= 0.5  # the last good state is kept
    halted_at, angles = sim.state, sim.wheel_angles
    sim.tick((12.5, 12.5), TICK)
    assert sim.state == halted_at and sim.wheel_angles == angles  # halted: nothing advances
    assert sim.last_stats.substeps == 0
    sim.reset(State(3.0, 0.0, 0.0))
    assert fault_of(sim) is None and sim.state == State(3.0, 0.0, 0.0)
    assert sim.wheel_angles == (0.0, 0.0) and sim.wheel_odometry.x == 3.0
    sim.tick((1.0, 1.0), TICK)
    assert sim.state.vx > 0.0


def test_guard_refuses_non_finite_states() -> None:
    sim = simulator()
    sim.tick((math.nan, 1.0), TICK)
    assert sim.fault is not None and "non-finite state" in sim.fault
    assert sim.state == State()


def test_speed_limit_is_twice_the_fastest_rim_speed_plus_one() -> None:
    assert speed_limit(ModelParameters(wheel_radius=0.1), 20.0) == pytest.approx(5.0)
    assert simulator(max_wheel_speed=20.0).speed_limit == pytest.approx(2 * 0.08 * 20 + 1)


def test_configure_takes_new_parameters_and_keeps_the_state() -> None:
    sim = simulator()
    for _ in range(50):
        sim.tick((5.0, 5.0), TICK)
    moving = sim.state
    sim.configure(ModelParameters(wheel_radius=0.16), NodeParameters(wheel_separation_multiplier=2))
    assert sim.state == moving and sim.parameters.wheel_radius == 0.16
    assert sim.odometry_track == pytest.approx(0.86)


# -- commands: watchdog and clamp -----------------------------------------------------------


def test_a_side_is_at_rest_before_its_first_command_and_no_watchdog_fires() -> None:
    hold = CommandHold()
    assert hold.wheel_speeds(100.0, 0.5) == (0.0, 0.0)
    assert hold.expired_sides(100.0, 0.5) == ()


def test_watchdog_zeroes_a_side_older_than_the_timeout_until_the_next_command() -> None:
    hold = CommandHold()
    assert hold.receive("left", 3.0, 10.0, 50.0) is CommandOutcome.ACCEPTED
    hold.receive("right", 4.0, 10.2, 50.0)
    assert hold.wheel_speeds(10.5, 0.5) == (3.0, 4.0)  # exactly the timeout: still held
    assert hold.wheel_speeds(10.6, 0.5) == (0.0, 4.0)
    assert hold.expired_sides(10.6, 0.5) == ("left",)
    hold.receive("left", 2.0, 10.6, 50.0)
    assert hold.wheel_speeds(10.6, 0.5) == (2.0, 4.0)
    assert hold.wheel_speeds(1e6, 0.0) == (2.0, 4.0)  # timeout 0: held forever


def test_commands_beyond_the_limit_are_clamped_and_non_finite_ones_refused() -> None:
    hold = CommandHold()
    assert hold.receive("left", 80.0, 0.0, 50.0) is CommandOutcome.CLAMPED
    assert hold.receive("right", -80.0, 0.0, 50.0) is CommandOutcome.CLAMPED
    assert hold.wheel_speeds(0.0, 0.5) == (50.0, -50.0)
    for bad in (math.nan, math.inf, -math.inf):
        assert hold.receive("left", bad, 0.1, 50.0) is CommandOutcome.REFUSED
    assert hold.wheel_speeds(0.1, 0.5) == (50.0, -50.0)  # the last valid command stays
    assert (hold.clamped, hold.refused) == (2, 3)
    hold.clear()
    assert hold.wheel_speeds(0.1, 0.5) == (0.0, 0.0)


# -- the tick schedule, on a fake clock ------------------------------------------------------


def schedule(rate: float = 100.0, anchor: int = 5_000 * MS) -> TickSchedule:
    ticks = TickSchedule(period_ns(rate), catch_up_limit(rate))
    ticks.start(anchor)
    return ticks


def run_due(ticks: TickSchedule, now_ns: int) -> int:
    due = ticks.due(now_ns)
    for _ in range(due):
        ticks.advance()
    return due


def test_one_tick_per_period_and_jitter_below_half_a_period_neither_skips_nor_doubles() -> None:
    ticks = schedule()
    jitters = [0, 4, -4, 3, -2, 4, 0, -4, 1, 2] * 10  # ms, within +/- half the 10 ms period
    run = [run_due(ticks, 5_000 * MS + (index + 1) * 10 * MS + jitter * MS)
           for index, jitter in enumerate(jitters)]  # fmt: skip
    assert run == [1] * len(jitters)
    assert ticks.tick_time_ns() == 5_000 * MS + 100 * 10 * MS
    assert ticks.late_callbacks == 0


def test_a_late_callback_runs_every_tick_it_missed_and_is_counted() -> None:
    ticks = schedule()
    assert run_due(ticks, 5_000 * MS + 10 * MS) == 1
    assert run_due(ticks, 5_000 * MS + 47 * MS) == 4  # ticks 2..5 (4.7 periods, rounded)
    assert ticks.late_callbacks == 1
    assert ticks.tick_time_ns() == 5_000 * MS + 50 * MS


def test_catching_up_is_bounded_per_callback_and_finishes_later() -> None:
    ticks = schedule(rate=100.0)
    ticks.max_jump_ns = 5_000 * MS  # a 3 s stall is load, to be made up
    assert catch_up_limit(100.0) == 100
    now = 5_000 * MS + 3_000 * MS  # 3 s of a stalled process
    assert run_due(ticks, now) == 100
    assert run_due(ticks, now) == 100
    assert run_due(ticks, now) == 100
    assert run_due(ticks, now) == 0
    assert ticks.elapsed_ns() == 3_000 * MS  # no tick skipped in the end


def test_lateness_beyond_max_jump_is_a_clock_jump_reanchored_without_catch_up() -> None:
    ticks = schedule(rate=100.0)  # max_jump_ns: 1 s by default
    run_due(ticks, 5_000 * MS + 500 * MS)
    assert ticks.take_jump() == 0  # half a second late: made up, tick by tick
    assert ticks.elapsed_ns() == 500 * MS
    hour = 3_600_000 * MS
    assert run_due(ticks, 5_500 * MS + hour) == 0  # /clock jumped forward an hour
    assert ticks.take_jump() == hour and ticks.take_jump() == 0
    assert ticks.clock_jumps == 1
    assert ticks.tick_time_ns() == 5_500 * MS + hour
    assert ticks.elapsed_ns() == 500 * MS  # the run goes on where it was
    assert run_due(ticks, 5_510 * MS + hour) == 1


def test_a_clock_that_goes_back_reanchors_instead_of_running_backwards() -> None:
    ticks = schedule()
    run_due(ticks, 5_000 * MS + 200 * MS)
    assert run_due(ticks, 1_000 * MS) == 0  # a restarted /clock
    assert ticks.tick_time_ns() == 1_000 * MS and ticks.tick_index == 0
    assert ticks.take_jump() == -4_200 * MS and ticks.elapsed_ns() == 200 * MS
    assert run_due(ticks, 1_010 * MS) == 1


def test_a_rate_change_makes_the_current_tick_tick_zero_of_the_new_schedule() -> None:
    ticks = schedule(rate=100.0)
    run_due(ticks, 5_000 * MS + 100 * MS)
    ticks.change_period(period_ns(50.0), catch_up_limit(50.0))
    assert ticks.tick_time_ns() == 5_100 * MS and ticks.elapsed_ns() == 100 * MS
    assert run_due(ticks, 5_100 * MS + 20 * MS) == 1
    assert ticks.tick_time_ns() == 5_120 * MS


def test_a_rate_change_after_a_pause_makes_up_the_pause_instead_of_reading_a_jump() -> None:
    """update_rate 0.1, 3 s later 100: the 3 s since the last tick are simulated (300 ticks).

    Before, they read as a clock jump of +3 s (a WARN) and were never simulated.
    """
    ticks = schedule(rate=0.1)
    start = ticks.tick_time_ns()
    ticks.change_period(period_ns(100.0), catch_up_limit(100.0), start + 3_000 * MS)
    total = 0
    while total < 300:
        ran = run_due(ticks, start + 3_000 * MS)
        assert ran > 0
        total += ran
    assert total == 300 and ticks.clock_jumps == 0 and ticks.take_jump() == 0
    assert ticks.elapsed_ns() == 3_000 * MS
    assert run_due(ticks, start + 3_010 * MS) == 1
    # A real jump after the change is still one.
    assert run_due(ticks, start + 9_000 * MS) == 0 and ticks.clock_jumps == 1


def test_tick_zero_is_the_timers_scheduled_time_not_the_late_callback() -> None:
    # The callback runs 3 ms late; the next call is due in 7 ms: tick 0 was scheduled 3 ms ago.
    assert first_tick_time(1_003 * MS, 7 * MS, 10 * MS) == 1_000 * MS
    assert first_tick_time(1_003 * MS, None, 10 * MS) == 1_003 * MS
    with pytest.raises(RuntimeError, match="not started"):
        TickSchedule(10 * MS).due(0)


# -- diagnostics, assembled without ROS -------------------------------------------------------


def report(
    reporter: DiagnosticsReporter,
    stamp_ns: int,
    wall_s: float,
    *,
    sim: Simulator | None = None,
    watchdog: tuple[str, ...] = (),
    totals: EventCounts = EventCounts.none(),  # noqa: B008 (frozen)
) -> Health:
    sim = sim if sim is not None else simulator()
    return reporter.report(
        stamp_ns, wall_s, simulator=sim, observables=sim.observe(),
        watchdog_sides=watchdog, totals=totals,
    )  # fmt: skip


def test_diagnostics_are_due_once_per_second_of_simulated_time() -> None:
    reporter = DiagnosticsReporter()
    reporter.start(7 * 10**9, wall_s=0.0)
    reported = []
    for stamp in range(7 * 10**9, 10 * 10**9 + 1, 10 * MS):
        if reporter.due(stamp):
            report(reporter, stamp, 1.0)
            reported.append(stamp)
    assert reported == [7 * 10**9, 8 * 10**9, 9 * 10**9, 10 * 10**9]


def test_ok_at_rest_and_the_real_time_factor_is_simulated_over_wall_time() -> None:
    reporter = DiagnosticsReporter()
    reporter.start(0, wall_s=100.0)
    health = report(reporter, 10**9, 102.0)  # 1 s simulated in 2 s of wall time
    assert health.level is Level.OK and health.message == "simulating"
    values = dict(health.values)
    assert values["real_time_factor"] == "0.50" and values["fault"] == "none"


def test_events_warn_in_the_period_they_happened_in_and_totals_keep_counting() -> None:
    reporter = DiagnosticsReporter()
    reporter.start(0, wall_s=0.0)
    totals = replace(EventCounts.none(), refused_commands=2, late_ticks=1)
    first = report(reporter, 10**9, 1.0, totals=totals)
    assert first.level is Level.WARN
    assert "2 non-finite command(s) refused" in first.message
    assert "1 tick(s) ran late" in first.message
    second = report(reporter, 2 * 10**9, 2.0, totals=totals)
    assert second.level is Level.OK
    assert dict(second.values)["refused_commands"] == "2"
    watchdog = report(reporter, 3 * 10**9, 3.0, watchdog=("left",))
    assert "cmd_timeout: no recent command on left" in watchdog.message


def test_a_fault_is_an_error_first_and_escalates_once() -> None:
    sim = simulator()
    sim.fault = "numerical guard at tick 3: test"
    reporter = DiagnosticsReporter()
    reporter.start(0, wall_s=0.0)
    health = report(reporter, 10**9, 1.0, sim=sim, watchdog=("right",))
    assert health.level is Level.ERROR
    assert health.message.startswith("numerical guard at tick 3")
    assert escalated(reporter)
    report(reporter, 2 * 10**9, 2.0, sim=sim)
    assert not escalated(reporter)  # still ERROR: logged once
    sim.fault = None
    report(reporter, 3 * 10**9, 3.0, sim=sim)
    sim.fault = "again"
    report(reporter, 4 * 10**9, 4.0, sim=sim)
    assert escalated(reporter)


def test_sliding_and_skidding_are_warnings() -> None:
    sim = Simulator.from_parameters(ModelParameters(tyre_force_law="paper"), NodeParameters())
    for _ in range(100):
        sim.tick((0.0, rpm(200)), TICK)  # a pivot: the driven side slides
    health = report(DiagnosticsReporter(), 10**9, 1.0, sim=sim)
    assert health.level is Level.WARN
    assert "right wheels slide" in health.message


def test_a_clock_jump_keeps_each_commands_age_for_the_watchdog() -> None:
    hold = CommandHold()
    hold.receive("left", 5.0, now=1000.0, max_wheel_speed=50.0)
    hold.shift(-1000.2)  # the clock restarted at 0.0 s, 0.2 s after the command
    assert hold.wheel_speeds(now=0.0, timeout=0.5) == (5.0, 0.0)
    assert hold.wheel_speeds(now=0.31, timeout=0.5) == (0.0, 0.0)  # 0.51 s old


def test_a_two_sided_command_is_refused_or_scaled_as_a_whole() -> None:
    hold = CommandHold()
    hold.receive_pair((2.0, 4.0), now=0.0, max_wheel_speed=50.0)
    assert hold.receive_pair((math.inf, 1.0), now=0.1, max_wheel_speed=50.0).value == "refused"
    assert hold.wheel_speeds(now=0.1, timeout=0.0) == (2.0, 4.0)  # both sides keep theirs
    # A left turn (right faster) stays a left turn, with the same ratio.
    assert hold.receive_pair((1e307, 4.65e307), now=0.2, max_wheel_speed=50.0).value == "clamped"
    left, right = hold.wheel_speeds(now=0.2, timeout=0.0)
    assert right == 50.0 and left == pytest.approx(50.0 / 4.65)
    assert (hold.refused, hold.clamped) == (1, 1)


def test_fast_mode_polls_every_tick_for_commands_and_by_wall_time_in_a_scenario() -> None:
    listening = FastPolls(every_tick=True)
    assert all(listening.due(0.0) for _ in range(5))
    scenario = FastPolls(every_tick=False, wall_period=0.05)
    assert scenario.due(10.0)  # the first tick polls
    assert not scenario.due(10.01) and not scenario.due(10.049)
    assert scenario.due(10.05)
    assert not scenario.due(10.06)
    assert scenario.due(11.0)  # however long a tick took


def test_a_pose_is_placed_within_the_initial_poses_range_only() -> None:
    assert pose_refusal(1e6, -1e6) == ""
    refused = pose_refusal(1e308, 0.0)
    assert refused == "x = 1e+308 m is outside -1e+06 <= x <= 1e+06 (initial_x's range)"
    assert "initial_y's range" in pose_refusal(0.0, -2e6)


def test_switching_to_the_reduced_model_while_turning_projects_onto_its_constraint() -> None:
    """ros2 param set ... model reduced at 30/45 rad/s: vy = -S r, as if started in it.

    Before, the full model's vy (-0.62 m/s) was kept forever, where the constraint gives
    -S r = -0.02 m/s, and S read from it grew to tens of metres.
    """
    full = Simulator.from_parameters(ModelParameters(powertrain="ideal"), NodeParameters())
    for _ in range(300):
        full.tick((30.0, 45.0), 0.01)
    assert abs(full.state.vy) > 0.1  # the full model skids sideways in this turn
    reduced_params = ModelParameters(powertrain="ideal", model="reduced")
    full.configure(reduced_params, NodeParameters())
    skid = reduced_params.reduced_model_skid
    assert full.state.vy == pytest.approx(-skid * full.state.yaw_rate, rel=1e-12)
    started_reduced = Simulator.from_parameters(reduced_params, NodeParameters())
    for _ in range(500):
        full.tick((30.0, 45.0), 0.01)
        started_reduced.tick((30.0, 45.0), 0.01)
    for switched, native in zip(full.state[3:6], started_reduced.state[3:6], strict=True):
        assert switched == pytest.approx(native, rel=1e-6, abs=1e-9)  # the same steady turn
    assert full.state.vy == pytest.approx(-skid * full.state.yaw_rate, rel=1e-9)
