"""Test against the simulator from pytest, launch-free: the pytest plugin.

Installed with the package (entry point ``pytest11``), so in any project that has
skidsteer_sim installed these fixtures are available:

``ros_domain_id``
    ROS_DOMAIN_ID when it is set; otherwise a domain in 1-101 that no parallel test process
    holds (:func:`~skidsteer_sim.testing.process.next_domain_id`).  DDS discovery is kept on
    localhost either way.
``ros_context``
    an rclpy Context initialised on that domain, shut down after the test.
``skidsteer_sim``
    a running ``skidsteer_sim_node`` process on that domain, odom already flowing; stopped
    (SIGINT) after the test.  Configure it with
    ``@pytest.mark.skidsteer_sim(parameters={...}, namespace="/robot1")``.

Example (see README.md)::

    def test_my_controller_turns_left(skidsteer_sim, ros_context):
        node = rclpy.create_node("controller_under_test", context=ros_context)
        ...  # publish to skidsteer_sim.topic("wheel_speed_cmd/left"), read .topic("odom")

rclpy is imported lazily, so loading the plugin costs nothing in projects that do not use it.
The process helpers behind the fixtures are in :mod:`skidsteer_sim.testing.process`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from typing import Any

import pytest

from skidsteer_sim.testing.process import SimulatorProcess, next_domain_id

__all__ = ["ros_context", "ros_domain_id", "skidsteer_sim"]


@pytest.fixture
def ros_domain_id() -> int:
    """ROS_DOMAIN_ID if set (the user's choice), else a free domain in 1-101."""
    configured = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if configured:
        try:
            return int(configured)
        except ValueError:
            pytest.fail(f"ROS_DOMAIN_ID={configured!r} is not an integer (allowed: 0-232)")
    return next_domain_id()


@pytest.fixture
def ros_context(ros_domain_id: int) -> Iterator[Any]:
    """An rclpy Context on ``ros_domain_id``; shut down after the test."""
    import rclpy
    from rclpy.context import Context

    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    context = Context()
    rclpy.init(context=context, domain_id=ros_domain_id)
    try:
        yield context
    finally:
        rclpy.try_shutdown(context=context)


@pytest.fixture
def skidsteer_sim(
    request: pytest.FixtureRequest, ros_domain_id: int, ros_context: Any
) -> Iterator[SimulatorProcess]:
    """A running skidsteer_sim_node (odom flowing), stopped after the test."""
    marker = request.node.get_closest_marker("skidsteer_sim")
    options = dict(marker.kwargs) if marker is not None else {}
    simulator = SimulatorProcess(domain_id=ros_domain_id, **options).start()
    try:
        simulator.wait_for_odom(ros_context)
        yield simulator
    finally:
        simulator.stop()


def pytest_configure(config: pytest.Config) -> None:
    """Register the ``skidsteer_sim`` marker."""
    config.addinivalue_line(
        "markers",
        "skidsteer_sim(parameters=None, namespace=''): configure the skidsteer_sim fixture",
    )
