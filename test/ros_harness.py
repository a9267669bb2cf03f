"""In-process harness: the simulator node and a test node on one executor and one Context."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.task import Future
from std_msgs.msg import Float64

from skidsteer_sim.node import SkidSteerSimNode
from skidsteer_sim.testing import next_domain_id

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
class Harness:
    """A Context with a test node; simulators are added with :meth:`add_simulator`."""

    context: Context
    executor: SingleThreadedExecutor
    node: Node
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

    def command(self, left: float, right: float, namespace: str = "") -> None:
        """Publish one command per side."""
        publishers = getattr(self, "_command_publishers", {})
        for side, value in (("left", left), ("right", right)):
            topic = f"{namespace}/wheel_speed_cmd/{side}"
            if topic not in publishers:
                publishers[topic] = self.publisher(topic)
            publishers[topic].publish(Float64(data=float(value)))
        self._command_publishers = publishers

    def drive(self, left: float, right: float, namespace: str = "", rate: float = 20.0) -> None:
        """Publish the command at ``rate`` Hz from now on (as a controller would)."""
        self.command(left, right, namespace)
        self.node.create_timer(1.0 / rate, lambda: self.command(left, right, namespace))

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
    result = Harness(context=context, executor=executor, node=node)
    try:
        yield result
    finally:
        executor.shutdown()
        for simulator in result.simulators:
            simulator.destroy_node()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
