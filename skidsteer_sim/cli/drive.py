"""skidsteer_sim_drive: drive the running node (or a robot) from a terminal, without the ros2 CLI.

Publishes constant wheel speeds, LEFT and RIGHT, on ``wheel_speed_cmd/left`` and
``wheel_speed_cmd/right`` (or with ``--cmd-vel`` the equivalent ``cmd_vel`` Twist, with
``--stamped`` TwistStamped) at ``--rate`` Hz, fast enough for the ``cmd_timeout`` watchdog,
until ``--duration`` s have passed or Ctrl-C; then it sends rest once and exits.  It starts
when the node listens.  ``--ros-args -r __ns:=/robot1`` and ``-p use_sim_time:=true``
apply as for any ROS node::

    skidsteer_sim_drive 6.283 12.566              # the paper's left turn, 60/120 rpm
    skidsteer_sim_drive 60 120 --units rpm --duration 20
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from skidsteer_sim.cli.play import Played, add_robot_arguments, robot_tables, run
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import CommandProfile, rpm
from skidsteer_sim.runtime import Scenario
from skidsteer_sim.runtime.scenario import MAX_DURATION

PROGRAM = "skidsteer_sim_drive"
UNITS = {"rad/s": 1.0, "rpm": rpm(1.0)}


def parse(argv: list[str]) -> argparse.Namespace:
    """The tool's own arguments (the ROS arguments are rclpy's)."""
    parser = argparse.ArgumentParser(prog=PROGRAM, description=__doc__.splitlines()[0])
    parser.add_argument("left", type=float, help="left wheels' speed (+ forward)")
    parser.add_argument("right", type=float, help="right wheels' speed (+ forward)")
    parser.add_argument("--units", choices=sorted(UNITS), default="rad/s",
                        help="of LEFT and RIGHT (default rad/s)")  # fmt: skip
    parser.add_argument("--duration", type=float, default=None,
                        help="seconds on the node's clock, then rest (default: until Ctrl-C)")
    parser.add_argument("--rate", type=float, default=20.0, help="commands per second (20)")
    parser.add_argument("--cmd-vel", action="store_true",
                        help="publish cmd_vel (Twist) instead of the per-side topics")  # fmt: skip
    add_robot_arguments(parser)
    return parser.parse_args(argv)


def check(argv: list[str]) -> Played:
    """The command as a one-segment scenario; a non-finite speed or bad duration refused."""
    arguments = parse(argv)
    scale = UNITS[arguments.units]
    for name in ("left", "right"):
        value = getattr(arguments, name)
        if not math.isfinite(value):
            raise InputError(f"{name.upper()} = {value:g} {arguments.units} is invalid: "
                             "allowed is a finite number (the node clamps to max_wheel_speed)")
    duration = MAX_DURATION if arguments.duration is None else arguments.duration
    if not 0.0 < duration <= MAX_DURATION:
        raise InputError(f"--duration {duration:g} is invalid: allowed is 0 < value <= "
                         f"{MAX_DURATION:g} s")  # fmt: skip
    profile = CommandProfile.constant(duration, arguments.left * scale, arguments.right * scale)
    name = f"{arguments.left:g}/{arguments.right:g} {arguments.units}"
    return Scenario(name, profile, Path("<command line>")), arguments, *robot_tables(arguments)


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: 0 after the duration or Ctrl-C, 2 and one line on bad input."""
    return run(PROGRAM, argv, check)


if __name__ == "__main__":
    sys.exit(main())
