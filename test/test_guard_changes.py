"""Valid run-time changes and fast scenarios never trip the numerical guard (real rclpy/DDS).

A robot faster than a new limit decelerates: physics, not a numerical fault.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from rclpy.parameter import Parameter

from ros_harness import harness, stamp_seconds

pytestmark = pytest.mark.ros
CHANGES = [("max_wheel_speed", 10.0, (50.0, 50.0)), ("wheel_radius", 0.02, (50.0, 50.0)),
           ("wheelbase", 5.0, (30.0, -30.0)), ("track_width", 10.0, (30.0, -30.0))]  # fmt: skip


@pytest.mark.parametrize(("name", "value", "drive"), CHANGES, ids=[c[0] for c in CHANGES])
@pytest.mark.parametrize("powertrain", ["ideal", "motor"])
def test_a_valid_change_while_driving_fast_is_no_numerical_fault(
    name: str, value: float, drive: tuple[float, float], powertrain: str
) -> None:
    with harness() as h:
        h.listen()
        simulator = h.add_simulator(parameter_overrides=[
            Parameter("powertrain", value=powertrain)])  # fmt: skip
        h.drive(*drive)
        h.wait_for_sim_time(2.0)
        result = simulator.set_parameters([Parameter(name, value=value)])[0]
        assert result.successful, result.reason
        changed = stamp_seconds(h.received["/odom"][-1])
        assert h.spin_until(lambda: stamp_seconds(h.received["/odom"][-1]) > changed + 2.0)
        assert simulator.simulator.fault is None
        assert simulator.simulator.speed_limit >= simulator.simulator.nominal_limit

        def pose() -> tuple[float, ...]:
            last = h.received["/odom"][-1].pose.pose
            return (last.position.x, last.position.y, last.orientation.z)

        before = pose()
        assert h.spin_until(lambda: pose() != before)  # moving on, not halted


def test_scenario_speeds_are_clamped_and_reported_like_topic_commands(tmp_path: Path) -> None:
    scenario = tmp_path / "too_fast.yaml"
    scenario.write_text("segments:\n  - {duration: 5.0, left: 1000.0, right: 1000.0}\n")
    with harness() as h:
        reports: list[DiagnosticArray] = []
        h.node.create_subscription(DiagnosticArray, "/diagnostics", reports.append, 10)
        simulator = h.add_simulator(parameter_overrides=[
            Parameter("scenario_file", value=str(scenario)),
            Parameter("powertrain", value="ideal")])  # fmt: skip
        assert h.spin_until(lambda: len(reports) >= 3, timeout=30)
        assert simulator.simulator.fault is None
        assert simulator.simulator.commands == (50.0, 50.0)
        messages = " ".join(status.message for report in reports for status in report.status)
        assert "clamped to max_wheel_speed" in messages
