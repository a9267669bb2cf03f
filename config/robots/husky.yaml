# Clearpath Husky A200. Geometry and masses: husky_description/urdf/husky.urdf.xacro and
# wheel.urdf.xacro (Clearpath's husky repository); odometry: husky_control/config/control.yaml.
# Load with: skidsteer_sim_node --ros-args --params-file config/robots/husky.yaml
/**:
  ros__parameters:
    wheel_radius: 0.1651      # [m] URDF wheel_radius
    track_width: 0.5708       # [m] URDF track
    wheelbase: 0.512          # [m] URDF wheelbase
    mass: 56.58               # [kg] URDF base 46.034 + 4 wheels x 2.637
    yaw_inertia: 3.68         # [kg*m^2] URDF base izz 2.0296 + wheels 4 x (2.637 (x^2 + y^2) + 0.02467)
    wheel_mass: 2.637         # [kg] URDF wheel mass
    com_offset_x: -0.0005     # [m] URDF inertial origin x -0.00065, with the wheels' mass
    com_height: 0.189         # [m] URDF base 46.034 kg at 0.194 (inertial z 0.062, base_link 0.132 up), wheels at 0.165
    friction_stiffness: 6.0   # [1] rubber on hard ground (docs/model.md §9); not published
    peak_slip: 0.15           # [1] idem
    sliding_ratio: 0.8        # [1] idem
    lateral_stiffness_ratio: 1.0875  # [1] so that the gentle-turn multiplier is Clearpath's 1.875
    rolling_resistance: 0.02  # [1] typical of rubber tyres on hard ground; not published
    powertrain: "motor"
    motor_max_speed: 6.06     # [rad/s] 1.0 m/s top speed (Husky datasheet) / 0.1651 m
    motor_max_torque: 41.2    # [N*m] per side: mu_p m g / 2 r, a drive that can skid its wheels (not published)
    motor_time_constant: 0.05 # [s] assumed speed-loop response; not published
    drive_inertia: 0.0882     # [kg*m^2] per side: 2 wheels x URDF axial 0.04411 (rotor not published)
    wheel_separation_multiplier: 1.875  # control.yaml, for cmd_vel and odom/wheel as the robot does
    cmd_timeout: 0.25         # [s] control.yaml cmd_vel_timeout
    wheel_joint_names: ["front_left_wheel", "rear_left_wheel", "front_right_wheel", "rear_right_wheel"]
