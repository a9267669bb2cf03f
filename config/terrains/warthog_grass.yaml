# Clearpath Warthog on grass: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_grass_2024_8_8_16h19s23 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml. Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_grass.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.152 / 0.049 / 0.050, fitted multiplier (1.607) 0.159 / 0.057 / 0.049
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    tyre_force_law: "sliding_speed"  # chosen held out: the robot keeps its mean rim speed in turns
    friction_stiffness: 4.572       # [1] +/- 14 (poorly identified: the contacts slide, only the turning resistance counts)
    peak_slip: 0.6338               # [1] +/- 7.3: a peak at 0.63 m/s of sliding (poorly identified)
    sliding_ratio: 0.9828           # [1] +/- 12 (poorly identified)
    lateral_stiffness_ratio: 0.8633 # [1] +/- 2.6 (correlated with track_width: their multiplier 1 + k L^2/W^2 is what is known)
    wheel_radius: 0.314             # [m] +/- 0.0079: the effective rolling radius
    track_width: 1.18               # [m] +/- 3.9 (correlated with lateral_stiffness_ratio)
