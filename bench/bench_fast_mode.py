"""Fast-mode real-time factor of the node, with and without recording, side by side.

Runs ``skidsteer_sim_node`` on the paper's left-turn scenario (20 s, 100 Hz ticks, every
contract topic each tick) in fast mode, alternating runs with and without a bag, and reads
the real-time factor the node logs at exit (simulated time over the wall time from tick 0,
start-up excluded).  Prints the medians and the recording cost per tick.
Run: ``python bench/bench_fast_mode.py [--repeat N]``.
"""

from __future__ import annotations

import argparse
import re
import statistics
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable
from pathlib import Path

import rclpy
from nav_msgs.msg import Odometry
from rclpy.context import Context
from rclpy.executors import Executor, SingleThreadedExecutor
from rclpy.experimental import EventsExecutor
from rclpy.node import Node

from skidsteer_sim.model import simulate
from skidsteer_sim.runtime import load_scenario
from skidsteer_sim.testing.process import next_domain_id, play_scenario

CONFIG = Path(__file__).resolve().parent.parent / "config"
SCENARIO = CONFIG / "scenarios" / "paper_left_turn.yaml"
HUSKY = CONFIG / "robots" / "husky.yaml"
SIMULATED = 20.0
TICKS = 2000


def one_run(bag: Path | None, params_file: Path | None = None) -> float:
    """Real-time factor of one fast-mode run of the scenario (on a preset, if given)."""
    arguments = ("--params-file", str(params_file)) if params_file else ()
    return _factor(play_scenario(SCENARIO, bag=bag, arguments=arguments))


def _factor(result: subprocess.CompletedProcess[str]) -> float:
    """The real-time factor the node logged at exit."""
    result.check_returncode()
    match = re.search(r"real-time factor ([0-9.]+)", result.stdout + result.stderr)
    if match is None:
        raise RuntimeError(
            f"no real-time factor in the node's output:\n{result.stdout}{result.stderr}"
        )
    return float(match.group(1))


def one_watched_run(bag: Path | None, executor_type: Callable[..., Executor]) -> tuple[float, int]:
    """Real-time factor with one subscriber on odom (spun in a thread of this process).

    Returns the factor and how many odom messages the subscriber received (the scenario
    publishes ``TICKS + 1``).  On two cores the node, the bag writer and this subscriber
    share the machine: a subscriber that costs more CPU per message slows the node down.
    """
    domain_id = next_domain_id()
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    executor = executor_type(context=context)
    node = Node("bench_odom_listener", context=context)
    received = [0]

    def count(_message: bytes) -> None:
        received[0] += 1

    # raw: it takes the bytes as they come (as a logger or relay does), no Python objects.
    node.create_subscription(Odometry, "/odom", count, 100, raw=True)
    executor.add_node(node)
    stop = threading.Event()

    def spin() -> None:  # spin_once with a timeout: the EventsExecutor's spin() can hang
        while not stop.is_set():
            executor.spin_once(timeout_sec=0.05)

    spinner = threading.Thread(target=spin, daemon=True)
    spinner.start()
    try:
        result = play_scenario(SCENARIO, bag=bag, domain_id=domain_id)
    finally:
        stop.set()
        spinner.join(timeout=5.0)
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
    return _factor(result), received[0]


def simulate_factor() -> float:
    """Real-time factor of the same scenario through simulate (no ROS), the physics alone."""
    profile = load_scenario(SCENARIO).profile
    started = time.perf_counter()
    simulate(profile)
    return SIMULATED / (time.perf_counter() - started)


# The subscribers of the watched runs: rclpy's EventsExecutor keeps up with fast mode's
# odom; the SingleThreadedExecutor, at several times its CPU per message, does not.
WATCHERS: dict[str, Callable[..., Executor]] = {
    "recording, odom sub (events)": EventsExecutor,
    "recording, odom sub (single)": SingleThreadedExecutor,
}


