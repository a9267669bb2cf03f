"""``skidsteer_sim_node``'s entry point: the node, or one line on how to get ROS 2.

Outside :mod:`skidsteer_sim.ros` so that importing it needs no rclpy: a pip-only install
without the ROS wheels learns the two ways to get them instead of reading a traceback.
"""

from __future__ import annotations

import sys

from skidsteer_sim.signals import STOP_SIGNALS, stop_on_signals

__all__ = ["EXECUTABLE", "STOP_SIGNALS", "main", "missing_ros_message", "stop_on_signals"]

EXECUTABLE = "skidsteer_sim_node"


def missing_ros_message(module: str, program: str = EXECUTABLE) -> str:
    """The one line of ``program`` for a missing ROS 2 Python package ``module``."""
    return (
        f"{program}: the ROS 2 Python package '{module}' is not importable; either source "
        "a ROS 2 Jazzy install (source /opt/ros/jazzy/setup.bash) or install the PyPI "
        "ROS 2 wheels: pip install 'skidsteer_sim[ros]'"
    )


def missing_dependency_message(module: str, program: str = EXECUTABLE) -> str:
    """The one line of ``program`` for a missing Python dependency (not a ROS 2 package)."""
    return (f"{program}: the Python package '{module}' that skidsteer_sim needs is not "
            f"importable; install skidsteer_sim with its dependencies (pip install "
            f"skidsteer_sim, or pip install {module})")  # fmt: skip


# What skidsteer_sim needs from PyPI (setup.py's install_requires), by their import names.
DEPENDENCIES = ("numpy", "scipy", "numba", "llvmlite", "yaml")


def main(args: list[str] | None = None) -> int:
    """Run the node (see :func:`skidsteer_sim.ros.main.main`); 2 when ROS 2 is missing.

    The stop signals are caught first, before the imports (rclpy, numpy, scipy take a few
    tenths of a second): a Ctrl-C then ends the start quietly instead of in a traceback.
    """
    stop = stop_on_signals()
    try:
        from skidsteer_sim.ros.main import main as run_node  # noqa: PLC0415 (rclpy on demand)
    except ModuleNotFoundError as error:
        top_level = (error.name or "").split(".")[0]
        if top_level in ("", "skidsteer_sim"):
            raise  # the package itself is broken: that is a bug, keep the traceback
        missing = (missing_dependency_message if top_level in DEPENDENCIES
                   else missing_ros_message)  # fmt: skip
        print(missing(top_level), file=sys.stderr)
        return 2
    return run_node(args, stop=stop)
