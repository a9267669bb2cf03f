# Clearpath Warthog on gravel: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_gravel_2024_8_6_12h2s46 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml (with its com_height 0.42 m). Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_gravel.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.742 / 0.593 / 0.546, fitted multiplier (2.186) 1.319 / 0.592 / 0.588
# Calibrated from the whole run instead (tools/drive_run_bag.py --layout whole: the same references,
# every step's wheel speeds), the ground holds far less friction (mu_p 0.13) and predicts the odd steps played through the
# run at 0.327 / 0.270 / 0.244 (this file: 0.774 / 0.609 / 0.570): docs/calibration.md, "What the
# checker's bag hides".
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    friction_stiffness: 0.4802      # [1] +/- 0.061: loose gravel, the wheels spin (mu_p = 0.48)
    peak_slip: 0.9999               # [1] at its bound (below 1), +/- 250: the friction still rises at full slip
    sliding_ratio: 1.0              # [1] at its bound 1, +/- 250 (poorly identified; correlated with peak_slip)
    lateral_stiffness_ratio: 0.3959 # [1] +/- 0.086
    wheel_radius: 0.2320            # [m] +/- 0.017: far below 0.3 m, the wheels slip in straight runs
    wheel_diameter_ratio: 0.9810    # [1] +/- 0.019: within its uncertainty of equal
    track_width: 1.144              # [m] +/- 0.096
