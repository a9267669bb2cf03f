"""The ROS 2 node: wiring only — declare, subscribe, publish, spin.

The behaviour lives in :mod:`skidsteer_sim.runtime` (simulator, commands and watchdog, tick
schedule, diagnostics) and the physics in :mod:`skidsteer_sim.model`; the topic names, types
and frames are the interface contract in README.md.
"""

from __future__ import annotations

import gc
import sys
import threading
import time
from typing import TYPE_CHECKING, Any

import rclpy
import yaml
from geometry_msgs.msg import Twist, TwistStamped
from rcl_interfaces.msg import SetParametersResult
from rclpy.exceptions import ParameterException
from rclpy.executors import Executor, ExternalShutdownException
from rclpy.experimental import EventsExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.serialization import serialize_message
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from skidsteer_sim.description import frame
from skidsteer_sim.errors import InputError, MissingDependencyError
from skidsteer_sim.model import State, wheel_speeds_for_twist
from skidsteer_sim.node_entry_point import stop_on_signals
from skidsteer_sim.parameter_spec import ParameterError
from skidsteer_sim.ros import clock_guard
from skidsteer_sim.ros.parameters import (
    PARAMETERS,
    Tables,
    declare_tables,
    ros_parameter_refusal,
    start_up_overrides,
    tables_with,
    to_ros_value,
)
from skidsteer_sim.ros.publishers import TickPublishers, tf_message_type, type_name
from skidsteer_sim.ros.stack import (
    CmdVelTypeWatch,
    DescriptionPublisher,
    DuplicateNameWatch,
    PoseInputs,
)
from skidsteer_sim.runtime import (
    NS_PER_S,
    SIDES,
    CommandHold,
    CommandOutcome,
    DiagnosticsReporter,
    EventCounts,
    FastPolls,
    NodeParameters,
    Simulator,
    TickSchedule,
    catch_up_limit,
    first_tick_time,
    initial_state,
    load_scenario,
    period_ns,
)
from skidsteer_sim.runtime.commands import clamp, finite_wheel_speeds_for_twist
from skidsteer_sim.runtime.ros_arguments import (
    check_params_files,
    unknown_parameter,
    unused_params_files,
)
from skidsteer_sim.runtime.velocity_limits import LimitedTwistCommand, TwistLimiter

if TYPE_CHECKING:
    from skidsteer_sim.bag import BagWriterProcess

NODE_NAME = "skidsteer_sim"
SPIN_TIMEOUT = 0.1  # s: how long a stop request may wait for the executor
CLOCK_WAIT_NOTICE = 1.0  # s of wall time without /clock before the node says it waits
EXIT_BAG_INCOMPLETE = 3  # exit code of a run whose bag writer failed (README: recording)
FAST_MODE_WRITER_WAIT = 10.0  # s a fast-mode tick waits for room in the bag writer's queue
# Batches queued behind the sender thread in fast mode.  Fast mode waits for the writer, so a
# long queue buys no throughput; it is what a SIGKILL of the node loses, so it stays short.
FAST_MODE_QUEUE_BATCHES = 4


