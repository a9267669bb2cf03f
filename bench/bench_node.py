"""The node in real time: CPU, tick period error, command latency, start-up — with baselines.

Each figure is measured beside a baseline run in the same process, on the same machine:
- real-time mode at 100 Hz and 1 kHz: node CPU % of a core (from /proc) and the p50/p99 error
  of the odom period seen by a subscriber, beside a bare rclpy node whose timer publishes one
  Float64 at the same rate;
- command -> joint_states latency (the first message whose wheel velocity is the new command),
  beside a bare rclpy relay node (Float64 in, Float64 out);
- start-up time to the first odom, beside a bare rclpy node's first message.
"""

from __future__ import annotations

import itertools
import os
import statistics
import subprocess
import sys
import textwrap
import time
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial
from typing import Any

import rclpy
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from skidsteer_sim.testing.process import executable_path, next_domain_id, ros_environment

MEASURE_SECONDS = 5.0
TICKS_PER_SECOND = os.sysconf("SC_CLK_TCK")

BARE_TIMER = textwrap.dedent(
    """
    import sys, rclpy
    from std_msgs.msg import Float64
    rclpy.init()
    node = rclpy.create_node("bare_timer")
    publisher = node.create_publisher(Float64, "/odom_baseline", 10)
    message = Float64()
    node.create_timer(1.0 / float(sys.argv[1]), lambda: publisher.publish(message))
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    """
)
BARE_RELAY = textwrap.dedent(
    """
    import rclpy
    from std_msgs.msg import Float64
    rclpy.init()
    node = rclpy.create_node("bare_relay")
    publisher = node.create_publisher(Float64, "/relay_out", 10)
    node.create_subscription(Float64, "/relay_in", publisher.publish, 10)
    try:
        rclpy.spin(node)
    except KeyboardInterrupt:
        pass
    """
)


@dataclass(frozen=True)
class Row:
    """One line of the table: a figure, its baseline and the target."""

    name: str
    value: float
    unit: str
    baseline_name: str
    baseline: float
    target: str = ""


def cpu_seconds(pid: int) -> float:
    """Utime + stime of a process, s."""
    fields = open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()  # noqa: SIM115
    return (int(fields[11]) + int(fields[12])) / TICKS_PER_SECOND


