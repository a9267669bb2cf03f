# Clearpath Warthog on grass: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_grass_2024_8_8_16h19s23 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml (with its com_height 0.42 m). Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_grass.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.152 / 0.048 / 0.049, fitted multiplier (1.607) 0.159 / 0.057 / 0.049
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    tyre_force_law: "sliding_speed"  # chosen held out: the robot keeps its mean rim speed in turns
    friction_stiffness: 38.44       # [1] +/- 800 (poorly identified: the contacts slide, only the turning resistance counts)
    peak_slip: 0.09084              # [1] +/- 2: a peak at 0.091 m/s of sliding (poorly identified)
    sliding_ratio: 0.6866           # [1] +/- 2.8 (poorly identified)
    lateral_stiffness_ratio: 0.08905 # [1] +/- 1.9 (correlated with track_width: their multiplier 1 + k L^2/W^2 is what is known)
    wheel_radius: 0.3130            # [m] +/- 0.0077: the effective mean rolling radius
    wheel_diameter_ratio: 1.025     # [1] +/- 0.012: the right side rolls 2.5 % further
    track_width: 1.761              # [m] +/- 0.93 (correlated with lateral_stiffness_ratio)
