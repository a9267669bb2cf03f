# Clearpath Warthog on asphalt: the ground fitted by skidsteer_sim_calibrate (no --commands) from the
# even command steps of DRIVE run warthog_wheels_asphalt_2024_8_8_11h46s24 (norlab-ulaval/DRIVE, BSD-3-Clause; Baril et al., ICRA 2024),
# starting from config/robots/warthog.yaml (with its com_height 0.42 m). Load after the robot preset:
#   skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml \
#     --params-file config/terrains/warthog_asphalt.yaml
# Held out (the odd steps, real_run_check.py, RMSE vx / vy / yaw rate):
#   simulator 0.065 / 0.023 / 0.047, fitted multiplier (1.662) 0.068 / 0.024 / 0.046
# One standard deviation in the comments; docs/calibration.md, "Real robot runs".
/**:
  ros__parameters:
    tyre_force_law: "sliding_speed"  # chosen held out: the robot keeps its mean rim speed in turns
    wheel_radius: 0.3214         # [m] +/- 0.0036: the effective mean rolling radius
    wheel_diameter_ratio: 1.013  # [1] +/- 0.018: right over left, within its uncertainty of equal
    track_width: 1.261           # [m] +/- 0.080: the effective track (the curve kept: fitting it did not predict the held-out steps better)
