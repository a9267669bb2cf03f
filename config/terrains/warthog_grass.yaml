# Clearpath Warthog on grass: the ground calibrated by skidsteer_sim_calibrate (no --commands)
# from DRIVE run warthog_wheels_grass_2024_8_8_16h19s23 (norlab-ulaval/DRIVE, BSD-3-Clause;
# Baril et al., ICRA 2024): every step's measured wheel speeds, the lidar's motion of the even
# command steps as the reference, starting from config/robots/warthog.yaml. Load after the preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_grass.yaml
# The odd command steps, which the fit did not see, played as the robot drove them (RMSE of
# their steady windows, vx m/s / vy m/s / yaw rate rad/s):
#   this file 0.153 / 0.048 / 0.049;
#   diff-drive with a fitted wheel_separation_multiplier (1.607) 0.159 / 0.057 / 0.049
# One standard deviation in the comments (none where the fit cannot give one).
/**:
  ros__parameters:
    tyre_force_law: "sliding_speed"  # chosen held out
    friction_stiffness: 49.98  # [1] (no uncertainty: at a bound)
    peak_slip: 0.1913  # [1] (no uncertainty: poorly identified)
    sliding_ratio: 0.03416  # [1] (no uncertainty: poorly identified)
    lateral_stiffness_ratio: 0.06832  # [1] (no uncertainty: poorly identified)
    wheel_radius: 0.3109  # [m] +/- 0.0061
    wheel_diameter_ratio: 1.02  # [1] +/- 0.0082
    track_width: 1.75  # [m] (no uncertainty: poorly identified)
