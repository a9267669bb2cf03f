"""cmd_vel limits against hand-derived ramps (diff_drive_controller's semantics)."""

from __future__ import annotations

import math

import pytest

from skidsteer_sim.parameter_spec import declared_parameters
from skidsteer_sim.runtime import NodeParameters
from skidsteer_sim.runtime.velocity_limits import AxisLimits, LimitedTwistCommand, TwistLimiter

DT = 0.01


def _ramp(limits: AxisLimits, target: float, ticks: int, start: float = 0.0) -> list[float]:
    values, previous, before = [], start, start
    for _ in range(ticks):
        value = limits.limit(target, previous, before, DT)
        values.append(value)
        before, previous = previous, value
    return values


def test_unlimited_passes_every_command_through_unchanged() -> None:
    limiter = TwistLimiter(AxisLimits(), AxisLimits())
    assert limiter.unlimited
    for command in [(0.3, -1.2), (1e300, -1e-300), (-5.0, 0.0)]:
        assert limiter.step(*command, DT) == command


def test_velocity_is_clamped_to_min_and_max() -> None:
    limits = AxisLimits(max_velocity=1.0, min_velocity=-0.5)
    assert limits.limit(2.0, 0.0, 0.0, DT) == 1.0
    assert limits.limit(-2.0, 0.0, 0.0, DT) == -0.5


def test_acceleration_ramps_up_and_deceleration_down_in_both_directions() -> None:
    limits = AxisLimits(max_acceleration=0.5, max_deceleration=-2.0)
    up = _ramp(limits, 1.0, 300)
    assert up[0] == pytest.approx(0.005) and up[199] == pytest.approx(1.0)  # 1 m/s in 2 s
    assert up[198] < 1.0
    down = _ramp(limits, 0.0, 100, start=1.0)
    assert down[0] == pytest.approx(0.98) and down[49] == pytest.approx(0.0, abs=1e-12)
    reverse = _ramp(limits, -1.0, 300)
    assert reverse[199] == pytest.approx(-1.0) and reverse[0] == pytest.approx(-0.005)
    braking_reverse = _ramp(limits, 0.0, 100, start=-1.0)
    assert braking_reverse[0] == pytest.approx(-0.98)


def test_jerk_limits_the_change_of_acceleration() -> None:
    limits = AxisLimits(max_jerk=10.0)
    values = _ramp(limits, 1.0, 50)
    accelerations = [(b - a) / DT for a, b in zip([0.0, *values], values, strict=False)]
    changes = [abs(b - a) / DT for a, b in zip([0.0, *accelerations], accelerations, strict=False)]
    assert max(changes) <= 10.0 + 1e-9
    assert accelerations[9] == pytest.approx(1.0)  # 10 m/s^3 for 0.1 s


def test_after_the_watchdog_the_target_is_rest_within_the_deceleration_limit() -> None:
    params = NodeParameters(linear_x_max_deceleration=-1.0)
    command = LimitedTwistCommand(TwistLimiter.from_parameters(params))
    assert command.receive(1.0, 0.0, now=0.0)
    speeds = [command.step(now=0.01 * k, duration=DT, timeout=0.5)[0] for k in range(200)]
    assert speeds[50] == 1.0  # within the timeout: the command (no acceleration limit)
    assert speeds[51] == pytest.approx(0.99)  # then braking at 1 m/s^2
    assert speeds[150] == 0.0
    assert not command.receive(math.nan, 0.0, now=2.0)


def test_limits_carry_diff_drive_controllers_names() -> None:
    names = {declared.name for declared in declared_parameters(NodeParameters)}
    for axis in ("linear.x", "angular.z"):
        for limit in ("max_velocity", "min_velocity", "max_acceleration", "max_deceleration",
                      "max_jerk"):  # fmt: skip
            assert f"{axis}.{limit}" in names
