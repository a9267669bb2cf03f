"""Long runs (``make soak``; over a minute each, so outside the default ``make test``).

Both print their figures; the bounds asserted are stated in each test.
"""

from __future__ import annotations

import contextlib
import subprocess
import sys
import textwrap
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from nav_msgs.msg import Odometry
from rclpy.task import Future
from std_msgs.msg import Float64

from ros_harness import probe
from skidsteer_sim.testing.process import SimulatorProcess, executable_path, ros_environment

pytestmark = [pytest.mark.ros, pytest.mark.slow]
MEMORY_BOUND_MB = 50.0  # growth of resident memory allowed over a run
# The bag writer holds the MCAP summary's chunk index until it closes the bag: one chunk per
# bag_flush_period of simulated time, about 0.4 kB each (16-24 channels' offsets); what it
# may grow beyond that is a leak.
CHUNK_INDEX_KB = 0.6
WRITER_SLACK_MB = 15.0


def process_rss_mb(pid: int) -> float:
    """Resident set size of one process, MB (0 once it is gone)."""
    try:
        status = Path(f"/proc/{pid}/status").read_text()
    except OSError:
        return 0.0
    for line in status.splitlines():
        if line.startswith("VmRSS:"):
            return float(line.split()[1]) / 1024.0
    return 0.0


def rss_mb(pid: int) -> float:
    """Resident set size of a process and its children (the bag writer), MB."""
    return sum(process_rss_mb(process) for process in [pid, *_children(pid)])


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(child) for child in text.split()]


def test_one_hour_of_simulated_time_with_recording(tmp_path: Path, ros_domain_id: int) -> None:
    scenario = tmp_path / "hour.yaml"
    scenario.write_text("units: rpm\nsegments:\n  - {duration: 3600, left: 60, right: 120}\n")
    bag = tmp_path / "hour"
    command = [
        executable_path(), "--ros-args", "-p", f"scenario_file:={scenario}",
        "-p", "fast_mode:=true",
        "-p", "shutdown_after_scenario:=true", "-p", f"bag_path:={bag}",
    ]  # fmt: skip
    started = time.monotonic()
    process = subprocess.Popen(
        command,
        env=ros_environment(ros_domain_id),
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
    )
    samples: list[tuple[float, float, float]] = []  # wall s, node MB, writer MB
    while process.poll() is None:
        writers = _children(process.pid)
        writer = sum(process_rss_mb(child) for child in writers)
        samples.append((time.monotonic() - started, process_rss_mb(process.pid), writer))
        with contextlib.suppress(subprocess.TimeoutExpired):
            process.wait(timeout=2.0)  # sampling period, not a synchronisation
    output = process.stdout.read() if process.stdout else ""
    wall = time.monotonic() - started
    assert process.returncode == 0, output
    metadata = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {
        item["topic_metadata"]["name"]: item["message_count"]
        for item in metadata["topics_with_message_count"]
    }
    assert (
        counts["/odom"] == 360001 and counts["/clock"] == 360001 and counts["/diagnostics"] == 3601
    )
    settled = [(node, writer) for elapsed, node, writer in samples if elapsed > 10.0 and writer]
    node_growth = max(node for node, _ in settled) - settled[0][0]
    writer_growth = max(writer for _, writer in settled) - settled[0][1]
    size = sum(path.stat().st_size for path in bag.iterdir()) / 2**20
    index_mb = 3600 / 1.0 * CHUNK_INDEX_KB / 1024  # bag_flush_period 1 s
    print(f"\n1 h simulated in {wall:.0f} s (RTF {3600 / wall:.1f}); bag {size:.0f} MiB, "
          f"{metadata['message_count']} messages; RSS node {settled[0][0]:.0f} -> "
          f"{settled[0][0] + node_growth:.0f} MB, writer {settled[0][1]:.0f} -> "
          f"{settled[0][1] + writer_growth:.0f} MB (chunk index {index_mb:.1f} MB)")  # fmt: skip
    assert node_growth < MEMORY_BOUND_MB
    assert writer_growth < index_mb + WRITER_SLACK_MB


FLOODER = textwrap.dedent(
    """
    import sys, time
    import rclpy
    from std_msgs.msg import Float64
    rclpy.init()
    node = rclpy.create_node("flooder")
    publishers = [
        node.create_publisher(Float64, f"/wheel_speed_cmd/{s}", 10) for s in ("left", "right")
    ]
    low, high = Float64(data=5.0), Float64(data=10.0)
    period, start = 1e-4, time.monotonic()
    sent, deadline = 0, start + float(sys.argv[1])
    while time.monotonic() < deadline:
        for publisher in publishers:
            publisher.publish(low)
        sent += 1
        while time.monotonic() < start + sent * period:
            pass
    print("rate", sent / (time.monotonic() - start), flush=True)
    print("switch", time.monotonic(), flush=True)
    for _ in range(20000):
        for publisher in publishers:
            publisher.publish(high)
        time.sleep(1e-4)
    node.destroy_node()
    rclpy.shutdown()
    """
)


def test_command_flood_grows_no_queue_and_no_latency(ros_domain_id: int, ros_context: Any) -> None:
    simulator = SimulatorProcess(domain_id=ros_domain_id).start()
    try:
        simulator.wait_for_odom(ros_context)
        assert simulator.process is not None
        before = rss_mb(simulator.process.pid)
        responded: Future = Future()
        armed = []

        def on_odom(message: Odometry) -> None:
            # Armed once the robot cruises steadily at the flood's 5 rad/s (0.4 m/s).
            if abs(message.twist.twist.linear.x - 0.4) < 1e-4:
                armed.append(True)

        def on_slip(message: Float64) -> None:
            # Then the slip jumps as soon as a tick integrates the 10 rad/s command.
            if armed and message.data > 0.2 and not responded.done():
                responded.set_result(time.monotonic())

        with probe(ros_context, "flood_probe") as flood:
            flood.node.create_subscription(Odometry, "/odom", on_odom, 10)
            flood.node.create_subscription(Float64, "/slip/left", on_slip, 10)
            flooder = subprocess.Popen(
                [sys.executable, "-c", FLOODER, "10"], env=ros_environment(ros_domain_id),
                stdout=subprocess.PIPE, text=True,
            )  # fmt: skip
            switched_at = flood.wait(responded, 60.0, simulator.output())
            after = rss_mb(simulator.process.pid)
            output, _ = flooder.communicate(timeout=60)
        figures = dict(
            line.split()
            for line in output.splitlines()
            if line.split()[:1] in (["rate"], ["switch"])
        )
        latency = switched_at - float(figures["switch"])
        rate = float(figures["rate"])
        print(f"\nflood: {rate:.0f} Hz per topic for 10 s; "
              f"command->slip latency {latency * 1e3:.1f} ms; "
              f"RSS {before:.0f} -> {after:.0f} MB")  # fmt: skip
        assert rate > 5000.0  # the flooder really flooded (10 kHz asked; Python may fall short)
        assert latency < 0.05  # no backlog: a queue of 10 s of commands would take seconds
        assert after - before < MEMORY_BOUND_MB
    finally:
        assert simulator.stop() == 0