def measure(repeat: int) -> tuple[dict[str, list[float]], dict[str, list[int]]]:
    """Real-time factors of every run, and the odom messages each watcher received."""
    factors: dict[str, list[float]] = {
        "without recording": [],
        "with recording (MCAP)": [],
        "with recording (sqlite3)": [],
        "Husky preset, no recording": [],
        **{name: [] for name in WATCHERS},
        "simulate (no ROS)": [],
    }
    received: dict[str, list[int]] = {name: [] for name in WATCHERS}
    with tempfile.TemporaryDirectory() as directory:
        for index in range(repeat):
            factors["without recording"].append(one_run(None))
            factors["with recording (MCAP)"].append(one_run(Path(directory) / f"mcap_{index}"))
            factors["with recording (sqlite3)"].append(one_run(Path(directory) / f"sqlite_{index}"))
            factors["Husky preset, no recording"].append(one_run(None, HUSKY))
            for number, (name, executor_type) in enumerate(WATCHERS.items()):
                bag = Path(directory) / f"watched_{index}_{number}"
                factor, count = one_watched_run(bag, executor_type)
                factors[name].append(factor)
                received[name].append(count)
            factors["simulate (no ROS)"].append(simulate_factor())
    return factors, received


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    arguments = parser.parse_args()
    factors, received = measure(arguments.repeat)
    baseline = statistics.median(factors["without recording"])
    print(f"Fast mode, paper's left turn ({SIMULATED:g} s, {TICKS} ticks at 100 Hz), "
          f"{arguments.repeat} runs each")  # fmt: skip
    print(f"{'run':<30} {'median RTF':>10} {'min':>7} {'max':>7} {'ratio':>6} {'wall us/tick':>13}")
    for name, values in factors.items():
        median = statistics.median(values)
        per_tick = SIMULATED / median / TICKS * 1e6
        spread = f"{min(values):>7.1f} {max(values):>7.1f}"
        print(f"{name:<30} {median:>10.1f} {spread} {median / baseline:>6.2f} {per_tick:>13.0f}")
    cost = SIMULATED / statistics.median(factors["with recording (MCAP)"]) - SIMULATED / baseline
    print(f"recording cost (MCAP): {cost / TICKS * 1e6:.0f} us per tick (10 messages)")
    for name, counts in received.items():
        print(f"{name}: received {min(counts)}-{max(counts)} of {TICKS + 1} odom messages")


if __name__ == "__main__":
    main()


def summary_rows(repeat: int = 3) -> list[tuple[str, float, str, str, float, str]]:
    """(figure, value, unit, baseline, baseline value, target) for `make bench`."""
    factors, _received = measure(repeat)
    baseline = statistics.median(factors["without recording"])
    physics = statistics.median(factors["simulate (no ROS)"])
    return [
        ("fast mode RTF, recording (MCAP)", statistics.median(factors["with recording (MCAP)"]), "x", "fast mode, no recording", baseline, ">= 25x"),
        ("fast mode RTF, recording (sqlite3)", statistics.median(factors["with recording (sqlite3)"]), "x", "fast mode, no recording", baseline, ""),
        ("fast mode RTF, Husky preset (motor)", statistics.median(factors["Husky preset, no recording"]), "x", "fast mode, paper robot (ideal)", baseline, ""),
        ("fast mode RTF, recording, no subscriber", statistics.median(factors["with recording (MCAP)"]), "x", "simulate, same scenario", physics, ">= 0.5"),
        ("fast mode RTF, recording, odom subscriber (EventsExecutor)", statistics.median(factors["recording, odom sub (events)"]), "x", "simulate, same scenario", physics, ">= 0.3"),
        ("fast mode RTF, recording, odom subscriber (SingleThreadedExecutor)", statistics.median(factors["recording, odom sub (single)"]), "x", "simulate, same scenario", physics, ""),
    ]  # fmt: skip