class SkidSteerSimNode(Node):
    """Simulates a skid-steered UGV; see README.md for topics, parameters and frames."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NODE_NAME, **node_options)
        self._log = self.get_logger()  # type: ignore[no-untyped-call]
        for name in start_up_overrides(self):
            refusal = unknown_parameter(name, PARAMETERS)
            if refusal is not None:
                raise ParameterError(refusal)
        model_params, node_params = declare_tables(self)
        self._node_params = node_params
        self._simulator = Simulator.from_parameters(model_params, node_params)
        self._commands = CommandHold()
        self._twist = LimitedTwistCommand(TwistLimiter.from_parameters(node_params))
        self._scenario = (
            load_scenario(node_params.scenario_file, top_speed=node_params.max_wheel_speed)
            if node_params.scenario_file
            else None
        )
        rate = node_params.update_rate
        self._schedule = TickSchedule(
            period_ns(rate), catch_up_limit(rate), max_jump_ns=jump_ns(node_params)
        )
        self._diagnostics = DiagnosticsReporter()
        self._wall_start = time.monotonic()
        self._said_waiting = False
        self._recorded_command: tuple[float, float] | None = None
        self.finished = False  # the scenario ended and shutdown_after_scenario is set
        self._shutdown_at_ns: float = float("inf")  # elapsed simulated time to finish at
        if self._scenario is not None and node_params.shutdown_after_scenario:
            self._shutdown_at_ns = round(self._scenario.profile.duration * NS_PER_S)
        self._command_topics = [
            self.resolve_topic_name(f"wheel_speed_cmd/{side}") for side in SIDES
        ]
        self._cmd_vel_type = TwistStamped if node_params.cmd_vel_stamped else Twist
        self._cmd_vel_topic = self.resolve_topic_name("cmd_vel")
        if self._scenario is None:
            for side in SIDES:
                self.create_subscription(
                    Float64, f"wheel_speed_cmd/{side}", self._command_callback(side), 10
                )
            self.create_subscription(self._cmd_vel_type, "cmd_vel", self._cmd_vel_callback, 10)
            self._cmd_vel_watch = CmdVelTypeWatch(
                self, self._cmd_vel_topic, type_name(self._cmd_vel_type),
                f"cmd_vel_stamped: {str(node_params.cmd_vel_stamped).lower()}",
            )  # fmt: skip
        self._name_watch = DuplicateNameWatch(self)
        tf_type, tf_off = tf_message_type()
        if tf_off and (node_params.publish_tf or node_params.publish_wheel_tf):
            self._log.warn(tf_off)
        self._outputs = TickPublishers(self, node_params, self._simulator.model, tf_type=tf_type)
        self._description = DescriptionPublisher(self, tf_type)
        self._description.update(model_params, node_params)
        self._pose_inputs = PoseInputs(
            self, self._place_at, lambda: frame(self._node_params, self._node_params.odom_frame_id)
        )
        if self._pose_inputs.unavailable:
            self._log.info(self._pose_inputs.unavailable)
        self._recorder = self._open_bag() if node_params.bag_path else None
        self._said_failure = False
        if self._recorder is not None:
            self._outputs.start_recording(self._recorder)
        self._tick_timer = (
            None if node_params.fast_mode else self.create_timer(1.0 / rate, self._on_tick)
        )
        self.create_service(Trigger, "~/reset", self._reset)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

    @property
    def simulator(self) -> Simulator:
        """The simulator this node runs (for inspection in tests and tools)."""
        return self._simulator

    def fast_polls(self) -> FastPolls:
        """Fast mode's executor polls: every tick, or every 10 ms of wall time in a scenario."""
        return FastPolls(every_tick=self._scenario is None)

    @property
    def published(self) -> dict[str, int]:
        """Messages handed to DDS per topic (a topic nobody listens to is not published)."""
        return dict(self._outputs.published)

    @property
    def fast_mode(self) -> bool:
        """Whether the caller drives the ticks with :meth:`fast_tick` (no timer)."""
        return self._node_params.fast_mode

    def _tables(self) -> Tables:
        return self._simulator.parameters, self._node_params

    def _open_bag(self) -> BagWriterProcess:
        """The writer process of ``bag_path``: every publication, command and the parameters."""
        node_params = self._node_params
        try:
            from skidsteer_sim.bag import PARAMETERS_KEY, BagWriterProcess, bag_spec  # noqa: PLC0415 (rosbags only when recording)
        except ModuleNotFoundError as error:
            if error.name != "rosbags" and not str(error.name).startswith("rosbags."):
                raise
            raise MissingDependencyError(
                f"bag_path '{node_params.bag_path}': recording needs the Python package "
                "'rosbags', which is not installed; install it with: pip install rosbags "
                "(rosdep has no key for it)"
            ) from error
        topics = self._outputs.topic_types()
        topics.update(dict.fromkeys(self._command_topics, "std_msgs/msg/Float64"))
        topics.update(self._description.topic_types())
        topics[self._cmd_vel_topic] = (
            "geometry_msgs/msg/TwistStamped" if node_params.cmd_vel_stamped
            else "geometry_msgs/msg/Twist"
        )  # fmt: skip
        tables = dict(zip((type(table) for table in self._tables()), self._tables(), strict=True))
        parameters = {
            name: to_ros_value(getattr(tables[table], declared.field_name))
            for name, (table, declared) in PARAMETERS.items()
        }
        spec = bag_spec(
            node_params.bag_path,
            topics=topics,
            storage=node_params.bag_storage,
            flush_period=node_params.bag_flush_period,
            custom_data={PARAMETERS_KEY: yaml.safe_dump(parameters, sort_keys=False)},
            latched=tuple(self._description.topic_types()),
        )
        # Fast mode waits for a writer that falls behind: a run off the wall clock loses time
        # rather than messages.  Real time never waits (the ticks keep their schedule).
        if node_params.fast_mode:
            return BagWriterProcess(
                spec, queue_batches=FAST_MODE_QUEUE_BATCHES, full_queue_wait=FAST_MODE_WRITER_WAIT
            )
        return BagWriterProcess(spec)

    def _record_description(self) -> None:
        """robot_description (and /tf_static) into the bag with tick 0, and at each change."""
        if self._schedule.started:
            for topic, message in self._description.latched():
                self._record(topic, self._now_ns(), message)

    def _record(self, topic: str, stamp_ns: int, message: Any) -> None:
        if self._recorder is not None:
            self._recorder.write(topic, stamp_ns, serialize_message(message))

    def _reset(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """~/reset: initial pose at rest, commands forgotten, numerical fault cleared."""
        fault = self._simulator.fault
        self._simulator.reset(initial_state(self._node_params))
        self._commands.clear()
        self._twist.clear()
        response.success = True
        response.message = "reset to the initial pose at rest" + (
            f" (cleared: {fault})" if fault else ""
        )
        self._log.info(response.message)
        return response

    def _place_at(self, x: float, y: float, yaw: float) -> str:
        """Put the robot at rest at (x, y, yaw), commands forgotten (initialpose, ~/set_pose)."""
        self._simulator.reset(State(x=x, y=y, yaw=yaw))
        self._commands.clear()
        self._twist.clear()
        return f"placed at rest at x={x:.6g} m, y={y:.6g} m, yaw={yaw:.6g} rad"

    def real_time_factor(self) -> float:
        """Simulated time since tick 0 over the wall time it took."""
        wall = time.monotonic() - self._wall_start
        if not self._schedule.started or wall <= 0:
            return 0.0
        return self._schedule.elapsed_ns() / NS_PER_S / wall

    @property
    def bag_incomplete(self) -> bool:
        """Whether recording failed (the bag lacks its summary or messages)."""
        return self._recorder is not None and self._recorder.failure is not None

    def destroy_node(self) -> None:
        """Close the bag (summary and metadata written), then destroy the node."""
        if self._schedule.started:
            self._log.info(
                f"simulated {self._schedule.elapsed_ns() / NS_PER_S:.2f} s, real-time factor "
                f"{self.real_time_factor():.1f}"
            )
        if self._recorder is not None:
            info = self._recorder.close()
            if self._recorder.failure:
                self._log.error(
                    f"the bag {info.path} is incomplete: {self._recorder.failure}; recover what "
                    f"was written with: skidsteer_sim_recover_bag {info.path} "
                    f"{info.path}_recovered (exit code {EXIT_BAG_INCOMPLETE})"
                )
            else:
                self._log.info(f"bag closed: {info.path} ({sum(info.counts.values())} messages)")
            if self._recorder.dropped:
                self._log.warn(f"{self._recorder.dropped} bag entries were dropped")
        super().destroy_node()  # type: ignore[no-untyped-call]

    # -- parameters at run time -----------------------------------------------------------

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            tables_with(parameters, self._tables())
        except ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Valid changes take effect on the next tick; a new update_rate restarts the timer."""
        model_params, node_params = tables_with(parameters, self._tables())
        rate = node_params.update_rate
        rate_changed = rate != self._node_params.update_rate
        if rate_changed:
            now_ns = None if self.fast_mode else self.get_clock().now().nanoseconds
            self._schedule.change_period(period_ns(rate), catch_up_limit(rate), now_ns)
        self._schedule.max_jump_ns = jump_ns(node_params)
        self._node_params = node_params
        self._simulator.configure(model_params, node_params)
        self._outputs.configure(node_params, self._simulator.model)
        if self._description.update(model_params, node_params):
            self._record_description()
        self._twist.limiter.configure(node_params)
        if rate_changed and self._tick_timer is not None:
            self.destroy_timer(self._tick_timer)
            self._tick_timer = self.create_timer(1.0 / rate, self._on_tick)

    # -- commands -----------------------------------------------------------------------

    def _command_callback(self, side: str) -> Any:
        topic = self._command_topics[SIDES.index(side)]

        def receive(message: Float64) -> None:
            now_ns = self._now_ns()
            limit = self._node_params.max_wheel_speed
            outcome = self._commands.receive(side, message.data, now_ns / NS_PER_S, limit)
            self._twist.clear()  # the latest command source wins
            if outcome is CommandOutcome.REFUSED:
                self._log.warn(
                    f"wheel_speed_cmd/{side}: refused {message.data!r} rad/s (must be finite); "
                    "the last valid command stays",
                    throttle_duration_sec=1.0,
                )
            elif outcome is CommandOutcome.CLAMPED:
                self._log.warn(
                    f"wheel_speed_cmd/{side}: {message.data!r} rad/s clamped to "
                    f"max_wheel_speed = {limit:g} rad/s",
                    throttle_duration_sec=1.0,
                )
            self._record(topic, now_ns, message)

        return receive

    def _cmd_vel_callback(self, message: Twist | TwistStamped) -> None:
        """cmd_vel: no-slip inverse kinematics to both sides; the latest command wins."""
        twist = message.twist if isinstance(message, TwistStamped) else message
        simulator = self._simulator
        now_ns = self._now_ns()
        limit = self._node_params.max_wheel_speed
        speeds = finite_wheel_speeds_for_twist(
            twist.linear.x,
            twist.angular.z,
            wheel_radius=simulator.parameters.wheel_radius,
            track=simulator.odometry_track,  # the same effective track as the encoders
            beyond=2.0 * limit,
        )
        outcome = self._commands.receive_pair(speeds, now_ns / NS_PER_S, limit)
        if outcome is not CommandOutcome.ACCEPTED:
            what = ("refused as a whole (the last command stays)"
                    if outcome is CommandOutcome.REFUSED
                    else f"both sides scaled to max_wheel_speed = {limit:g} rad/s")  # fmt: skip
            self._log.warn(
                f"cmd_vel: ({twist.linear.x!r} m/s, {twist.angular.z!r} rad/s) gives "
                f"({speeds[0]!r}, {speeds[1]!r}) rad/s: {what}",
                throttle_duration_sec=1.0,
            )
        self._record(self._cmd_vel_topic, now_ns, message)  # every command received
        if outcome is not CommandOutcome.REFUSED and not self._twist.limiter.unlimited:
            self._twist.receive(twist.linear.x, twist.angular.z, now_ns / NS_PER_S)

    # -- ticks --------------------------------------------------------------------------

    def _now_ns(self) -> int:
        """Simulated time now; before tick 0, what tick 0 will be."""
        if self._schedule.started:
            return self._schedule.tick_time_ns()
        return 0 if self.fast_mode else self.get_clock().now().nanoseconds

    def _start(self, anchor_ns: int) -> None:
        """Tick 0 at ``anchor_ns``: publish the initial state."""
        self._schedule.start(anchor_ns)
        self._wall_start = time.monotonic()
        self._diagnostics.start(anchor_ns, self._wall_start)
        self._record_description()
        self._publish_tick()

    def _on_tick(self) -> None:
        """Real-time mode: run every tick due on the node's clock, publish each, skip none."""
        if not self.context.ok():  # shutting down (SIGINT/SIGTERM): publishing would fail
            return
        now_ns = self.get_clock().now().nanoseconds
        if not self._schedule.started:
            until_next = self._tick_timer.time_until_next_call() if self._tick_timer else None
            self._start(first_tick_time(now_ns, until_next, self._schedule.period_ns))
            return
        due = self._schedule.due(now_ns)
        jump = self._schedule.take_jump()
        if jump:
            self._clock_jumped(jump)
        for _ in range(due):
            self._advance()

    def _clock_jumped(self, jump_ns: int) -> None:
        """The clock jumped: commands keep their age, diagnostics their period; say so."""
        self._commands.shift(jump_ns / NS_PER_S)
        self._twist.shift(jump_ns / NS_PER_S)
        self._diagnostics.shift(jump_ns)
        self._log.warn(
            f"the clock jumped by {jump_ns / NS_PER_S:+.3f} s: ticks follow the new time "
            f"(no catch-up beyond max_clock_jump = {self._node_params.max_clock_jump:g} s)",
            throttle_duration_sec=1.0,
        )

    def say_if_waiting_for_clock(self) -> None:
        """Once, a second after start: use_sim_time is on and no /clock has come."""
        if self._said_waiting or self._schedule.started:
            return
        if time.monotonic() - self._wall_start < CLOCK_WAIT_NOTICE:
            return
        self._said_waiting = True
        if self.get_parameter("use_sim_time").value:
            self._log.warn(
                "use_sim_time is true and no /clock message has arrived: waiting for /clock "
                "before the first tick (publish it, e.g. from a bag player, or set "
                "use_sim_time:=false)"
            )

    def fast_tick(self) -> None:
        """Fast mode: one tick now (the caller spins the executor in between)."""
        if not self._schedule.started:
            self._start(0)
        else:
            self._advance()

    def _advance(self) -> None:
        if self.finished:
            return
        tick_start_ns = self._schedule.tick_time_ns()
        commands = self._command_at(tick_start_ns)
        self._simulator.tick(commands, self._schedule.period_ns / NS_PER_S)
        self._schedule.advance()
        self._publish_tick()
        if self._schedule.elapsed_ns() >= self._shutdown_at_ns:
            self.finished = True

    def _command_at(self, tick_start_ns: int) -> tuple[float, float]:
        """Wheel speeds over the tick: the scenario's, or the held commands (watchdog)."""
        if self._scenario is None and self._twist.active:
            return self._limited_cmd_vel(tick_start_ns)
        if self._scenario is None:
            return self._commands.wheel_speeds(
                tick_start_ns / NS_PER_S, self._node_params.cmd_timeout
            )
        elapsed = self._schedule.elapsed_ns() / NS_PER_S
        speeds = self._scenario.profile.wheel_speeds_at(elapsed)
        limit = self._node_params.max_wheel_speed
        left, right = (clamp(omega, limit) for omega in speeds)
        if speeds != self._recorded_command:  # a new segment: recorded, and checked once
            self._recorded_command = speeds
            for topic, value in zip(self._command_topics, speeds, strict=True):
                self._record(topic, tick_start_ns, Float64(data=value))
            if (left, right) != speeds:
                self._commands.clamped += 1
                self._log.warn(
                    f"scenario_file: segment at {elapsed:.3f} s commands {speeds} rad/s, "
                    f"clamped to max_wheel_speed = {limit:g} rad/s"
                )
        return left, right

    def _limited_cmd_vel(self, tick_start_ns: int) -> tuple[float, float]:
        """cmd_vel through the velocity, acceleration and jerk limits, as wheel speeds."""
        node_params, simulator = self._node_params, self._simulator
        linear, angular = self._twist.step(
            tick_start_ns / NS_PER_S, self._schedule.period_ns / NS_PER_S, node_params.cmd_timeout
        )
        left, right = wheel_speeds_for_twist(
            linear, angular, wheel_radius=simulator.parameters.wheel_radius,
            track=simulator.odometry_track,
        )  # fmt: skip
        limit = node_params.max_wheel_speed
        return clamp(left, limit), clamp(right, limit)

    def _publish_tick(self) -> None:
        stamp_ns = self._schedule.tick_time_ns()
        if self._recorder is not None and self._recorder.failure and not self._said_failure:
            self._said_failure = True
            self._log.error(f"recording stopped, the simulation goes on: {self._recorder.failure}")
        self._outputs.publish_tick(stamp_ns, self._simulator)
        if not self._diagnostics.due(stamp_ns):
            return
        commands, recorder = self._commands, self._recorder
        health = self._diagnostics.report(
            stamp_ns,
            time.monotonic(),
            simulator=self._simulator,
            observables=self._simulator.observe(),
            watchdog_sides=commands.expired_sides(
                stamp_ns / NS_PER_S, self._node_params.cmd_timeout
            ),
            totals=EventCounts(
                commands.refused,
                commands.clamped,
                self._schedule.late_callbacks,
                self._simulator.over_budget_ticks,
                self._schedule.clock_jumps,
                recorder.dropped if recorder is not None else 0,
            ),
            recording_failure=recorder.failure if recorder is not None else None,
        )
        if self._diagnostics.escalated:
            self._log.error(health.message)
        self._outputs.publish_diagnostics(stamp_ns, health)


def jump_ns(node_params: NodeParameters) -> int:
    """max_clock_jump in integer nanoseconds."""
    return round(node_params.max_clock_jump * NS_PER_S)


def make_executor() -> Executor:
    """The EventsExecutor of rclpy, chosen by measurement for both modes (see bench/).

    Fast mode polls the executor once per tick (spin_once with zero timeout, so commands
    and parameter requests are served between ticks); the SingleThreadedExecutor rebuilds
    its wait set on each poll, the EventsExecutor does not, and in real-time mode it also
    costs less CPU.  The loop always spins with a timeout and never shuts rclpy down from a
    callback, which avoids the EventsExecutor's known hangs on Jazzy.
    """
    return EventsExecutor()


def _spin(node: SkidSteerSimNode, executor: Executor, stop: threading.Event) -> None:
    """Serve callbacks (and, in fast mode, run the ticks) until a stop or the scenario's end."""
    # Everything allocated so far (rclpy, numpy, scipy, ...) is permanent: keep the cyclic
    # collector from walking it every few hundred ticks, which showed as tick jitter.
    gc.collect()
    gc.freeze()
    if not node.fast_mode:
        while not stop.is_set() and not node.finished and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT)  # the timer runs the ticks
            node.say_if_waiting_for_clock()
        return
    polls = node.fast_polls()
    while not stop.is_set() and not node.finished and rclpy.ok():
        if polls.due(time.monotonic()):
            executor.spin_once(timeout_sec=0.0)  # commands and requests arrive between ticks
        node.fast_tick()


