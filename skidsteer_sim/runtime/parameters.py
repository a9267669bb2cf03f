"""The node's parameter table: rates, frames, covariances, commands, recording (no ROS).

The ROS adapter declares these (and the model's) as ROS parameters; see
:mod:`skidsteer_sim.ros.parameters`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from skidsteer_sim.parameter_spec import (
    ParameterError,
    ParameterSpec,
    declare,
    spec_of,
    validate_fields,
)

BAG_STORAGES = ("mcap", "sqlite3")  # the storages a bag is written in; bag/writer.py maps them


def _per_axis(unit: str, description: str, maximum: float) -> Any:
    """An x, y, z noise density of the IMU, 0 by default (noise-free)."""
    spec = ParameterSpec(unit, description, minimum=0.0, maximum=maximum, length=3)
    return declare((0.0, 0.0, 0.0), spec)


def _limit(ros_name: str, default: float, unit: str, description: str, **bounds: Any) -> Any:
    """A cmd_vel limit under diff_drive_controller's dotted name; infinite = no limit."""
    return declare(default, ParameterSpec(unit, description, ros_name=ros_name, **bounds))


@dataclass(frozen=True, slots=True)
class NodeParameters:
    """Parameters of the ROS 2 node beyond the model: rates, frames, covariances, commands."""

    update_rate: float = declare(
        100.0,
        ParameterSpec(
            "Hz",
            "Fixed tick rate of the simulation on the node's clock; every tick integrates "
            "1/update_rate s and publishes every topic. Higher = finer command sampling, more CPU. "
            "At least 0.1 Hz: a slower tick would outlast every timeout and report.",
            minimum=0.1,
            maximum=10000.0,
        ),
    )
    max_clock_jump: float = declare(
        1.0,
        ParameterSpec(
            "s",
            "Real-time mode: a tick later than this is a clock jump (a /clock restarted or "
            "moved forward, use_sim_time switched, a suspended machine), not load: the "
            "schedule re-anchors on the new time instead of catching up, the watchdog keeps "
            "each command's age, and /diagnostics reports it. Shorter lateness is made up, "
            "tick by tick. A clock going back always re-anchors.",
            minimum=0.001,
            maximum=3600.0,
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
    footprint_frame_id: str = declare(
        "base_footprint",
        ParameterSpec(
            "",
            "The REP-105 footprint frame of robot_description: on the ground under "
            "base_frame_id (a fixed joint, wheel_radius below it). Empty = none.",
            allowed_text="a string other than base_frame_id and odom_frame_id, or empty",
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
            allowed_text="a path without leading or trailing spaces; empty = no recording",
            read_only=True,
        ),
    )
    bag_storage: str = declare(
        "mcap",
        ParameterSpec(
            "",
            "Storage of the bag: 'mcap' (Jazzy's default) or 'sqlite3'.",
            choices=BAG_STORAGES,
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
        ParameterSpec("", "Names of the wheel joints in joint_states, as the robot's URDF "
                      "names them: the left side front to back, then the right (four wheels: "
                      "left-front, left-rear, right-front, right-rear); one per wheel, "
                      "2 x axle_count.", allowed_text="distinct non-empty names, one per wheel",
                      read_only=True))  # fmt: skip

    publish_tf: bool = declare(
        True,
        ParameterSpec(
            "",
            "Publish the odom -> base transform on /tf every tick (tf2_msgs/TFMessage), as "
            "diff_drive_controller's enable_odom_tf. Needs tf2_msgs (a ROS install, or "
            "skidsteer_sim_build_interfaces); without it the node says once that /tf is off.",
            allowed_text="true or false",
            read_only=True,
        ),
    )
    tf_frame_prefix: str = declare(
        "",
        ParameterSpec(
            "",
            "Prefix of every frame id the node publishes (odom, base, IMU, wheels), as "
            "diff_drive_controller's tf_frame_prefix; e.g. 'robot1/'. Empty: none.",
            allowed_text="a string; empty = no prefix",
        ),
    )
    publish_wheel_tf: bool = declare(
        False,
        ParameterSpec(
            "",
            "Also publish base -> wheel transforms on /tf (the wheel joints of "
            "robot_description at the encoder angles), so RViz turns the wheels without "
            "robot_state_publisher. Leave false when robot_state_publisher runs.",
            allowed_text="true or false",
            read_only=True,
        ),
    )
    publish_imu: bool = declare(
        True,
        ParameterSpec(
            "",
            "Publish imu (sensor_msgs/Imu): gyro, accelerometer (with gravity on z) and the "
            "yaw integrated from the gyro, at the mass centre, every tick.",
            allowed_text="true or false",
            read_only=True,
        ),
    )
    imu_frame_id: str = declare(
        "",
        ParameterSpec(
            "",
            "header.frame_id of imu (prefixed by tf_frame_prefix). Empty: the base frame.",
            allowed_text="a string; empty = base_frame_id",
        ),
    )
    imu_gyro_noise_density: tuple[float, ...] = _per_axis(
        "rad/s/sqrt(Hz)",
        "Gyro white-noise density per axis (x, y, z); a sample's standard deviation is "
        "density * sqrt(update_rate). 0 = noise-free.",
        10.0,
    )
    imu_gyro_bias_random_walk: tuple[float, ...] = _per_axis(
        "rad/s^2/sqrt(Hz)",
        "Gyro bias random walk per axis (x, y, z): the bias drifts by density * sqrt(dt) per "
        "tick. 0 = no drift.",
        10.0,
    )
    imu_accel_noise_density: tuple[float, ...] = _per_axis(
        "m/s^2/sqrt(Hz)",
        "Accelerometer white-noise density per axis (x, y, z). 0 = noise-free.",
        100.0,
    )
    imu_accel_bias_random_walk: tuple[float, ...] = _per_axis(
        "m/s^3/sqrt(Hz)",
        "Accelerometer bias random walk per axis (x, y, z). 0 = no drift.",
        100.0,
    )
    encoder_ticks_per_revolution: int = declare(
        0,
        ParameterSpec(
            "1",
            "Counts per wheel revolution of the encoders behind joint_states and odom/wheel: "
            "angles are whole counts, speeds count differences per tick. 0 = ideal encoders.",
            minimum=0, maximum=10_000_000,
        ),
    )  # fmt: skip
    encoder_speed_noise: float = declare(
        0.0,
        ParameterSpec(
            "rad/s",
            "Standard deviation of white noise on each measured wheel speed (joint_states "
            "velocity, and what odom/wheel integrates). 0 = noise-free.",
            minimum=0.0, maximum=100.0,
        ),
    )  # fmt: skip
    odom_twist_noise: tuple[float, ...] = declare(
        (0.0, 0.0, 0.0),
        ParameterSpec(
            "m/s, m/s, rad/s",
            "Standard deviations of white noise on odom's twist (vx, vy, yaw rate), for a "
            "reference that measures like motion capture or lidar odometry (calibration "
            "studies). The pose, /tf and the dynamics stay exact. 0 = the true twist.",
            minimum=0.0, maximum=10.0, length=3,
        ),
    )  # fmt: skip
    noise_seed: int = declare(
        0,
        ParameterSpec(
            "1",
            "Seed of the IMU, encoder and odom twist noise: the same seed and inputs give the same "
            "messages, run after run.",
            minimum=0, maximum=2**31 - 1, read_only=True,
        ),
    )  # fmt: skip
    linear_x_max_velocity: float = _limit(
        "linear.x.max_velocity",
        math.inf,
        "m/s",
        "cmd_vel limit (diff_drive_controller's name): largest forward speed. inf = no limit.",
        minimum=0.0,
    )
    linear_x_min_velocity: float = _limit(
        "linear.x.min_velocity",
        -math.inf,
        "m/s",
        "cmd_vel limit: most negative (reverse) speed. -inf = no limit.",
        maximum=0.0,
    )
    linear_x_max_acceleration: float = _limit(
        "linear.x.max_acceleration",
        math.inf,
        "m/s^2",
        "cmd_vel limit: largest rate at which the commanded magnitude grows (forward and "
        "reverse alike). inf = no limit.",
        minimum=0.0,
        minimum_exclusive=True,
    )
    linear_x_max_deceleration: float = _limit(
        "linear.x.max_deceleration",
        -math.inf,
        "m/s^2",
        "cmd_vel limit, negative as diff_drive_controller's: fastest rate at which the "
        "commanded magnitude shrinks (also after the watchdog). -inf = no limit.",
        maximum=0.0,
        maximum_exclusive=True,
    )
    linear_x_max_jerk: float = _limit(
        "linear.x.max_jerk",
        math.inf,
        "m/s^3",
        "cmd_vel limit: largest rate of change of the commanded acceleration, both signs. "
        "inf = no limit.",
        minimum=0.0,
        minimum_exclusive=True,
    )
    angular_z_max_velocity: float = _limit(
        "angular.z.max_velocity",
        math.inf,
        "rad/s",
        "cmd_vel limit (diff_drive_controller's name): largest counter-clockwise yaw rate. "
        "inf = no limit.",
        minimum=0.0,
    )
    angular_z_min_velocity: float = _limit(
        "angular.z.min_velocity",
        -math.inf,
        "rad/s",
        "cmd_vel limit: most negative yaw rate (clockwise). -inf = no limit.",
        maximum=0.0,
    )
    angular_z_max_acceleration: float = _limit(
        "angular.z.max_acceleration",
        math.inf,
        "rad/s^2",
        "cmd_vel limit: largest rate at which the commanded magnitude grows (forward and "
        "reverse alike). inf = no limit.",
        minimum=0.0,
        minimum_exclusive=True,
    )
    angular_z_max_deceleration: float = _limit(
        "angular.z.max_deceleration",
        -math.inf,
        "rad/s^2",
        "cmd_vel limit, negative as diff_drive_controller's: fastest rate at which the "
        "commanded magnitude shrinks (also after the watchdog). -inf = no limit.",
        maximum=0.0,
        maximum_exclusive=True,
    )
    angular_z_max_jerk: float = _limit(
        "angular.z.max_jerk",
        math.inf,
        "rad/s^3",
        "cmd_vel limit: largest rate of change of the commanded acceleration, both signs. "
        "inf = no limit.",
        minimum=0.0,
        minimum_exclusive=True,
    )

    def __post_init__(self) -> None:
        validate_fields(self)
        self._check_frames_differ()
        self._check_bag_path()

    def _check_bag_path(self) -> None:
        """A blank or space-padded bag_path is a typo, not a folder named by spaces."""
        if self.bag_path != self.bag_path.strip():
            message = (
                f"parameter 'bag_path' = {self.bag_path!r} is invalid: allowed is a path "
                "without leading or trailing spaces, or empty (no recording)"
            )
            raise ParameterError(message)

    def _check_frames_differ(self) -> None:
        """odom, base and footprint frames are three frames: a tree cannot repeat a name."""
        if self.base_frame_id == self.odom_frame_id:
            message = (
                f"parameter 'base_frame_id' = {self.base_frame_id!r} is invalid: it must "
                "differ from odom_frame_id (odom -> base is the transform published)"
            )
            raise ParameterError(message)
        if self.footprint_frame_id in (self.base_frame_id, self.odom_frame_id):
            message = (
                f"parameter 'footprint_frame_id' = {self.footprint_frame_id!r} is invalid: "
                "it must differ from base_frame_id and odom_frame_id (or be empty)"
            )
            raise ParameterError(message)

    @property
    def tick_period(self) -> float:
        """1 / update_rate, s."""
        return 1.0 / self.update_rate


def pose_refusal(x: float, y: float) -> str:
    """Why a pose cannot be placed ('' if it can): the range of initial_x and initial_y.

    initialpose and ~/set_pose place the robot as the initial pose does, so one range
    holds for both (a pose of 1e308 m would trip the numerical guard on the first tick).
    """
    for axis, value in (("x", x), ("y", y)):
        spec = spec_of(NodeParameters, f"initial_{axis}")
        low, high = spec.minimum, spec.maximum
        if low is not None and high is not None and not low <= value <= high:
            return (
                f"{axis} = {value:g} m is outside {low:g} <= {axis} <= {high:g} "
                f"(initial_{axis}'s range)"
            )
    return ""
