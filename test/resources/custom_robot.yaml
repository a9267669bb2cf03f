# A different robot for test_params_file_is_loaded: any node name.
/**:
  ros__parameters:
    wheel_radius: 0.1
    mass: 12
    yaw_inertia: 1.2
    odom_frame_id: "world"
    base_frame_id: "robot"
    cmd_timeout: 0.0
