# Clearpath Warthog on gravel: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_gravel_2024_8_6_12h2s46 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml. Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_gravel.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.750 / 0.593 / 0.545, fitted multiplier (2.186) 1.319 / 0.592 / 0.588
# Calibrated from the whole run instead (tools/drive_run_bag.py --layout whole: the same references,
# every step's wheel speeds), the ground is far softer and predicts the odd steps played through the
# run at 0.324 / 0.272 / 0.262 (this file: 0.781 / 0.608 / 0.568): docs/calibration.md, "What the
# checker's bag hides".
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    friction_stiffness: 0.5075      # [1] +/- 0.07: loose gravel, the wheels spin (mu_p = 0.49)
    peak_slip: 0.964                # [1] +/- 1.5: near its bound 1 (the friction still rises at full slip)
    sliding_ratio: 0.9652           # [1] +/- 1.6 (poorly identified; correlated with peak_slip)
    lateral_stiffness_ratio: 0.381  # [1] +/- 0.082
    wheel_radius: 0.2344            # [m] +/- 0.017: far below 0.3 m, the wheels slip in straight runs
    wheel_diameter_ratio: 0.9799    # [1] +/- 0.019: within its uncertainty of equal
    track_width: 1.157              # [m] +/- 0.096
