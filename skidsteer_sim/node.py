"""The ROS 2 node: parameters, command subscriptions, the fixed-rate timer, publishing.

A thin adapter around :class:`skidsteer_sim.simulator.Simulator`; the topic names, types and
frames are the interface contract of DESIGN.md section 2.
"""

from __future__ import annotations

import gc
import math
import signal
import sys
import threading
import time
from collections.abc import Sequence
from typing import Any

import rclpy
import yaml
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PointStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from skidsteer_sim import cdr
from skidsteer_sim.dynamics import wheel_forces
from skidsteer_sim.observables import Observables
from skidsteer_sim.parameters import (
    ModelParameters,
    NodeParameters,
    ParameterError,
    ParameterValue,
    from_mapping,
)
from skidsteer_sim.recording import PARAMETERS_KEY, BagWriterProcess, RecordingError
from skidsteer_sim.ros_parameters import (
    descriptor,
    parameters_of,
    to_ros_value,
)
from skidsteer_sim.scenario import ScenarioError, load_scenario
from skidsteer_sim.simulator import (
    SIDES,
    CommandHold,
    EventCounts,
    Simulator,
    assess,
    initial_state,
    speed_limit,
)
from skidsteer_sim.wheel_odometry import wheel_speeds_for_twist

NODE_NAME = "skidsteer_sim"
PARAMETERS = parameters_of((ModelParameters, NodeParameters))
DIAGNOSTICS_PERIOD = 1.0  # s of simulated time between /diagnostics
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
        self._log = self.get_logger()  # type: ignore[no-untyped-call]
        model, config = self._declare_tables()
        self._config = config
        self._simulator = Simulator(model, initial_state(config))
        self._configure_simulator(model, config)
        self._commands = CommandHold()
        self._scenario = load_scenario(config.scenario_file) if config.scenario_file else None
        # Simulated time: tick 0 is the node clock's reading at the first tick (real-time
        # mode) or 0 (fast mode); tick k is k periods later.
        self._anchor_ns: int | None = None
        self._run_start_ns = 0
        self._wall_start = time.monotonic()
        self._tick_index = 0
        self._late_ticks = 0
        self._next_diagnostics_ns = 0
        self._reported = EventCounts()  # counters at the last /diagnostics
        self._last_level = "OK"
        self._wheel_speeds = (0.0, 0.0)
        self._recorded_command: tuple[float, float] | None = None
        self.finished = False  # the scenario ended and shutdown_after_scenario is set
        self._shutdown_at_ns: float = math.inf  # elapsed simulated time at which to finish
        if self._scenario is not None and config.shutdown_after_scenario:
            self._shutdown_at_ns = round(self._scenario.profile.duration * _NS_PER_S)
        self._command_topics = [
            self.resolve_topic_name(f"wheel_speed_cmd/{side}") for side in SIDES
        ]
        twist_type = TwistStamped if config.cmd_vel_stamped else Twist
        self._cmd_vel_topic = self.resolve_topic_name("cmd_vel")
        if self._scenario is None:
            for side in SIDES:
                self.create_subscription(
                    Float64, f"wheel_speed_cmd/{side}", self._command_callback(side), 10
                )
            self.create_subscription(twist_type, "cmd_vel", self._cmd_vel_callback, 10)
        self._build_encoders(config)
        self._odom_pub = self._publisher(Odometry, "odom", 10)
        self._slip_pubs = [self._publisher(Float64, f"slip/{side}", 10) for side in SIDES]
        self._skid_pub = self._publisher(Float64, "skid", 10)
        self._icr_pubs = [
            self._publisher(PointStamped, f"icr/{name}", 10) for name in ("left", "right", "body")
        ]
        self._diagnostics_pub = self._publisher(DiagnosticArray, "/diagnostics", 10)
        self._wheel_odom_pub = self._publisher(Odometry, "odom/wheel", 10)
        self._joint_pub = self._publisher(JointState, "joint_states", 10)
        self._clock_pub = self._publisher(Clock, "/clock", 10) if config.fast_mode else None
        self._topic_names = {
            publisher: publisher.topic_name
            for publisher in (
                self._odom_pub, self._wheel_odom_pub, self._joint_pub, *self._slip_pubs,
                self._skid_pub, *self._icr_pubs, self._diagnostics_pub, self._clock_pub,
            )
            if publisher is not None
        }  # fmt: skip
        self._recorder = self._open_bag(model, config) if config.bag_path else None
        self._tick_timer = (
            None if config.fast_mode else self.create_timer(config.tick_period, self._on_tick)
        )
        self.create_service(Trigger, "~/reset", self._reset)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self._diagnostics_wall = time.monotonic()
        self._diagnostics_sim_ns = 0

    def _configure_simulator(self, model: ModelParameters, config: NodeParameters) -> None:
        """The model and what the simulator derives from both tables (at start, on change)."""
        simulator = self._simulator
        simulator.model = model
        simulator.speed_limit = speed_limit(model, config.max_wheel_speed)
        simulator.odometry_track = model.track_width * config.wheel_separation_multiplier

    def _build_encoders(self, config: NodeParameters) -> None:
        """Per-tick messages as fixed-layout CDR (skidsteer_sim.cdr), rebuilt on parameters."""
        self._odom_encoder = cdr.OdometryEncoder(config.odom_frame_id, config.base_frame_id)
        self._icr_encoder = cdr.PointStampedEncoder(config.base_frame_id)
        self._joint_encoder = cdr.JointStateEncoder("", config.wheel_joint_names)
        self._pose_covariance = covariance(config.pose_covariance_diagonal)
        self._twist_covariance = covariance(config.twist_covariance_diagonal)

    def _publisher(self, message_type: Any, topic: str, depth: int) -> Any:
        """A publisher without rclpy's default QoS-event handlers.

        Each handler would join every wait set, and in fast mode the executor builds one
        per tick.
        """
        return self.create_publisher(
            message_type,
            topic,
            depth,
            event_callbacks=PublisherEventCallbacks(use_default_callbacks=False),
        )

    @property
    def fast_mode(self) -> bool:
        """Whether the caller drives the ticks with :meth:`fast_tick` (no timer)."""
        return self._config.fast_mode

    def _open_bag(self, model: ModelParameters, config: NodeParameters) -> BagWriterProcess:
        topics = {
            name: _type_name(publisher.msg_type) for publisher, name in self._topic_names.items()
        }
        topics.update(dict.fromkeys(self._command_topics, "std_msgs/msg/Float64"))
        twist = (
            "geometry_msgs/msg/TwistStamped"
            if config.cmd_vel_stamped
            else "geometry_msgs/msg/Twist"
        )
        topics[self._cmd_vel_topic] = twist
        parameters = {
            name: to_ros_value(getattr(model if table is ModelParameters else config, name))
            for name, (table, _declared) in PARAMETERS.items()
        }
        return BagWriterProcess(
            config.bag_path,
            topics=topics,
            storage=config.bag_storage,
            flush_period=config.bag_flush_period,
            custom_data={PARAMETERS_KEY: yaml.safe_dump(parameters, sort_keys=False)},
        )

    def _reset(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """~/reset: initial pose at rest, commands forgotten, numerical fault cleared."""
        fault = self._simulator.fault
        self._simulator.reset(initial_state(self._config))
        self._commands.clear()
        response.success = True
        response.message = "reset to the initial pose at rest" + (
            f" (cleared: {fault})" if fault else ""
        )
        self._log.info(response.message)
        return response

    def real_time_factor(self) -> float:
        """Simulated time since tick 0 over the wall time it took."""
        wall = time.monotonic() - self._wall_start
        return (
            self._elapsed_ns() / _NS_PER_S / wall
            if self._anchor_ns is not None and wall > 0
            else 0.0
        )

    def destroy_node(self) -> None:
        """Close the bag (summary and metadata written), then destroy the node."""
        if self._anchor_ns is not None:
            self._log.info(
                f"simulated {self._elapsed_ns() / _NS_PER_S:.2f} s, real-time factor "
                f"{self.real_time_factor():.1f}"
            )
        if self._recorder is not None:
            info = self._recorder.close()
            self._log.info(f"bag closed: {info.path} ({sum(info.counts.values())} messages)")
        super().destroy_node()  # type: ignore[no-untyped-call]

    # -- parameters -----------------------------------------------------------------------

    def _declare_tables(self) -> tuple[ModelParameters, NodeParameters]:
        """Validate overrides with the tables' messages, then declare every parameter."""
        # rclpy offers no public view of the overrides before declaration.
        overrides = getattr(self, "_parameter_overrides", {})
        values: dict[str, ParameterValue] = {}
        for name, (_table, declared) in PARAMETERS.items():
            override = overrides.get(name)
            values[name] = declared.default if override is None else declared.coerce(override.value)
        grouped = self._by_table(values)
        model = from_mapping(ModelParameters, grouped[ModelParameters])
        config = from_mapping(NodeParameters, grouped[NodeParameters])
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
    def _by_table(values: dict[str, ParameterValue]) -> dict[type, dict[str, ParameterValue]]:
        """Validated values grouped by the table that declares them (model table first)."""
        grouped: dict[type, dict[str, ParameterValue]] = {ModelParameters: {}, NodeParameters: {}}
        for name, value in values.items():
            grouped[PARAMETERS[name][0]][name] = value
        return grouped

    def _tables_with(self, parameters: list[Parameter]) -> tuple[ModelParameters, NodeParameters]:
        """The current tables with ``parameters`` applied; raises ParameterError."""
        changes = self._by_table({
            parameter.name: PARAMETERS[parameter.name][1].coerce(parameter.value)
            for parameter in parameters
            if parameter.name in PARAMETERS
        })  # fmt: skip
        return (
            from_mapping(ModelParameters, changes[ModelParameters], base=self._simulator.model),
            from_mapping(NodeParameters, changes[NodeParameters], base=self._config),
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
        if rate_changed:
            self._reanchor()  # with the old period
        self._config = config
        self._configure_simulator(model, config)
        self._build_encoders(config)
        if rate_changed and self._tick_timer is not None:
            self.destroy_timer(self._tick_timer)
            self._tick_timer = self.create_timer(config.tick_period, self._on_tick)

    # -- commands and ticks -----------------------------------------------------------------

    def _command_callback(self, side: str) -> Any:
        index = SIDES.index(side)

        def receive(message: Float64) -> None:
            now_ns = self._now_ns()
            limit = self._config.max_wheel_speed
            outcome = self._commands.receive(side, message.data, now_ns / _NS_PER_S, limit)
            if outcome == "refused":
                self._log.warn(
                    f"wheel_speed_cmd/{side}: refused {message.data!r} rad/s (must be finite); "
                    "the last valid command stays",
                    throttle_duration_sec=1.0,
                )
            elif outcome == "clamped":
                self._log.warn(
                    f"wheel_speed_cmd/{side}: {message.data!r} rad/s clamped to "
                    f"max_wheel_speed = {limit:g} rad/s",
                    throttle_duration_sec=1.0,
                )
            if self._recorder is not None:
                self._recorder.write(
                    self._command_topics[index], now_ns, serialize_message(message)
                )

        return receive

    def _cmd_vel_callback(self, message: Twist | TwistStamped) -> None:
        """cmd_vel: no-slip inverse kinematics to both sides; the latest command wins."""
        twist = message.twist if isinstance(message, TwistStamped) else message
        simulator = self._simulator
        speeds = wheel_speeds_for_twist(
            twist.linear.x,
            twist.angular.z,
            wheel_radius=simulator.model.wheel_radius,
            track=simulator.odometry_track,  # the same effective track as the encoders
        )
        now_ns = self._now_ns()
        for side, omega in zip(SIDES, speeds, strict=True):
            outcome = self._commands.receive(
                side, omega, now_ns / _NS_PER_S, self._config.max_wheel_speed
            )
            if outcome != "accepted":
                self._log.warn(
                    f"cmd_vel: ({twist.linear.x!r} m/s, {twist.angular.z!r} rad/s) gives "
                    f"{omega!r} rad/s on the {side} side: {outcome}",
                    throttle_duration_sec=1.0,
                )
        if self._recorder is not None:
            self._recorder.write(self._cmd_vel_topic, now_ns, serialize_message(message))

    @property
    def _period_ns(self) -> int:
        return round(self._config.tick_period * _NS_PER_S)

    def _reanchor(self) -> None:
        """Make the current simulated time tick 0 of a new schedule (rate change)."""
        if self._anchor_ns is not None:
            self._anchor_ns += self._tick_index * self._period_ns
        self._tick_index = 0

    def _sim_time_ns(self) -> int:
        assert self._anchor_ns is not None
        return self._anchor_ns + self._tick_index * self._period_ns

    def _now_ns(self) -> int:
        """Simulated time now; before tick 0, what tick 0 will be."""
        if self._anchor_ns is not None:
            return self._sim_time_ns()
        return 0 if self.fast_mode else self.get_clock().now().nanoseconds

    def _start(self, now_ns: int) -> None:
        """Tick 0: anchor the schedule at ``now_ns`` and publish the initial state."""
        self._anchor_ns = self._run_start_ns = self._next_diagnostics_ns = now_ns
        self._wall_start = self._diagnostics_wall = time.monotonic()
        self._diagnostics_sim_ns = now_ns
        self._publish_tick()

    def _on_tick(self) -> None:
        """Real-time mode: run every tick due on the node's clock, publish each, skip none."""
        if not self.context.ok():  # shutting down (SIGINT/SIGTERM): publishing would fail
            return
        now_ns = self.get_clock().now().nanoseconds
        if self._anchor_ns is None:
            # Tick 0 at this call's *scheduled* time, so the schedule has the timer's phase and
            # the half-period rounding below absorbs jitter in both directions.
            until_next = self._tick_timer.time_until_next_call() if self._tick_timer else None
            scheduled = now_ns if until_next is None else now_ns + until_next - self._period_ns
            self._start(min(now_ns, scheduled))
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

    def fast_tick(self) -> None:
        """Fast mode: one tick now (the caller spins the executor in between)."""
        if self._anchor_ns is None:
            self._start(0)
        else:
            self._advance()

    def _advance(self) -> None:
        if self.finished:
            return
        tick_start_ns = self._sim_time_ns()
        self._wheel_speeds = self._command_at(tick_start_ns)
        self._simulator.tick(self._wheel_speeds, self._period_ns / _NS_PER_S)
        self._tick_index += 1
        self._publish_tick()
        if self._elapsed_ns() >= self._shutdown_at_ns:
            self.finished = True

    def _elapsed_ns(self) -> int:
        """Simulated time since tick 0 of the run (rate changes included)."""
        return self._sim_time_ns() - self._run_start_ns

    def _command_at(self, tick_start_ns: int) -> tuple[float, float]:
        """Wheel speeds over the tick: the scenario's, or the held commands (watchdog)."""
        if self._scenario is None:
            return self._commands.wheel_speeds(tick_start_ns / _NS_PER_S, self._config.cmd_timeout)
        speeds = self._scenario.profile.wheel_speeds_at(self._elapsed_ns() / _NS_PER_S)
        if self._recorder is not None and speeds != self._recorded_command:
            self._recorded_command = speeds
            for topic, value in zip(self._command_topics, speeds, strict=True):
                self._recorder.write(topic, tick_start_ns, serialize_message(Float64(data=value)))
        return speeds

    # -- publishing -----------------------------------------------------------------------

    def _publish(self, publisher: Any, data: bytes, stamp_ns: int) -> None:
        """Publish serialised bytes and, when recording, write the same bytes to the bag."""
        publisher.publish(data)
        if self._recorder is not None:
            self._recorder.write(self._topic_names[publisher], stamp_ns, data)

    def _odometry(
        self, stamp_ns: int, pose: tuple[float, float, float], twist: tuple[float, float, float]
    ) -> bytes:
        """An Odometry (x, y, yaw; vx, vy, yaw rate) with the configured frames and covariances."""
        x, y, yaw = pose
        values = (
            x, y, 0.0, 0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw), *self._pose_covariance,
            twist[0], twist[1], 0.0, 0.0, 0.0, twist[2], *self._twist_covariance,
        )  # fmt: skip
        return self._odom_encoder.encode(*divmod(stamp_ns, _NS_PER_S), values)

    def _publish_tick(self) -> None:
        """Publish odom, slips, skid, the ICRs, the wheels (and /clock) at simulated time."""
        stamp_ns = self._sim_time_ns()
        sec, nanosec = divmod(stamp_ns, _NS_PER_S)
        if self._clock_pub is not None:
            self._publish(self._clock_pub, cdr.clock(sec, nanosec), stamp_ns)
        state = self._simulator.state
        seen = self._simulator.observe(self._wheel_speeds)
        odom = self._odometry(
            stamp_ns, (state.x, state.y, state.yaw), (state.vx, state.vy, state.yaw_rate)
        )
        self._publish(self._odom_pub, odom, stamp_ns)
        left_slip, right_slip = self._slip_pubs
        self._publish(left_slip, cdr.float64(seen.slip_left), stamp_ns)
        self._publish(right_slip, cdr.float64(seen.slip_right), stamp_ns)
        self._publish(self._skid_pub, cdr.float64(seen.skid), stamp_ns)
        for publisher, icr_y in zip(
            self._icr_pubs, (seen.icr_left_y, seen.icr_right_y, seen.icr_body_y), strict=True
        ):
            self._publish(
                publisher, self._icr_encoder.encode(sec, nanosec, (seen.skid, icr_y, 0.0)), stamp_ns
            )
        self._publish_wheels(stamp_ns)
        if stamp_ns >= self._next_diagnostics_ns:
            self._next_diagnostics_ns = stamp_ns + round(DIAGNOSTICS_PERIOD * _NS_PER_S)
            self._publish_diagnostics(stamp_ns, seen)

    def _publish_wheels(self, stamp_ns: int) -> None:
        """joint_states (angle, speed, torque F_i r of wheels 1-4) and encoder odom/wheel."""
        state, model = self._simulator.state, self._simulator.model
        forces = wheel_forces(state.vx, state.vy, state.yaw_rate, *self._wheel_speeds, model)
        left_angle, right_angle = self._simulator.wheel_angles
        left_speed, right_speed = self._wheel_speeds
        joints = self._joint_encoder.encode(
            *divmod(stamp_ns, _NS_PER_S),
            (left_angle, left_angle, right_angle, right_angle),
            (left_speed, left_speed, right_speed, right_speed),
            [force * model.wheel_radius for force in forces.longitudinal],
        )
        self._publish(self._joint_pub, joints, stamp_ns)
        encoder = self._simulator.wheel_odometry
        wheel = self._odometry(
            stamp_ns, (encoder.x, encoder.y, encoder.yaw), (encoder.linear, 0.0, encoder.angular)
        )
        self._publish(self._wheel_odom_pub, wheel, stamp_ns)

    def _publish_diagnostics(self, stamp_ns: int, seen: Observables) -> None:
        """/diagnostics, once per DIAGNOSTICS_PERIOD of simulated time."""
        now = stamp_ns / _NS_PER_S
        watchdog = tuple(
            side for side in SIDES if self._commands.expired(side, now, self._config.cmd_timeout)
        )
        totals = EventCounts(
            self._commands.refused,
            self._commands.clamped,
            self._late_ticks,
            self._simulator.truncated_ticks,
        )
        wall = time.monotonic()
        elapsed_wall = wall - self._diagnostics_wall
        factor = (
            (stamp_ns - self._diagnostics_sim_ns) / _NS_PER_S / elapsed_wall
            if elapsed_wall > 0
            else 0.0
        )
        self._diagnostics_wall, self._diagnostics_sim_ns = wall, stamp_ns
        health = assess(
            self._simulator,
            seen,
            watchdog_sides=watchdog,
            totals=totals,
            since_last_report=totals - self._reported,
            real_time_factor=factor,
        )
        self._reported = totals
        if health.level == "ERROR" and self._last_level != "ERROR":
            self._log.error(health.message)
        self._last_level = health.level
        status = DiagnosticStatus(
            level=_LEVELS[health.level],
            name=f"{self.get_name()}: simulation",
            message=health.message,
            hardware_id=self.get_fully_qualified_name(),
            values=[KeyValue(key=key, value=value) for key, value in health.values],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp = stamp(stamp_ns)
        self._publish(self._diagnostics_pub, serialize_message(array), stamp_ns)  # once a second


def _type_name(message_type: Any) -> str:
    """'nav_msgs/msg/Odometry' of a generated message class."""
    module = message_type.__module__.split(".")  # e.g. nav_msgs.msg._odometry
    return f"{module[0]}/msg/{message_type.__name__}"


def make_executor() -> Executor:
    """The EventsExecutor of rclpy, chosen by measurement for both modes.

    Fast mode polls the executor once per tick (spin_once with zero timeout, so commands
    and parameter requests are served between ticks): 145 us per poll for the
    SingleThreadedExecutor, which rebuilds its wait set each time, 63 us for the
    EventsExecutor.  Real-time mode, node CPU over 3 s: 12 % vs 8 % of a core at 100 Hz,
    90 % vs 50 % at 1 kHz.  The loop always spins with a timeout and never shuts rclpy down
    from a callback, which avoids the EventsExecutor's known hangs on Jazzy.
    """
    return EventsExecutor()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``skidsteer_sim_node``: spin until SIGINT/SIGTERM; 2 on bad parameters.

    The signals only set a flag, and the loop below ends after the callback in progress:
    rclpy's own handlers shut the context down under a running callback.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda _signum, _frame: stop.set())
    executor: Executor | None = None
    node = None
    try:
        node = SkidSteerSimNode()
        executor = make_executor()
        executor.add_node(node)
        # Everything allocated so far (rclpy, numpy, scipy, ...) is permanent: keep the cyclic
        # collector from walking it every few hundred ticks, which showed as p99 jitter.
        gc.collect()
        gc.freeze()
        timeout = 0.0 if node.fast_mode else SPIN_TIMEOUT
        while not stop.is_set() and not node.finished and rclpy.ok():
            executor.spin_once(timeout_sec=timeout)  # commands arrive between ticks
            if node.fast_mode:
                node.fast_tick()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ParameterError, ScenarioError, RecordingError) as error:
        rclpy.logging.get_logger(NODE_NAME).fatal(str(error))
        print(f"{NODE_NAME}: {error}", file=sys.stderr)
        return 2
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
