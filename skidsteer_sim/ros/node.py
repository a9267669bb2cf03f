"""The ROS 2 node: wiring only — declare, subscribe, publish, log.

The loop (ticks, commands, diagnostics, the end) is :class:`~skidsteer_sim.runtime.loop.
SimulationLoop`, the bag's life :class:`~skidsteer_sim.ros.recorder.RunRecorder`, the run
:mod:`skidsteer_sim.ros.main`; the topic names, types and frames are the interface contract
in README.md.
"""

from __future__ import annotations

import time
from typing import Any

from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from rclpy.parameter import Parameter
from std_msgs.msg import Float64
from std_srvs.srv import Trigger

from skidsteer_sim.description import frame
from skidsteer_sim.model import State
from skidsteer_sim.parameter_spec import ParameterError
from skidsteer_sim.ros.parameters import (
    PARAMETERS,
    Tables,
    declare_tables,
    start_up_overrides,
    tables_with,
)
from skidsteer_sim.ros.publishers import TickPublishers, tf_message_type
from skidsteer_sim.ros.recorder import RunRecorder
from skidsteer_sim.ros.stack import (
    ClockWaitNotice,
    CommandInputs,
    DescriptionPublisher,
    DuplicateNameWatch,
    PoseInputs,
)
from skidsteer_sim.runtime import (
    FastPolls,
    Simulator,
    first_tick_time,
    initial_state,
    load_scenario,
)
from skidsteer_sim.runtime.loop import SimulationLoop
from skidsteer_sim.runtime.ros_arguments import unknown_parameter

NODE_NAME = "skidsteer_sim"


