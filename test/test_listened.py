"""Publish what someone listens to; the bag has every message of every topic regardless."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from geometry_msgs.msg import PointStamped
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64

from bag_helpers import TYPESTORE, canonical_messages
from ros_harness import harness, probe, stamp_ns
from skidsteer_sim.testing.process import play_scenario

pytestmark = pytest.mark.ros
SCENARIOS = Path(__file__).resolve().parent.parent / "config" / "scenarios"
TICK_NS = 10_000_000


def test_a_topic_nobody_listens_to_is_not_published_and_a_late_subscriber_gets_every_tick() -> None:
    with harness() as h:
        odometry: list[Odometry] = []
        h.node.create_subscription(Odometry, "/odom", odometry.append, 1000)
        sim = h.add_simulator()
        h.spin_until(lambda: len(odometry) > 30)
        assert sim.published["/slip/left"] == 0 and sim.published["/icr/body"] == 0
        assert sim.published["/odom"] >= 30 and sim.published["/diagnostics"] >= 1
        slips: list[Float64] = []
        h.node.create_subscription(Float64, "/slip/left", slips.append, 1000)
        assert h.spin_until(lambda: len(slips) > 0)
        # From its first message on, the late subscriber gets every tick: as many slips as
        # odom messages (one each per tick) over the next 100 ticks.
        odometry_then, slips_then = len(odometry), len(slips)
        h.spin_until(lambda: len(odometry) >= odometry_then + 100)
        h.spin_until(lambda: len(slips) - slips_then >= len(odometry) - odometry_then, 2.0)
        assert len(slips) - slips_then == len(odometry) - odometry_then
        stamps = [stamp_ns(message) for message in odometry[odometry_then:]]
        assert stamps == [stamps[0] + k * TICK_NS for k in range(len(stamps))]


def test_a_subscriber_that_leaves_is_no_longer_published_to() -> None:
    with harness() as h:
        received: list[Float64] = []
        subscription = h.node.create_subscription(Float64, "/skid", received.append, 100)
        sim = h.add_simulator()
        assert h.spin_until(lambda: len(received) > 20)
        h.node.destroy_subscription(subscription)

        def ticks_later(count: int) -> None:
            until = sim.simulator.ticks + count
            assert h.spin_until(lambda: sim.simulator.ticks >= until)

        ticks_later(30)  # the leave reaches the publisher
        left_at = sim.published["/skid"]
        ticks_later(30)
        assert sim.published["/skid"] == left_at  # nothing more handed to DDS
        assert sim.published["/odom"] == 0  # nobody ever listened to odom here


def test_the_bag_is_the_same_with_and_without_subscribers(
    tmp_path: Path, ros_domain_id: int, ros_context: Any
) -> None:
    alone, watched = tmp_path / "alone", tmp_path / "watched"
    scenario = SCENARIOS / "accelerate_brake.yaml"
    assert play_scenario(scenario, bag=alone, domain_id=ros_domain_id).returncode == 0
    with probe(ros_context, "bag_watcher") as watcher:
        seen: list[Odometry] = []
        watcher.node.create_subscription(Odometry, "/odom", seen.append, 1000)
        assert play_scenario(scenario, bag=watched, domain_id=ros_domain_id).returncode == 0
        watcher.executor.spin_once(timeout_sec=0.5)
    assert canonical_messages(alone) == canonical_messages(watched)


# Topics derived in two places: the node (for a subscriber) and the bag writer (for the bag).
COMPARED = {"/odom": Odometry, "/joint_states": JointState, "/slip/left": Float64,
            "/icr/right": PointStamped}  # fmt: skip


def test_what_is_published_is_byte_for_byte_what_is_recorded(tmp_path: Path) -> None:
    """Odom, and the slips, ICRs and efforts, which the node and the writer each derive.

    Also after a model parameter changes mid-run (the writer is told the new model).
    """
    bag = tmp_path / "both"
    published: dict[str, list[bytes]] = {topic: [] for topic in COMPARED}
    with harness() as h:
        for topic, message_type in COMPARED.items():
            h.node.create_subscription(message_type, topic, published[topic].append, 1000, raw=True)
        sim = h.add_simulator(parameter_overrides=[
            Parameter("bag_path", value=str(bag)),
            Parameter("scenario_file", value=str(SCENARIOS / "accelerate_brake.yaml")),
        ])  # fmt: skip
        assert h.spin_until(lambda: min(len(messages) for messages in published.values()) > 50)
        result = sim.set_parameters([Parameter("friction_stiffness", value=3.0)])
        assert result[0].successful, result[0].reason
        assert h.spin_until(lambda: min(len(messages) for messages in published.values()) > 120)
    with AnyReader([bag], default_typestore=TYPESTORE) as reader:
        for topic, messages in published.items():
            connections = [connection for connection in reader.connections
                           if connection.topic == topic]  # fmt: skip
            recorded = [bytes(raw) for _c, _t, raw in reader.messages(connections=connections)]
            start = recorded.index(messages[10])
            assert messages[10:110] == recorded[start : start + 100], topic
