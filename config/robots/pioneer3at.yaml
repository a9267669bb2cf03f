# Adept MobileRobots Pioneer 3-AT. Geometry and masses: description/urdf/pioneer3at.urdf
# (MobileRobots amr-ros-config); top speed: Pioneer 3 Operations Manual; turning resistance:
# Mandow et al., "Experimental kinematics for wheeled skid-steer mobile robots", IROS 2007.
# Load with: skidsteer_sim_node --ros-args --params-file config/robots/pioneer3at.yaml
/**:
  ros__parameters:
    wheel_radius: 0.111       # [m] URDF wheel cylinder radius
    track_width: 0.394        # [m] URDF axle y 0.156 + hub 0.041, both sides
    wheelbase: 0.269          # [m] URDF axles at x 0.135 and -0.134
    mass: 27.1                # [kg] URDF chassis 21.5 + 4 x (wheel 1.2 + axle 0.1 + hub 0.1)
    yaw_inertia: 0.70         # [kg*m^2] URDF chassis izz 0.3338 + wheels 4 x (1.4 (x^2 + y^2) + 0.0118)
    wheel_mass: 1.4           # [kg] URDF wheel 1.2 + axle 0.1 + hub 0.1
    com_height: 0.163         # [m] URDF chassis 21.5 kg at z 0.177, wheels, axles and hubs at 0.111 (base_link on the ground)
    friction_stiffness: 6.0   # [1] rubber on hard ground (docs/model.md §9)
    peak_slip: 0.15           # [1] idem
    sliding_ratio: 0.8        # [1] idem
    lateral_stiffness_ratio: 0.8  # [1] puts the multiplier (1.37) inside Mandow's measured 1.31-1.44
    rolling_resistance: 0.02  # [1] typical of rubber tyres on hard ground; not published
    powertrain: "motor"
    motor_max_speed: 6.31     # [rad/s] 0.7 m/s top speed (Pioneer 3 manual) / 0.111 m
    motor_max_torque: 13.3    # [N*m] per side: mu_p m g / 2 r, a drive that can skid its wheels (not published)
    motor_time_constant: 0.05 # [s] assumed speed-loop response; not published
    drive_inertia: 0.0304     # [kg*m^2] per side: 2 wheels x URDF iyy 0.0152 (rotor not published)
    wheel_joint_names: ["p3at_front_left_wheel_joint", "p3at_back_left_wheel_joint", "p3at_front_right_wheel_joint", "p3at_back_right_wheel_joint"]