class Probe:
    """A context and node of the benchmark's own on one domain."""

    def __init__(self, domain_id: int) -> None:
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = Node("bench_probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)

    def spin_for(self, seconds: float, until: Callable[[], bool] = lambda: False) -> None:
        """Spin for ``seconds``, or until ``until()`` holds."""
        end = time.monotonic() + seconds
        while time.monotonic() < end and not until():
            self.executor.spin_once(timeout_sec=0.01)

    def close(self) -> None:
        """Destroy the node and shut the context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _start(arguments: list[str], domain_id: int) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        arguments,
        env=ros_environment(domain_id),
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )


def _stop(process: subprocess.Popen[bytes]) -> None:
    process.send_signal(2)
    try:
        process.wait(timeout=10)
    except subprocess.TimeoutExpired:
        process.kill()


def periodic(
    arguments: list[str], topic: str, message_type: Any, rate: float
) -> tuple[float, float, float]:
    """(CPU % of a core, p50 and p99 |period error| ms) of a process publishing ``topic``."""
    domain_id = next_domain_id()
    probe = Probe(domain_id)
    arrivals: list[float] = []
    probe.node.create_subscription(
        message_type, topic, lambda _m: arrivals.append(time.monotonic()), 1000
    )
    process = _start(arguments, domain_id)
    try:
        probe.spin_for(20.0, until=lambda: len(arrivals) > rate)  # started and matched
        arrivals.clear()
        cpu_start, wall_start = cpu_seconds(process.pid), time.monotonic()
        probe.spin_for(MEASURE_SECONDS)
        cpu = (cpu_seconds(process.pid) - cpu_start) / (time.monotonic() - wall_start) * 100.0
    finally:
        _stop(process)
        probe.close()
    errors = sorted(abs(b - a - 1.0 / rate) * 1e3 for a, b in itertools.pairwise(arrivals))
    return cpu, errors[len(errors) // 2], errors[int(0.99 * (len(errors) - 1))]


def latency_node() -> float:
    """Median ms from a wheel command to the first joint_states carrying it (100 Hz node)."""
    domain_id = next_domain_id()
    probe = Probe(domain_id)
    publishers = [
        probe.node.create_publisher(Float64, f"/wheel_speed_cmd/{side}", 10)
        for side in ("left", "right")
    ]
    pending: dict[str, float] = {}
    samples: list[float] = []

    def on_joints(message: JointState) -> None:
        if "value" in pending and abs(message.velocity[0] - pending["value"]) < 1e-9:
            samples.append((time.monotonic() - pending.pop("sent")) * 1e3)
            pending.pop("value")

    probe.node.create_subscription(JointState, "/joint_states", on_joints, 100)
    process = _start([executable_path(), "--ros-args", "-p", "cmd_timeout:=0.0"], domain_id)
    try:
        probe.spin_for(20.0, until=lambda: probe.node.count_publishers("/joint_states") > 0)
        probe.spin_for(1.0)
        for index in range(40):
            value = 1.0 + index % 2
            pending.update(value=value, sent=time.monotonic())
            for publisher in publishers:
                publisher.publish(Float64(data=value))
            probe.spin_for(0.2, until=lambda: "value" not in pending)
    finally:
        _stop(process)
        probe.close()
    return statistics.median(samples)


def latency_relay() -> float:
    """Median ms through a bare rclpy relay node (the DDS and executor floor)."""
    domain_id = next_domain_id()
    probe = Probe(domain_id)
    publisher = probe.node.create_publisher(Float64, "/relay_in", 10)
    pending: dict[str, float] = {}
    samples: list[float] = []

    def on_out(message: Float64) -> None:
        if "sent" in pending and message.data == pending.get("value"):
            samples.append((time.monotonic() - pending.pop("sent")) * 1e3)

    probe.node.create_subscription(Float64, "/relay_out", on_out, 10)
    process = _start([sys.executable, "-c", BARE_RELAY], domain_id)
    try:
        probe.spin_for(20.0, until=lambda: probe.node.count_subscribers("/relay_in") > 0)
        probe.spin_for(1.0)
        for index in range(40):
            pending.update(value=float(index), sent=time.monotonic())
            publisher.publish(Float64(data=float(index)))
            probe.spin_for(0.2, until=lambda: "sent" not in pending)
    finally:
        _stop(process)
        probe.close()
    return statistics.median(samples)


def startup(arguments: list[str], topic: str, message_type: Any) -> float:
    """Median s from process start to the first message on ``topic`` (3 runs)."""
    times = []
    for _ in range(3):
        domain_id = next_domain_id()
        probe = Probe(domain_id)
        received: list[float] = []

        def arrived(_message: object, log: list[float] = received) -> None:
            log.append(time.monotonic())

        probe.node.create_subscription(message_type, topic, arrived, 10)
        started = time.monotonic()
        process = _start(arguments, domain_id)
        try:
            probe.spin_for(30.0, until=partial(bool, received))
            times.append(received[0] - started)
        finally:
            _stop(process)
            probe.close()
    return statistics.median(times)


def rows() -> list[Row]:
    """Every node figure with its baseline."""
    result = []
    for rate, target in ((100.0, "<= 10 %, p99 <= 1 ms"), (1000.0, "")):
        node = periodic(
            [executable_path(), "--ros-args", "-p", f"update_rate:={rate}"], "/odom", Odometry, rate
        )
        bare = periodic(
            [sys.executable, "-c", BARE_TIMER, str(rate)], "/odom_baseline", Float64, rate
        )
        label = f"{rate:g} Hz"
        result.append(
            Row(
                f"real time {label}: node CPU",
                node[0],
                "% core",
                "bare rclpy timer",
                bare[0],
                target.split(",")[0],
            )
        )
        result.append(
            Row(f"real time {label}: period error p50", node[1], "ms", "bare rclpy timer", bare[1])
        )
        result.append(
            Row(
                f"real time {label}: period error p99",
                node[2],
                "ms",
                "bare rclpy timer",
                bare[2],
                target.split(", ")[-1] if target else "",
            )
        )
    result.append(
        Row(
            "command -> joint_states latency",
            latency_node(),
            "ms",
            "bare rclpy relay",
            latency_relay(),
            "<= 11 ms (tick + 1 ms)",
        )
    )
    result.append(
        Row(
            "start-up to first odom",
            startup([executable_path()], "/odom", Odometry),
            "s",
            "bare rclpy node, first message",
            startup([sys.executable, "-c", BARE_TIMER, "100"], "/odom_baseline", Float64),
        )
    )
    return result


if __name__ == "__main__":
    for row in rows():
        print(row)
