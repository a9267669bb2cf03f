# Clearpath Warthog on gravel: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_gravel_2024_8_6_12h2s46 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml. Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_gravel.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.750 / 0.583 / 0.542, fitted multiplier (2.186) 1.319 / 0.592 / 0.588
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    friction_stiffness: 0.5058      # [1] +/- 0.068: loose gravel, the wheels spin (mu_p = 0.51)
    peak_slip: 0.9996               # [1] +/- 1.4: at its bound (the friction still rises at full slip)
    sliding_ratio: 0.9204           # [1] +/- 1.3 (poorly identified; correlated with peak_slip)
    lateral_stiffness_ratio: 0.3934 # [1] +/- 0.082
    wheel_radius: 0.2337            # [m] +/- 0.017: far below 0.3 m, the wheels slip in straight runs
    track_width: 1.136              # [m] +/- 0.096
