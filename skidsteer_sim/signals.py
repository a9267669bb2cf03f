"""The signals that end a run (SIGINT, SIGTERM, SIGHUP), caught as a flag.

A module of its own, importing nothing of the package: the entry point sets the flag up
before the ROS imports, and the node's loop reads it.
"""

from __future__ import annotations

import signal
import threading

__all__ = ["STOP_SIGNALS", "stop_on_signals"]

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)  # HUP: a closed terminal


def stop_on_signals() -> threading.Event:
    """An event that SIGINT, SIGTERM and SIGHUP set.

    rclpy's own handlers would shut the context down under a running callback (and the bag
    with it); a flag lets the loop end after the callback in progress.  SIGHUP (a closed
    terminal or SSH session) ends the run as cleanly as SIGTERM: the bag is closed.
    """
    stop = threading.Event()
    for signum in STOP_SIGNALS:
        signal.signal(signum, lambda _signum, _frame: stop.set())
    return stop
