#!/usr/bin/env bash
# Build the ROS interface packages the PyPI wheels lack (tf2_msgs for /tf, robot_localization's
# SetPose for ~/set_pose) into a venv that has the ROS 2 Jazzy wheels: the installed
# package's skidsteer_sim_build_interfaces, run here by its path (the venv need not have the
# package yet). Usage: tools/build_interfaces.sh VENV
set -euo pipefail
venv=$(cd "${1:?usage: build_interfaces.sh VENV}" && pwd)
here=$(cd "$(dirname "$0")/.." && pwd)
exec "$venv/bin/python" "$here/skidsteer_sim/cli/build_interfaces.py" --prefix "$venv"
