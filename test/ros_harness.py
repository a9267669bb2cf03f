"""Test helpers on real rclpy: a probe node with its executor, futures, service calls.

:func:`probe` is a test node and executor on a given Context (for tests that talk to a
simulator process); :func:`harness` adds a fresh Context and in-process simulator nodes.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile
from rclpy.task import Future
from std_msgs.msg import Float64, String

from skidsteer_sim.ros import SkidSteerSimNode
from skidsteer_sim.testing.process import next_domain_id

SIM_TOPICS: dict[str, Any] = {
    "odom": Odometry,
    "slip/left": Float64,
    "slip/right": Float64,
    "skid": Float64,
    "icr/left": PointStamped,
    "icr/right": PointStamped,
    "icr/body": PointStamped,
}


def stamp_ns(message: Any) -> int:
    """header.stamp of a message in integer nanoseconds (exact)."""
    return int(message.header.stamp.sec) * 1_000_000_000 + int(message.header.stamp.nanosec)


def stamp_seconds(message: Any) -> float:
    """header.stamp of a message in seconds (for durations; precision ~0.2 us at epoch times)."""
    return stamp_ns(message) * 1e-9


@dataclass
class Probe:
    """A test node and the executor that spins it."""

    node: Node
    executor: SingleThreadedExecutor

    def wait(self, future: Future, timeout: float = 20.0, what: str = "the future") -> Any:
        """Spin until ``future`` is done (AssertionError naming ``what`` if it is not)."""
        self.executor.spin_until_future_complete(future, timeout_sec=timeout)
        assert future.done(), f"{what}: nothing within {timeout:g} s"
        return future.result()

    def first(
        self,
        message_type: Any,
        topic: str,
        accept: Callable[[Any], bool] = lambda _message: True,
        timeout: float = 20.0,
    ) -> Any:
        """The first message on ``topic`` that ``accept`` accepts."""
        found: Future = Future()

        def check(message: Any) -> None:
            if not found.done() and accept(message):
                found.set_result(message)

        subscription = self.node.create_subscription(message_type, topic, check, 100)
        try:
            return self.wait(found, timeout, f"a matching message on {topic}")
        finally:
            self.node.destroy_subscription(subscription)

    def spin_until(self, condition: Callable[[], bool], timeout: float = 30.0) -> bool:
        """Spin until ``condition()`` holds or ``timeout`` s pass; whether it holds."""
        deadline = time.monotonic() + timeout
        while not condition() and time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.05)
        return bool(condition())

    def call(self, service_type: Any, name: str, request: Any, timeout: float = 10.0) -> Any:
        """Call the service ``name`` once it is there; its response."""
        client = self.node.create_client(service_type, name)
        try:
            assert client.wait_for_service(timeout_sec=timeout), f"no service {name}"
            return self.wait(client.call_async(request), timeout, f"the response of {name}")
        finally:
            self.node.destroy_client(client)


@contextmanager
def probe(context: Context, name: str = "test_probe") -> Iterator[Probe]:
    """A test node ``name`` and its executor on ``context``; both destroyed after."""
    executor = SingleThreadedExecutor(context=context)
    node = Node(name, context=context)
    executor.add_node(node)
    try:
        yield Probe(node, executor)
    finally:
        executor.shutdown()
        node.destroy_node()


@dataclass
class Harness(Probe):
    """A Context with a test node; simulators are added with :meth:`add_simulator`."""

    context: Context = field(kw_only=True)
    namespace: str = ""
    received: dict[str, list[Any]] = field(default_factory=dict)
    simulators: list[SkidSteerSimNode] = field(default_factory=list)

    def add_simulator(self, **node_options: Any) -> SkidSteerSimNode:
        simulator = SkidSteerSimNode(context=self.context, **node_options)
        self.executor.add_node(simulator)
        self.simulators.append(simulator)
        return simulator

    def listen(self, namespace: str = "") -> None:
        """Record every contract topic under ``namespace`` (key: the absolute topic)."""
        for name, message_type in {**SIM_TOPICS, "/diagnostics": DiagnosticArray}.items():
            topic = name if name.startswith("/") else f"{namespace}/{name}"
            self.received[topic] = []
            self.node.create_subscription(message_type, topic, self.received[topic].append, 100)

    def publisher(self, topic: str) -> Any:
        return self.node.create_publisher(Float64, topic, 10)

    def collect(self, message_type: Any, topic: str, qos: Any = 100) -> list[Any]:
        """A list that a subscription to ``topic`` fills from now on."""
        messages: list[Any] = []
        self.node.create_subscription(message_type, topic, messages.append, qos)
        return messages

    def robot_description(self, folder: Path) -> Any:
        """The latched robot_description, as a late subscriber gets it, loaded by yourdfpy."""
        import yourdfpy  # noqa: PLC0415  (the tests that read URDFs only)

        latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
        descriptions = self.collect(String, "/robot_description", latched)
        assert self.spin_until(lambda: bool(descriptions)), "no robot_description"
        path = folder / "robot.urdf"
        path.write_text(descriptions[0].data)
        return yourdfpy.URDF.load(str(path), load_meshes=False)

    def command(self, left: float, right: float, namespace: str = "") -> None:
        """Publish one command per side."""
        publishers = getattr(self, "_command_publishers", {})
        for side, value in (("left", left), ("right", right)):
            topic = f"{namespace}/wheel_speed_cmd/{side}"
            if topic not in publishers:
                publishers[topic] = self.publisher(topic)
            publishers[topic].publish(Float64(data=float(value)))
        self._command_publishers = publishers

    def drive(self, left: float, right: float, namespace: str = "", rate: float = 20.0) -> Any:
        """Publish the command at ``rate`` Hz from now on (as a controller would); its timer."""
        self.command(left, right, namespace)
        return self.node.create_timer(1.0 / rate, lambda: self.command(left, right, namespace))

    def spin_until(self, condition: Callable[[], bool], timeout: float = 20.0) -> bool:
        """Spin the executor until ``condition()`` holds (checked after every callback)."""
        done: Future = Future()
        timer = self.node.create_timer(
            0.005, lambda: condition() and not done.done() and done.set_result(True)
        )
        try:
            self.executor.spin_until_future_complete(done, timeout_sec=timeout)
        finally:
            self.node.destroy_timer(timer)
        return bool(done.done())

    def wait_for_list(self, messages: list[Any], count: int, timeout: float = 20.0) -> bool:
        """Spin until ``messages`` (filled by a subscription) has ``count`` entries."""
        return self.spin_until(lambda: len(messages) >= count, timeout)

    def wait_for_messages(self, topic: str, count: int, timeout: float = 20.0) -> list[Any]:
        """At least ``count`` messages on ``topic`` (recorded by :meth:`listen`)."""
        messages = self.received[topic]
        assert self.spin_until(lambda: len(messages) >= count, timeout), (
            f"only {len(messages)} of {count} messages on {topic}"
        )
        return messages

    def wait_for_sim_time(self, seconds: float, topic: str = "/odom", timeout: float = 30.0) -> Any:
        """The first message on ``topic`` stamped ``seconds`` after the first one."""
        messages = self.received[topic]

        def reached() -> bool:
            return (
                len(messages) > 1
                and stamp_seconds(messages[-1]) - stamp_seconds(messages[0]) >= seconds
            )

        assert self.spin_until(reached, timeout), f"{topic} did not reach {seconds} s"
        return messages[-1]


@contextmanager
def harness(domain_id: int | None = None) -> Iterator[Harness]:
    """A fresh Context (own domain), executor and test node; everything destroyed after."""
    context = Context()
    rclpy.init(context=context, domain_id=next_domain_id() if domain_id is None else domain_id)
    executor = SingleThreadedExecutor(context=context)
    node = Node("test_driver", context=context)
    executor.add_node(node)
    result = Harness(node, executor, context=context)
    try:
        yield result
    finally:
        executor.shutdown()
        for simulator in result.simulators:
            simulator.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
