"""The ROS 2 node: parameters, command subscriptions, the fixed-rate timer, publishing.

A thin adapter around :class:`skidsteer_sim.simulator.Simulator`; the topic names, types and
frames are the interface contract of DESIGN.md section 2.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
from collections.abc import Sequence
from typing import Any

import rclpy
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64

from skidsteer_sim.parameters import (
    ModelParameters,
    NodeParameters,
    ParameterError,
    ParameterValue,
)
from skidsteer_sim.ros_parameters import (
    descriptor,
    from_ros_value,
    parameters_of,
    replace_fields,
    to_ros_value,
)
from skidsteer_sim.simulator import (
    SIDES,
    CommandHold,
    EventCounts,
    Simulator,
    assess,
    initial_state,
)

NODE_NAME = "skidsteer_sim"
PARAMETERS = parameters_of((ModelParameters, NodeParameters))
DIAGNOSTICS_PERIOD = 1.0  # s, on the node's clock
MAX_CATCH_UP = 1.0  # s of simulated time one timer callback may run to catch up
SPIN_TIMEOUT = 0.1  # s: how long a stop request may wait for the executor
_LEVELS = {
    "OK": DiagnosticStatus.OK,
    "WARN": DiagnosticStatus.WARN,
    "ERROR": DiagnosticStatus.ERROR,
}
_NS_PER_S = 1_000_000_000


def stamp(nanoseconds: int) -> Time:
    """builtin_interfaces/Time of an integer time in ns."""
    return Time(sec=nanoseconds // _NS_PER_S, nanosec=nanoseconds % _NS_PER_S)


def covariance(diagonal: Sequence[float]) -> list[float]:
    """Row-major 6x6 covariance with ``diagonal`` (as diff_drive_controller fills it)."""
    matrix = [0.0] * 36
    for index, value in enumerate(diagonal):
        matrix[7 * index] = value
    return matrix


class SkidSteerSimNode(Node):
    """Simulates a skid-steered UGV; see README.md for topics, parameters and frames."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NODE_NAME, **node_options)
        model, config = self._declare_tables()
        self._config = config
        self._simulator = Simulator(model, initial_state(config))
        self._commands = CommandHold()
        self._anchor_ns: int | None = None  # node-clock time of tick 0
        self._tick_index = 0
        self._late_ticks = 0
        self._reported = EventCounts()  # counters at the last /diagnostics
        self._wheel_speeds = (0.0, 0.0)
        for side in SIDES:
            self.create_subscription(
                Float64, f"wheel_speed_cmd/{side}", self._command_callback(side), 10
            )
        self._odom = Odometry()
        self._odom_pub = self.create_publisher(Odometry, "odom", 10)
        self._slip_pubs = [self.create_publisher(Float64, f"slip/{side}", 10) for side in SIDES]
        self._skid_pub = self.create_publisher(Float64, "skid", 10)
        self._icr_pubs = [
            self.create_publisher(PointStamped, f"icr/{name}", 10)
            for name in ("left", "right", "body")
        ]
        self._diagnostics_pub = self.create_publisher(DiagnosticArray, "/diagnostics", 10)
        self._tick_timer = self.create_timer(config.tick_period, self._on_tick)
        self.create_timer(DIAGNOSTICS_PERIOD, self._publish_diagnostics)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

    # -- parameters -----------------------------------------------------------------------

    def _declare_tables(self) -> tuple[ModelParameters, NodeParameters]:
        """Validate overrides with the tables' messages, then declare every parameter."""
        # rclpy offers no public view of the overrides before declaration.
        overrides = getattr(self, "_parameter_overrides", {})
        values: dict[str, ParameterValue] = {}
        for name, (_table, declared) in PARAMETERS.items():
            override = overrides.get(name)
            values[name] = (
                declared.default if override is None else from_ros_value(declared, override.value)
            )
        model, config = self._tables(values)
        self.declare_parameters(
            "",
            [
                (name, to_ros_value(values[name]), descriptor(declared))
                for name, (_table, declared) in PARAMETERS.items()
            ],
            ignore_override=True,
        )
        return model, config

    @staticmethod
    def _tables(values: dict[str, ParameterValue]) -> tuple[ModelParameters, NodeParameters]:
        model = {
            name: value for name, value in values.items() if PARAMETERS[name][0] is ModelParameters
        }
        config = {
            name: value for name, value in values.items() if PARAMETERS[name][0] is NodeParameters
        }
        return ModelParameters(**model), NodeParameters(**config)  # type: ignore[arg-type]

    def _tables_with(self, parameters: list[Parameter]) -> tuple[ModelParameters, NodeParameters]:
        """The current tables with ``parameters`` applied; raises ParameterError."""
        changes: dict[type, dict[str, ParameterValue]] = {ModelParameters: {}, NodeParameters: {}}
        for parameter in parameters:
            if parameter.name in PARAMETERS:
                table, declared = PARAMETERS[parameter.name]
                changes[table][parameter.name] = from_ros_value(declared, parameter.value)
        return (
            replace_fields(self._simulator.model, changes[ModelParameters]),
            replace_fields(self._config, changes[NodeParameters]),
        )

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            self._tables_with(parameters)
        except ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Valid changes take effect on the next tick; a new update_rate restarts the timer."""
        model, config = self._tables_with(parameters)
        rate_changed = config.update_rate != self._config.update_rate
        self._simulator.model, self._config = model, config
        if rate_changed:
            self.destroy_timer(self._tick_timer)
            self._reanchor()
            self._tick_timer = self.create_timer(config.tick_period, self._on_tick)

    # -- commands and ticks ---------------------------------------------------------------

    def _command_callback(self, side: str) -> Any:
        def receive(message: Float64) -> None:
            now = self.get_clock().now().nanoseconds / _NS_PER_S
            if not self._commands.receive(side, message.data, now):
                self.get_logger().warn(  # type: ignore[no-untyped-call]
                    f"wheel_speed_cmd/{side}: refused {message.data!r} rad/s (must be finite); "
                    "the last valid command stays",
                    throttle_duration_sec=1.0,
                )

        return receive

    @property
    def _period_ns(self) -> int:
        return round(self._config.tick_period * _NS_PER_S)

    def _reanchor(self) -> None:
        """Make the current simulated time tick 0 of a new schedule (rate change, clock jump)."""
        if self._anchor_ns is not None:
            self._anchor_ns += self._tick_index * self._period_ns
        self._tick_index = 0

    def _sim_time_ns(self) -> int:
        assert self._anchor_ns is not None
        return self._anchor_ns + self._tick_index * self._period_ns

    def _on_tick(self) -> None:
        """Run every tick that is due on the node's clock, publishing each (none skipped)."""
        if not self.context.ok():  # shutting down (SIGINT/SIGTERM): publishing would fail
            return
        now_ns = self.get_clock().now().nanoseconds
        if self._anchor_ns is None:
            self._anchor_ns = now_ns
            self._publish_tick()
            return
        # Ticks due, rounded: timer jitter of up to half a period neither skips nor doubles one.
        due = (now_ns - self._anchor_ns + self._period_ns // 2) // self._period_ns
        if due < self._tick_index:  # the clock went back (e.g. a restarted /clock)
            self._anchor_ns, self._tick_index = now_ns, 0
            return
        behind = due - self._tick_index
        if behind > 1:
            self._late_ticks += 1
        limit = max(1, int(MAX_CATCH_UP * self._config.update_rate))
        for _ in range(min(behind, limit)):
            self._advance()

    def _advance(self) -> None:
        tick_start = self._sim_time_ns() / _NS_PER_S
        self._wheel_speeds = self._commands.wheel_speeds(tick_start, self._config.cmd_timeout)
        self._simulator.tick(self._wheel_speeds, self._period_ns / _NS_PER_S)
        self._tick_index += 1
        self._publish_tick()

    # -- publishing -----------------------------------------------------------------------

    def _publish_tick(self) -> None:
        """Publish odom, slips, skid and the three ICRs stamped with the simulated time."""
        now = stamp(self._sim_time_ns())
        state = self._simulator.state
        seen = self._simulator.observe(self._wheel_speeds)
        config = self._config
        odom = self._odom
        odom.header.stamp = now
        odom.header.frame_id = config.odom_frame_id
        odom.child_frame_id = config.base_frame_id
        odom.pose.pose.position.x = state.x
        odom.pose.pose.position.y = state.y
        odom.pose.pose.orientation.z = math.sin(0.5 * state.yaw)
        odom.pose.pose.orientation.w = math.cos(0.5 * state.yaw)
        odom.pose.covariance = covariance(config.pose_covariance_diagonal)
        odom.twist.twist.linear.x = state.vx
        odom.twist.twist.linear.y = state.vy
        odom.twist.twist.angular.z = state.yaw_rate
        odom.twist.covariance = covariance(config.twist_covariance_diagonal)
        self._odom_pub.publish(odom)
        for publisher, value in zip(
            self._slip_pubs, (seen.slip_left, seen.slip_right), strict=True
        ):
            publisher.publish(Float64(data=value))
        self._skid_pub.publish(Float64(data=seen.skid))
        for publisher, icr_y in zip(
            self._icr_pubs, (seen.icr_left_y, seen.icr_right_y, seen.icr_body_y), strict=True
        ):
            point = PointStamped()
            point.header.stamp = now
            point.header.frame_id = config.base_frame_id
            point.point.x, point.point.y = seen.skid, icr_y
            publisher.publish(point)

    def _publish_diagnostics(self) -> None:
        if self._anchor_ns is None or not self.context.ok():
            return
        now = self._sim_time_ns() / _NS_PER_S
        watchdog = tuple(
            side for side in SIDES if self._commands.expired(side, now, self._config.cmd_timeout)
        )
        totals = EventCounts(
            self._commands.refused, self._late_ticks, self._simulator.truncated_ticks
        )
        health = assess(
            self._simulator,
            self._simulator.observe(self._wheel_speeds),
            watchdog_sides=watchdog,
            totals=totals,
            since_last_report=totals - self._reported,
        )
        self._reported = totals
        status = DiagnosticStatus(
            level=_LEVELS[health.level],
            name=f"{self.get_name()}: simulation",
            message=health.message,
            hardware_id=self.get_fully_qualified_name(),
            values=[KeyValue(key=key, value=value) for key, value in health.values],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp(self._sim_time_ns())
        self._diagnostics_pub.publish(array)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``skidsteer_sim_node``: spin until SIGINT/SIGTERM; 2 on bad parameters.

    The signals only set a flag, and the loop below ends after the callback in progress:
    rclpy's own handlers shut the context down under a running callback.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda _signum, _frame: stop.set())
    executor = SingleThreadedExecutor()
    node = None
    try:
        node = SkidSteerSimNode()
        executor.add_node(node)
        while not stop.is_set() and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParameterError as error:
        rclpy.logging.get_logger(NODE_NAME).fatal(str(error))
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        return 2
    finally:
        executor.shutdown()
        if node is not None:
            node.destroy_node()  # type: ignore[no-untyped-call]
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
