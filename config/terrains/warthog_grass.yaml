# Clearpath Warthog on grass: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_grass_2024_8_8_16h19s23 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml. Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_grass.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.162 / 0.041 / 0.051, fitted multiplier (1.607) 0.159 / 0.057 / 0.049
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    friction_stiffness: 4.188       # [1] +/- 1.1
    peak_slip: 0.8016               # [1] +/- 0.32 (poorly identified: 15 steps)
    sliding_ratio: 0.7513           # [1] +/- 0.24
    lateral_stiffness_ratio: 0.9015 # [1] +/- 0.085
    wheel_radius: 0.3204            # [m] +/- 0.0052
    track_width: 0.9976             # [m] +/- 0.25 (correlated with lateral_stiffness_ratio)
