# Clearpath Warthog (heavy, 0.3 m wheels). Geometry and masses: warthog_description/urdf/
# warthog_params.xacro and warthog.urdf.xacro (Clearpath's warthog repository); limits and
# odometry: warthog_control/config/control.yaml.
# Load with: skidsteer_sim_node --ros-args --params-file config/robots/warthog.yaml
/**:
  ros__parameters:
    wheel_radius: 0.3         # [m] wheel_radius
    track_width: 1.12         # [m] diff units at y 0.55 + axle 0.01, both sides
    wheelbase: 0.92           # [m] axle_x_offset 0.46 each way
    mass: 260.0               # [kg] chassis 100 + 2 diff units x 50 + 4 wheels x 15
    yaw_inertia: 98.4         # [kg*m^2] chassis, diff units and wheels as boxes and cylinders at their offsets
    wheel_mass: 15.0          # [kg] wheel mass, as in mass
    com_offset_x: -0.0154     # [m] the wheels and diff units sit 0.04 m ahead of the chassis origin
    com_height: 0.42          # [m] chassis 100 kg at 0.41, diff units 2 x 50 at 0.502, wheels 4 x 15 at 0.30 above the ground (URDF link heights)
    friction_stiffness: 6.0   # [1] rubber on hard ground (docs/model.md §9)
    peak_slip: 0.15           # [1] idem
    sliding_ratio: 0.8        # [1] idem
    rolling_resistance: 0.02  # [1] typical of rubber tyres on hard ground; not published
    powertrain: "motor"
    motor_max_speed: 16.7     # [rad/s] 5.0 m/s top speed (control.yaml max_velocity) / 0.3 m
    motor_max_torque: 344.0   # [N*m] per side: mu_p m g / 2 r, a drive that can skid its wheels (not published)
    motor_time_constant: 0.05 # [s] assumed speed-loop response; not published
    drive_inertia: 1.35       # [kg*m^2] per side: 2 wheels x 15 kg x 0.3^2 / 2 (rotor not published)
    wheel_separation_multiplier: 0.964  # control.yaml's wheel_separation 1.08 m over the 1.12 m track
    cmd_timeout: 0.25         # [s] control.yaml cmd_vel_timeout
    max_wheel_speed: 50.0     # [rad/s] command clamp
    wheel_joint_names: ["fl_wheel_jnt", "bl_wheel_jnt", "fr_wheel_jnt", "br_wheel_jnt"]
