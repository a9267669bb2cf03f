"""The node's per-tick output: the contract topics, published to whoever listens, recorded whole."""

from __future__ import annotations

import importlib
from functools import partial
from typing import Any, Protocol

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.event_handler import PublisherEventCallbacks
from rclpy.node import Node
from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from skidsteer_sim.description import frame, wheel_link_names
from skidsteer_sim.messages import cdr
from skidsteer_sim.messages.tick import (
    TICK_TOPIC_TABLE,
    TICK_TOPICS,
    TickEncoder,
    TickFrames,
    TickMotion,
    TickSample,
    covariance,
)
from skidsteer_sim.model import ModelParameters, VehicleModel, motion_outputs
from skidsteer_sim.model.vehicle import wheel_positions
from skidsteer_sim.runtime import NS_PER_S, Health, NodeParameters, Simulator
from skidsteer_sim.runtime.simulator import imu_densities


def message_class(message_type: str) -> Any:
    """The generated class of 'nav_msgs/msg/Odometry' (the inverse of :func:`type_name`)."""
    package, _kind, name = message_type.split("/")
    return getattr(importlib.import_module(f"{package}.msg"), name)


# The per-tick topics' classes, from the one table (/tf: tf_message_type, it may be missing).
TICK_TYPES = {topic.name: message_class(topic.message_type) for topic in TICK_TOPIC_TABLE
              if topic.name != "/tf"}  # fmt: skip


def tf_message_type() -> tuple[Any, str]:
    """tf2_msgs' TFMessage class, or None and why /tf is off."""
    try:
        from tf2_msgs.msg import TFMessage  # noqa: PLC0415 (optional: not among the PyPI wheels)
    except ImportError as error:
        return None, (
            f"/tf is off: tf2_msgs is not importable ({error}); source a ROS 2 install, or "
            "build it into this environment with skidsteer_sim_build_interfaces"
        )
    return TFMessage, ""


class TickRecorder(Protocol):
    """Where the run is recorded (the bag writer process)."""

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """One serialised message of ``topic``."""

    def write_tick(self, sample: TickSample) -> None:
        """Every per-tick message of one tick (the recorder encodes them)."""

    def configure_ticks(
        self, frames: TickFrames, topics: dict[str, str], clock: str, model: ModelParameters
    ) -> None:
        """Frames, absolute per-tick topic names, /clock's name ('' for none), and the model."""


def type_name(message_type: Any) -> str:
    """'nav_msgs/msg/Odometry' of a generated message class."""
    module = message_type.__module__.split(".")  # e.g. nav_msgs.msg._odometry
    return f"{module[0]}/msg/{message_type.__name__}"


# The variance published for a quantity the simulation knows exactly (a noise-free axis; roll
# and pitch; the yaw before any gyro noise): small but positive, since REP-145 reads an
# all-zero covariance as "unknown", and -1 as "not estimated".
EXACT_VARIANCE = 1e-9


def imu_covariances(node_params: NodeParameters) -> tuple[float, ...]:
    """Orientation, angular velocity and linear acceleration covariances (REP-145).

    Orientation is estimated (the yaw integrated from the gyro, roll = pitch = 0), so its
    diagonal is positive; the yaw drifts with the gyro's noise from a start that is exact,
    so it gets :data:`EXACT_VARIANCE` like roll and pitch.  The rates and accelerations
    have each sample's white-noise variance, density^2 * update_rate, on the diagonal, at
    least :data:`EXACT_VARIANCE`.
    """
    gyro, accelerometer = imu_densities(node_params)
    blocks: list[float] = [EXACT_VARIANCE, 0.0, 0.0, 0.0, EXACT_VARIANCE, 0.0, 0.0, 0.0,
                           EXACT_VARIANCE]  # fmt: skip
    for densities in (gyro, accelerometer):
        block = [0.0] * 9
        for axis, variance in enumerate(densities.variances(node_params.tick_period)):
            block[4 * axis] = max(variance, EXACT_VARIANCE)
        blocks += block
    return tuple(blocks)


def tick_frames(node_params: NodeParameters, model_params: ModelParameters) -> TickFrames:
    """The fixed parts of the per-tick messages from the parameters (frames prefixed)."""
    wheels: tuple[tuple[str, float, float], ...] = ()
    if node_params.publish_wheel_tf:
        wheels = tuple(
            (frame(node_params, link), x, y)
            for link, (x, y) in zip(
                wheel_link_names(node_params), wheel_positions(model_params), strict=True
            )
        )
    imu_frame = node_params.imu_frame_id or node_params.base_frame_id
    return TickFrames(
        odom_frame_id=frame(node_params, node_params.odom_frame_id),
        base_frame_id=frame(node_params, node_params.base_frame_id),
        joint_names=node_params.wheel_joint_names,
        pose_covariance=covariance(node_params.pose_covariance_diagonal),
        twist_covariance=covariance(node_params.twist_covariance_diagonal),
        odom_tf=node_params.publish_tf,
        wheel_frames=wheels,
        imu_frame_id=frame(node_params, imu_frame),
        imu_covariances=imu_covariances(node_params),
    )


def tick_topics(node_params: NodeParameters, tf_type: Any) -> tuple[str, ...]:
    """The per-tick topics this configuration publishes, in :data:`TICK_TOPICS` order."""
    wanted_tf = node_params.publish_tf or node_params.publish_wheel_tf
    skipped = {"/tf"} if tf_type is None or not wanted_tf else set()
    if not node_params.publish_imu:
        skipped.add("imu")
    return tuple(name for name in TICK_TOPICS if name not in skipped)


