"""``make demo``: the paper's left turn (60/120 rpm) through the real node, as a user drives it.

Starts ``skidsteer_sim_node`` as a process, publishes the wheel commands from a second node at
20 Hz for ``--duration`` seconds, records odom, slips and skid from the topics, and prints them
beside the dynamics core's steady state and the paper's values.  Writes the recorded series
(CSV) and a trajectory figure under ``--output``.
"""

from __future__ import annotations

import argparse
import csv
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from skidsteer_sim.simulation import rpm
from skidsteer_sim.steady_state import solve_steady_state
from skidsteer_sim.testing import SimulatorProcess, next_domain_id

PAPER = {"slip_left": -0.107, "slip_right": 0.107, "skid": 0.152}


@dataclass
class Recording:
    """Topic samples: (stamp s, value...) rows per topic."""

    odom: list[tuple[float, float, float, float, float, float]] = field(default_factory=list)
    slip_left: list[tuple[float, float]] = field(default_factory=list)
    slip_right: list[tuple[float, float]] = field(default_factory=list)
    skid: list[tuple[float, float]] = field(default_factory=list)


def record_run(
    context: Any, simulator: SimulatorProcess, left: float, right: float, duration: float
) -> Recording:
    """Drive the simulator and record its topics for ``duration`` s of simulated time."""
    import math

    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from rclpy.task import Future
    from std_msgs.msg import Float64

    node = Node("skidsteer_sim_demo", context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    recording = Recording()
    done: Future = Future()
    clock: dict[str, float] = {}

    def on_odom(message: Odometry) -> None:
        now = message.header.stamp.sec + 1e-9 * message.header.stamp.nanosec
        start = clock.setdefault("start", now)
        clock["now"] = now - start
        pose, twist = message.pose.pose, message.twist.twist
        yaw = 2.0 * math.atan2(pose.orientation.z, pose.orientation.w)
        recording.odom.append(
            (now - start, pose.position.x, pose.position.y, yaw, twist.linear.x, twist.angular.z)
        )
        if now - start >= duration and not done.done():
            done.set_result(True)

    def series(rows: list[tuple[float, float]]) -> Any:
        return lambda message: rows.append((clock.get("now", 0.0), message.data))

    node.create_subscription(Odometry, simulator.topic("odom"), on_odom, 100)
    node.create_subscription(
        Float64, simulator.topic("slip/left"), series(recording.slip_left), 100
    )
    node.create_subscription(
        Float64, simulator.topic("slip/right"), series(recording.slip_right), 100
    )
    node.create_subscription(Float64, simulator.topic("skid"), series(recording.skid), 100)
    publishers = [
        node.create_publisher(Float64, simulator.topic(f"wheel_speed_cmd/{side}"), 10)
        for side in ("left", "right")
    ]

    def command() -> None:
        for publisher, value in zip(publishers, (left, right), strict=True):
            publisher.publish(Float64(data=value))

    command()
    node.create_timer(0.05, command)
    try:
        executor.spin_until_future_complete(done, timeout_sec=duration + 30.0)
    finally:
        executor.shutdown()
        node.destroy_node()
    if not done.done():
        raise RuntimeError(f"the simulator stopped publishing:\n{simulator.output()}")
    return recording


def write_outputs(recording: Recording, output: Path) -> list[Path]:
    """CSV of odom and a trajectory figure (if matplotlib is installed)."""
    output.mkdir(parents=True, exist_ok=True)
    table = output / "odom.csv"
    with table.open("w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["t", "x", "y", "yaw", "vx", "yaw_rate"])
        writer.writerows(recording.odom)
    written = [table]
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        return written
    figure, axes = plt.subplots(1, 2, figsize=(10, 4))
    axes[0].plot([row[1] for row in recording.odom], [row[2] for row in recording.odom])
    axes[0].set(title="odom: trajectory", xlabel="X [m]", ylabel="Y [m]")
    axes[0].set_aspect("equal", adjustable="datalim")
    axes[1].plot(*zip(*recording.slip_left, strict=True), label="slip/left")
    axes[1].plot(*zip(*recording.slip_right, strict=True), label="slip/right")
    axes[1].set(title="slip topics", xlabel="t [s]")
    axes[1].legend()
    for axis in axes:
        axis.grid(True, alpha=0.3)
    figure.tight_layout()
    path = output / "trajectory.png"
    figure.savefig(path, dpi=90)
    plt.close(figure)
    return [*written, path]


def main(argv: list[str] | None = None) -> int:
    """Run the demo; print the table and where the outputs are."""
    import rclpy
    from rclpy.context import Context

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated seconds")
    parser.add_argument("--output", type=Path, default=Path("out/demo"))
    arguments = parser.parse_args(argv)
    domain_id = int(os.environ.get("ROS_DOMAIN_ID", next_domain_id()))
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    left, right = rpm(60), rpm(120)
    simulator = SimulatorProcess(domain_id=domain_id).start()
    try:
        simulator.wait_for_odom(context)
        print(f"skidsteer_sim_node running (ROS_DOMAIN_ID={domain_id}); 60/120 rpm for "
              f"{arguments.duration:g} s")  # fmt: skip
        recording = record_run(context, simulator, left, right, arguments.duration)
    finally:
        simulator.stop()
        rclpy.try_shutdown(context=context)
    steady = solve_steady_state(left, right)
    measured = {
        "slip_left": recording.slip_left[-1][1],
        "slip_right": recording.slip_right[-1][1],
        "skid": recording.skid[-1][1],
    }
    print(f"\n{'quantity':<12} {'topic':>10} {'steady state':>13} {'paper':>8}")
    for name, value in measured.items():
        print(f"{name:<12} {value:>10.4f} {getattr(steady, name):>13.4f} {PAPER[name]:>8.3f}")
    print(f"{'yaw_rate':<12} {recording.odom[-1][5]:>10.4f} {steady.yaw_rate:>13.4f} {'-':>8}")
    radius = recording.odom[-1][4] / recording.odom[-1][5]
    print(f"{'turn radius':<12} {radius:>10.4f} {steady.turn_radius:>13.4f} {'-':>8}")
    print("\nS differs from the paper's 0.152 m by design: see docs/paper_reproduction.md")
    for path in write_outputs(recording, arguments.output):
        print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
