"""What the node does, without ROS: its parameter table, the simulator, the tick schedule.

Everything here runs on plain numbers and simulated nanoseconds, so it is unit-tested
without DDS; :mod:`skidsteer_sim.ros` only wires it to topics, parameters and services.
Imports the model and PyYAML (scenario files), never rclpy, rosbags or matplotlib.
"""

from skidsteer_sim.runtime.commands import SIDES, CommandHold, CommandOutcome
from skidsteer_sim.runtime.diagnostics import (
    DIAGNOSTICS_PERIOD,
    DiagnosticsReporter,
    EventCounts,
    Health,
    Level,
    assess,
)
from skidsteer_sim.runtime.parameters import NodeParameters
from skidsteer_sim.runtime.scenario import Scenario, ScenarioError, load_scenario
from skidsteer_sim.runtime.schedule import (
    NS_PER_S,
    FastPolls,
    TickSchedule,
    catch_up_limit,
    first_tick_time,
    period_ns,
)
from skidsteer_sim.runtime.simulator import Simulator, initial_state, speed_limit, violation

__all__ = [
    "DIAGNOSTICS_PERIOD",
    "NS_PER_S",
    "SIDES",
    "CommandHold",
    "CommandOutcome",
    "DiagnosticsReporter",
    "EventCounts",
    "FastPolls",
    "Health",
    "Level",
    "NodeParameters",
    "Scenario",
    "ScenarioError",
    "Simulator",
    "TickSchedule",
    "assess",
    "catch_up_limit",
    "first_tick_time",
    "initial_state",
    "load_scenario",
    "period_ns",
    "speed_limit",
    "violation",
]