class TickPublishers:
    """Publishers of odom, slips, skid, ICRs, joint_states, odom/wheel, /diagnostics (/clock).

    Each tick becomes one :class:`TickSample`.  A per-tick topic is encoded and published only
    while it has a subscriber (checked every tick in real time, every 10 in fast mode);
    /clock (fast mode) and /diagnostics always are.  With a ``recorder`` the sample goes to
    it whole, and it encodes every topic with the same :class:`TickEncoder` (deriving the
    slips, skid, ICRs and efforts from the sample's motion with the same model), so the bag
    holds every message, byte for byte what would have been published.  Frames, covariances
    and joint names come from the node's parameters (:meth:`configure` on a change).
    """

    def __init__(
        self, node: Node, node_params: NodeParameters, model: VehicleModel,
        *, tf_type: Any = None,
    ) -> None:  # fmt: skip
        self.recorder: TickRecorder | None = None
        self._node = node
        types = {**TICK_TYPES, "/tf": tf_type}
        # Fast mode checks for subscribers every 10 ticks: under a millisecond of wall time,
        # far below DDS discovery; in real time every tick.
        self._recount_every = 10 if node_params.fast_mode else 1
        self._until_recount = 0
        self._listened: list[tuple[str, Any]] = []
        self._ticks = [
            (name, self._create(types[name], name)) for name in tick_topics(node_params, tf_type)
        ]
        self._diagnostics = self._create(DiagnosticArray, "/diagnostics")
        self._clock = self._create(Clock, "/clock") if node_params.fast_mode else None
        publishers = [*(publisher for _name, publisher in self._ticks), self._diagnostics]
        if self._clock is not None:
            publishers.append(self._clock)
        self._names = {publisher: publisher.topic_name for publisher in publishers}
        self.published = dict.fromkeys(self._names.values(), 0)  # messages handed to DDS
        self.configure(node_params, model)

    def _create(self, message_type: Any, topic: str) -> Any:
        """A publisher without rclpy's default QoS-event handlers.

        Each handler would join every wait set, and in fast mode the executor builds one
        per tick.
        """
        return self._node.create_publisher(
            message_type, topic, 10,
            event_callbacks=PublisherEventCallbacks(use_default_callbacks=False),
        )  # fmt: skip

    def configure(self, node_params: NodeParameters, model: VehicleModel) -> None:
        """Encoders for the frames, joint names and covariances (at start, on a change).

        ``model`` is the simulator's: the derived topics come from the model that runs.
        """
        self._frames = tick_frames(node_params, model.parameters)
        self._model_params = model.parameters
        outputs_of = partial(motion_outputs, model)
        self._encoders = TickEncoder(self._frames, outputs_of).encoders()
        if self.recorder is not None:
            self.start_recording(self.recorder)

    def start_recording(self, recorder: TickRecorder) -> None:
        """Record every tick to ``recorder`` from now on."""
        self.recorder = recorder
        topics = {name: self._names[publisher] for name, publisher in self._ticks}
        clock = self._names[self._clock] if self._clock is not None else ""
        recorder.configure_ticks(self._frames, topics, clock, self._model_params)

    def topic_types(self) -> dict[str, str]:
        """Absolute topic name -> message type of every publication (for the bag)."""
        return {name: type_name(publisher.msg_type) for publisher, name in self._names.items()}

    def _subscribed(self) -> list[tuple[str, Any]]:
        """The per-tick topics that have a subscriber (recounted every few ticks)."""
        self._until_recount -= 1
        if self._until_recount <= 0:
            self._until_recount = self._recount_every
            self._listened = [(name, publisher) for name, publisher in self._ticks
                              if publisher.get_subscription_count() > 0]  # fmt: skip
        return self._listened

    def _publish(self, publisher: Any, data: bytes) -> None:
        publisher.publish(data)
        self.published[self._names[publisher]] += 1

    def publish_tick(self, stamp_ns: int, simulator: Simulator) -> None:
        """The tick at simulated time ``stamp_ns``: to the subscribers, and to the bag."""
        if self._clock is not None:
            self._publish(self._clock, cdr.clock(*divmod(stamp_ns, NS_PER_S)))
        listened = self._subscribed()
        recorder = self.recorder
        if not listened and recorder is None:
            return
        state, odometry = simulator.state, simulator.wheel_odometry
        wheels, imu = simulator.measured_wheels(), simulator.imu_reading
        sample = TickSample(
            stamp_ns=stamp_ns,
            pose=(state.x, state.y, state.yaw),
            twist=simulator.reported_twist,
            motion=TickMotion(state.vx, state.vy, state.yaw_rate, *simulator.wheel_speeds()),
            wheel_angles=wheels.angles,
            wheel_speeds=wheels.speeds,
            wheel_odometry=(
                odometry.x,
                odometry.y,
                odometry.yaw,
                odometry.linear,
                odometry.angular,
            ),
            imu=(imu.yaw, *imu.angular_velocity, *imu.linear_acceleration),
        )
        encoders = self._encoders
        for name, publisher in listened:
            self._publish(publisher, encoders[name](sample))
        if recorder is not None:
            recorder.write_tick(sample)

    def publish_diagnostics(self, stamp_ns: int, health: Health) -> None:
        """/diagnostics: one status named after the node (always published and recorded)."""
        status = DiagnosticStatus(
            level=bytes([health.level.value]),
            name=f"{self._node.get_name()}: simulation",
            message=health.message,
            hardware_id=self._node.get_fully_qualified_name(),
            values=[KeyValue(key=key, value=value) for key, value in health.values],
        )
        array = DiagnosticArray(status=[status])
        array.header.stamp.sec, array.header.stamp.nanosec = divmod(stamp_ns, NS_PER_S)
        data = serialize_message(array)
        self._publish(self._diagnostics, data)
        if self.recorder is not None:
            self.recorder.write(self._names[self._diagnostics], stamp_ns, data)
