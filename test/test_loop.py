"""The node's loop and command arbiter without ROS: a fake clock in integer nanoseconds.

What the node does between its callbacks (ticks on a schedule, clock jumps, the watchdog, the
scenario's end, which command source wins) is tested here; test_node.py keeps the wiring.
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from skidsteer_sim.model import CommandProfile, ModelParameters, Segment
from skidsteer_sim.runtime import NodeParameters, Scenario, Simulator
from skidsteer_sim.runtime.loop import SimulationLoop

MS = 1_000_000  # ns
RATE = 100.0  # Hz: a 10 ms tick


def _loop(scenario: Scenario | None = None, **node_values: float | bool) -> SimulationLoop:
    node_params = NodeParameters(update_rate=RATE, **node_values)  # type: ignore[arg-type]
    simulator = Simulator.from_parameters(ModelParameters(), node_params)
    return SimulationLoop.of(simulator, node_params, scenario)


def _scenario(*segments: Segment) -> Scenario:
    return Scenario("test", CommandProfile(tuple(segments)), Path("test.yaml"))


def _run(loop: SimulationLoop, clock_ns: int) -> int:
    """What the node's timer callback does at ``clock_ns``: the ticks due; how many ran."""
    catch_up = loop.catch_up(clock_ns)
    return sum(1 for _ in range(catch_up.ticks) if loop.advance() is not None)


def test_ticks_follow_the_clock_and_a_late_callback_catches_up() -> None:
    loop = _loop()
    loop.start(1_000 * MS, 0.0)
    assert _run(loop, 1_010 * MS) == 1
    assert _run(loop, 1_040 * MS) == 3  # 30 ms late: three ticks, none skipped
    assert loop.schedule.elapsed_ns() == 40 * MS and loop.schedule.late_callbacks == 1
    assert loop.now_ns(0) == 1_040 * MS  # the tick's time, not the clock's


def test_a_clock_jump_keeps_each_commands_age_and_is_reported() -> None:
    loop = _loop(cmd_timeout=0.5, max_clock_jump=1.0)
    loop.start(0, 0.0)
    loop.arbiter.receive_wheel("left", 2.0, 0)
    loop.arbiter.receive_wheel("right", 2.0, 0)
    assert _run(loop, 100 * MS) == 10
    catch_up = loop.catch_up(60_100 * MS)  # a minute later: a jump, not load
    assert catch_up.ticks == 0 and catch_up.warning is not None
    assert catch_up.warning.startswith("the clock jumped by +60.000 s")
    assert loop.schedule.clock_jumps == 1
    command = loop.advance()  # the command is 0.1 s old, as before the jump: still held
    assert command is not None and (command.left, command.right) == (2.0, 2.0)
    assert loop.arbiter.expired_sides(60_100 * MS) == ()
    assert loop.arbiter.expired_sides(60_700 * MS) == ("left", "right")


def test_the_watchdog_stops_a_side_whose_command_is_too_old() -> None:
    loop = _loop(cmd_timeout=0.05)
    loop.start(0, 0.0)
    loop.arbiter.receive_wheel("left", 1.5, 0)
    speeds = [(c.left, c.right) for c in (loop.advance() for _ in range(8)) if c is not None]
    assert speeds[:6] == [(1.5, 0.0)] * 6 and speeds[6:] == [(0.0, 0.0)] * 2  # > 50 ms: 0


def test_the_latest_command_source_wins() -> None:
    loop = _loop(linear_x_max_velocity=0.5)
    loop.start(0, 0.0)
    loop.arbiter.receive_twist(0.2, 0.0, 0)  # cmd_vel, through the velocity limits
    command = loop.advance()
    assert command is not None and command.left == command.right > 0.0
    loop.arbiter.receive_wheel("left", -1.0, 10 * MS)  # a wheel command replaces it
    command = loop.advance()
    assert command is not None and command.left == -1.0
    warning = loop.arbiter.receive_wheel("right", float("nan"), 20 * MS)
    assert warning is not None and "refused nan rad/s" in warning
    assert loop.arbiter.held.refused == 1


def test_a_scenario_drives_alone_its_segments_are_recorded_once_and_it_ends_the_run() -> None:
    scenario = _scenario(Segment(0.03, 1.0, 1.0), Segment(0.02, 99.0, 2.0))
    loop = _loop(scenario, shutdown_after_scenario=True, max_wheel_speed=10.0)
    loop.start(0, 0.0)
    loop.arbiter.receive_wheel("left", -5.0, 0)  # ignored: the scenario drives
    commands = []
    while (command := loop.advance()) is not None:
        commands.append(command)
    assert [(c.left, c.right) for c in commands] == [(1.0, 1.0)] * 3 + [(10.0, 2.0)] * 2
    assert [c.new_segment for c in commands] == [(1.0, 1.0), None, None, (99.0, 2.0), None]
    assert [c.start_ns for c in commands] == [0, 10 * MS, 20 * MS, 30 * MS, 40 * MS]
    assert commands[3].warning is not None and "clamped to max_wheel_speed = 10" in (
        commands[3].warning)  # fmt: skip
    assert loop.finished and loop.schedule.elapsed_ns() == 50 * MS
    assert loop.arbiter.held.clamped == 1


def test_a_new_update_rate_takes_effect_from_the_next_tick() -> None:
    loop = _loop()
    loop.start(0, 0.0)
    assert _run(loop, 20 * MS) == 2
    faster = dataclasses.replace(loop.node_params, update_rate=200.0)
    assert loop.configure(faster, 20 * MS)
    assert not loop.configure(faster, 20 * MS)  # the same rate: nothing to restart
    assert _run(loop, 30 * MS) == 2  # 5 ms ticks now
    assert loop.schedule.elapsed_ns() == 30 * MS


def test_diagnostics_come_once_a_period_and_the_factor_needs_wall_time() -> None:
    loop = _loop()
    assert loop.real_time_factor(1.0) == 0.0 and loop.summary(1.0) is None
    loop.start(0, 10.0)
    reports = 0
    for _ in range(200):  # 2 s of ticks
        loop.advance()
        reports += loop.health(loop.schedule.tick_time_ns(), 10.0, None) is not None
    assert reports == 2  # one per second
    assert loop.real_time_factor(12.0) == pytest.approx(1.0)
    assert loop.summary(14.0) == "simulated 2.00 s, real-time factor 0.5"
