# The robot of Rousseau & Ha (2013), section 4, with the bounded tyre law and ideal wheels.
# Load with: skidsteer_sim_node --ros-args --params-file config/robots/paper.yaml
/**:
  ros__parameters:
    wheel_radius: 0.08        # [m] paper, section 4
    track_width: 0.43         # [m] paper, section 4 (W)
    wheelbase: 0.28           # [m] paper, section 4 (L)
    mass: 5.0                 # [kg] paper, section 4
    yaw_inertia: 0.45         # [kg*m^2] paper, section 4 (I_g)
    friction_stiffness: 6.0   # [1] not in the paper: rubber on hard ground (docs/model.md §9)
    peak_slip: 0.15           # [1] idem
    sliding_ratio: 0.8        # [1] idem
    tyre_force_law: "friction_circle"
    powertrain: "ideal"       # the paper's wheels are speed sources
