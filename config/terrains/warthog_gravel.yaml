# Clearpath Warthog on gravel: the ground calibrated by skidsteer_sim_calibrate (no --commands)
# from DRIVE run warthog_wheels_gravel_2024_8_6_12h2s46 (norlab-ulaval/DRIVE, BSD-3-Clause;
# Baril et al., ICRA 2024): every step's measured wheel speeds, the lidar's motion of the even
# command steps as the reference, starting from config/robots/warthog.yaml. Load after the preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_gravel.yaml
# The odd command steps, which the fit did not see, played as the robot drove them (RMSE of
# their steady windows, vx m/s / vy m/s / yaw rate rad/s):
#   this file 0.304 / 0.257 / 0.229;
#   diff-drive with a fitted wheel_separation_multiplier (2.186) 1.319 / 0.592 / 0.588
# One standard deviation in the comments (none where the fit cannot give one).
/**:
  ros__parameters:
    friction_stiffness: 0.575  # [1] +/- 0.097
    peak_slip: 0.2365  # [1] +/- 0.043
    sliding_ratio: 0.8333  # [1] +/- 0.032
    lateral_stiffness_ratio: 0.865  # [1] +/- 0.064
    wheel_radius: 0.3184  # [m] +/- 0.0087
    wheel_diameter_ratio: 0.9938  # [1] +/- 0.0069
    track_width: 1.042  # [m] +/- 0.042
