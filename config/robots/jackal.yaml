# Clearpath Jackal UGV. Geometry and masses: jackal_description/urdf/jackal.urdf.xacro
# (Clearpath's jackal repository); odometry and limits: jackal_control/config/control.yaml.
# Load with: skidsteer_sim_node --ros-args --params-file config/robots/jackal.yaml
/**:
  ros__parameters:
    wheel_radius: 0.098       # [m] URDF wheel_radius
    track_width: 0.37559      # [m] URDF track
    wheelbase: 0.262          # [m] URDF wheelbase
    mass: 18.43               # [kg] URDF chassis 16.523 + 4 wheels x 0.477
    yaw_inertia: 0.554        # [kg*m^2] URDF chassis izz 0.4485 + wheels 4 x (0.477 (x^2 + y^2) + 0.0013)
    wheel_mass: 0.477         # [kg] URDF wheel mass
    com_offset_x: 0.0108      # [m] URDF chassis centre of mass x 0.012, with the wheels' mass
    com_height: 0.127         # [m] URDF chassis 16.523 kg at 0.131 (inertial z 0.067, base_link 0.0635 up), wheels at 0.098
    friction_stiffness: 6.0   # [1] rubber on hard ground (docs/model.md §9); not published
    peak_slip: 0.15           # [1] idem
    sliding_ratio: 0.8        # [1] idem
    lateral_stiffness_ratio: 1.0275  # [1] so that the gentle-turn multiplier is Clearpath's 1.5
    rolling_resistance: 0.02  # [1] typical of rubber tyres on hard ground; not published
    powertrain: "motor"
    motor_max_speed: 20.4     # [rad/s] 2.0 m/s top speed (control.yaml max_velocity) / 0.098 m
    motor_max_torque: 7.97    # [N*m] per side: mu_p m g / 2 r, a drive that can skid its wheels (not published)
    motor_time_constant: 0.05 # [s] assumed speed-loop response; not published
    drive_inertia: 0.0048     # [kg*m^2] per side: 2 wheels x URDF iyy 0.0024 (rotor not published)
    wheel_separation_multiplier: 1.5  # control.yaml, for cmd_vel and odom/wheel as the robot does
    cmd_timeout: 0.25         # [s] control.yaml cmd_vel_timeout
    wheel_joint_names: ["front_left_wheel_joint", "rear_left_wheel_joint", "front_right_wheel_joint", "rear_right_wheel_joint"]
