"""A /clock message no ROS Time can hold is ignored, with a throttled warning, not fatal.

rclpy's TimeSource turns every /clock message into a Time in its own subscription callback,
and ``Time.from_msg`` raises ValueError for a negative ``sec`` (a publisher's ``sec = -1``,
or ``2**31``, which the int32 field carries as negative): the exception leaves the
executor and ends the process.  rclpy offers no hook for this, so :func:`install` wraps
TimeSource.clock_callback once per process, before any node subscribes (the subscription
takes the method when it is created).  A clock within a day of 2**31 s is refused too: the
ticks after it would carry stamps past what builtin_interfaces/Time holds.
"""

from __future__ import annotations

import time
from typing import Any

from rclpy.logging import get_logger
from rclpy.time_source import TimeSource

from skidsteer_sim.runtime.schedule import NS_PER_S

LATEST_CLOCK_SEC = 2**31 - 1 - 86_400  # s: a day of ticks still fits in an int32 stamp
WARNING_PERIOD = 5.0  # s of wall time between two warnings
_last_warning = [-float("inf")]


def refusal(sec: int, nanosec: int) -> str:
    """Why a /clock message of ``sec``, ``nanosec`` cannot be used ('' if it can)."""
    if sec < 0:
        return f"sec = {sec} is negative (a value of 2**31 or more arrives negative)"
    if not 0 <= nanosec < NS_PER_S:
        return f"nanosec = {nanosec} is outside 0 <= nanosec < 1e9"
    if sec > LATEST_CLOCK_SEC:
        return f"sec = {sec} leaves no room for the ticks' stamps (at most {LATEST_CLOCK_SEC})"
    return ""


def install(node_name: str) -> None:
    """Wrap TimeSource.clock_callback (idempotent): unusable messages are warned about, skipped."""
    original = TimeSource.clock_callback
    if getattr(original, "skidsteer_sim_guard", False):
        return
    logger = get_logger(node_name)

    def guarded(self: TimeSource, message: Any) -> None:
        reason = refusal(int(message.clock.sec), int(message.clock.nanosec))
        if not reason:
            original(self, message)
            return
        now = time.monotonic()
        if now - _last_warning[0] >= WARNING_PERIOD:
            _last_warning[0] = now
            logger.warning(f"/clock message ignored: {reason}; the simulation goes on")

    guarded.skidsteer_sim_guard = True  # type: ignore[attr-defined]
    TimeSource.clock_callback = guarded  # type: ignore[method-assign,assignment]
