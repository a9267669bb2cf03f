"""The node's parameter table: rates, frames, covariances, commands, recording (no ROS).

The ROS adapter declares these (and the model's) as ROS parameters; see
:mod:`skidsteer_sim.ros.parameters`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from skidsteer_sim.parameter_spec import ParameterSpec, declare, validate_fields


@dataclass(frozen=True, slots=True)
class NodeParameters:
    """Parameters of the ROS 2 node beyond the model: rates, frames, covariances, commands."""

    update_rate: float = declare(
        100.0,
        ParameterSpec(
            "Hz",
            "Fixed tick rate of the simulation on the node's clock; every tick integrates "
            "1/update_rate s and publishes every topic. Higher = finer command sampling, more CPU.",
            minimum=0.0,
            maximum=10000.0,
            minimum_exclusive=True,
        ),
    )
    odom_frame_id: str = declare(
        "odom",
        ParameterSpec(
            "",
            "header.frame_id of odom: the fixed frame the pose is given in (REP-105).",
            non_empty=True,
            allowed_text="a non-empty string",
        ),
    )
    base_frame_id: str = declare(
        "base_link",
        ParameterSpec(
            "",
            "child_frame_id of odom and frame of the ICR points: the body frame at the mass "
            "centre, x forward, y left (REP-103).",
            non_empty=True,
            allowed_text="a non-empty string",
        ),
    )
    pose_covariance_diagonal: tuple[float, ...] = declare(
        (0.001, 0.001, 0.001, 0.001, 0.001, 0.01),
        ParameterSpec(
            "",
            "Diagonal of odom's pose covariance (x, y, z, roll, pitch, yaw), m^2 and rad^2, "
            "as diff_drive_controller publishes it. The pose is ground truth; set what a "
            "consumer such as robot_localization should assume.",
            minimum=0.0,
            maximum=1e6,
            length=6,
        ),
    )
    twist_covariance_diagonal: tuple[float, ...] = declare(
        (0.001, 0.001, 0.001, 0.001, 0.001, 0.01),
        ParameterSpec(
            "",
            "Diagonal of odom's twist covariance (vx, vy, vz, wx, wy, wz), (m/s)^2 and (rad/s)^2.",
            minimum=0.0,
            maximum=1e6,
            length=6,
        ),
    )
    cmd_timeout: float = declare(
        0.5,
        ParameterSpec(
            "s",
            "Command watchdog, as diff_drive_controller's cmd_vel_timeout: a side whose last "
            "command is older than this is set to 0 rad/s. 0 disables it (the last command is "
            "held forever).",
            minimum=0.0,
            maximum=3600.0,
        ),
    )
    max_wheel_speed: float = declare(
        50.0,
        ParameterSpec(
            "rad/s",
            "Largest wheel speed command accepted; larger magnitudes are clamped to it and "
            "reported on /diagnostics. Also sets the numerical guard's physical speed bound "
            "(2 r max_wheel_speed + 1 m/s).",
            minimum=0.0,
            maximum=10000.0,
            minimum_exclusive=True,
        ),
    )
    initial_x: float = declare(
        0.0,
        ParameterSpec("m", "Initial X of the robot in the odom frame.", minimum=-1e6, maximum=1e6),
    )
    initial_y: float = declare(
        0.0,
        ParameterSpec("m", "Initial Y of the robot in the odom frame.", minimum=-1e6, maximum=1e6),
    )
    initial_yaw: float = declare(
        0.0,
        ParameterSpec(
            "rad",
            "Initial heading of the robot in the odom frame.",
            minimum=-math.pi,
            maximum=math.pi,
        ),
    )

    bag_path: str = declare(
        "",
        ParameterSpec(
            "",
            "Record a rosbag2 of every published topic and every received command to this "
            "new directory (an existing one is refused). Empty: no recording.",
            allowed_text="a path; empty = no recording",
            read_only=True,
        ),
    )
    bag_storage: str = declare(
        "mcap",
        ParameterSpec(
            "",
            "Storage of the bag: 'mcap' (Jazzy's default) or 'sqlite3'.",
            choices=("mcap", "sqlite3"),
            read_only=True,
        ),
    )
    bag_flush_period: float = declare(
        1.0,
        ParameterSpec(
            "s",
            "Simulated time between durable flushes of the bag: the most a hard crash "
            "(SIGKILL, power loss) can lose. Shorter = safer, more I/O.",
            minimum=0.01,
            maximum=3600.0,
            read_only=True,
        ),
    )
    scenario_file: str = declare(
        "",
        ParameterSpec(
            "",
            "Play this scenario file (YAML command profile, see config/scenarios/) instead of "
            "listening to the command topics. Empty: listen to the topics.",
            allowed_text="a path; empty = listen to the topics",
            read_only=True,
        ),
    )
    shutdown_after_scenario: bool = declare(
        False,
        ParameterSpec(
            "",
            "Exit cleanly (bag closed) when the scenario's last segment ends.",
            allowed_text="true or false",
            read_only=True,
        ),
    )
    fast_mode: bool = declare(
        False,
        ParameterSpec(
            "",
            "Run as fast as the machine allows on simulated time starting at 0, publishing "
            "/clock; false = real-time pacing on the node's clock.",
            allowed_text="true or false",
            read_only=True,
        ),
    )

    cmd_vel_stamped: bool = declare(
        False,
        ParameterSpec(
            "",
            "cmd_vel type: false = geometry_msgs/Twist (teleop tools), true = TwistStamped "
            "(Jazzy's diff_drive_controller).",
            allowed_text="true or false",
            read_only=True,
        ),
    )
    wheel_separation_multiplier: float = declare(
        1.0,
        ParameterSpec(
            "1",
            "Multiplier on track_width used by the no-slip kinematics of cmd_vel and of the "
            "encoder odometry odom/wheel, as diff_drive_controller's. 1 = kinematic; the slip "
            "of a skid-steer calls for about 1 + L^2/W^2 (skidsteer_sim_track_table).",
            minimum=0.0,
            maximum=10.0,
            minimum_exclusive=True,
        ),
    )
    wheel_joint_names: tuple[str, ...] = declare(
        ("front_left_wheel_joint", "rear_left_wheel_joint", "front_right_wheel_joint",
         "rear_right_wheel_joint"),
        ParameterSpec("", "Names of the wheel joints 1-4 (left-front, left-rear, right-front, "
                      "right-rear) in joint_states, as the robot's URDF names them.", length=4,
                      allowed_text="4 distinct non-empty names", read_only=True))  # fmt: skip

    def __post_init__(self) -> None:
        validate_fields(self)

    @property
    def tick_period(self) -> float:
        """1 / update_rate, s."""
        return 1.0 / self.update_rate
