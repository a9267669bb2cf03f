"""The suite's own fixtures on top of the plugin's (skidsteer_sim.testing.plugin)."""

from __future__ import annotations

import pytest

from skidsteer_sim.testing.process import next_domain_id


@pytest.fixture
def ros_domain_id() -> int:
    """Every test in its own domain, even where ROS_DOMAIN_ID is set (the Makefile sets it).

    The plugin's fixture honours ROS_DOMAIN_ID, as a user's suite expects; this suite kills
    and restarts nodes on purpose, and a killed node's endpoints linger in discovery, so
    each test here takes a fresh domain.
    """
    return next_domain_id()
