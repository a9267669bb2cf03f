"""skidsteer_sim_urdf: print the robot description the node publishes on robot_description.

The same URDF as the node's for the same parameters (frames with ``tf_frame_prefix``), e.g.
for robot_state_publisher or RViz without the simulator running.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from skidsteer_sim.cli.params_file import tables_from_params_file
from skidsteer_sim.description import robot_description
from skidsteer_sim.errors import InputError
from skidsteer_sim.model import ModelParameters
from skidsteer_sim.runtime import NodeParameters


def main(argv: list[str] | None = None) -> int:
    """CLI entry point: the URDF on stdout; 2 and one line on a bad params file."""
    parser = argparse.ArgumentParser(prog="skidsteer_sim_urdf", description=__doc__.splitlines()[0])
    parser.add_argument(
        "--params-file", type=Path, help="ROS params file of the robot (default: defaults)"
    )
    parser.add_argument("--name", default="skidsteer_sim", help="robot name in the URDF")
    arguments = parser.parse_args(argv)
    try:
        tables = (
            tables_from_params_file(arguments.params_file)
            if arguments.params_file
            else (ModelParameters(), NodeParameters())
        )
    except InputError as error:
        print(f"skidsteer_sim_urdf: {error}", file=sys.stderr)
        return 2
    sys.stdout.write(robot_description(*tables, name=arguments.name))
    return 0


if __name__ == "__main__":
    sys.exit(main())
