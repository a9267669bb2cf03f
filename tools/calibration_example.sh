#!/usr/bin/env bash
# The worked example of docs/calibration.md: the node plays the calibration grid on the Husky
# preset with a hidden ground and drive, noise on the reference (odom) and the encoders; the
# calibration recovers them from the bag alone, starting from the preset's values.
#   bash tools/calibration_example.sh [OUTPUT_DIR]      (make calibration-example)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-out/calibration_example}"
bin="${VENV_BIN:-.venv/bin}"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( $$ % 90 + 10 ))}"
rm -rf "$out" && mkdir -p "$out"
# The "true" robot: only the bag knows it.
"$bin/skidsteer_sim_node" --ros-args --params-file config/robots/husky.yaml \
  -p friction_stiffness:=4.0 -p peak_slip:=0.2 -p sliding_ratio:=0.6 \
  -p motor_time_constant:=0.08 \
  -p encoder_speed_noise:=0.05 -p "odom_twist_noise:=[0.01,0.01,0.02]" -p noise_seed:=1 \
  -p max_wheel_speed:=6.0 -p scenario_file:=config/scenarios/calibration_grid.yaml \
  -p fast_mode:=true -p shutdown_after_scenario:=true -p bag_path:="$out/grid" \
  > "$out/node.log" 2>&1
"$bin/skidsteer_sim_calibrate" "$out/grid" --params-file config/robots/husky.yaml \
  --commands wheel_speed_cmd --output "$out/fitted.yaml" --plot "$out/fit.png"