class SkidSteerSimNode(Node):
    """Simulates a skid-steered UGV; see README.md for topics, parameters and frames."""

    def __init__(self, **node_options: Any) -> None:
        super().__init__(NODE_NAME, **node_options)
        self._log = self.get_logger()  # type: ignore[no-untyped-call]
        for name in start_up_overrides(self):
            if refusal := unknown_parameter(name, PARAMETERS):
                raise ParameterError(refusal)
        model_params, node_params = declare_tables(self)
        scenario = (load_scenario(node_params.scenario_file, top_speed=node_params.max_wheel_speed)
                    if node_params.scenario_file else None)  # fmt: skip
        self._loop = SimulationLoop.of(Simulator.from_parameters(model_params, node_params),
                                       node_params, scenario)  # fmt: skip
        self._clock_notice = ClockWaitNotice(self)
        self._recorder: RunRecorder | None = None  # opened once the topics are known
        self._inputs = CommandInputs(self, self._loop.arbiter, self._record, self._now_ns,
                                     stamped=node_params.cmd_vel_stamped)  # fmt: skip
        self._name_watch = DuplicateNameWatch(self)
        tf_type, tf_off = tf_message_type()
        if tf_off and (node_params.publish_tf or node_params.publish_wheel_tf):
            self._log.warn(tf_off)
        self._outputs = TickPublishers(self, node_params, self.simulator.model, tf_type=tf_type)
        self._description = DescriptionPublisher(self, tf_type)
        self._description.update(model_params, node_params)
        self._pose_inputs = PoseInputs(self, self._place_at, lambda: frame(
            self._loop.node_params, self._loop.node_params.odom_frame_id))  # fmt: skip
        if self._pose_inputs.unavailable:
            self._log.info(self._pose_inputs.unavailable)
        if node_params.bag_path:
            topics = {**self._outputs.topic_types(), **self._description.topic_types(),
                      **self._inputs.topic_types()}  # fmt: skip
            latched = tuple(self._description.topic_types())
            self._recorder = RunRecorder.open(self._tables(), topics, latched)
            self._outputs.start_recording(self._recorder.writer)
        rate = node_params.update_rate
        self._tick_timer = None if self.fast_mode else self.create_timer(1.0 / rate, self._on_tick)
        self.create_service(Trigger, "~/reset", self._reset)
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        if scenario is None:  # last: the commands a publisher sends from now on are recorded
            self._inputs.subscribe(self)

    @property
    def simulator(self) -> Simulator:
        """The simulator this node runs (for inspection in tests and tools)."""
        return self._loop.simulator

    def fast_polls(self) -> FastPolls:
        """Fast mode's executor polls: every tick, or every 10 ms of wall time in a scenario."""
        return FastPolls(every_tick=self._loop.arbiter.scenario is None)

    @property
    def published(self) -> dict[str, int]:
        """Messages handed to DDS per topic (a topic nobody listens to is not published)."""
        return dict(self._outputs.published)

    @property
    def fast_mode(self) -> bool:
        """Whether the caller drives the ticks with :meth:`fast_tick` (no timer)."""
        return self._loop.node_params.fast_mode

    @property
    def finished(self) -> bool:
        """The scenario ended and shutdown_after_scenario is set."""
        return self._loop.finished

    def real_time_factor(self) -> float:
        """Simulated time since tick 0 over the wall time it took."""
        return self._loop.real_time_factor(time.monotonic())

    @property
    def bag_incomplete(self) -> bool:
        """Whether recording failed (the bag lacks its summary or messages)."""
        return self._recorder is not None and self._recorder.incomplete

    def _tables(self) -> Tables:
        return self.simulator.parameters, self._loop.node_params

    def _record(self, topic: str, stamp_ns: int, message: Any) -> None:
        if self._recorder is not None:
            self._recorder.write(topic, stamp_ns, message)

    def _record_description(self) -> None:
        """robot_description (and /tf_static) into the bag with tick 0, and at each change."""
        if self._loop.started:
            for topic, message in self._description.latched():
                self._record(topic, self._now_ns(), message)

    def _reset(self, _request: Trigger.Request, response: Trigger.Response) -> Trigger.Response:
        """~/reset: initial pose at rest, commands forgotten, numerical fault cleared."""
        fault = self.simulator.fault
        self.simulator.reset(initial_state(self._loop.node_params))
        self._loop.arbiter.clear()
        response.success = True
        cleared = f" (cleared: {fault})" if fault else ""
        response.message = f"reset to the initial pose at rest{cleared}"
        self._log.info(response.message)
        return response

    def _place_at(self, x: float, y: float, yaw: float) -> str:
        """Put the robot at rest at (x, y, yaw), commands forgotten (initialpose, ~/set_pose)."""
        self.simulator.reset(State(x=x, y=y, yaw=yaw))
        self._loop.arbiter.clear()
        return f"placed at rest at x={x:.6g} m, y={y:.6g} m, yaw={yaw:.6g} rad"

    def destroy_node(self) -> None:
        """Close the bag (summary and metadata written), then destroy the node."""
        if summary := self._loop.summary(time.monotonic()):
            self._log.info(summary)
        for level, line in self._recorder.close() if self._recorder is not None else ():
            getattr(self._log, level)(line)
        super().destroy_node()  # type: ignore[no-untyped-call]

    def _validate_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        try:
            tables_with(parameters, self._tables())
        except ParameterError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters: list[Parameter]) -> None:
        """Valid changes take effect on the next tick; a new update_rate restarts the timer."""
        model_params, node_params = tables_with(parameters, self._tables())
        clock_ns = None if self.fast_mode else self.get_clock().now().nanoseconds
        rate_changed = self._loop.configure(node_params, clock_ns)
        self.simulator.configure(model_params, node_params)
        self._outputs.configure(node_params, self.simulator.model)
        if self._description.update(model_params, node_params):
            self._record_description()
        if rate_changed and self._tick_timer is not None:
            self.destroy_timer(self._tick_timer)
            self._tick_timer = self.create_timer(1.0 / node_params.update_rate, self._on_tick)

    def _now_ns(self) -> int:
        """Simulated time now; before tick 0, what tick 0 will be."""
        return self._loop.now_ns(0 if self.fast_mode else self.get_clock().now().nanoseconds)

    def _start(self, anchor_ns: int) -> None:
        """Tick 0 at ``anchor_ns``: publish the initial state."""
        self._loop.start(anchor_ns, time.monotonic())
        self._record_description()
        self._publish_tick()

    def _on_tick(self) -> None:
        """Real-time mode: run every tick due on the node's clock, publish each, skip none."""
        if not self.context.ok():  # shutting down (SIGINT/SIGTERM): publishing would fail
            return
        now_ns = self.get_clock().now().nanoseconds
        if not self._loop.started:
            until_next = self._tick_timer.time_until_next_call() if self._tick_timer else None
            self._start(first_tick_time(now_ns, until_next, self._loop.schedule.period_ns))
            return
        catch_up = self._loop.catch_up(now_ns)
        if catch_up.warning:
            self._log.warn(catch_up.warning, throttle_duration_sec=1.0)
        for _ in range(catch_up.ticks):
            self._advance()

    def say_if_waiting_for_clock(self) -> None:
        """Once, a second after start: use_sim_time is on and no /clock has come."""
        self._clock_notice.check(self._loop.started)

    def fast_tick(self) -> None:
        """Fast mode: one tick now (the caller spins the executor in between)."""
        if not self._loop.started:
            self._start(0)
        else:
            self._advance()

    def _advance(self) -> None:
        """One tick; a scenario segment that begins is recorded and its clamp said once."""
        if (command := self._loop.advance()) is None:
            return
        if command.new_segment is not None:
            if command.warning:
                self._log.warn(command.warning)
            for topic, value in zip(self._inputs.wheel_topics, command.new_segment, strict=True):
                self._record(topic, command.start_ns, Float64(data=value))
        self._publish_tick()

    def _publish_tick(self) -> None:
        if self._recorder is not None and (failure := self._recorder.new_failure()):
            self._log.error(failure)
        stamp_ns = self._loop.schedule.tick_time_ns()
        self._outputs.publish_tick(stamp_ns, self.simulator)
        recorder = self._recorder.health if self._recorder is not None else None
        if (health := self._loop.health(stamp_ns, time.monotonic(), recorder)) is None:
            return
        if self._loop.diagnostics.escalated:
            self._log.error(health.message)
        self._outputs.publish_diagnostics(stamp_ns, health)