def _refuse(error: object) -> int:
    """Bad input: one line on stderr, exit code 2 (no log line: it would say it twice)."""
    print(f"{NODE_NAME}: {error}", file=sys.stderr)
    return 2


def main(args: list[str] | None = None, *, stop: threading.Event | None = None) -> int:
    """Entry point of ``skidsteer_sim_node``: spin until SIGINT/SIGTERM/SIGHUP; 2 on bad input.

    ``stop``: the event the entry point's early signal handlers set (a signal during the
    imports ends the run without a traceback); without one, handlers are installed here.
    """
    stop = stop if stop is not None else stop_on_signals()
    arguments = sys.argv if args is None else args
    try:
        files = check_params_files(arguments)
    except InputError as error:
        return _refuse(error)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except rclpy_implementation.RCLError as error:  # what rcl refuses beyond the checks above
        return _refuse(str(error).split(", at ")[0])
    executor: Executor | None = None
    node = None
    clock_guard.install(NODE_NAME)
    try:
        if stop.is_set():
            return 0
        node = SkidSteerSimNode()
        for warning in unused_params_files(files, node.get_fully_qualified_name()):
            node.get_logger().warn(warning)  # type: ignore[no-untyped-call]
        executor = make_executor()
        executor.add_node(node)
        _spin(node, executor, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except InputError as error:  # a bad parameter, scenario file or bag path
        return _refuse(error)
    except ParameterException as error:  # ROS's own parameters at start: use_sim_time:=abc
        return _refuse(ros_parameter_refusal(error))
    finally:
        if executor is not None:
            executor.shutdown()
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return EXIT_BAG_INCOMPLETE if node is not None and node.bag_incomplete else 0


if __name__ == "__main__":
    sys.exit(main())
