# Clearpath Warthog on asphalt: the ground calibrated by skidsteer_sim_calibrate (no --commands)
# from DRIVE run warthog_wheels_asphalt_2024_8_8_11h46s24 (norlab-ulaval/DRIVE, BSD-3-Clause;
# Baril et al., ICRA 2024): every step's measured wheel speeds, the lidar's motion of the even
# command steps as the reference, starting from config/robots/warthog.yaml. Load after the preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_asphalt.yaml
# The odd command steps, which the fit did not see, played as the robot drove them (RMSE of
# their steady windows, vx m/s / vy m/s / yaw rate rad/s):
#   this file 0.065 / 0.024 / 0.046;
#   diff-drive with a fitted wheel_separation_multiplier (1.662) 0.068 / 0.024 / 0.046
# One standard deviation in the comments (none where the fit cannot give one).
/**:
  ros__parameters:
    wheel_radius: 0.3219  # [m] +/- 0.0043
    wheel_diameter_ratio: 1.017  # [1] +/- 0.017
    track_width: 1.271  # [m] +/- 0.075
