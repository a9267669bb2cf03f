# Calibration grid: constant wheel-speed steps over the command space, each held long
# enough to settle (4 s), with 1.5 s at rest between them, so every step gives a steady
# window and a start-up transient. Speeds are fractions of a top wheel speed:
#   skidsteer_sim_play config/scenarios/calibration_grid.yaml --top-speed 10   (rad/s)
# (the node playing it as scenario_file uses max_wheel_speed). Record the robot's
# joint_states and a reference odometry while it plays; docs/calibration.md.
name: calibration_grid
units: top_speed
segments:
  - {duration: 4.0, left: 1, right: 1}  # forward, full
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0.5, right: 0.5}  # forward, half
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -0.5, right: -0.5}  # reverse, half
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -1, right: -1}  # reverse, full
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0.75, right: 1}  # arc left, gentle
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 1, right: 0.75}  # arc right, gentle
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0.5, right: 1}  # arc left, tight
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 1, right: 0.5}  # arc right, tight
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0.25, right: 1}  # arc left, tighter
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 1, right: 0.25}  # arc right, tighter
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -0.5, right: -1}  # reverse arc
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -1, right: -0.5}  # reverse arc
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0, right: 1}  # pivot on the left wheels
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 1, right: 0}  # pivot on the right wheels
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0, right: -1}  # reverse pivot
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -1, right: 0}  # reverse pivot
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -0.5, right: 0.5}  # spin left, half
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0.5, right: -0.5}  # spin right, half
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -1, right: 1}  # spin left, full
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 1, right: -1}  # spin right, full
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: -0.25, right: 0.75}  # counter-steer, slow
  - {duration: 1.5, left: 0, right: 0}
  - {duration: 4.0, left: 0.75, right: -0.25}  # counter-steer, slow
  - {duration: 1.5, left: 0, right: 0}
